"""How the paper's pad uses its 8-bit range: the default data, real walking, simulated walking.

The calibration target of :data:`footsee.pad_range.PAPER_RANGE_TARGET` (the
footwork actions' peaks at 70-90 % of full scale, < 1 % of loaded sensels
saturated) measured on

* the default data (``data/default``, built on first use), pooled -- the
  target's figure -- and per recording: the peak of each step and kick (its
  highest sensel), their median as a fraction of full scale, the saturated
  fraction of all loaded sensels and the median loaded level;
* the real F-Scan walk (``FrasP01L.asf``, in-shoe, 5.08 mm, kPa) regridded
  onto the paper's 12.7 mm sensels (area-weighted, averaged over 4 x 4 grid
  offsets) and read with the paper pad's calibration at its own 31.25 Hz;
* the simulated Bandai walk (:func:`experiments.validate_pad.simulated_stances`
  on virtual plates) at 5.08 mm and 12.7 mm: heel and forefoot peak pressures
  (kPa) against F-Scan's, the check that the simulator's kPa are real ones, on
  which a calibration in kPa relies.

Run ``python -m experiments.pad_range`` to write ``figures/pad_range.csv``.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np

_ROOT = Path(__file__).resolve().parent.parent
if str(_ROOT) not in sys.path:
    sys.path.insert(0, str(_ROOT))

from footsee.pad_range import PAPER_RANGE_TARGET, full_scale_for, pooled_range_use, range_use, span_peaks  # noqa: E402
from footsee.paths import PROJECT_ROOT, shared_path  # noqa: E402
from footsee.pressure import PAPER_PAD, PadSpec, PressureSequence  # noqa: E402
from footsee.resample import placement_offset, resample_grid  # noqa: E402

#: Action types whose peaks the target speaks of (the footwork that loads one foot).
PEAK_TYPES = ("step", "kick")
#: Grid offsets per axis when regridding a real recording (the coarse grid's phase moves peaks by ~10 %).
N_OFFSETS = 4


def action_spans(take, types=PEAK_TYPES) -> list[tuple[int, int]]:
    """Pad-frame spans of the take's actions of the given types."""
    return [(s.pad_start, s.pad_end) for s in take.segments if s.label.split("/")[0] in types]


def default_data_rows(spec: PadSpec = PAPER_PAD) -> tuple[list[dict], np.ndarray]:
    """One row per recording of the default data and one of them pooled (the target's); the pooled peaks (kPa)."""
    from footsee.database import load_database
    from footsee.synth.sessions import ensure_default

    rows, pooled, all_kpa = [], [], []
    for name, path in ensure_default(progress=False).items():
        db = load_database(path)
        frames = np.concatenate([t.pressure.frames for t in db.takes])
        spans, off = [], 0
        for t in db.takes:
            spans += [(a + off, b + off) for a, b in action_spans(t)]
            off += len(t.pressure)
        seq = PressureSequence(frames, np.arange(len(frames)) / spec.rate, db.takes[0].pressure.spec)
        use = range_use(seq, spans)
        peaks_kpa = seq.spec.to_kpa(span_peaks(frames, spans))
        pooled.append((seq, spans))
        all_kpa.append(peaks_kpa)
        rows.append(_row(name, "simulated (default data)", seq.spec, use, float(np.median(peaks_kpa)),
                         f"median of {use.n_peaks} step and kick peaks; per recording, for information"))
    all_kpa = np.concatenate(all_kpa)
    use = pooled_range_use(pooled)
    rows.append(_row("default data, pooled", "simulated (default data)", pooled[0][0].spec, use,
                     float(np.median(all_kpa)), f"the target: median of all {use.n_peaks} step and kick peaks "
                                                 f"of the {len(pooled)} recordings"))
    return rows, all_kpa


def fscan_on_pad(spec: PadSpec = PAPER_PAD, path=None, n_offsets: int = N_OFFSETS):
    """The F-Scan walk on ``spec``'s sensels: one :class:`~footsee.pressure.PressureSequence` per grid offset.

    The recording is regridded (area-weighted) onto the pad's pitch, centred on
    the pad and shifted by ``k / n_offsets`` of a sensel in each axis, and read
    with the pad's calibration at the recording's own rate (a pad reading
    instants; time averaging would lower the peaks).
    """
    from footsee.io.tekscan import read_tekscan

    field = read_tekscan(path or shared_path("pressure", "footpress_fscan", "FrasP01L.asf"))
    on_pad = spec.with_(rate=field.rate)
    base = placement_offset(field.shape, (field.row_pitch, field.col_pitch), on_pad)
    out = []
    for dr in np.arange(n_offsets) / n_offsets * spec.pitch:
        for dc in np.arange(n_offsets) / n_offsets * spec.pitch:
            g = resample_grid(field, dst_pitch=spec.pitch, offset=(base[0] + dr, base[1] + dc), dst_shape=spec.shape)
            out.append(PressureSequence(on_pad.to_levels(g.values), g.timestamps - g.timestamps[0], on_pad))
    return out


