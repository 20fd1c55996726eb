"""The online recognizer as a pure streaming function (§5): ``step(state, frame) -> (state, events)``.

:func:`initial_state` starts a stream on a model, :func:`step` feeds one pad
frame's feature vector, :func:`finish` decides the last ``k`` frames at the
end of a stream, and :func:`recognize` is the batch path (identical events).

Clocks: everything here counts *pad* frames. A decision about frame ``i`` is
made when frame ``i + k`` arrives (``Event.decided_at``).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import ValidationError
from .events import Event
from .model import RecognitionModel
from .monitor import monitor_step
from .onset import onset_step
from .params import MODEL_FIELDS, RecognitionParams
from .state import RecognizerState, history_length

__all__ = ["RecognizerState", "initial_state", "step", "finish", "recognize", "run_stream"]


def initial_state(model: RecognitionModel, params: RecognitionParams | None = None) -> RecognizerState:
    """The recognizer before the first pad frame (idle, nothing buffered).

    ``params`` defaults to the model's; runtime settings (thresholds of the
    monitor, warp grid, refractory...) may differ from the model's, the
    template-defining ones (:data:`~footsee.recognition.params.MODEL_FIELDS`:
    ``look_back``, ``look_ahead``, activity, matcher...) may not.
    """
    p = model.params if params is None else params
    for f in MODEL_FIELDS:
        if getattr(p, f) != getattr(model.params, f):
            raise ValidationError(f"params.{f} = {getattr(p, f)!r} differs from the model's "
                                  f"{getattr(model.params, f)!r}; rebuild the model with these params")
    return RecognizerState(model, p)


def _decide(state: RecognizerState, i: int) -> tuple[RecognizerState, tuple[Event, ...]]:
    s_i = state.activity_at(i)
    if state.play is None:
        return onset_step(state, i, s_i)
    return monitor_step(state, i, s_i)


def step(state: RecognizerState, x_new) -> tuple[RecognizerState, tuple[Event, ...]]:
    """Feed the newest pad frame's feature vector; returns the new state and its events (§5).

    Pure: ``state`` is not modified. With ``n`` frames received, the decision
    concerns frame ``i = n - 1 - k`` (none while ``n <= k``).
    """
    m, p = state.model, state.params
    x = np.asarray(x_new, dtype=float).reshape(-1)
    if x.shape != (m.n_features,):
        raise ValidationError(f"frame {state.n}: feature vector has {x.size} values, the model expects {m.n_features}")
    if not np.all(np.isfinite(x)):
        raise ValidationError(f"frame {state.n}: feature vector contains NaN/inf: {x}")
    dx = x - m.quiet.mean
    s = float(np.dot(dx * dx, m.quiet_inv))   # activity s (quiet variances)
    b = float(np.dot(dx * dx, m.inv_variance))  # eq. 1 distance to mu (database variances)
    if state.n == 0:
        h = history_length(p)
        frames = np.repeat(x[None], h, axis=0)
        act = np.full(h, s)
        base = np.full(h, b)
    else:
        frames = np.concatenate([state.frames[1:], x[None]])
        act = np.append(state.act[1:], s)
        base = np.append(state.base[1:], b)
    for a in (frames, act, base):
        a.setflags(write=False)
    state = replace(state, n=state.n + 1, frames=frames, act=act, base=base)
    i = state.n - 1 - p.onset.look_ahead
    if i < 0:
        return state, ()
    state, events = _decide(state, i)
    if events and p.onset.tempo_variants:
        events = tuple(_in_source_clock(m, e) for e in events)
    return state, events


def _in_source_clock(model: RecognitionModel, ev: Event) -> Event:
    """An event about a tempo variant, told in its recorded take's clock (take id, frame, warp rate)."""
    if ev.take_id is None:
        return ev
    src, r = model.source_of(ev.take_id)
    if r == 1.0:
        return ev
    return replace(ev, take_id=src, take_frame=None if ev.take_frame is None else float(ev.take_frame) * r,
                   warp_rate=float(ev.warp_rate) * r)


def finish(state: RecognizerState) -> tuple[RecognizerState, tuple[Event, ...]]:
    """End of stream: decide the last ``k`` frames by repeating the last frame (edge rule)."""
    if state.n == 0:
        return state, ()
    last = state.frames[-1]
    events: list[Event] = []
    for _ in range(state.params.look_ahead):
        state, ev = step(state, last)
        events.extend(ev)
    return state, tuple(events)


def run_stream(start, step_fn, finish_fn, features) -> list[Event]:
    """Every event of a feature stream (T, D): ``start()``'s state through ``step_fn`` row by row, then ``finish_fn``.

    The batch path of any streaming recognizer built on this one (the
    features are checked before ``start`` builds the state).
    """
    x = np.asarray(features, dtype=float)
    if x.ndim != 2:
        raise ValidationError(f"features must be (T, D), got shape {x.shape}")
    state = start()
    out: list[Event] = []
    for row in x:
        state, ev = step_fn(state, row)
        out.extend(ev)
    state, ev = finish_fn(state)
    out.extend(ev)
    return out


def recognize(model: RecognitionModel, features, params: RecognitionParams | None = None) -> list[Event]:
    """Batch path: all events for a whole feature stream (T, D), identical to streaming + :func:`finish`."""
    return run_stream(lambda: initial_state(model, params), step, finish, features)
