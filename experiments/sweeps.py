"""Parameter sweeps: recognition rate against latency, and a denser, faster pad (§5, §7, §8).

Two families, both on the default data (:func:`footsee.synth.sessions.load_default`:
the 5.5-minute database and the four test sessions of the other performer, the default benchmark):

* **window and threshold** (:func:`window_sweep`) -- the look-ahead ``k``
  sets the system's latency, ``(k + 2) / 12`` s (§5: 1 current + k
  look-ahead + 1 buffer frame; the paper's k = 10 gives 1 s); the look-back
  ``l`` and the activity threshold change what the onset search sees and
  when it starts. Every (k, l) pair of the grid, and the threshold at the
  paper's (k, l) = (10, 6).
* **pad density and rate** (:func:`pad_sweep`) -- §8 asks whether a denser,
  faster pad would help. The pad is re-simulated under the same motions
  (:func:`resimulate`) at 0.25 in (6.35 mm: 160 x 128 sensels over the same
  1.016 x 0.813 m) and/or 24 Hz. A take's motion must be a whole multiple of
  the pad rate (:func:`footsee.database.sync_ratio`), so for 24 Hz the 60 Hz
  motion is resampled to 72 Hz (3 frames per pad frame; 120 Hz with 5 works
  too, ``motion_rate=120``). The recognizer's frame counts are kept
  (``window="frames"``: at 24 Hz, k = 10 halves the latency to 0.5 s) or
  scaled with the rate (``window="time"``: the same 1 s latency with twice
  the frames, :func:`scale_frames`).

Run ``python -m experiments.sweeps`` (``--quick`` for a reduced grid on the
small example data, ``--only window|pad``) to write ``figures/sweep_window.csv``,
``figures/sweep_threshold.csv``, ``figures/sweep_pad.csv`` and the PNGs
``figures/sweep_latency.png``, ``figures/sweep_pad.png``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
import pandas as pd

_ROOT = Path(__file__).resolve().parent.parent
if str(_ROOT) not in sys.path:  # run as a file
    sys.path.insert(0, str(_ROOT))

from footsee.database import Database, Take, sync_ratio  # noqa: E402
from footsee.features import FeatureParams, FeatureSet, batch_step, initial_state  # noqa: E402
from footsee.labels import Segment  # noqa: E402
from footsee.normalization import NormalizationParams  # noqa: E402
from footsee.pressure import PAPER_PAD, PadSpec  # noqa: E402
from footsee.recognition import RecognitionParams  # noqa: E402
from footsee.synth.pad_model import PadModelParams, simulate_pad  # noqa: E402

from experiments.fig_recognition import latency_seconds, run_recognition, summary  # noqa: E402

__all__ = [
    "PadConfig",
    "PAD_CONFIGS",
    "pad_spec",
    "motion_rate_for",
    "resimulate_take",
    "resimulate",
    "take_features_chunked",
    "scale_frames",
    "window_sweep",
    "threshold_sweep",
    "pad_sweep",
    "plot_window_sweep",
    "plot_pad_sweep",
    "FULL_GRID",
    "QUICK_GRID",
    "main",
]

#: Full grid on the default data: look-ahead k, look-back l, activity thresholds (chi-square scale of s_i).
FULL_GRID = {"k": (2, 4, 6, 8, 10, 12, 14), "l": (0, 2, 4, 6, 8, 10),
             "threshold": (10.0, 20.0, None, 50.0, 100.0, 200.0, 400.0)}
#: Reduced grid (notebooks, ``--quick``).
QUICK_GRID = {"k": (4, 10), "l": (3, 6), "threshold": (15.0, None, 100.0)}


# ---------------------------------------------------------------------------------------
# Pads
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PadConfig:
    """A pad to try: sensel pitch (m) and frame rate (Hz) over the paper pad's area."""

    name: str
    pitch: float
    rate: float

    @property
    def spec(self) -> PadSpec:
        return pad_spec(self.pitch, self.rate)


def pad_spec(pitch: float, rate: float, base: PadSpec = PAPER_PAD) -> PadSpec:
    """``base`` with another pitch and rate over the same area (rows and cols rounded to whole sensels)."""
    rows = int(round(base.depth / pitch))
    cols = int(round(base.width / pitch))
    return base.with_(pitch=float(pitch), rate=float(rate), rows=rows, cols=cols,
                      name=f"{cols}x{rows}-{pitch * 1000:.2f}mm-{rate:g}Hz")