def regional_peaks(stances, to_pitch: float | None = None, n_offsets: int = N_OFFSETS) -> dict[str, np.ndarray]:
    """Heel and forefoot peak pressure (kPa) of each stance, optionally regridded to ``to_pitch``.

    ``stances`` is an :class:`experiments.validate_pad.Stances`; the regions are
    those of :func:`experiments.validate_pad.footprint_metrics` (heel: the rear
    30 % of the footprint, forefoot: from 60 %). Regridded peaks are the mean
    over ``n_offsets`` x ``n_offsets`` grid offsets.
    """
    from experiments.validate_pad import footprint_metrics

    heel, fore = [], []
    for st in stances.stances:
        images = [st.max(axis=0)]
        pitch = stances.pitch
        if to_pitch is not None:
            steps = np.arange(n_offsets) / n_offsets * to_pitch
            images = [resample_grid(images[0], stances.pitch, to_pitch, offset=(a, b)) for a in steps for b in steps]
            pitch = (to_pitch, to_pitch)
        h, f = [], []
        for im in images:
            m = footprint_metrics(im, pitch)
            h.append(m["heel_peak"] * im.max())
            f.append(m["forefoot_peak"] * im.max())
        heel.append(np.mean(h))
        fore.append(np.mean(f))
    return {"heel": np.asarray(heel), "forefoot": np.asarray(fore)}


def _row(name, source, spec, use, peak_kpa, note) -> dict:
    return {"recording": name, "source": source, "full_scale_kpa": spec.saturation_kpa,
            "peak_kpa": round(peak_kpa, 1), "peak_fraction": round(use.peak_fraction, 3),
            "saturated_pct": round(100 * use.saturated_fraction, 3), "median_level": use.median_level,
            "meets_target": use.meets(PAPER_RANGE_TARGET), "note": note}


def walking_rows(spec: PadSpec = PAPER_PAD) -> list[dict]:
    """The F-Scan walk on the pad, and heel / forefoot peaks of F-Scan and the simulated walk."""
    from experiments.validate_pad import fscan_stances, simulated_stances

    from experiments.validate_pad import stance_runs

    seqs = fscan_on_pad(spec)
    stances = [(r.start, r.stop) for r in stance_runs(spec.to_kpa(seqs[0].frames).sum(axis=(1, 2)))]
    uses = [range_use(s, stances) for s in seqs]
    rows = [{"recording": "F-Scan walk on the pad", "source": "real (F-Scan, FrasP01L)",
             "full_scale_kpa": spec.saturation_kpa,
             "peak_kpa": round(float(np.mean([spec.to_kpa(s.frames.max()) for s in seqs])), 1),
             "peak_fraction": round(float(np.mean([u.peak_fraction for u in uses])), 3),
             "saturated_pct": round(100 * float(np.mean([u.saturated_fraction for u in uses])), 3),
             "median_level": float(np.mean([u.median_level for u in uses])),
             "meets_target": "", "note": f"median of {len(stances)} stance peaks; mean over {len(seqs)} grid "
                                         "offsets; walking is not the repertoire: a target for its saturation only"}]
    real, sim = fscan_stances(), simulated_stances()
    for pitch in (None, spec.pitch):
        label = "5.08 mm" if pitch is None else f"{1000 * pitch:.1f} mm"
        r, s = regional_peaks(real, pitch), regional_peaks(sim, pitch)
        for region in ("heel", "forefoot"):
            rows.append({"recording": f"walk {region} peak, {label}", "source": "F-Scan / simulated Bandai walk",
                         "full_scale_kpa": "", "peak_kpa": round(float(np.median(s[region])), 1),
                         "peak_fraction": "", "saturated_pct": "", "median_level": "", "meets_target": "",
                         "note": f"simulated median of {len(s[region])} stances; F-Scan median "
                                 f"{np.median(r[region]):.1f} kPa of {len(r[region])}; ratio "
                                 f"{np.median(s[region]) / np.median(r[region]):.2f}"})
    return rows


def main(argv=None) -> int:
    rows, peaks = default_data_rows()
    print(f"full scale that puts the pooled step and kick peaks' median at 80 %: {full_scale_for(peaks):.0f} kPa; "
          f"PAPER_PAD: {PAPER_PAD.saturation_kpa:.0f} kPa")
    if shared_path("pressure", "footpress_fscan", "FrasP01L.asf").exists():
        rows += walking_rows()
    else:
        print("shared data not found: the walking rows are left out")
    out = PROJECT_ROOT / "figures" / "pad_range.csv"
    with open(out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print(", ".join(f"{k}={v}" for k, v in r.items()))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
