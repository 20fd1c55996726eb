"""Growing windows: the training and test samples of the learned label stage (beyond the paper).

The paper's recognizer labels the window ``X_i = (x_{i-l} .. x_{i+k})`` at the
trigger frame ``i`` (§5, eq. 2); with deferred commitment it may decide ``m``
frames later. The learned stage labels the *growing window*: every frame from
``l`` before the trigger ``t`` to the newest one, ``t + m + k`` (``m`` = 0 ..
``max_defer``). To give a classifier one input shape, a window is padded to
``max_length = l + max_defer + k + 1`` frames by repeating its newest frame
(:func:`growing_window`) and carries ``m``.

Training samples (:func:`training_samples`) are cut from a database's labelled
takes at every decision length the stage will see:

* every action segment at its activity onset (the first frame above the quiet
  threshold, where :func:`footsee.recognition.onset_templates` puts the
  templates) shifted by each of ``shifts`` (detection jitter), at every ``m``
  whose decision frame ``t + m`` still lies inside the segment, labelled with
  the segment's class;
* rejections: every rising edge of the activity (a frame above the threshold
  after one at or below it) inside quiet standing, at least ``look_back``
  frames before the next action -- where the recognizer triggers outside any
  action -- at every ``m``, labelled :data:`~footsee.labels.QUIET`.

``group`` keeps each sample's recording (a take and its mirror share one), so
that a leave-one-out never trains on what it tests.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..errors import ValidationError
from ..labels import QUIET
from ..recognition import LabelledFeatures, QuietModel, activity_score, onset_frame

__all__ = ["WindowSpec", "WindowSamples", "growing_window", "growing_windows", "training_samples",
           "onset_samples"]


@dataclass(frozen=True)
class WindowSpec:
    """``look_back`` l, ``look_ahead`` k and ``max_defer`` (the largest ``m``) of the growing window."""

    look_back: int = 6
    look_ahead: int = 10
    max_defer: int = 12

    def __post_init__(self) -> None:
        for f in ("look_back", "look_ahead", "max_defer"):
            v = getattr(self, f)
            if int(v) != v or v < 0:
                raise ValidationError(f"WindowSpec: {f} must be an int >= 0, got {v}")
            object.__setattr__(self, f, int(v))

    @property
    def max_length(self) -> int:
        return self.look_back + self.max_defer + self.look_ahead + 1

    def length(self, m: int) -> int:
        """Frames seen ``m`` frames after the trigger: ``l + m + k + 1``."""
        return self.look_back + int(m) + self.look_ahead + 1


def growing_window(features, trigger: int, m: int, spec: WindowSpec) -> np.ndarray:
    """Frames ``trigger - l .. trigger + m + k`` (edge frames repeated outside the take), padded to ``max_length``.

    >>> x = np.arange(10.0)[:, None]
    >>> growing_window(x, 3, 1, WindowSpec(1, 1, 2))[:, 0].tolist()
    [2.0, 3.0, 4.0, 5.0, 5.0]
    """
    return growing_windows(features, [trigger], [m], spec)[0]


def growing_windows(features, triggers, ms, spec: WindowSpec) -> np.ndarray:
    """:func:`growing_window` for many ``(trigger, m)`` pairs of one take: ``(n, max_length, D)``."""
    x = np.asarray(features, dtype=float)
    t = np.asarray(triggers, dtype=int).reshape(-1, 1)
    m = np.asarray(ms, dtype=int).reshape(-1, 1)
    if t.shape != m.shape:
        raise ValidationError(f"growing_windows: {t.size} triggers but {m.size} decision lengths")
    if np.any(m < 0) or np.any(m > spec.max_defer):
        raise ValidationError(f"growing_windows: m must be in 0..{spec.max_defer}")
    j = np.arange(spec.max_length)[None, :]
    idx = t - spec.look_back + np.minimum(j, spec.look_back + m + spec.look_ahead)
    return x[np.clip(idx, 0, x.shape[0] - 1)]


@dataclass(frozen=True, eq=False)
class WindowSamples:
    """Padded growing windows ``X`` (n, max_length, D) with their ``m``, label, recording group and trigger."""

    X: np.ndarray
    m: np.ndarray
    labels: np.ndarray
    groups: np.ndarray
    triggers: np.ndarray
    spec: WindowSpec

    def __len__(self) -> int:
        return int(self.X.shape[0])

    def select(self, mask) -> "WindowSamples":
        mask = np.asarray(mask)
        return WindowSamples(self.X[mask], self.m[mask], self.labels[mask], self.groups[mask], self.triggers[mask],
                             self.spec)

    @staticmethod
    def concat(parts: Sequence["WindowSamples"]) -> "WindowSamples":
        parts = [p for p in parts if len(p)]
        if not parts:
            raise ValidationError("WindowSamples.concat: nothing to concatenate")
        spec = parts[0].spec
        if any(p.spec != spec for p in parts):
            raise ValidationError("WindowSamples.concat: window specs differ")
        return WindowSamples(*(np.concatenate([getattr(p, f) for p in parts]) for f in
                               ("X", "m", "labels", "groups", "triggers")), spec)


def _empty(spec: WindowSpec, d: int) -> WindowSamples:
    return WindowSamples(np.zeros((0, spec.max_length, d)), np.zeros(0, int), np.zeros(0, dtype=object),
                         np.zeros(0, dtype=object), np.zeros(0, int), spec)


def _cut(take: LabelledFeatures, rows: list[tuple[int, int, str]], group: str, spec: WindowSpec) -> WindowSamples:
    if not rows:
        return _empty(spec, take.features.shape[1])
    t, m, lab = zip(*rows)
    X = growing_windows(take.features, t, m, spec)
    n = len(rows)
    return WindowSamples(X, np.array(m, int), np.array(lab, dtype=object), np.full(n, group, dtype=object),
                         np.array(t, int), spec)


def _action_rows(take, act, quiet, spec, shifts) -> list[tuple[int, int, str]]:
    rows = []
    for s in take.segments:
        if s.is_quiet:
            continue
        a, b = take.pad_range(s)
        if b <= a:
            continue
        on = onset_frame(act, a, b, quiet.threshold)
        for d in shifts:
            t = max(on + int(d), a - spec.look_back)
            rows += [(t, m, s.label) for m in range(spec.max_defer + 1) if t + m < b]
    return rows


def _rejection_rows(take, act, quiet, spec) -> list[tuple[int, int, str]]:
    above = act > quiet.threshold
    edges = np.flatnonzero(above[1:] & ~above[:-1]) + 1
    starts = sorted(s.pad_start for s in take.segments if not s.is_quiet)
    rows = []
    for s in take.segments:
        if not s.is_quiet:
            continue
        a, b = take.pad_range(s)
        for t in edges[(edges >= a) & (edges < b)]:
            nxt = next((v for v in starts if v > t), None)
            if nxt is not None and t >= nxt - spec.look_back:
                continue  # the recognizer's look-back credits this trigger to the next action
            rows += [(int(t), m, QUIET) for m in range(spec.max_defer + 1)]
    return rows


def training_samples(takes: Sequence[LabelledFeatures], quiet: QuietModel, spec: WindowSpec = WindowSpec(),
                     shifts: Sequence[int] = (-2, 0, 2, 4), rejections: bool = True,
                     groups: Sequence[str] | None = None) -> WindowSamples:
    """Growing windows of every action (at each onset shift and decision length) and the rejections (module docstring)."""
    takes = list(takes)
    if groups is not None and len(groups) != len(takes):
        raise ValidationError(f"training_samples: {len(takes)} takes but {len(groups)} groups")
    if not takes:
        raise ValidationError("training_samples: no takes")
    parts = []
    for n, take in enumerate(takes):
        act = activity_score(take.features, quiet)
        rows = _action_rows(take, act, quiet, spec, shifts)
        if rejections:
            rows += _rejection_rows(take, act, quiet, spec)
        parts.append(_cut(take, rows, take.take_id if groups is None else groups[n], spec))
    parts = [p for p in parts if len(p)]
    return WindowSamples.concat(parts) if parts else _empty(spec, takes[0].features.shape[1])


def onset_samples(takes: Sequence[LabelledFeatures], quiet: QuietModel, spec: WindowSpec, m: int,
                  groups: Sequence[str] | None = None) -> WindowSamples:
    """One window per action: at its activity onset, ``m`` frames after it (offline test samples)."""
    parts = []
    for n, take in enumerate(takes):
        act = activity_score(take.features, quiet)
        rows = []
        for s in take.segments:
            if s.is_quiet or take.pad_range(s)[1] <= s.pad_start:
                continue
            a, b = take.pad_range(s)
            rows.append((onset_frame(act, a, b, quiet.threshold), int(m), s.label))
        parts.append(_cut(take, rows, take.take_id if groups is None else groups[n], spec))
    parts = [p for p in parts if len(p)]
    if not parts:
        raise ValidationError("onset_samples: no action segments")
    return WindowSamples.concat(parts)