#: The paper's pad and the §8 alternatives: 0.25 in pitch, 24 Hz, both.
PAD_CONFIGS = (
    PadConfig("paper 0.5 in, 12 Hz", 0.0127, 12.0),
    PadConfig("0.25 in, 12 Hz", 0.00635, 12.0),
    PadConfig("0.5 in, 24 Hz", 0.0127, 24.0),
    PadConfig("0.25 in, 24 Hz", 0.00635, 24.0),
)


def motion_rate_for(pad_rate: float, motion_rate: float = 60.0) -> float:
    """The motion rate a take needs for a pad rate: ``motion_rate`` if it is a whole multiple, else the
    smallest whole multiple of ``pad_rate`` above it (72 Hz for a 24 Hz pad under 60 Hz motion)."""
    r = motion_rate / pad_rate
    if abs(r - round(r)) < 1e-9 and round(r) >= 1:
        return float(motion_rate)
    return float(math.ceil(r) * pad_rate)


def _rescale_segments(segments: Sequence[Segment], factor: float, n_frames: int, ratio: int) -> tuple[Segment, ...]:
    """Segments in a motion resampled by ``factor``; boundaries map the same way, so they still tile."""
    out = []
    for s in segments:
        a = int(round(s.start * factor))
        b = min(int(round(s.end * factor)), n_frames)
        if b > a:
            out.append(Segment.from_motion_frames(s.label, a, b, ratio, dict(s.meta)))
    return tuple(out)


def resimulate_take(take: Take, spec: PadSpec, motion_rate: float | None = None,
                    pad_params: PadModelParams | None = None, seed: int | None = None) -> Take:
    """The take on another pad: the pad simulated again under the same motion (same noise seed).

    When the motion's rate is not a whole multiple of ``spec.rate`` the motion
    is resampled (``motion_rate``, default :func:`motion_rate_for`) and the
    segments are mapped to the new frames.
    """
    rate = motion_rate or motion_rate_for(spec.rate, take.motion.rate)
    sync_ratio(rate, spec.rate)  # raises with a clear message when not whole
    motion = take.motion
    segments = tuple(take.segments)
    if abs(rate - motion.rate) > 1e-9:
        factor = rate / motion.rate
        motion = motion.resample(rate)
        segments = _rescale_segments(segments, factor, motion.n_frames, sync_ratio(rate, spec.rate))
    s = int(take.get("pad_seed", 0) if seed is None else seed)
    sim = simulate_pad(motion, spec, pad_params, rng=np.random.default_rng(s))
    meta = dict(take.meta)
    meta.update({"pad": spec.name, "resimulated_from": take.pressure.spec.name})
    return Take(take.name, motion, sim.pressure, segments, take.performer, meta)


def resimulate(db: Database, spec: PadSpec, motion_rate: float | None = None,
               pad_params: PadModelParams | None = None) -> Database:
    """Every take of a database (or session) on another pad (:func:`resimulate_take`)."""
    return Database(tuple(resimulate_take(t, spec, motion_rate, pad_params) for t in db.takes), db.name, db.meta)


def _concat_features(parts: Sequence[FeatureSet]) -> FeatureSet:
    if len(parts) == 1:
        return parts[0]
    names = ("vector", "cop", "cop_valid", "labels", "foot_present", "foot_cop", "areas", "foot_force", "ankle", "ankle_cell",
             "ankle_valid", "hu_raw")
    kw = {n: np.concatenate([getattr(p, n) for p in parts]) for n in names}
    return FeatureSet(**kw, spec=parts[0].spec, params=parts[0].params)


def take_features_chunked(take: Take, params: FeatureParams | None = None, chunk: int = 1024) -> FeatureSet:
    """:func:`footsee.pipeline.take_features` in chunks of frames (the streaming state is threaded), so a
    dense pad's long takes do not need gigabytes of temporaries. Same result as the one-shot batch."""
    frames = take.pressure.frames
    state = initial_state(take.pressure.spec, params or FeatureParams())
    parts = []
    for a in range(0, max(len(frames), 1), chunk):
        state, fs = batch_step(state, frames[a:a + chunk])
        parts.append(fs)
    return _concat_features(parts)


