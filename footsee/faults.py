"""Sensor faults: which pad frames can be believed (beyond the paper).

A pad in use fails in ways the paper does not discuss: frames go missing,
arrive with the wrong shape or type, hold NaN, the pad goes dead (a cable
pulled: every sensel reads 0 while the user still stands on it), a short
floods it (hundreds of sensels at the top level), or single sensels stick at
one reading. Taken as pressure, such frames look like violent footwork: 5 %
of all-zero or all-saturated frames started 38-44 actions on a session whose
clean frames start 8. This module tells each frame's kind, so that the
controller (:mod:`footsee.controller`) can treat a fault as a gap.

Kinds (:data:`KINDS`), checked in this order:

* ``missing`` -- no frame (None);
* ``shape``, ``dtype`` -- not an array of the pad's shape, or not real numbers;
* ``non-finite`` -- NaN or infinite sensels;
* ``out-of-range``, ``not-whole`` -- levels below 0 or above the pad's top
  level, or fractional levels;
* ``saturated`` -- a flood: at least :attr:`FaultParams.saturated_min`
  sensels at the top level (two feet of clean data saturate at most 2), or
  more than :attr:`FaultParams.flood_fraction` of the pad loaded (two feet
  cover about 4 % of the paper's pad);
* ``dead`` -- every sensel 0 while the user stood on the pad a moment ago, and
  nothing in that moment explains an empty pad (the rule below);
* ``valid`` -- everything else, possibly with *stuck* sensels masked (below).

**The dead-pad rule.** An all-zero frame is ambiguous: the pad died, or the
user left it -- a flight phase (a hop or jump lasts well under a second and
follows a loading push-off), stepping off across an edge, or rising onto a
toe and off. The kind of a run of zero frames is decided at its first frame
from the last frames before it (``W`` is the standing load: an exponential
mean of the total load of valid loaded frames, time constant
:attr:`~FaultParams.load_time`):

1. nobody stood on the pad yet (no loaded frame so far): ``valid``, an empty pad;
2. the last loaded frame carried at most :attr:`~FaultParams.unload_ratio`
   x ``W`` (the body had nearly left the pad: a toe-off, the last foot
   stepping off), or it touched the pad's border (within
   :attr:`~FaultParams.edge` sensels) carrying at most
   :attr:`~FaultParams.edge_ratio` x ``W`` (stepping off across an edge):
   ``valid`` for as long as it lasts -- the user is off the pad;
3. the load peaked at :attr:`~FaultParams.pushoff_ratio` x ``W`` or more in
   the :attr:`~FaultParams.pushoff_window` before the run (a loading
   push-off): ``valid`` for at most :attr:`~FaultParams.flight_max`, a
   flight; its frames beyond that are ``dead`` (nobody flies that long);
4. otherwise (the user's weight on the pad, then nothing): ``dead``, until a
   frame with load arrives.

A dead pad caught in the middle of a push-off, or while a foot touches the
border, is taken for a real empty pad (for at most ``flight_max`` after a
push-off); a real flight without a push-off peak or unloading (not
physically possible) would be called dead. Measured on the project's data:
the clean default sessions have no zero frame and no frame that fails a
rule; the HDM05 hops and jogs put on the simulated pad leave it after
push-off peaks of 1.2-2.4 ``W`` or with the load nearly gone
(``tests/test_faults.py``).

**Stuck sensels.** A sensel that holds the same level for
:attr:`~FaultParams.stuck_time` (a level from :attr:`~FaultParams.stuck_level`
to just below the top) or for :attr:`~FaultParams.stuck_time_low` (a low
non-zero level, or the top level) is stuck: it reads 0 in the frame handed
on (``Verdict.frame``) until its reading changes. Low levels (the partial
sensels at a footprint's rim) and the top level (a saturated heel in a deep
squat) legitimately hold still: in the clean default data no sensel holds a
level above 5 for 2 s, nor any level for more than 5.1 s; in the HDM05 takes
on the simulated pad heels hold the top level for 2 s and more. Stuck
sensels do not make the frame a fault: the frame is used without them
(``Verdict.stuck`` counts them).

Streaming: :func:`step` is pure (``step(state, frame) -> (state, verdict)``);
:func:`classify` is the batch path over a stack or sequence of frames,
identical to stepping.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .errors import ValidationError
from .pressure import PadSpec

__all__ = [
    "KINDS",
    "FAULTS",
    "FaultParams",
    "FaultState",
    "Verdict",
    "check_frame",
    "initial_state",
    "step",
    "classify",
]

#: Every kind a pad frame can be given; all but ``"valid"`` are faults.
KINDS = ("valid", "missing", "shape", "dtype", "non-finite", "out-of-range", "not-whole", "saturated", "dead")
#: The faults.
FAULTS = KINDS[1:]


@dataclass(frozen=True)
class FaultParams:
    """Thresholds of the fault rules (see the module docstring), in seconds where they are durations.

    Parameters
    ----------
    saturated_min
        Sensels at the top level that make a flood (clean two-foot frames: 2 at most).
    flood_fraction
        Fraction of the pad's sensels loaded above which a frame is a flood
        (two feet: about 0.04 of the paper's pad).
    edge
        Border width (sensels) in which a foot counts as stepping off the pad.
    pushoff_ratio, pushoff_window
        A peak of the total load of at least ``pushoff_ratio`` times the
        standing load within ``pushoff_window`` seconds before a zero run is a
        push-off (HDM05 hops: 1.2-2.4).
    unload_ratio
        A last loaded frame carrying at most this fraction of the standing load
        means the body had nearly left the pad.
    edge_ratio
        A last loaded frame touching the border and carrying at most this
        fraction of the standing load means the user was stepping off.
    flight_max
        Longest flight phase (s); a hop or jump lasts well under a second.
    load_time
        Time constant (s) of the standing load's exponential mean.
    stuck_time, stuck_level, stuck_time_low
        A sensel unchanged at a level from ``stuck_level`` to below the top
        for ``stuck_time`` s, or at any non-zero level for ``stuck_time_low``
        s, is stuck.
    """

    saturated_min: int = 64
    flood_fraction: float = 0.3
    edge: int = 1
    pushoff_ratio: float = 1.2
    pushoff_window: float = 0.5
    unload_ratio: float = 0.25
    edge_ratio: float = 0.6
    flight_max: float = 0.5
    load_time: float = 5.0
    stuck_time: float = 2.0
    stuck_level: int = 8
    stuck_time_low: float = 10.0

    def __post_init__(self) -> None:
        def need(cond: bool, msg: str) -> None:
            if not cond:
                raise ValidationError(f"FaultParams: {msg}")

        need(self.stuck_time <= self.stuck_time_low, "stuck_time must not exceed stuck_time_low")

        need(self.saturated_min >= 1, f"saturated_min must be >= 1, got {self.saturated_min}")
        need(0 < self.flood_fraction <= 1, f"flood_fraction must be in (0, 1], got {self.flood_fraction}")
        need(self.edge >= 0, f"edge must be >= 0, got {self.edge}")
        need(self.pushoff_ratio > 0 and self.pushoff_window >= 0, "pushoff_ratio > 0 and pushoff_window >= 0")
        need(0 <= self.unload_ratio <= self.edge_ratio < 1,
             f"need 0 <= unload_ratio <= edge_ratio < 1, got {self.unload_ratio}, {self.edge_ratio}")
        for name in ("flight_max", "load_time", "stuck_time", "stuck_time_low"):
            v = getattr(self, name)
            need(np.isfinite(v) and v > 0, f"{name} must be a positive number of seconds, got {v!r}")
        need(self.stuck_level >= 1, f"stuck_level must be >= 1, got {self.stuck_level}")


@dataclass(frozen=True)
class Verdict:
    """What one pad frame is.

    Attributes
    ----------
    kind
        One of :data:`KINDS`.
    frame
        The frame to use (``uint8``, stuck sensels zeroed), or None for a fault.
    detail
        Why, in words (empty for a valid frame).
    stuck
        Number of stuck sensels masked in ``frame``.
    """

    kind: str
    frame: np.ndarray | None
    detail: str = ""
    stuck: int = 0

    @property
    def fault(self) -> bool:
        return self.kind != "valid"


@dataclass(frozen=True, eq=False)
class FaultState:
    """The context of the rules between two frames (immutable; arrays read-only).

    ``load``: the standing load ``W`` (None before the first loaded frame);
    ``recent``: total loads of the last valid frames (the push-off window);
    ``last_total``, ``last_edge``: the last loaded frame's total load and
    whether it touched the border; ``run``: the verdict of the current zero
    run (``"empty"``, ``"off"``, ``"flight"``, ``"dead"``) and ``run_len`` its
    length so far; ``prev``: the last valid frame; ``same``: per sensel, for
    how many frames its non-zero reading has not changed.
    """

    spec: PadSpec
    params: FaultParams
    load: float | None = None
    recent: tuple = ()
    last_total: float = 0.0
    last_edge: bool = False
    run: str | None = None
    run_len: int = 0
    prev: np.ndarray | None = None
    same: np.ndarray | None = None


def check_frame(frame, spec: PadSpec) -> tuple[np.ndarray | None, str, str]:
    """The structural checks alone: ``(uint8 frame, "", "")`` if well formed, else ``(None, kind, detail)``.

    Kinds ``missing``, ``shape``, ``dtype``, ``non-finite``, ``out-of-range``,
    ``not-whole``. Never raises. Whole float levels are accepted and
    converted.

    >>> spec = PadSpec()
    >>> check_frame(None, spec)
    (None, 'missing', 'no frame')
    >>> check_frame(np.full(spec.shape, 2.5), spec)[1:]
    ('not-whole', 'fractional levels')
    """
    if frame is None:
        return None, "missing", "no frame"
    try:
        a = np.asarray(frame)
    except Exception as exc:  # noqa: BLE001 - anything unreadable is a bad frame
        return None, "dtype", f"not an array: {exc}"
    if a.shape != spec.shape:
        return None, "shape", f"shape {a.shape}, expected {spec.shape}"
    if a.dtype == np.uint8:
        if int(a.max(initial=0)) > spec.levels:
            return None, "out-of-range", f"level {int(a.max())} above the top level {spec.levels}"
        return a, "", ""
    if a.dtype == bool or not np.issubdtype(a.dtype, np.number) or np.issubdtype(a.dtype, np.complexfloating):
        return None, "dtype", f"dtype {a.dtype}"
    af = a.astype(float)
    if not np.all(np.isfinite(af)):
        return None, "non-finite", f"{int(np.count_nonzero(~np.isfinite(af)))} NaN/inf sensels"
    if af.min() < 0 or af.max() > spec.levels:
        return None, "out-of-range", f"levels in [{af.min():g}, {af.max():g}], expected 0..{spec.levels}"
    if np.any(af != np.round(af)):
        return None, "not-whole", "fractional levels"
    return af.astype(np.uint8), "", ""


def initial_state(spec: PadSpec, params: FaultParams | None = None) -> FaultState:
    """The classifier before the first frame: nobody has stood on the pad yet."""
    if not isinstance(spec, PadSpec):
        raise ValidationError(f"faults.initial_state: spec must be a PadSpec, got {type(spec).__name__}")
    state = FaultState(spec, params or FaultParams())
    if _frames(state, state.params.stuck_time_low) > 254:  # the unchanged counts are bytes
        raise ValidationError(f"FaultParams: stuck_time_low {state.params.stuck_time_low:g} s is more than 254 "
                              f"frames of a {spec.rate:g} Hz pad")
    return state


def _frames(state: FaultState, seconds: float) -> int:
    return max(1, int(round(seconds * state.spec.rate)))


def _zero_run(state: FaultState) -> str:
    """The verdict of a zero run starting now, from the frames before it (rules 1-4 of the module docstring)."""
    p = state.params
    if state.load is None:
        return "empty"
    last = state.last_total
    if last <= p.unload_ratio * state.load or (state.last_edge and last <= p.edge_ratio * state.load):
        return "off"
    if max(state.recent, default=0.0) >= p.pushoff_ratio * state.load:
        return "flight"
    return "dead"


def _empty(state: FaultState, frame: np.ndarray) -> tuple[FaultState, Verdict]:
    run = _zero_run(state) if state.run is None else state.run
    n = state.run_len + 1
    new = replace(state, run=run, run_len=n)
    if run == "flight" and n > _frames(state, state.params.flight_max):
        return new, Verdict("dead", None, f"no load for {n / state.spec.rate:.2f} s after a push-off or "
                                          f"unloading: longer than a flight ({state.params.flight_max:g} s)")
    if run == "dead":
        return new, Verdict("dead", None, f"no load while the user stood on the pad (last load "
                                          f"{state.last_total:.0f}, standing load {state.load:.0f})")
    return new, Verdict("valid", frame)


def _stuck(state: FaultState, frame: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """Per-sensel unchanged counts after ``frame``, the frame with stuck sensels zeroed, and how many."""
    if state.prev is None:
        same = np.zeros(frame.shape, dtype=np.uint8)
    else:  # counts saturate at 255 frames: longer than any rule needs
        same = (np.minimum(state.same, 254) + 1) * ((frame == state.prev) & (frame != 0))
    low = _frames(state, state.params.stuck_time)
    if int(same.max()) < low:
        return same, frame, 0
    mid = (frame >= state.params.stuck_level) & (frame < state.spec.levels)
    limit = np.where(mid, low, _frames(state, state.params.stuck_time_low))
    stuck = same >= limit
    n = int(np.count_nonzero(stuck))
    return same, (np.where(stuck, 0, frame).astype(np.uint8) if n else frame), n


def step(state: FaultState, frame) -> tuple[FaultState, Verdict]:
    """Classify the newest pad frame; returns the new context and the frame's :class:`Verdict`.

    Pure: ``state`` is not modified. A fault frame does not change the
    context (the rules look at believable frames only), except that a dead
    zero run grows. A valid frame's ``Verdict.frame`` is a read-only copy.
    """
    spec, p = state.spec, state.params
    good, kind, detail = check_frame(frame, spec)
    if good is None:
        return state, Verdict(kind, None, detail)
    n_sat = int(np.count_nonzero(good == spec.levels)) if spec.levels == 255 else int(np.count_nonzero(good >= spec.levels))
    n_load = int(np.count_nonzero(good))
    if n_sat >= p.saturated_min or n_load > p.flood_fraction * good.size:
        return state, Verdict("saturated", None, f"{n_sat} sensels at the top level, {n_load} loaded")
    if n_load == 0:
        return _empty(state, good)
    prev = np.array(good)
    prev.setflags(write=False)
    same, used, n_stuck = _stuck(state, prev)
    total = float(used.sum(dtype=np.int64))
    e = p.edge
    edge = e > 0 and total > float(used[e:-e, e:-e].sum(dtype=np.int64))
    a = 1.0 - math.exp(-1.0 / (p.load_time * spec.rate))
    load = total if state.load is None else state.load + a * (total - state.load)
    recent = (state.recent + (total,))[-_frames(state, p.pushoff_window):]
    same.setflags(write=False)
    if used is not prev:
        used.setflags(write=False)
    new = FaultState(spec, p, load, recent, total, edge, None, 0, prev, same)
    return new, Verdict("valid", used, "", n_stuck)


def classify(frames, spec: PadSpec, params: FaultParams | None = None) -> list[Verdict]:
    """Batch path: the verdicts of a sequence of frames (or a ``(T, rows, cols)`` stack), as :func:`step` gives them."""
    state = initial_state(spec, params)
    out = []
    for fr in (list(frames) if isinstance(frames, np.ndarray) and np.ndim(frames) == 3 else frames):
        state, v = step(state, fr)
        out.append(v)
    return out
