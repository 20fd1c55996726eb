"""Validate the pad simulator against real plantar pressure (unit-free metrics).

Real data (``../shared/data``, see its MANIFEST):

* the Tekscan F-Scan **in-shoe** recording of a left foot walking overground
  (``FrasP01L.asf``, 5.08 mm, 31.25 Hz, kPa; 5 complete stance phases);
* the MUN104 template (mean peak plantar pressure of 104 subjects, barefoot;
  unit and pitch unknown);
* the SpeedPP2DS **barefoot** floor-plate trials of the optional package
  ``jiku-data`` (Pataky et al. 2008, J Biomech 41:1987; read by
  :mod:`footsee.io.jiku`): 10 subjects, one foot contact per trial, 500 Hz,
  unit and pitch not stated. The reader assumes 5.08 mm square sensels; then
  the peak footprints are 244-301 mm long with a median length/width of 2.9
  (F-Scan 3.1, the simulation 3.0), while the 7.62 x 5.08 mm sensels of some
  plates would make their length/width 1.9 or 4.3. Used here: the 20
  normal-speed trials of every subject (:func:`speedpp2ds_stances`; 200
  stances of 0.53-0.69 s).

Simulated data: the Bandai-Namco walk ``dataset-1_walk_normal_001.bvh``
retargeted to the common skeleton, run through
:func:`footsee.synth.pad_model.simulate_pad` on a *virtual plate* under each
stance foot (5.08 mm pitch like F-Scan, 60 Hz: the walk travels metres, the
paper's pad would lose it). Right-foot stances are mirrored to look like left
ones.

Every metric is unit-free or in seconds, computed the same way for real and
simulated stances by :func:`stance_metrics` / :func:`footprint_metrics`
(:func:`arch_indices` for the arch rows).
Tolerance ranges come from the real data's spread and the gait literature
only (:func:`tolerance`, :data:`LITERATURE`, :data:`REAL_MARGIN`), never from
the simulator's output. The ``reference`` column of the table names the
source of every row's range.

Why the footprint-shape rows use a barefoot reference
-----------------------------------------------------
The Hu moments of the binary contact image (``hu1``, ``hu2`` at mid-stance,
``hu1_peak``, ``hu2_peak`` of the peak footprint) measure the footprint's
*shape*, and that depends on what the foot stands on. In a shoe the insole
fills the arch, so F-Scan's mid-stance footprint is one compact blob (Hu1
0.45-0.53 over its 5 stances). FootSee's user stands barefoot on a floor pad,
where the arch band is low or unloaded: at mid-stance the image is often a
heel blob and a forefoot blob (or, after an early heel-off, the forefoot
alone). On SpeedPP2DS the subject medians of mid-stance Hu1 run 0.25-1.23
(median of subjects 0.70; 7 of 10 subjects above F-Scan's largest stance
value 0.53, 2 above 1.2, where the in-shoe F-Scan tolerance stopped at 0.63).
F-Scan is therefore the wrong reference for these four rows: their tolerance
is the SpeedPP2DS range over subjects
(:data:`FOOTPRINT_SHAPE`, :func:`subject_medians`; the same
:func:`tolerance` rule, range +- :data:`REAL_MARGIN` of the median), and
F-Scan's in-shoe values stay in the table's ``fscan`` columns for comparison,
not as a tolerance. Every other row keeps F-Scan / MUN104 / the literature.

Pitch and rate of SpeedPP2DS. Its assumed 5.08 mm pitch equals the virtual
plate's (and F-Scan's), so the contact images are sampled alike; the trials
still go through the area-weighted :func:`footsee.resample.resample_grid`
onto the simulated plate's pitch (an exact identity at 5.08 mm, a real
regridding if another pitch is assumed). Hu moments of a binary image are
scale invariant up to sampling, so only the pixel count across the foot
matters, and it is the same here. The 500 Hz rate is kept: mid-stance is one
frame (frame ``T // 2`` of the stance, 2 ms from 50 % at 500 Hz vs 8 ms at the
simulation's 60 Hz) and the peak footprint a maximum over frames, neither of
which depends on the rate beyond that sampling of the instant. Hu1 and Hu2 are
invariant to mirroring, so which foot a SpeedPP2DS trial holds does not
matter. The pitch *assumption*, however, matters: were the sensels 5.08 mm
front-back x 7.62 mm across (length/width 1.9), the subject
medians of mid-stance Hu1 would be 0.28-0.93 instead (``pitch`` and
``to_pitch`` of :func:`speedpp2ds_stances` make that check one call).

The arch: arch index and Chippaux-Smirak index
----------------------------------------------
Hu moments describe a whole shape, and the barefoot range of subjects is so
wide (mid-stance Hu1 0.11..1.37) that those rows can barely fail and do not
tell a filled arch from an open one. Two published footprint indices measure
the arch itself, on the peak footprint (contact image of the peak-pressure
image, :data:`CONTACT_FRACTION`, toes excluded), both by
:func:`arch_indices`, which :func:`footprint_metrics` calls on its oriented
principal axis -- one function for F-Scan, SpeedPP2DS, MUN104 and the
simulation:

* ``arch_index`` (Cavanagh & Rodgers 1987, J Biomech 20:547): the footprint
  length without toes, between the tangents to the back of the heel and the
  front of the forefoot (perpendicular to the foot axis), in thirds;
  AI = midfoot-third contact area / area of all three thirds. Published:
  mean 0.230, SD 0.046 over 107 subjects; normal 0.21-0.26, high arch
  <= 0.21, flat >= 0.26.
* ``chippaux_smirak`` (CSI; e.g. Forriol & Pascual 1990, Foot Ankle 11:101):
  least contact width across the midfoot third / greatest across the
  forefoot third; 0 for a print interrupted at the arch; normal ~0.25-0.45.

Toes (cut off by hand in the paper) by a rule: along the axis, the widest
one-sensel band of the front half of the print is the metatarsal-head row,
and the toe line is the deepest valley of the contact-width profile in front
of it (the toe sulcus, or the empty band between ball and toe prints);
contact from there on is the toes (details, and the no-valley case, in
:func:`arch_indices`; known answers on footprints of rectangles in the
tests). The rule finds toes in 199 of the 200 SpeedPP2DS prints (toes 7-28 %
of the print's area) and in all 5 F-Scan ones (10-12 %).

The tolerance is the rule of the Hu rows: the range of the 10 SpeedPP2DS
subject medians +- :data:`REAL_MARGIN` of their median, clipped to the
indices' floor 0. Measured: subject medians AI 0.005-0.258 (median 0.14),
CSI 0-0.404 (6 of 10 subjects 0), so the tolerance is AI 0..0.286 and CSI
0..0.404. Its low side cannot fail -- two subjects' prints are nearly
interrupted at the arch (AI 0.005, 0.02), as healthy high-arched feet can be
(Wong et al. 2012, Physiother Can 64:280: AI 0.017-0.370 over 22 feet) --,
its high side can: a print whose midfoot is as wide as its forefoot (a flat
foot; AI 0.38, CSI 1 for the rectangles of the tests) fails both. The literature ranges
(:data:`ARCH_LITERATURE`) are a cross-check in the table's ``literature`` /
``in_literature`` columns, not a bound: Cavanagh & Rodgers' normal band
holds only 1 of the 10 barefoot subject medians (their ink prints of
standing subjects record any skin contact; these are pressure prints of
walking), and where the two disagree the bound is the real data's. The
barefoot values hardly depend on the analysis choices: with any non-zero
pressure as contact the subject medians of AI are 0.012-0.261, with sensels
assumed 7.62 mm across 0.005-0.257. F-Scan in-shoe (AI 0.24-0.25, CSI
0.33-0.35) lies inside the barefoot range (the subject with the fullest arch
has AI 0.26, CSI 0.40): at 5 % contact the insole's arch is not fuller than
a barefoot one, so these rows do not single it out either; it is shown for
comparison only.

Run ``python -m experiments.validate_pad`` (or the file) to write
``figures/pad_validation.csv`` and ``figures/pad_validation.png``.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np

# The experiments folder is not a package on sys.path when run as a file.
_ROOT = Path(__file__).resolve().parent.parent
if str(_ROOT) not in sys.path:
    sys.path.insert(0, str(_ROOT))

from footsee.paths import PROJECT_ROOT  # noqa: E402

from experiments.footprint_metrics import (CONTACT_FRACTION, arch_indices, footprint_metrics,  # noqa: E402
                                           hu_binary, profile_correlation)
from experiments.pad_stances import (SPEEDPP2DS_CONDITION, Stances, fscan_stances, mun104_peak,  # noqa: E402
                                     simulated_stances, speedpp2ds_stances, subject_medians)


# ---------------------------------------------------------------------------
# The table
# ---------------------------------------------------------------------------

#: Literature ranges (low, high, source) where the gait literature gives one;
#: the tolerance of a metric is the union of its literature range and the real
#: data's range widened by :data:`REAL_MARGIN` (see :func:`tolerance`).
LITERATURE = {
    "stance_s": (0.55, 0.85, "Perry & Burnfield 2010: stance ~60 % of a 0.95-1.3 s cycle at free speed"),
    "cop_start": (0.0, 0.20, "initial contact on the posterior heel"),
    "cop_end": (0.70, 1.0, "toe-off under the hallux / first metatarsal head"),
    "peak1_time": (15.0, 35.0, "Winter 2009 / Perry & Burnfield 2010: loading-response peak"),
    "valley_time": (40.0, 60.0, "Winter 2009 / Perry & Burnfield 2010: mid-stance valley"),
    "peak2_time": (65.0, 85.0, "Winter 2009 / Perry & Burnfield 2010: push-off peak"),
    "valley_peak_ratio": (0.60, 0.90, "Winter 2009: valley ~0.7-0.8 BW vs peaks ~1.1-1.25 BW; "
                                      "deeper at faster speeds"),
    "rank_ok": (1.0, 1.0, "heel and forefoot peaks above the midfoot's"),
}
#: Widening of the real data's range: +- this fraction of the real median (one
#: F-Scan subject; inter-subject CVs of plantar-pressure and GRF metrics are
#: ~10-30 %).
REAL_MARGIN = 0.20

#: (metric, real sources of its tolerance) in table order: "fscan", "mun104"
#: or both, or "speedpp2ds" (the barefoot subjects' medians) for
#: :data:`FOOTPRINT_SHAPE`.
METRICS = (
    ("stance_s", ("fscan",)),
    ("area_ratio", ("fscan", "mun104")),
    ("heel_peak", ("fscan", "mun104")),
    ("midfoot_peak", ("fscan", "mun104")),
    ("forefoot_peak", ("fscan", "mun104")),
    ("midfoot_heel_ratio", ("fscan", "mun104")),
    ("rank_ok", ("fscan", "mun104")),
    ("cop_start", ("fscan",)),
    ("cop_end", ("fscan",)),
    ("cop_mid_time", ("fscan",)),
    ("peak1_time", ("fscan",)),
    ("valley_time", ("fscan",)),
    ("peak2_time", ("fscan",)),
    ("valley_peak_ratio", ("fscan",)),
    ("hu1", ("speedpp2ds",)),
    ("hu2", ("speedpp2ds",)),
    ("hu1_peak", ("speedpp2ds",)),
    ("hu2_peak", ("speedpp2ds",)),
    ("arch_index", ("speedpp2ds",)),
    ("chippaux_smirak", ("speedpp2ds",)),
    ("profile_r_mun104", ("fscan",)),
)
#: The footprint-shape metrics (Hu moments of the binary contact image): their
#: tolerance is the barefoot SpeedPP2DS range over subjects, not the in-shoe
#: F-Scan one (module docstring). MUN104 (a 104-subject *mean* image, whose
#: binary footprint is no real foot's) is shown for comparison only.
FOOTPRINT_SHAPE = ("hu1", "hu2", "hu1_peak", "hu2_peak")
#: The arch metrics of the peak footprint (:func:`arch_indices`): their
#: tolerance is the barefoot SpeedPP2DS range over subjects too; the
#: literature ranges of :data:`ARCH_LITERATURE` are a cross-check shown in the
#: table (``literature``, ``in_literature``), not part of the tolerance.
ARCH_METRICS = ("arch_index", "chippaux_smirak")
#: Metrics whose tolerance is the barefoot reference (SpeedPP2DS subject medians).
BAREFOOT_METRICS = FOOTPRINT_SHAPE + ARCH_METRICS
#: Published ranges of the arch metrics (low, high, source), for comparison
#: only: they come from ink / photo footprints of standing subjects, whose
#: contact is any touch of the skin, not a pressure above a fraction of the
#: peak, so they need not hold for pressure-plate footprints of walking.
ARCH_LITERATURE = {
    "arch_index": (0.21, 0.26, "Cavanagh & Rodgers 1987 (J Biomech 20:547), 107 subjects: mean 0.230, "
                               "SD 0.046; normal 0.21-0.26, high arch <= 0.21, flat >= 0.26"),
    "chippaux_smirak": (0.25, 0.45, "Forriol & Pascual 1990 (Foot Ankle 11:101): normal ~0.25-0.45"),
}
#: Names of the real sources in the table's ``reference`` column.
SOURCE_NAMES = {"fscan": "F-Scan", "mun104": "MUN104", "speedpp2ds": "SpeedPP2DS barefoot"}


def tolerance(metric: str, real_values) -> tuple[float, float, str]:
    """The accepted range of a metric from the real values and the literature.

    ``[min(real) - m, max(real) + m]`` with ``m = REAL_MARGIN * |median(real)|``,
    united with the literature range where one exists (``rank_ok`` must be 1).
    Ratios bounded by definition are clipped to their domain: ``profile_r``
    to at most 1, the :data:`ARCH_METRICS` to ``[0, 1]``, Hu 1 and Hu 2 to
    at least 0 (which changes no verdict; it shows that a bound is the
    domain's, not the data's).
    """
    v = np.asarray([x for x in real_values if np.isfinite(x)], dtype=float)
    if metric == "rank_ok":
        return 1.0, 1.0, LITERATURE["rank_ok"][2]
    m = REAL_MARGIN * abs(float(np.median(v)))
    lo, hi = float(v.min() - m), float(v.max() + m)
    if metric.startswith("profile_r"):
        hi = 1.0
    if metric in ARCH_METRICS:
        lo, hi = max(lo, 0.0), min(hi, 1.0)
    if metric.startswith("hu"):  # Hu 1 and Hu 2 are never negative
        lo = max(lo, 0.0)
    basis = f"real range +- {REAL_MARGIN:.0%} of median"
    if metric in LITERATURE:
        a, b, src = LITERATURE[metric]
        lo, hi = min(lo, a), max(hi, b)
        basis += f"; {src}"
    return lo, hi, basis


def _summary(rows: list[dict], key: str) -> float:
    vals = np.array([r[key] for r in rows if key in r and np.isfinite(r[key])], dtype=float)
    return float(np.median(vals)) if vals.size else np.nan


def reference_name(metric: str, sources) -> str:
    """The ``reference`` column: the sources of a metric's tolerance range."""
    if metric == "rank_ok":  # the literature rule alone, whatever the data
        return "literature: " + LITERATURE["rank_ok"][2]
    names = [SOURCE_NAMES[s] for s in sources]
    if metric in LITERATURE:
        names.append("literature: " + LITERATURE[metric][2].split(":")[0])
    ref = " + ".join(names)
    if metric in ARCH_LITERATURE:
        ref += " (cross-check, not a bound: " + ARCH_LITERATURE[metric][2].split(" (")[0] + ")"
    return ref