def scale_frames(params: RecognitionParams, factor: float) -> RecognitionParams:
    """The recognizer's frame counts scaled by ``factor`` (same durations on a pad ``factor`` times as fast)."""
    def s(v):
        return max(int(round(v * factor)), 0)

    return params.with_(look_back=s(params.look_back), look_ahead=s(params.look_ahead),
                   refractory_frames=s(params.refractory_frames), mismatch_frames=max(s(params.mismatch_frames), 1),
                   warp_window=s(params.warp_window), end_hold=s(params.end_hold),
                   warp_offsets=params.warp_offsets * factor, research_offsets=params.research_offsets * factor)


# ---------------------------------------------------------------------------------------
# Sweeps
# ---------------------------------------------------------------------------------------
def _features(db: Database, sessions: Sequence[Database], fparams: FeatureParams | None = None):
    dbf = [take_features_chunked(t, fparams) for t in db.takes]
    sf = [[take_features_chunked(t, fparams) for t in s.takes] for s in sessions]
    return dbf, sf


def _row(rr, params: RecognitionParams, rate_hz: float, **extra) -> dict:
    rec = dict(extra)
    rec.update(summary(rr.evaluation, params, rate_hz))
    rec["seconds"] = rr.seconds
    return rec


def window_sweep(db: Database, sessions: Sequence[Database], ks: Sequence[int] = FULL_GRID["k"],
                 ls: Sequence[int] = FULL_GRID["l"], base: RecognitionParams | None = None,
                 db_features=None, sess_features=None, progress: Callable[[str], None] | None = None) -> pd.DataFrame:
    """Recognition rate for every (k, l): one row each with the latency ``(k + 2) / rate`` s."""
    base = base or RecognitionParams()
    if db_features is None or sess_features is None:
        db_features, sess_features = _features(db, sessions)
    rate = db.spec.rate
    recs = []
    for k in ks:
        for l in ls:
            p = base.with_(look_ahead=int(k), look_back=int(l))
            rr = run_recognition(db, sessions, p, db_features=db_features, sess_features=sess_features)
            recs.append(_row(rr, p, rate, k=int(k), l=int(l)))
            if progress:
                progress(f"k={k:2d} l={l:2d}: rate {rr.rate:.3f} ({rr.seconds:.1f} s)")
    return pd.DataFrame(recs)


def threshold_sweep(db: Database, sessions: Sequence[Database], thresholds: Sequence[float | None] = FULL_GRID["threshold"],
                    base: RecognitionParams | None = None, db_features=None, sess_features=None,
                    progress: Callable[[str], None] | None = None) -> pd.DataFrame:
    """Recognition rate and false alarms against the activity threshold (None: the chi-square quantile)."""
    base = base or RecognitionParams()
    if db_features is None or sess_features is None:
        db_features, sess_features = _features(db, sessions)
    rate = db.spec.rate
    recs = []
    for th in thresholds:
        p = base.with_(activity_threshold=None if th is None else float(th))
        rr = run_recognition(db, sessions, p, db_features=db_features, sess_features=sess_features)
        used = float(rr.model.recognition.quiet.threshold)
        recs.append(_row(rr, p, rate, threshold=used, default=th is None, k=p.look_ahead, l=p.look_back))
        if progress:
            progress(f"threshold {used:7.2f}{' (default)' if th is None else ''}: rate {rr.rate:.3f}, "
                     f"false alarms {rr.evaluation.false_alarms}")
    return pd.DataFrame(recs)


