"""Motions on the simulated pad, for the figures: procedural or real takes with pad frames and features.

A :class:`PadTake` is a motion, the pad frames the simulator
(:func:`footsee.synth.pad_model.simulate_pad`) makes under it with the
simulator's ground truth (contacts, load share, ankles), and the features of
those frames (:func:`footsee.features.extract_features`). The takes come from
a procedural behaviour (:func:`procedural_take`) or a real HDM05 take
retargeted to the common skeleton (:func:`hdm05_take`); :func:`pick_frames`
chooses the frames that show the footwork (Fig. 3). The real F-Scan recording
(in-shoe, 5.08 mm, kPa) is read by :func:`fscan_left`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..features import FeatureSet, extract_features
from ..motion import Motion
from ..paths import shared_path
from ..pressure import PAPER_PAD, PadSpec, PressureField
from ..runs import true_runs
from ..synth.behaviours import Behaviour, generate
from ..synth.pad_model import PadModelParams, PadSimulation, simulate_pad
from ..synth.subject import DATABASE_SUBJECT, Subject

__all__ = [
    "PadTake",
    "procedural_take",
    "simulate_take",
    "hdm05_take",
    "hdm05_kick",
    "pick_frames",
    "pose_at",
    "pad_cells",
    "fscan_left",
    "fscan_stance_frame",
]

HDM05_KICK = "kickLFront1Reps"
FSCAN_LEFT = ("pressure", "footpress_fscan", "FrasP01L.asf")


@dataclass(frozen=True, eq=False)
class PadTake:
    """A motion with its simulated pad frames, the simulator's ground truth and the features."""

    motion: Motion
    sim: PadSimulation
    features: FeatureSet
    name: str = ""

    @property
    def spec(self) -> PadSpec:
        return self.sim.spec


def simulate_take(motion: Motion, spec: PadSpec = PAPER_PAD, seed: int = 0, name: str = "",
                  body_mass: float | None = None) -> PadTake:
    """Simulate the pad under a motion (whose rate must be a whole multiple of the pad's) and extract features.

    ``body_mass`` (kg): the performer's; None derives it from the skeleton's height."""
    sim = simulate_pad(motion, spec, PadModelParams(body_mass=body_mass), rng=np.random.default_rng(seed))
    if abs(sim.motion_rate - motion.rate) > 1e-9:
        raise ValueError(f"simulate_take: motion at {motion.rate:g} Hz is not a whole multiple of the pad's "
                         f"{spec.rate:g} Hz; resample it first")
    return PadTake(motion, sim, extract_features(sim.pressure), name or motion.name)


def procedural_take(label: str = "kick/left/middle", seed: int = 3, subject: Subject = DATABASE_SUBJECT,
                    spec: PadSpec = PAPER_PAD) -> tuple[Behaviour, PadTake]:
    """One procedural behaviour (:func:`footsee.synth.behaviours.generate`) on the pad."""
    b = generate(label, subject, np.random.default_rng(seed))
    return b, simulate_take(b.motion, spec, seed, name=label, body_mass=subject.mass)


def hdm05_take(motion_class: str = "kickLFront1Reps", index: int = 0, performer: str | None = "bd",
               rate: float = 60.0) -> Motion | None:
    """A real HDM05 take whose file name holds ``motion_class``, retargeted to the common skeleton, at ``rate``.

    ``performer`` (``bd``, ``bk``, ``dg``) is preferred when it has such a
    take; ``index`` picks among the matching files in name order. Returns None
    when the shared data folder (:func:`footsee.paths.shared_data_dir`) has no
    such HDM05 take.
    """
    folder = shared_path("mocap", "hdm05")
    if not folder.is_dir():
        return None
    from ..io.loader import find_takes, load_take

    refs = [r for r in find_takes(folder) if motion_class in r.path.name]
    mine = [r for r in refs if performer is None or r.performer == performer]
    refs = mine or refs
    if not refs:
        return None
    ref = sorted(refs, key=lambda r: r.path.name)[min(index, len(refs) - 1)]
    return load_take(ref).resample(rate)


def hdm05_kick(index: int = 0, performer: str = "bd", rate: float = 60.0) -> Motion | None:
    """A real HDM05 front kick (:data:`HDM05_KICK`), retargeted and resampled; None without the shared data."""
    return hdm05_take(HDM05_KICK, index, performer, rate)


def pick_frames(sim: PadSimulation, n: int = 3) -> list[int]:
    """Pad frames that show the foot work: double support, the last frame before a lift, single support.

    From the simulator's ground truth (a foot is down when its heel or
    forefoot touches): the first frame with both feet down, the last
    double-support frame before the longest single-support run (typically one
    heel already off), and the middle of that run. Without single support the
    most lopsided load share stands in for it; missing picks are filled with
    evenly spaced frames.
    """
    T = len(sim)
    if T <= n:
        return list(range(T))
    down = np.asarray(sim.heel_contact) | np.asarray(sim.forefoot_contact)
    both = down.all(axis=1)
    single = down.sum(axis=1) == 1
    first = int(np.flatnonzero(both)[0]) if both.any() else 0
    runs = true_runs(single)
    if runs:
        a, b = max(runs, key=lambda ab: ab[1] - ab[0])
        mid_single = (a + b - 1) // 2
        before = np.flatnonzero(both[:a])
        pre = int(before[-1]) if before.size else max(a - 1, 0)
    else:
        share = np.asarray(sim.load_share)
        mid_single = int(np.argmax(np.abs(share[:, 0] - share[:, 1])))
        pre = (first + mid_single) // 2
    picks = sorted({first, pre, mid_single})
    extra = [int(i) for i in np.linspace(0, T - 1, n + 2)[1:-1].round()]
    while len(picks) < n and extra:
        picks = sorted(set(picks) | {extra.pop(0)})
    return picks[:n]


def pose_at(take: PadTake, i: int) -> np.ndarray:
    """World joint positions ``(J, 3)`` on the pad at the middle of pad frame ``i`` (the simulator's instant)."""
    r = take.sim.frames_per_pad
    m = min(int(i) * r + r // 2, take.motion.n_frames - 1)
    pos = take.motion[m].positions()[0]
    return take.sim.placement.apply(pos)


def pad_cells(spec: PadSpec, xz) -> np.ndarray:
    """World planar points ``(..., 2)`` (x, z) as ``(..., 2)`` (row, col) sensel coordinates; NaN stays NaN."""
    xz = np.asarray(xz, dtype=float)
    r, c = spec.world_to_cell(xz[..., 0], xz[..., 1])
    return np.stack([r, c], axis=-1)


# ---------------------------------------------------------------------------------------
# Real F-Scan frame beside a simulated one
# ---------------------------------------------------------------------------------------
def fscan_left() -> PressureField | None:
    """The real F-Scan left-foot recording (kPa, 5.08 mm, 31.25 Hz), or None without the shared data."""
    path = shared_path(*FSCAN_LEFT)
    if not path.exists():
        return None
    from ..io.tekscan import read_tekscan

    return read_tekscan(path)


def fscan_stance_frame(field: PressureField) -> int:
    """The frame with the largest contact area (mid-stance: heel and forefoot both down); ties: more force."""
    v = field.loaded()
    area = (v > 0).sum(axis=(1, 2))
    force = v.sum(axis=(1, 2))
    return int(np.lexsort((force, area))[-1])
