"""The live loop's timing, as pure functions: when each 60 Hz frame is due, when a pad frame counts as missing.

The controller (:mod:`footsee.controller`) has no clock: it fills pad-frame
slots in order and, at each arrival, hands out the five frames it buffered at
the previous one (§5: 1 current + ``k`` look-ahead + 1 buffer frame). This
module puts that schedule on the wall clock (``time.monotonic()`` seconds):

* **Pad time to wall time.** Slot ``m`` covers pad time ``[m/R, (m+1)/R)``
  from the first frame (``R`` the pad rate; timestamps are the pad's clock);
  a stream ``speed`` times real time maps pad time ``tau`` to wall time
  ``anchor + tau / speed``. Each arrival gives a candidate anchor, its arrival
  minus the end of its interval (a frame is available when it ends); the
  anchor follows the smallest candidate of the last ``anchor_window`` seconds
  (the least delayed frame), moving at most ``slew`` seconds per arrival, so
  transport delay, a slow first frame or a drifting pad clock never jerk the
  output.
* **Output.** After every controller call, the frames it buffered
  (``ControllerState.pending``: computed already, emitted at the next slot
  whatever that slot brings) are scheduled at ``wall(display_time) +
  output_delay``; so a step has a whole pad period to run before its frames
  are due, and a pad frame's frames go out ``(k + 2) / R`` s after it began
  (plus ``output_delay``).
* **Missing frames.** Slot ``n`` (the next to fill) is declared missing when
  no frame for it has come ``late_after`` seconds after it should have
  arrived; the controller gets ``None`` for it (a gap) and the 60 Hz output
  goes on. A frame arriving after its slot was filled is late: the controller
  logs and drops it.

:func:`arrive`, :func:`expire` and :func:`end` are ``step``-style functions:
``(state, input) -> (state, Tick)``; the driver (:mod:`footsee.live.loop`)
calls them against the real clock, tests against a made-up one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import controller as C
from ..controller import FrameBlock, Output
from ..errors import ValidationError

__all__ = ["LoopParams", "LoopState", "Tick", "start", "arrive", "expire", "end", "wall", "next_deadline"]


@dataclass(frozen=True)
class LoopParams:
    """Settings of the live loop (wall-clock seconds).

    Parameters
    ----------
    output_delay
        Added to every frame's due time (the scheduling margin).
    late_after
        A slot with no frame this long after its frame should have arrived is
        missing; default half a pad period of wall time. At most one pad
        period minus the controller's step time: the slot's computed frames
        are due one period after it.
    miss_after
        An output frame emitted more than this after its due time is a
        deadline miss (half a 60 Hz period: a display would show it a refresh
        late).
    step_budget
        A controller step is started only when the next output frame is due
        later than this; otherwise that frame goes out first.
    anchor_window, slew, resync
        The clock anchor: the least delayed arrival of the last
        ``anchor_window`` seconds, approached by at most ``slew`` per arrival;
        when frames arrive more than ``resync`` earlier than the anchor
        allows (frames that queued up before the loop read them, a sender
        that stalled), it jumps there and the frames already due go out at once.
    input_queue, sink_queue
        Bounds of the arrivals queue and of each output's queue (items); what
        does not fit is dropped and counted.
    """

    output_delay: float = 0.002
    late_after: float | None = None
    miss_after: float = 1.0 / 120.0
    step_budget: float = 0.006
    anchor_window: float = 30.0
    slew: float = 0.0005
    resync: float = 0.1
    input_queue: int = 64
    sink_queue: int = 1024

    def __post_init__(self) -> None:
        for name in ("output_delay", "miss_after", "step_budget", "anchor_window", "slew", "resync"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ValidationError(f"LoopParams: {name} must be a finite time >= 0, got {v!r}")
        if self.late_after is not None and not (np.isfinite(self.late_after) and self.late_after > 0):
            raise ValidationError(f"LoopParams: late_after must be a positive time or None, got {self.late_after!r}")
        if self.input_queue < 1 or self.sink_queue < 1:
            raise ValidationError("LoopParams: the queues hold at least one item")


@dataclass(frozen=True, eq=False)
class LoopState:
    """The controller's state and the clock around it (immutable).

    ``anchor``: wall time of pad time 0 (None before the first arrival);
    ``window``: the recent ``(arrival, candidate anchor)`` pairs;
    ``scheduled``: the last output index scheduled; ``late_after``: in force;
    ``jumps``: times the anchor jumped (``LoopParams.resync``).
    """

    controller: C.ControllerState
    speed: float
    params: LoopParams
    late_after: float
    anchor: float | None = None
    window: tuple = ()
    scheduled: int | None = None
    t0: float | None = None
    jumps: int = 0

    @property
    def rate(self) -> float:
        """The pad rate the controller runs at (Hz)."""
        return self.controller.session.timing.pad_rate

    @property
    def slots(self) -> int:
        """Slots filled so far."""
        return self.controller.clock.n


@dataclass(frozen=True, eq=False)
class Tick:
    """What one call did: frames newly scheduled with their ``due`` wall times, the controller's
    outputs (their records), the slots filled by arrivals (``(slot, arrival)``), late arrivals, and each
    arrival's delay (arrival minus the end of its interval on the anchored clock)."""

    frames: FrameBlock
    due: np.ndarray
    outputs: tuple = ()
    filled: tuple = ()
    late: int = 0
    delays: tuple = ()
    steps: tuple = ()