def pad_sweep(db: Database, sessions: Sequence[Database], configs: Sequence[PadConfig] = PAD_CONFIGS,
              base: RecognitionParams | None = None, windows: Sequence[str] = ("frames", "time"),
              motion_rate: float | None = None, progress: Callable[[str], None] | None = None) -> pd.DataFrame:
    """Recognition on re-simulated pads: one row per pad config x window convention.

    ``window="frames"`` keeps ``base``'s frame counts, ``"time"`` scales them
    with the pad rate (same durations; at the paper's 12 Hz both are the
    same and only one row is written). The normalization's calibration
    (1 s at 12 Hz) is scaled with the rate in both. Columns also give the
    sensel count, the seconds spent simulating and extracting features
    (per pad frame: the cost of a denser, faster pad).
    """
    base = base or RecognitionParams()
    base_rate = db.spec.rate
    recs = []
    for cfg in configs:
        spec = cfg.spec
        t0 = time.perf_counter()
        dbs = resimulate(db, spec, motion_rate)
        ss = [resimulate(s, spec, motion_rate) for s in sessions]
        t_sim = time.perf_counter() - t0
        t0 = time.perf_counter()
        dbf, sf = _features(dbs, ss)
        t_feat = time.perf_counter() - t0
        n_frames = sum(len(t.pressure) for t in dbs.takes) + sum(len(t.pressure) for s in ss for t in s.takes)
        factor = spec.rate / base_rate
        norm = NormalizationParams(calibration_frames=max(int(round(NormalizationParams().calibration_frames * factor)), 1))
        for w in windows:
            if w not in ("frames", "time"):
                raise ValueError(f"pad_sweep: window must be 'frames' or 'time', got {w!r}")
            if w == "time" and abs(factor - 1.0) < 1e-9 and "frames" in windows:
                continue
            p = base if w == "frames" else scale_frames(base, factor)
            rr = run_recognition(dbs, ss, p, normalization=norm, db_features=dbf, sess_features=sf)
            recs.append(_row(rr, p, spec.rate, pad=cfg.name, pitch_mm=cfg.pitch * 1000, pad_rate=spec.rate,
                             sensels=spec.rows * spec.cols, window=w, k=p.look_ahead, l=p.look_back,
                             motion_rate=dbs.takes[0].motion.rate, simulate_s=t_sim, features_s=t_feat,
                             features_ms_per_frame=1000 * t_feat / max(n_frames, 1)))
            if progress:
                progress(f"{cfg.name:18s} window={w:6s} k={p.look_ahead:2d}: rate {rr.rate:.3f}, latency "
                         f"{latency_seconds(p, spec.rate):.2f} s (simulate {t_sim:.0f} s, features {t_feat:.0f} s)")
        del dbs, ss, dbf, sf
    return pd.DataFrame(recs)


