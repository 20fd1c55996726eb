"""Real peak-pressure statistics for the calibration of the pad simulator (notebook 07).

Computes the unit-free statistics of :func:`footsee.calibration.footprint_statistics`
on real plantar pressure and writes them, with their uncertainties and the
source files named, to ``figures/calibration_stats.json`` (derived data, small;
the raw recordings stay in the shared data folder):

* **MUN104** (``pressure/mun104_template/MUN104L.csv``; Pataky et al. 2011,
  Gait & Posture 33:418): the mean peak-pressure template of 104 barefoot
  subjects. Its statistics are the calibration target ``y``.
* **F-Scan** (``pressure/footpress_fscan/FrasP01L.asf``): one subject's left
  foot, in-shoe, five complete stance phases. The statistics of each stance's
  peak image give the **step-to-step spread** ``sd_within``; the stances'
  median force curve and centre-of-pressure progression are recorded under
  ``stance`` (they are the defaults of :class:`footsee.calibration.StanceProfile`).
* **SpeedPP2DS** (optional package ``jiku-data``; Pataky et al. 2008,
  J Biomech 41:1987): ten barefoot subjects, twenty normal-speed trials each.
  The standard deviation of the subjects' median statistics is the
  **between-subject spread** ``sd_between``. Without the package it is
  replaced by the difference between F-Scan's mean and MUN104 (one subject's
  deviation from the population), and the JSON says so.

The observation error of each statistic is ``sigma = sqrt(sd_between^2 +
sd_within^2)``: how far one foot's stance may lie from the population's
template. Unless ``--no-sim-check`` is given, the statistics of the full
simulator (:func:`~footsee.synth.pad_model.simulate_pad` on the Bandai walk,
via ``experiments/validate_pad.py``; skipped with a note if unavailable) at its
default parameters are recorded too, next to the forward model's, to show the
forward model's discrepancy. They are a snapshot of the simulator when the
script ran: rerun it after changing ``pad_model``.

Run ``python experiments/calibration_stats.py`` to write the JSON, then the
corner plot ``figures/calibration_corner.png`` (an MCMC run from the JSON;
``--stats-only`` / ``--corner-only`` do one of the two).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

# The experiments folder is not a package on sys.path when run as a file.
_ROOT = Path(__file__).resolve().parent.parent
if str(_ROOT) not in sys.path:
    sys.path.insert(0, str(_ROOT))

from footsee.calibration import (  # noqa: E402
    CONTACT_FRACTION,
    DEFAULT_STATS_PATH,
    DEFAULT_THETA,
    EXTRA_STAT_NAMES,
    FOOT_BANDS,
    PARAMETER_NAMES,
    STAT_DESCRIPTIONS,
    STAT_NAMES,
    corner_plot,
    footprint_axis,
    footprint_statistics,
    load_stats,
    run_mcmc,
    simulate_statistics,
)
from footsee.paths import PROJECT_ROOT, shared_path  # noqa: E402

FSCAN_LEFT = ("pressure", "footpress_fscan", "FrasP01L.asf")
MUN104_LEFT = ("pressure", "mun104_template", "MUN104L.csv")
#: A stance: consecutive frames whose total load exceeds this fraction of the recording's peak.
LOAD_FRACTION = 0.05
#: Times (fraction of stance) of the recorded force and COP knots.
KNOT_TIMES = np.linspace(0.0, 1.0, 11)
ALL_STATS = STAT_NAMES + EXTRA_STAT_NAMES


def stance_runs(total: np.ndarray, fraction: float = LOAD_FRACTION, min_frames: int = 5) -> list[slice]:
    """Complete stance phases: runs above ``fraction`` of the peak load, not touching either end."""
    on = np.asarray(total, dtype=float) > fraction * float(np.max(total))
    runs, start = [], None
    for i, v in enumerate(np.append(on, False)):
        if v and start is None:
            start = i
        elif not v and start is not None:
            if start > 0 and i < on.size and i - start >= min_frames:
                runs.append(slice(start, i))
            start = None
    return runs


def _stats(peak, pitch) -> dict:
    d = footprint_statistics(peak, pitch)
    return {k: float(d[k]) for k in ALL_STATS + ("length", "width")}


def _summary(rows: list[dict]) -> dict:
    out = {}
    for k in ALL_STATS:
        v = np.array([r[k] for r in rows], dtype=float)
        v = v[np.isfinite(v)]
        out[k] = {"mean": float(v.mean()), "median": float(np.median(v)),
                  "sd": float(v.std(ddof=1)) if v.size > 1 else float("nan"), "n": int(v.size)}
    return out


def fscan_statistics(path=None) -> dict:
    """Per-stance statistics of the F-Scan left recording, and its median stance profile."""
    from footsee.io.tekscan import read_tekscan

    path = Path(path) if path is not None else shared_path(*FSCAN_LEFT)
    field = read_tekscan(path)
    v = field.loaded()
    pitch = (field.row_pitch, field.col_pitch)
    runs = stance_runs(v.sum(axis=(1, 2)))
    rows, force, cop, dur = [], [], [], []
    for r in runs:
        st = v[r]
        peak = st.max(axis=0)
        rows.append(_stats(peak, pitch))
        ax = footprint_axis(peak, pitch)
        F = st.sum(axis=(1, 2))
        rr, cc = np.indices(st.shape[1:])
        cop_pts = np.column_stack([(st * rr).sum(axis=(1, 2)) / F * pitch[0], (st * cc).sum(axis=(1, 2)) / F * pitch[1]])
        t = (np.arange(st.shape[0]) + 0.5) / st.shape[0]
        force.append(np.interp(KNOT_TIMES, t, F / F.max()))
        cop.append(np.interp(KNOT_TIMES, t, ax.along(cop_pts)))
        dur.append(st.shape[0] / field.rate)
    return {
        "file": "/".join(FSCAN_LEFT),
        "what": "Tekscan F-Scan in-shoe insole, left foot, overground walking; one subject",
        "pitch_m": list(pitch), "rate_hz": field.rate, "n_stances": len(runs),
        "per_stance": rows, "summary": _summary(rows),
        "stance": {
            "duration_s_median": float(np.median(dur)),
            "knot_times": KNOT_TIMES.round(3).tolist(),
            "force_median": np.median(force, axis=0).round(3).tolist(),
            "cop_along_median": np.median(cop, axis=0).round(3).tolist(),
        },
    }


def mun104_statistics(path=None) -> dict:
    from footsee.io.plantar import read_mun104

    path = Path(path) if path is not None else shared_path(*MUN104_LEFT)
    f = read_mun104(path)
    return {"file": "/".join(MUN104_LEFT),
            "what": "MUN104 mean peak-pressure template of 104 barefoot subjects (Pataky et al. 2011), left; "
                    "pitch assumed 5 mm (unit-free statistics need only square sensels)",
            "values": _stats(f.values[0], (f.row_pitch, f.col_pitch))}


def speedpp2ds_statistics() -> dict | None:
    """Between-subject spread from SpeedPP2DS (jiku-data), or None without the package."""
    from footsee.io import jiku

    if not jiku.jiku_available():
        return None
    subjects, within = [], []
    for s in range(jiku.N_SUBJECTS):
        trials = [t["trial"] for t in jiku.speedpp2ds_trials(s) if t["speed_name"] == "normal"]
        rows = []
        for tr in trials:
            f = jiku.read_speedpp2ds(s, tr)
            rows.append(_stats(f.values.max(axis=0), (f.row_pitch, f.col_pitch)))
        summ = _summary(rows)
        subjects.append({k: summ[k]["median"] for k in ALL_STATS} | {"n_trials": len(rows)})
        within.append({k: summ[k]["sd"] for k in ALL_STATS})
    between = {k: float(np.std([r[k] for r in subjects], ddof=1)) for k in ALL_STATS}
    return {
        "package": "jiku-data (SpeedPP2DS, Pataky et al. 2008, J Biomech 41:1987)",
        "what": "10 barefoot subjects, normal-speed trials on a floor plate; per subject the median statistic "
                "over its trials; pitch assumed 5.08 mm",
        "subject_medians": subjects,
        "mean_of_subjects": {k: float(np.mean([r[k] for r in subjects])) for k in ALL_STATS},
        "sd_between_subjects": between,
        "mean_sd_within_subject": {k: float(np.nanmean([w[k] for w in within])) for k in ALL_STATS},
    }


def simulator_check() -> dict | None:
    """The full simulator's statistics on the Bandai walk at default parameters (validate_pad's stances)."""
    try:
        from experiments.validate_pad import simulated_stances
        sim = simulated_stances()
    except Exception as e:  # the check is optional: missing data or a changed helper script
        return {"unavailable": f"{type(e).__name__}: {e}"}
    rows = []
    for st in sim.stances:
        try:
            rows.append(_stats(st.max(axis=0), sim.pitch))
        except Exception:
            continue
    return {"what": "simulate_pad on the Bandai walk (dataset-1_walk_normal_001.bvh), virtual 5.08 mm plates, "
                    "default PadModelParams; experiments/validate_pad.py simulated_stances()",
            "n_stances": len(rows), "summary": _summary(rows),
            "forward_model_at_defaults": dict(zip(STAT_NAMES, simulate_statistics(DEFAULT_THETA).round(4).tolist()))}


def build(sim_check: bool = True) -> dict:
    fs = fscan_statistics()
    mun = mun104_statistics()
    spp = speedpp2ds_statistics()
    y = {k: mun["values"][k] for k in ALL_STATS}
    sd_within = {k: fs["summary"][k]["sd"] for k in ALL_STATS}
    if spp is not None:
        sd_between = spp["sd_between_subjects"]
        basis = ("sigma^2 = sd_between^2 + sd_within^2: sd_between = SD of the 10 SpeedPP2DS subjects' "
                 "median statistics (barefoot); sd_within = SD over the 5 F-Scan stances (one subject)")
    else:
        sd_between = {k: abs(fs["summary"][k]["mean"] - y[k]) for k in ALL_STATS}
        basis = ("sigma^2 = sd_between^2 + sd_within^2: SpeedPP2DS not installed, so sd_between = "
                 "|F-Scan mean - MUN104| (one subject's deviation from the population template); "
                 "sd_within = SD over the 5 F-Scan stances")
    sigma = {k: float(np.hypot(sd_between[k], sd_within[k])) for k in ALL_STATS}
    doc = {
        "description": "Unit-free peak-pressure statistics of real feet for the Bayesian calibration of the pad "
                       "simulator's plantar shape (footsee/calibration.py, notebooks/07_calibration.ipynb). "
                       "Derived data; the raw recordings are not copied.",
        "generated_by": "experiments/calibration_stats.py",
        "definitions": {k: STAT_DESCRIPTIONS[k] for k in ALL_STATS},
        "settings": {"contact_fraction": CONTACT_FRACTION, "foot_bands": {k: list(v) for k, v in FOOT_BANDS.items()},
                     "fitted": list(STAT_NAMES), "reported_only": list(EXTRA_STAT_NAMES)},
        "target": {
            "source": "MUN104L.csv (value); " + ("SpeedPP2DS + F-Scan (sigma)" if spp else "F-Scan (sigma)"),
            "values": {k: round(y[k], 4) for k in ALL_STATS},
            "sigma": {k: round(sigma[k], 4) for k in ALL_STATS},
            "sd_between": {k: round(sd_between[k], 4) for k in ALL_STATS},
            "sd_within": {k: round(sd_within[k], 4) for k in ALL_STATS},
            "sigma_basis": basis,
        },
        "sources": {"mun104": mun, "fscan": fs, "speedpp2ds": spp},
    }
    if sim_check:
        doc["simulator_check"] = simulator_check()
    return doc


def _round(x):
    if isinstance(x, float):
        return round(x, 4)
    if isinstance(x, dict):
        return {k: _round(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_round(v) for v in x]
    return x


def write_json(doc: dict, path: Path = DEFAULT_STATS_PATH) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(_round(doc), indent=1) + "\n", encoding="utf-8")
    tmp.replace(path)
    return path


def write_corner(path: Path = PROJECT_ROOT / "figures" / "calibration_corner.png", nwalkers: int = 24,
                 nsteps: int = 400, seed: int = 0) -> Path:
    """Run the MCMC on the JSON's target and save a corner plot (about 0.1 MB)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    res = run_mcmc(load_stats(), nwalkers=nwalkers, nsteps=nsteps, seed=seed)
    fig = corner_plot(res.samples, PARAMETER_NAMES, truths=DEFAULT_THETA)
    fig.suptitle(f"posterior of the plantar shape given MUN104 (emcee, {nwalkers} x {nsteps}, "
                 f"burn {res.burn}); red: simulator defaults", fontsize=10)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=85, bbox_inches="tight")
    plt.close(fig)
    for row in res.summary():
        print(f"{row['parameter']:<20} default {row['default']:.3f}  median {row['median']:.3f}  "
              f"68% [{row['low68']:.3f}, {row['high68']:.3f}]  tau {row['tau']:.1f}")
    print(f"acceptance {res.acceptance_fraction.mean():.2f}, tau reliable: {res.autocorr_reliable}")
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stats-only", action="store_true", help="write the JSON only")
    ap.add_argument("--corner-only", action="store_true", help="only the corner plot, from the existing JSON")
    ap.add_argument("--no-sim-check", action="store_true", help="skip the full simulator's statistics")
    a = ap.parse_args(argv)
    if not a.corner_only:
        doc = build(sim_check=not a.no_sim_check)
        p = write_json(doc)
        t = doc["target"]
        for k in ALL_STATS:
            print(f"{k:<13} y {t['values'][k]:.3f}  sigma {t['sigma'][k]:.3f}  "
                  f"(between {t['sd_between'][k]:.3f}, within {t['sd_within'][k]:.3f})")
        print(f"wrote {p.relative_to(PROJECT_ROOT)}")
    if not a.stats_only:
        p = write_corner()
        print(f"wrote {p.relative_to(PROJECT_ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
