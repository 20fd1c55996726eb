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

``experiments/sweeps.py`` runs them and writes ``figures/sweep_window.csv``,
``figures/sweep_threshold.csv``, ``figures/sweep_pad.csv`` and the PNGs
``figures/sweep_latency.png``, ``figures/sweep_pad.png``
(:mod:`footsee.viz.sweeps` draws them).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
import pandas as pd

from ..database import Database, Take, sync_ratio
from ..features import FeatureParams, FeatureSet, batch_step, initial_state
from ..labels import Segment
from ..normalization import NormalizationParams
from ..pressure import PAPER_PAD, PadSpec
from ..recognition import RecognitionParams
from ..synth.pad_model import PadModelParams, simulate_pad
from ..synth.sessions import take_pad_params
from .recognition import latency_seconds, run_recognition, summary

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
    "sweep_features",
    "FULL_GRID",
    "QUICK_GRID",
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
    """The take on another pad: the pad simulated again under the same motion (same noise seed and
    body mass, :func:`~footsee.synth.sessions.take_pad_params`).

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
    sim = simulate_pad(motion, spec, take_pad_params(take, pad_params), rng=np.random.default_rng(s))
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
def sweep_features(db: Database, sessions: Sequence[Database], fparams: FeatureParams | None = None):
    """Features of every database and session take (chunked: :func:`take_features_chunked`)."""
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
        db_features, sess_features = sweep_features(db, sessions)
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
        db_features, sess_features = sweep_features(db, sessions)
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
        dbf, sf = sweep_features(dbs, ss)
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