def start(controller: C.ControllerState, speed: float = 1.0, params: LoopParams | None = None) -> LoopState:
    """The loop before the first arrival, around a controller in its initial state."""
    params = params or LoopParams()
    if not (np.isfinite(speed) and speed > 0):
        raise ValidationError(f"live loop: speed must be positive, got {speed!r}")
    late = params.late_after if params.late_after is not None else 0.5 / (controller.session.timing.pad_rate * speed)
    return LoopState(controller, float(speed), params, float(late))


def wall(state: LoopState, pad_time: float) -> float:
    """Wall time of pad time ``pad_time`` (seconds from the start of slot 0)."""
    return state.anchor + pad_time / state.speed


def next_deadline(state: LoopState) -> float | None:
    """When the next slot counts as missing (None before the first arrival or after the end)."""
    if state.anchor is None or state.controller.finished:
        return None
    return wall(state, (state.slots + 1) / state.rate) + state.late_after


def _schedule(state: LoopState, outs: list[Output]) -> tuple[LoopState, FrameBlock, np.ndarray]:
    """Schedule every frame not yet scheduled: those the calls returned, then the new output buffer."""
    J = state.controller.session.kin.skeleton.n_joints
    block = FrameBlock.concat([o.frames for o in outs] + [state.controller.pending], J)
    last = -np.inf if state.scheduled is None else state.scheduled
    new = block[block.index > last] if len(block) else block
    if not len(new):
        return state, new, np.zeros(0)
    due = state.anchor + new.display_time / state.speed + state.params.output_delay
    return _with(state, scheduled=int(new.index[-1])), new, due


def _with(state: LoopState, **kw) -> LoopState:
    return LoopState(**{**state.__dict__, **kw})


def _anchor(state: LoopState, arrival: float, timestamp, slot: int) -> LoopState:
    """The clock anchor updated with one arrival: its arrival minus the end of its interval on the pad clock.

    The interval comes from the frame's timestamp when it has one (and the
    controller's clock is set), else from the slot it filled.
    """
    t0 = state.controller.clock.t0
    start = (timestamp - t0) if (timestamp is not None and t0 is not None) else slot / state.rate
    cand = arrival - (start + 1.0 / state.rate) / state.speed
    if state.anchor is None or state.t0 != t0:  # the first frame, or a clock jump the controller re-set
        return _with(state, anchor=cand, window=((arrival, cand),), t0=t0)
    horizon = arrival - state.params.anchor_window
    window = tuple(w for w in state.window if w[0] >= horizon) + ((arrival, cand),)
    lo = min(c for _, c in window)
    if lo < state.anchor - state.params.resync:  # a backlog at the start, a stalled sender caught up: jump
        return _with(state, anchor=lo, window=window, jumps=state.jumps + 1)
    move = float(np.clip(lo - state.anchor, -state.params.slew, state.params.slew))
    return _with(state, anchor=state.anchor + move, window=window)


def _timestamp(pad_frame) -> float | None:
    try:
        ts = float(pad_frame.timestamp)
    except (TypeError, ValueError):
        return None
    return ts if np.isfinite(ts) else None


def arrive(state: LoopState, pad_frame, step_timer=None) -> tuple[LoopState, Tick]:
    """One pad frame arrived (a :class:`~footsee.live.sources.PadFrame`): the controller steps on it.

    ``step_timer``: an optional ``() -> float`` clock; the controller call's
    duration is returned in ``Tick.steps``.
    """
    before = state.slots
    ts = _timestamp(pad_frame)
    t = step_timer() if step_timer else 0.0
    ctl, out = C.step(state.controller, pad_frame.frame, ts)
    steps = (step_timer() - t,) if step_timer else ()
    state = _with(state, controller=ctl)
    if ctl.clock.n == before:  # late: its slot was filled already; the controller logged and dropped it
        return state, Tick(FrameBlock.empty(ctl.session.kin.skeleton.n_joints), np.zeros(0), (out,), late=1,
                           steps=steps)
    slot = ctl.clock.n - 1
    state = _anchor(state, float(pad_frame.arrival), ts, slot)
    state, frames, due = _schedule(state, [out])
    delay = float(pad_frame.arrival - wall(state, (slot + 1) / state.rate))
    return state, Tick(frames, due, (out,), ((slot, float(pad_frame.arrival)),), 0, (delay,), steps)


def expire(state: LoopState, now: float, step_timer=None) -> tuple[LoopState, Tick]:
    """Declare missing every slot whose deadline has passed at ``now`` (the controller gets None for each)."""
    outs, steps = [], []
    timer = step_timer or (lambda: 0.0)
    while (d := next_deadline(state)) is not None and d <= now:
        t0 = state.controller.clock.t0
        ts = None if t0 is None else t0 + state.slots / state.rate
        t = timer()
        ctl, out = C.step(state.controller, None, ts)
        if step_timer:
            steps.append(timer() - t)
        state = _with(state, controller=ctl)
        outs.append(out)
    if not outs:
        return state, Tick(FrameBlock.empty(state.controller.session.kin.skeleton.n_joints), np.zeros(0))
    state, frames, due = _schedule(state, outs)
    return state, Tick(frames, due, tuple(outs), steps=tuple(steps))


def end(state: LoopState) -> tuple[LoopState, Tick]:
    """End of the stream: the controller decides and hands out its last ``k + 1`` slots, on the same schedule."""
    J = state.controller.session.kin.skeleton.n_joints
    if state.controller.finished:
        return state, Tick(FrameBlock.empty(J), np.zeros(0))
    ctl, out = C.finish(state.controller)
    state = _with(state, controller=ctl)
    if state.anchor is None:  # nothing ever arrived
        return state, Tick(FrameBlock.empty(J), np.zeros(0), (out,))
    state, frames, due = _schedule(state, [out])
    return state, Tick(frames, due, (out,))
