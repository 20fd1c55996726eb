"""What the avatar plays: database takes, rule motions and the idle loop as plain arrays (:class:`Clip`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..motion import Motion

__all__ = ["TakeData", "Clip", "StepPlan", "take_data", "clip_of", "action_clip", "rule_clip", "plan_steps"]


def frozen(a, dtype=float) -> np.ndarray:
    """A read-only copy of ``a``."""
    a = np.array(a, dtype=dtype)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class TakeData:
    """A motion ready to play: ``quats`` ``(T, J, 4)``, ``root`` ``(T, 3)``, foot ``contacts`` ``(T, 2)`` (read-only)."""

    name: str
    quats: np.ndarray
    root: np.ndarray
    contacts: np.ndarray
    segments: tuple = ()

    @property
    def n(self) -> int:
        return int(self.quats.shape[0])


def take_data(motion: Motion, contacts: np.ndarray, name: str, segments=()) -> TakeData:
    return TakeData(name, frozen(motion.quats()), frozen(motion.root_positions), frozen(contacts, bool), tuple(segments))


@dataclass(frozen=True, eq=False)
class Clip:
    """A stretch of motion being played: frames ``[offset, offset + n)`` of a take, or a corrected copy.

    ``kind``: ``"action"``, ``"rule"``, ``"idle"`` or ``"hold"``; ``source``
    and ``take`` are what output frames report; ``segment_end``: the clip
    frame where the labelled segment ends.
    """

    quats: np.ndarray
    root: np.ndarray
    contacts: np.ndarray
    kind: str
    source: str
    take: str | None
    offset: int
    label: str
    loop: bool = False
    segment_end: int = 0

    @property
    def n(self) -> int:
        return int(self.quats.shape[0])

    def motion(self, skeleton, rate: float, a: int = 0, b: int | None = None) -> Motion:
        """Frames ``a .. b - 1`` as a :class:`~footsee.motion.Motion` (for the IK)."""
        b = self.n if b is None else b
        return Motion(skeleton, Rotation.from_quat(self.quats[a:b]), self.root[a:b], rate, name=self.source)


def clip_of(take: TakeData, a: int, b: int, kind: str, source: str, label: str, loop: bool = False,
            segment_end: int = 0) -> Clip:
    """Frames ``a .. b - 1`` of ``take`` as a clip (views, no copy)."""
    return Clip(take.quats[a:b], take.root[a:b], take.contacts[a:b], kind, source, take.name, a, label, loop,
                segment_end)


def action_clip(take: TakeData, take_frame: float, label: str, ratio: int, post_roll_frames: int) -> tuple[Clip, float]:
    """The take from the event's motion frame (``take_frame x ratio``) to its segment end plus post-roll; and u0."""
    T = take.n
    x = float(np.clip(take_frame * ratio, 0.0, T - 1))
    a = int(np.floor(x))
    seg_end = T
    for s in take.segments:
        if s.label == label and s.start <= x < s.end + ratio:
            seg_end = min(s.end, T)
            break
    b = int(min(T, max(seg_end, a + 2) + post_roll_frames))
    b = max(b, min(T, a + 2))
    if b - a < 2:
        a = max(0, b - 2)
    return clip_of(take, a, b, "action", take.name, label, False, max(1, seg_end - a)), x - a


def rule_clip(take: TakeData, label: str, loop: bool) -> Clip:
    """A rule's whole motion as a clip."""
    return Clip(take.quats, take.root, take.contacts, "rule", take.name, take.name, 0, label, loop, take.n)


@dataclass(frozen=True)
class StepPlan:
    """Database swings of the clip still to be corrected: (foot, takeoff, touchdown) in clip frames."""

    steps: tuple[tuple[int, int, int], ...]
    start_frame: int  # user pad frame the action started at


def plan_steps(clip: Clip, u0: float, start_frame: int, ratio: int) -> StepPlan | None:
    """The clip's single-support swings after ``u0`` within its segment: (foot, takeoff, touchdown)."""
    c = clip.contacts
    end = min(clip.n, clip.segment_end + ratio)
    steps = []
    for f in range(2):
        x = np.concatenate([[True], c[:end, f], [True]]).astype(int)
        d = np.diff(x)
        offs = np.flatnonzero(d == -1)   # first frame off the floor
        ons = np.flatnonzero(d == 1)     # first frame back on it
        for a, b in zip(offs, ons):
            if a < u0 or b >= end or a == 0:
                continue
            if c[b, 1 - f] and b - a >= 2:
                steps.append((f, int(a), int(b)))
    if not steps:
        return None
    steps.sort(key=lambda s: s[2])
    return StepPlan(tuple(steps), start_frame)
