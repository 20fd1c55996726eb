"""The stance phases the pad validation compares: real (F-Scan in-shoe, SpeedPP2DS barefoot plates, the
MUN104 template) and simulated (a real walk on a virtual plate of the pad simulator).

Each source's stances are a :class:`Stances` (arrays with their pitch and rate,
their :func:`~experiments.footprint_metrics.stance_metrics` computed once);
the data and the choices are described in :mod:`experiments.validate_pad`.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

# The experiments folder is not a package on sys.path when run as a file.
_ROOT = Path(__file__).resolve().parent.parent
if str(_ROOT) not in sys.path:
    sys.path.insert(0, str(_ROOT))

from footsee.paths import shared_path  # noqa: E402
from footsee.pressure import PadSpec  # noqa: E402
from footsee.runs import stance_runs  # noqa: E402
from footsee.synth.pad_model import PadModelParams, foot_tracks, simulate_pad  # noqa: E402

from experiments.footprint_metrics import stance_metrics  # noqa: E402

__all__ = ["FSCAN_LEFT", "SPEEDPP2DS_CONDITION", "SIM_PITCH", "MUN104_LEFT", "BANDAI_WALK", "Stances",
           "plate_stance", "speedpp2ds_stances", "subject_medians", "fscan_stances", "mun104_peak", "walk_motion",
           "simulated_stances"]

FSCAN_LEFT = ("pressure", "footpress_fscan", "FrasP01L.asf")
#: SpeedPP2DS speed condition used as the barefoot reference (2 = "normal").
SPEEDPP2DS_CONDITION = 2
#: Pitch (metres) of the simulated virtual plate; real plates are regridded to it.
SIM_PITCH = 0.00508
MUN104_LEFT = ("pressure", "mun104_template", "MUN104L.csv")
BANDAI_WALK = ("mocap", "bandai", "dataset-1_walk_normal_001.bvh")


@dataclass(frozen=True)
class Stances:
    """Stance phases of one source: ``(T, rows, cols)`` arrays with a pitch and rate.

    ``groups`` optionally names the subject of each stance (same length as
    ``stances``) for sources with several subjects (SpeedPP2DS).
    """

    name: str
    stances: tuple
    pitch: tuple[float, float]
    rate: float
    groups: tuple = ()

    def __post_init__(self) -> None:
        if self.groups and len(self.groups) != len(self.stances):
            raise ValueError(f"{self.name}: {len(self.groups)} groups for {len(self.stances)} stances")

    @cached_property
    def _metrics(self) -> tuple:
        return tuple(stance_metrics(s, self.pitch, self.rate) for s in self.stances)

    def metrics(self) -> list[dict]:
        """:func:`stance_metrics` of every stance (computed once; fresh dicts each call)."""
        return [dict(m) for m in self._metrics]


def plate_stance(values: np.ndarray) -> np.ndarray:
    """The stance phase of a floor-plate trial holding one foot contact.

    A plate trial (SpeedPP2DS) starts and ends with the contact itself, unlike
    a continuous in-shoe recording, so it is framed by one unloaded frame on
    each side before :func:`stance_runs` (which drops runs touching the ends)
    applies the same :data:`footsee.runs.STANCE_FRACTION` rule as for F-Scan and the
    simulation. Returns the longest run's frames.

    Raises
    ------
    ValueError
        If the trial holds no stance (no run of at least 5 loaded frames).
    """
    v = np.nan_to_num(np.asarray(values, dtype=float))
    z = np.zeros((1,) + v.shape[1:])
    framed = np.concatenate([z, v, z])
    runs = stance_runs(framed.sum(axis=(1, 2)))
    if not runs:
        raise ValueError(f"no stance phase in a plate trial of shape {v.shape}")
    return framed[max(runs, key=lambda r: r.stop - r.start)]


def speedpp2ds_stances(subjects=range(10), condition: int = SPEEDPP2DS_CONDITION,
                       pitch=None, to_pitch: float = SIM_PITCH) -> Stances:
    """Barefoot stances of SpeedPP2DS (jiku-data): every trial of ``condition`` of each subject.

    Each trial (:func:`footsee.io.jiku.read_speedpp2ds`, 500 Hz, rows toes
    first) is taken to have sensels of ``pitch`` (metres, a scalar or
    ``(row, col)``; default the reader's assumed 5.08 mm square), regridded
    area-weighted (:func:`footsee.resample.resample_grid`) onto square
    sensels of ``to_pitch`` (default the simulated plate's; an exact identity
    when the pitches agree) and cut to its stance with :func:`plate_stance`.
    ``groups`` holds the subject of each stance. The rate is kept (see the
    module docstring).

    Raises
    ------
    footsee.errors.FootSeeError
        If jiku-data (with PyTables) is not installed.
    """
    from footsee.io.jiku import SPEEDPP2DS_PITCH, read_speedpp2ds, speedpp2ds_trials
    from footsee.resample import resample_grid
    src = np.broadcast_to(np.asarray(SPEEDPP2DS_PITCH if pitch is None else pitch, dtype=float), (2,))
    out, groups, rate = [], [], None
    for subj in subjects:
        for info in speedpp2ds_trials(subj):
            if info["condition"] != condition:
                continue
            f = read_speedpp2ds(subj, info["trial"])
            rate = f.rate
            v = resample_grid(f.values, (float(src[0]), float(src[1])), to_pitch)
            out.append(plate_stance(v))
            groups.append(int(subj))
    if not out:
        raise ValueError(f"SpeedPP2DS: no trial of condition {condition} for subjects {list(subjects)}")
    return Stances(f"SpeedPP2DS barefoot (real, condition {condition})", tuple(out), (to_pitch, to_pitch),
                   float(rate), tuple(groups))


def subject_medians(metrics: list[dict], groups, key: str) -> dict:
    """Median of ``key`` over each subject's stances: ``{subject: median}`` (NaNs ignored)."""
    by = {}
    for m, g in zip(metrics, groups):
        if key in m and np.isfinite(m[key]):
            by.setdefault(g, []).append(float(m[key]))
    return {g: float(np.median(v)) for g, v in sorted(by.items())}


def fscan_stances(path=None) -> Stances:
    """The complete stance phases of the F-Scan left recording."""
    from footsee.io.tekscan import read_tekscan
    f = read_tekscan(path or shared_path(*FSCAN_LEFT))
    v = f.loaded()
    runs = stance_runs(v.sum(axis=(1, 2)))
    return Stances("F-Scan left (real)", tuple(v[r] for r in runs), (f.row_pitch, f.col_pitch), f.rate)


def mun104_peak(path=None):
    """MUN104 left template (toes first) and its assumed pitch."""
    from footsee.io.plantar import read_mun104
    f = read_mun104(path or shared_path(*MUN104_LEFT))
    return f.values[0], (f.row_pitch, f.col_pitch)


def walk_motion(path=None):
    """The Bandai walk retargeted to the common skeleton, at 60 Hz."""
    from footsee.io.bvh import read_bvh
    from footsee.retarget import to_common
    m = to_common(read_bvh(path or shared_path(*BANDAI_WALK)))
    return m.resample(60.0)


def simulated_stances(motion=None, pitch: float = SIM_PITCH, params: PadModelParams | None = None,
                      seed: int = 0, margin_s: float = 0.4) -> Stances:
    """Stance phases of both feet of a walk, each on a virtual plate under the foot.

    The take is placed once (:func:`~footsee.synth.pad_model.estimate_placement`);
    for each stance (a foot's heel or ball site within 2 cm of the floor for
    at least 0.3 s) a 64 x 32 plate of ``pitch`` at the motion's rate is
    centred on the foot's mean heel-toe midpoint and the motion around the
    stance (``margin_s`` either side) is simulated on it. Right-foot stances
    are mirrored (columns reversed) to compare with a left foot.
    """
    params = params or PadModelParams()
    motion = motion if motion is not None else walk_motion()
    _, S, A, placement = foot_tracks(motion, None, PadSpec(), params)
    low = S[:, :, :2, 1].min(axis=2) < 0.02  # (T, 2): heel or ball near the floor
    out = []
    rate = motion.rate
    m = int(round(margin_s * rate))
    for f in (0, 1):
        for r in stance_runs(low[:, f].astype(float), 0.5, int(0.3 * rate)):
            a, b = max(0, r.start - m), min(motion.n_frames, r.stop + m)
            centre = 0.5 * (S[r, f, 0] + S[r, f, 2]).mean(axis=0)
            spec = PadSpec(rows=64, cols=32, pitch=pitch, rate=rate, x0=float(centre[0]),
                           z0=float(centre[2]), saturation_kpa=1500.0, threshold_kpa=2.0,
                           name="virtual plate")
            sim = simulate_pad(motion[a:b], spec, params, rng=seed + len(out), placement=placement)
            kpa = sim.pressure.kpa()
            # keep only this foot's pressure (the other may step onto the plate)
            kpa = np.where(sim.foot_labels == f + 1, kpa, 0.0)
            runs = stance_runs(kpa.sum(axis=(1, 2)))
            if not runs:
                continue
            st = kpa[max(runs, key=lambda s: s.stop - s.start)]
            out.append(st[:, :, ::-1] if f == 1 else st)
    return Stances("simulated (Bandai walk)", tuple(out), (pitch, pitch), rate)