# ---------------------------------------------------------------------------------------
# Plots
# ---------------------------------------------------------------------------------------
def plot_window_sweep(window: pd.DataFrame, thresholds: pd.DataFrame | None = None, title: str | None = None):
    """Rate against latency (one line per look-back l) and, if given, rate and false alarms against the threshold."""
    import matplotlib.pyplot as plt

    n = 2 if thresholds is not None and len(thresholds) else 1
    fig, axes = plt.subplots(1, n, figsize=(5.0 * n, 3.6), dpi=100, squeeze=False)
    ax = axes[0, 0]
    for l, g in window.groupby("l"):
        g = g.sort_values("latency_s")
        ax.plot(g["latency_s"], 100 * g["rate"], marker="o", ms=3, label=f"l = {l}")
    for _, r in window.drop_duplicates("k").iterrows():
        ax.annotate(f"k={int(r['k'])}", (r["latency_s"], 0), xycoords=("data", "axes fraction"), xytext=(0, 3),
                    textcoords="offset points", ha="center", fontsize=6, color="0.4")
    ax.axvline(1.0, color="0.6", ls=":", lw=0.8)
    ax.set_xlabel("latency (k + 2) / rate  (s)", fontsize=8)
    ax.set_ylabel("recognition rate (%)", fontsize=8)
    ax.set_title("rate against latency (look-ahead k), per look-back l", fontsize=9)
    ax.legend(fontsize=6, ncol=2)
    ax.grid(True, lw=0.3)
    if n == 2:
        ax = axes[0, 1]
        t = thresholds.sort_values("threshold")
        ax.semilogx(t["threshold"], 100 * t["rate"], marker="o", ms=3, color="C0", label="rate")
        d = t[t["default"]]
        ax.semilogx(d["threshold"], 100 * d["rate"], marker="*", ms=9, color="C0", ls="none", label="default")
        ax.set_xlabel("activity threshold on $s_i$", fontsize=8)
        ax.set_ylabel("recognition rate (%)", fontsize=8, color="C0")
        ax2 = ax.twinx()
        ax2.semilogx(t["threshold"], t["false_alarms"], marker="s", ms=3, color="C3", label="false alarms")
        ax2.set_ylabel("false alarms", fontsize=8, color="C3")
        k, l = int(t["k"].iloc[0]), int(t["l"].iloc[0])
        ax.set_title(f"activity threshold (k = {k}, l = {l})", fontsize=9)
        ax.grid(True, lw=0.3)
        ax2.tick_params(labelsize=7)
    for a in axes.ravel():
        a.tick_params(labelsize=7)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def plot_pad_sweep(df: pd.DataFrame, title: str | None = None):
    """Rate and latency per pad configuration (bars), and the feature cost per frame."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9.5, 3.6), dpi=100)
    labels = [f"{r.pad}\n{r.window}: k={r.k}, {r.latency_s:.2f} s" for r in df.itertuples()]
    x = np.arange(len(df))
    axes[0].bar(x, 100 * df["rate"], color=["C0" if w == "frames" else "C1" for w in df["window"]])
    axes[0].set_xticks(x)
    axes[0].set_xticklabels(labels, fontsize=6, rotation=30, ha="right")
    axes[0].set_ylabel("recognition rate (%)", fontsize=8)
    axes[0].set_title("recognition per pad (blue: same frames, orange: same time)", fontsize=9)
    cost = df.drop_duplicates("pad")
    axes[1].bar(np.arange(len(cost)), cost["features_ms_per_frame"] * cost["pad_rate"], color="C2")
    axes[1].set_xticks(np.arange(len(cost)))
    axes[1].set_xticklabels(cost["pad"], fontsize=7, rotation=20, ha="right")
    axes[1].set_ylabel("feature extraction, ms per second of input", fontsize=8)
    axes[1].set_title("cost of the features (this machine, one core)", fontsize=9)
    for a in axes:
        a.tick_params(labelsize=7)
        a.grid(True, axis="y", lw=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------------------
# Script
# ---------------------------------------------------------------------------------------
def main(argv: Sequence[str] | None = None) -> int:
    from experiments.fig_common import describe, figures_dir, recognition_data, save_figure, save_table

    ap = argparse.ArgumentParser(prog="python -m experiments.sweeps", description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="reduced grid on the small example data")
    ap.add_argument("--only", choices=("window", "pad"), help="run one family only")
    ap.add_argument("--out", default=None, help="output folder (default figures/)")
    args = ap.parse_args(argv)
    out = figures_dir(args.out)
    grid = QUICK_GRID if args.quick else FULL_GRID
    t_all = time.perf_counter()
    db, sessions, what = recognition_data(args.quick)
    n_actions = sum(len(t.actions) for s in sessions for t in s.takes)
    print(f"data: {what}: database {db.duration:.0f} s, {len(db.index())} actions; "
          f"{len(sessions)} sessions, {n_actions} actions", flush=True)
    written = []
    if args.only in (None, "window"):
        t0 = time.perf_counter()
        dbf, sf = _features(db, sessions)
        print(f"features: {time.perf_counter() - t0:.1f} s", flush=True)
        win = window_sweep(db, sessions, grid["k"], grid["l"], db_features=dbf, sess_features=sf,
                           progress=lambda m: print("  " + m, flush=True))
        th = threshold_sweep(db, sessions, grid["threshold"], db_features=dbf, sess_features=sf,
                             progress=lambda m: print("  " + m, flush=True))
        written += [save_table(win, out / "sweep_window.csv"), save_table(th, out / "sweep_threshold.csv"),
                    save_figure(plot_window_sweep(win, th, f"recognition against latency ({what})"),
                                out / "sweep_latency.png")]
    if args.only in (None, "pad"):
        pad = pad_sweep(db, sessions, progress=lambda m: print("  " + m, flush=True))
        written += [save_table(pad, out / "sweep_pad.csv"),
                    save_figure(plot_pad_sweep(pad, f"a denser, faster pad (§8; {what})"), out / "sweep_pad.png")]
    for p in written:
        print("wrote", describe(p))
    print(f"total {time.perf_counter() - t_all:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