def _range(v) -> str:
    v = np.asarray([x for x in v if np.isfinite(x)], dtype=float)
    return f"{v.min():.3g}..{v.max():.3g}" if v.size else ""


def validation_rows(real: Stances | None = None, sim: Stances | None = None, mun104=None,
                    barefoot: Stances | None = None) -> list[dict]:
    """One row per metric: its reference, the real values, the simulated ones, tolerance, pass.

    A metric passes when the simulated median lies in its tolerance range
    (:func:`tolerance`, computed from the real data and the literature only).
    Columns: ``reference`` (the sources of the range), ``fscan`` /
    ``fscan_range`` (F-Scan in-shoe median and range over its stances; for
    the footprint-shape rows for comparison only, not a tolerance),
    ``mun104``, ``barefoot`` / ``barefoot_range`` (SpeedPP2DS: median and
    range of the subject medians; footprint-shape rows only), ``simulated`` /
    ``sim_range``, ``tolerance``, ``pass``, ``basis`` and the counts.

    Without ``barefoot`` (jiku-data not installed) the footprint-shape rows
    get no tolerance (``tolerance`` and ``pass`` empty) rather than falling
    back to the in-shoe reference.
    """
    real = real or fscan_stances()
    sim = sim or simulated_stances()
    rm = real.metrics()
    sm = sim.metrics()
    bm = barefoot.metrics() if barefoot is not None else []
    mm = {}
    if mun104 is not None:
        img, pitch = mun104
        mm = footprint_metrics(img, pitch)
        mm.pop("_axis")
        # the along-foot peak profile of each stance against MUN104's
        for src, ms in ((real, rm), (sim, sm)):
            for st, m in zip(src.stances, ms):
                m["profile_r_mun104"] = profile_correlation(np.nan_to_num(st).max(axis=0), src.pitch, img, pitch)
    metrics = [(k, srcs) for k, srcs in METRICS if k in rm[0]]
    n_subj = len(set(barefoot.groups)) if barefoot is not None else 0
    rows = []
    for k, sources in metrics:
        fs = [r[k] for r in rm]
        sv = [r[k] for r in sm]
        s_med = _summary(sm, k)
        bf = []
        if barefoot is not None and "speedpp2ds" in sources:
            bf = list(subject_medians(bm, barefoot.groups, k).values())
        rv = []
        if "fscan" in sources:
            rv += fs
        if "mun104" in sources and k in mm:
            rv += [mm[k]]
        if "speedpp2ds" in sources:
            rv += bf
        if rv:
            lo, hi, basis = tolerance(k, rv)
            tol, ok = f"{lo:.3g}..{hi:.3g}", bool(lo - 1e-12 <= s_med <= hi + 1e-12)
        else:
            tol, ok, basis = "", "", "no reference: SpeedPP2DS (jiku-data) not installed"
        if "speedpp2ds" in sources and bf:
            basis = (f"range of the {n_subj} SpeedPP2DS barefoot subject medians ({len(bm)} stances, "
                     f"condition {SPEEDPP2DS_CONDITION}) +- {REAL_MARGIN:.0%} of median")
            if k in ARCH_METRICS:
                basis += _arch_basis(k, bf, lo, s_med)
            basis += "; F-Scan in-shoe values for comparison, not a tolerance"
        lit, in_lit = "", ""
        if k in ARCH_LITERATURE:
            a, b, _ = ARCH_LITERATURE[k]
            lit, in_lit = f"{a:.3g}..{b:.3g}", bool(a <= s_med <= b)
        rows.append({
            "metric": k,
            "reference": reference_name(k, sources),
            "fscan": round(float(np.median(fs)), 4),
            "fscan_range": _range(fs),
            "mun104": round(float(mm[k]), 4) if k in mm else "",
            "barefoot": round(float(np.median(bf)), 4) if bf else "",
            "barefoot_range": _range(bf),
            "simulated": round(s_med, 4),
            "sim_range": _range(sv),
            "tolerance": tol,
            "pass": ok,
            "literature": lit,
            "in_literature": in_lit,
            "basis": basis,
            "n_fscan": len(rm),
            "n_barefoot": f"{n_subj} subjects / {len(bm)} stances" if bf else "",
            "n_sim": len(sm),
        })
    return rows


def _arch_basis(metric: str, subject_values, lo: float, sim_value: float) -> str:
    """The ``basis`` note of an arch row: the domain clip and the literature cross-check."""
    a, b, src = ARCH_LITERATURE[metric]
    v = np.asarray(subject_values, dtype=float)
    note = ""
    if lo <= 0.0:
        note += (f", clipped to the index's floor 0 (lowest subject median {v.min():.3g}: a print "
                 "interrupted at the arch), so only a too full arch can fail")
    inside = int(((v >= a) & (v <= b)).sum())
    note += (f"; literature cross-check, not a bound: {src.split(' (')[0]} normal {a:.3g}-{b:.3g} holds "
             f"{inside} of {v.size} subject medians")
    if inside < v.size:
        note += " (where the two disagree the bound is the real data's)"
    note += f" and {'holds' if a <= sim_value <= b else 'does not hold'} the simulated median"
    return note


def write_csv(rows: list[dict], path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return path


def _representative(src: Stances, key: str = "hu1") -> np.ndarray:
    """The stance of ``src`` whose ``key`` is nearest the median over its stances."""
    v = np.array([m[key] for m in src.metrics()])
    return src.stances[int(np.argmin(np.abs(v - np.median(v))))]


def _heel_hint(st: np.ndarray, pitch) -> np.ndarray:
    """The COP of a stance's first loaded tenth (as :func:`stance_metrics` orients the foot)."""
    w0 = st[: max(1, st.shape[0] // 10)].sum(axis=0)
    rr, cc = np.indices(w0.shape)
    return np.array([(w0 * rr).sum() / w0.sum() * pitch[0], (w0 * cc).sum() / w0.sum() * pitch[1]])


def _draw_arch(ax, st: np.ndarray, pitch) -> tuple[float, float]:
    """The peak footprint of a stance with the arch index's lines; returns (AI, CSI)."""
    peak = st.max(axis=0)
    fm = footprint_metrics(peak, pitch, heel_hint=_heel_hint(st, pitch))
    mu, major, minor = fm["_axis"][:3]
    mask = peak > CONTACT_FRACTION * peak.max()
    ar = arch_indices(mask, pitch, mu, major, lines=True)
    h, w = peak.shape
    ext = (0, w * pitch[1] * 100, h * pitch[0] * 100, 0)
    ax.imshow(np.ma.masked_where(~mask, peak / peak.max()), cmap="viridis", vmin=0, vmax=1, extent=ext,
              interpolation="nearest")
    half = 0.6 * max(h * pitch[0], w * pitch[1])
    for i, s in enumerate(ar["_lines"]):
        if not np.isfinite(s):
            continue
        p0 = mu + s * major
        ends = np.array([p0 - half * minor, p0 + half * minor]) + 0.5 * np.array(pitch)  # sensel centres
        ax.plot(ends[:, 1] * 100, ends[:, 0] * 100, color="red" if i == 4 else "0.25",
                lw=0.9, ls="--" if i == 4 else "-")
    ax.set_xlim(ext[0], ext[1])
    ax.set_ylim(ext[2], ext[3])
    return ar["arch_index"], ar["chippaux_smirak"]


def write_png(real: Stances, sim: Stances, path: Path, barefoot: Stances | None = None) -> Path:
    """Real F-Scan (in-shoe), SpeedPP2DS (barefoot) and simulated footprints side by side.

    Top row: mid-stance frames (the Hu rows). Bottom row: peak footprints
    with the arch index's lines (grey: heel and front tangents and the
    thirds; red dashed: the toe line). The F-Scan and simulated panels show
    each source's first stance; the SpeedPP2DS panels the stance whose
    mid-stance Hu1 (top) or arch index (bottom) is nearest the median.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    panels = [(real, real.stances[0], real.stances[0], "real F-Scan\n(in-shoe)")]
    if barefoot is not None:
        panels.append((barefoot, _representative(barefoot), _representative(barefoot, "arch_index"),
                       "real SpeedPP2DS\n(barefoot plate)"))
    panels.append((sim, sim.stances[0], sim.stances[0], "simulated\n(Bandai walk)"))
    fig, axes = plt.subplots(2, len(panels), figsize=(2.1 * len(panels), 7.6), dpi=100, squeeze=False)
    for j, (src, st, st_arch, title) in enumerate(panels):
        ax = axes[0, j]
        st = np.nan_to_num(st)
        fr = st[st.shape[0] // 2] / max(st.max(), 1e-9)
        hu = hu_binary(fr > CONTACT_FRACTION)
        h, w = fr.shape
        im = ax.imshow(np.ma.masked_where(fr <= CONTACT_FRACTION, fr), cmap="viridis", vmin=0, vmax=1,
                       extent=(0, w * src.pitch[1] * 100, h * src.pitch[0] * 100, 0), interpolation="nearest")
        ax.set_title(f"{title}\nthis mid-stance: Hu1 {hu[0]:.2f}", fontsize=8)
        ai, csi = _draw_arch(axes[1, j], np.nan_to_num(st_arch), src.pitch)
        axes[1, j].set_title(f"peak footprint\narch index {ai:.2f}, CSI {csi:.2f}", fontsize=8)
        for a in axes[:, j]:
            a.set_xlabel("cm", fontsize=7)
            a.tick_params(labelsize=6)
            a.set_aspect("equal")
    fig.suptitle("contact > 5 % of the stance's peak, peak-normalised; Hu1 of the stance shown "
                 "(figures/pad_validation.csv gives the medians over stances)", fontsize=7)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    cax = fig.add_axes([0.3, 0.02, 0.4, 0.012])
    cb = fig.colorbar(im, cax=cax, orientation="horizontal")
    cb.set_label("pressure / the stance's peak", fontsize=7)
    cb.ax.tick_params(labelsize=6)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def main(argv=None) -> int:
    from footsee.io.jiku import jiku_available
    real = fscan_stances()
    sim = simulated_stances()
    try:
        mun = mun104_peak()
    except FileNotFoundError:
        mun = None
    barefoot = speedpp2ds_stances() if jiku_available() else None
    if barefoot is None:
        print("jiku-data not installed: the footprint-shape rows get no (barefoot) tolerance")
    rows = validation_rows(real, sim, mun, barefoot)
    out = PROJECT_ROOT / "figures"
    write_csv(rows, out / "pad_validation.csv")
    write_png(real, sim, out / "pad_validation.png", barefoot)
    w = max(len(r["metric"]) for r in rows)
    for r in rows:
        ref = f"barefoot {r['barefoot']!s:>7} ({r['barefoot_range']:>11})" if r["barefoot"] != "" else " " * 30
        verdict = {True: "PASS", False: "FAIL", "": "n/a"}[r["pass"]]
        print(f"{r['metric']:<{w}}  F-Scan {r['fscan']!s:>8} ({r['fscan_range']:>11})  mun104 {r['mun104']!s:>7}  "
              f"{ref}  sim {r['simulated']!s:>8} ({r['sim_range']:>11})  tol {r['tolerance']:>11}  "
              f"{verdict}  [{r['reference']}]")
        if r["literature"]:
            print(f"{'':<{w}}  literature cross-check {r['literature']}: simulated "
                  f"{'inside' if r['in_literature'] else 'outside'}")
    print(f"wrote {out / 'pad_validation.csv'} and {out / 'pad_validation.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
