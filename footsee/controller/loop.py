"""The loop itself: :class:`ControllerState`, :func:`initial_state`, :func:`step`, :func:`finish`, :func:`run`.

One arrival (:func:`step`) goes: clock (timestamps: holes are missing frames)
-> input (the frame's fault kind, :mod:`footsee.faults`; a fault becomes a
gap, filled with the last good frame or the quiet mean) -> features ->
normalization -> recognizer -> events applied to the avatar -> pressure
corrections -> render -> the output buffer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import faults as _faults
from .. import features as _features
from .. import normalization as _normalization
from .. import recognition as _recognition
from ..database import Database
from ..errors import ValidationError
from ..features import FrameFeatures
from ..pressure import PressureSequence
from .avatar import Avatar, apply_event, ensure_room, initial_avatar
from .clips import frozen
from .corrections import AnkleHistory, calibrate, correct_steps, empty_history, push, recentre
from .frames import FrameBlock
from .params import ControllerParams
from .records import Decision, Gap, Output, Recorder, TransitionRecord
from .render import hold_frames, render
from .run import ControllerRun
from .session import Session, open_session

__all__ = ["Clock", "Inputs", "ControllerState", "initial_state", "step", "finish", "run", "run_from_state"]


@dataclass(frozen=True)
class Clock:
    """Pad-frame slots filled so far (``n``), the timestamp of slot 0 (``t0``, once one was given), finished or not."""

    n: int = 0
    t0: float | None = None
    finished: bool = False


@dataclass(frozen=True, eq=False)
class Inputs:
    """The input stage's state: the fault classifier's context, the last good frame, the stuck sensels last masked."""

    faults: _faults.FaultState | None
    last_good: np.ndarray | None = None
    stuck: int = 0


@dataclass(frozen=True, eq=False)
class ControllerState:
    """The controller's whole state between two pad frames (immutable, of bounded size).

    ``session``: everything fixed (:class:`~footsee.controller.session.Session`);
    ``clock``, ``inputs``; the ``features``, ``norm`` and ``recognizer``
    stages' states; ``history``: the last pressure ankles; ``avatar``: the
    editing state (:class:`~footsee.controller.avatar.Avatar`); ``pending``:
    the output buffer (the frames emitted at the next arrival);
    ``pad_offset``: the per-foot pad -> avatar offset ``(2, 2)`` once known.
    """

    session: Session
    clock: Clock
    inputs: Inputs
    features: _features.FeatureState
    norm: _normalization.NormalizationState
    recognizer: _recognition.RecognizerState
    history: AnkleHistory
    avatar: Avatar
    pending: FrameBlock
    pad_offset: np.ndarray | None = None

    @property
    def n(self) -> int:
        """Pad frames received (including the missing ones a timestamp hole stands for)."""
        return self.clock.n

    @property
    def finished(self) -> bool:
        return self.clock.finished

    @property
    def look_ahead(self) -> int:
        return self.session.timing.k

    @property
    def latency(self) -> float:
        """Seconds from the start of a pad frame to the emission of its motion frames: ``(k + 2) / rate``."""
        return self.session.timing.latency

    @property
    def mode(self) -> str:
        return self.avatar.playback.mode


def _with(state, **changes):
    """A copy of a frozen dataclass with ``changes`` (``dataclasses.replace`` without its per-call field scan)."""
    return type(state)(**{**state.__dict__, **changes})


def initial_state(db: Database, model, params: ControllerParams | None = None) -> ControllerState:
    """The controller before the first pad frame: idle, showing the initial neutral pose.

    ``model`` is a :class:`~footsee.recognition.RecognitionModel` (e.g. from
    :func:`~footsee.controller.model_from_database`) or a bundle that carries
    one as ``.recognition`` with its ``.features`` and ``.normalization``
    settings (:class:`footsee.pipeline.FootSeeModel`). Precomputes the
    database motions' foot contacts, picks the quiet segment looped while
    idle, and fills the output buffer with five frames of the neutral pose.
    """
    s = open_session(db, model, params)
    p = s.params
    offset = None
    if p.pad_offset is not None:
        offset = frozen(np.repeat(np.asarray(p.pad_offset, dtype=float)[None], 2, axis=0))
    fstate = None if p.faults is None else _faults.initial_state(s.spec, p.faults)
    return ControllerState(
        session=s, clock=Clock(), inputs=Inputs(fstate), features=_features.initial_state(s.spec, s.fparams),
        norm=_normalization.initial_state(s.nparams), recognizer=_recognition.initial_state(s.model, s.rparams),
        history=empty_history(), avatar=initial_avatar(s), pending=hold_frames(s, -s.timing.k - 1),
        pad_offset=offset)


# ---------------------------------------------------------------------------------------
# clock and input stage
# ---------------------------------------------------------------------------------------
def _slot(state: ControllerState, timestamp) -> tuple[Clock, int, Gap | None]:
    """Where a frame with ``timestamp`` goes: ``(clock, missing slots before it, a gap note)``; ``-1`` when late.

    Slot ``m`` covers ``[t0 + m / rate, t0 + (m + 1) / rate)``; a frame goes to
    the nearest slot. A frame whose slot is already filled is late (dropped);
    a hole longer than ``max_hole``, or a timestamp that is not a finite
    number, is a clock fault: the frame takes the next slot, and a frame with
    a timestamp after that re-sets the clock.
    """
    clock = state.clock
    if timestamp is None:
        return clock, 0, None
    rate = state.session.timing.pad_rate
    n = clock.n
    try:
        t = float(timestamp)
    except (TypeError, ValueError):
        t = float("nan")
    if not np.isfinite(t):
        return clock, 0, Gap(n, "timestamp", f"timestamp {timestamp!r} is not a finite number", "none")
    if clock.t0 is None:
        return _with(clock, t0=t - n / rate), 0, None
    m = int(np.floor((t - clock.t0) * rate + 0.5))
    if m < n:
        return clock, -1, Gap(n, "late", f"timestamp {t:.4f} s falls in the filled slot {m}", "dropped")
    hole = (m - n) / rate
    if hole > state.session.params.max_hole:
        return (_with(clock, t0=t - n / rate), 0,
                Gap(n, "timestamp", f"a hole of {hole:.1f} s, longer than max_hole: taken as a clock jump", "none"))
    return clock, m - n, None


def _input(state: ControllerState, inputs: Inputs, frame, n: int, hole: bool = False):
    """The input stage for slot ``n``: ``(inputs, frame for the features or None, substitute, gaps)``.

    ``substitute``: None (the frame as it came, stuck sensels masked),
    ``"last-good"`` (repeat the last good frame) or ``"quiet-mean"`` (no
    frame: the recognizer gets the quiet-standing mean).
    """
    p = state.session.params
    gaps = []
    if inputs.faults is None:
        good, kind, detail = _faults.check_frame(frame, state.session.spec)
        fstate, n_stuck = None, 0
        if good is not None:
            good = frozen(good, np.uint8)
    else:
        fstate, v = _faults.step(inputs.faults, frame)
        good, kind, detail, n_stuck = v.frame, v.kind, v.detail, v.stuck
    if hole:
        detail = "no frame in the timestamps' hole"
    if good is not None:
        if n_stuck != inputs.stuck:
            gaps.append(Gap(n, "stuck", f"{n_stuck} stuck sensels read as 0", "masked"))
        return Inputs(fstate, good, n_stuck), good, None, gaps
    new = Inputs(fstate, inputs.last_good, inputs.stuck)
    if p.bad_frame == "repeat" and inputs.last_good is not None:
        gaps.append(Gap(n, kind, detail, "last-good"))
        return new, inputs.last_good, "last-good", gaps
    gaps.append(Gap(n, kind, detail, "quiet-mean"))
    return new, None, "quiet-mean", gaps


# ---------------------------------------------------------------------------------------
# after the features: recognizer, avatar, output
# ---------------------------------------------------------------------------------------
def _recognize(state: ControllerState, x, direct, gaps: list):
    """Normalization and recognizer for one frame; a vector the recognizer refuses becomes a gap."""
    s = state.session
    nstate = state.norm
    if direct is None:
        nstate, xr = _normalization.step(state.norm, x)
    else:
        xr = direct
    try:
        rstate, events = _recognition.step(state.recognizer, xr)
    except ValidationError as exc:
        gaps.append(Gap(state.clock.n, "recognition", str(exc), "quiet-mean"))
        nstate = state.norm
        rstate, events = _recognition.step(state.recognizer, s.quiet_mean)
    return nstate, rstate, events


def _play(state: ControllerState, hist: AnkleHistory, events, i: int):
    """Events about pad frame ``i`` applied, corrections made, its frames rendered: (avatar, frames, offset, logs)."""
    s = state.session
    r = s.timing.ratio
    av: Avatar = state.avatar
    decisions, trans = [], []
    for ev in events:
        av, action, recs = apply_event(s, av, ev, i)
        decisions.append(Decision(ev, action, r * ev.frame))
        trans.extend(recs)
    offset = calibrate(hist, av, state.pad_offset, i)
    av = recentre(s, hist, av, offset, i)
    fixes = ()
    if s.params.ik:
        av, fixes = correct_steps(s, hist, av, offset, i)
    av, wraps = ensure_room(s, av)
    trans.extend(TransitionRecord(r * i, i, a, b, ang, s.editing.trans_frames) for a, b, ang in wraps)
    av, frames = render(s, av, i)
    return av, frames, offset, (tuple(decisions), tuple(trans), fixes)


def _advance(state: ControllerState, ff: FrameFeatures | None, fstate, inputs: Inputs, gaps: list,
             direct: np.ndarray | None = None) -> tuple[ControllerState, Output]:
    """Everything after the feature stage for one arrival; emits the buffered frames.

    ``ff``: the frame's features (normalized here); or ``direct``: a vector
    already in the recognizer's space (the quiet mean for a frame without a
    substitute, the last vector at the end of the stream), fed as it is.
    """
    s = state.session
    n = state.clock.n
    hist = push(state.history, None if ff is None else ff.ankle, None if ff is None else ff.ankle_valid)
    nstate, rstate, events = _recognize(state, None if ff is None else ff.vector, direct, gaps)
    out = state.pending
    state = _with(state, clock=_with(state.clock, n=n + 1), inputs=inputs, features=fstate, norm=nstate,
                    recognizer=rstate, history=hist)
    i = n - s.timing.k  # the pad frame decided now
    if i < 0:
        return _with(state, pending=hold_frames(s, i)), Output(out, (), tuple(gaps))
    av, frames, offset, (decisions, trans, fixes) = _play(state, hist, events, i)
    state = _with(state, avatar=av, pending=frames, pad_offset=offset)
    return state, Output(out, decisions, tuple(gaps), trans, fixes)


def _arrive(state: ControllerState, frame, hole: bool = False, notes=()) -> tuple[ControllerState, Output]:
    """One pad-frame slot filled: input stage, features (a fault substituted), then :func:`_advance`."""
    n = state.clock.n
    inputs, use, sub, gaps = _input(state, state.inputs, frame, n, hole)
    gaps = list(notes) + gaps
    fstate, ff = state.features, None
    if use is not None:
        try:
            fstate, ff = _features.step(state.features, use)
        except ValidationError as exc:  # pragma: no cover - the input stage catches what features reject
            gaps.append(Gap(n, "features", str(exc), "quiet-mean"))
            ff = None
    if ff is None:
        return _advance(state, None, fstate, inputs, gaps, direct=state.session.quiet_mean)
    return _advance(state, ff, fstate, inputs, gaps)


def step(state: ControllerState, pad_frame, timestamp: float | None = None) -> tuple[ControllerState, Output]:
    """Feed the newest pad frame (None when it is missing); returns the new state and the :class:`Output`.

    Pure: ``state`` is not modified. Each pad-frame slot emits five 60 Hz
    frames (the output buffer's): those of pad frame ``n - k - 1`` where ``n``
    is the slot's index (pre-roll frames of the neutral pose while
    ``n <= k``). A fault frame (:mod:`footsee.faults`) becomes a gap: logged
    in the output's ``gaps``, substituted, never raising.

    ``timestamp`` (seconds, optional; the clock the frames were stamped with)
    places the frame in its slot: the first timestamped frame fixes the
    clock (slot ``m`` covers ``[t0 + m/rate, t0 + (m+1)/rate)``), a hole
    before a frame stands for missing frames (each a gap, each emitting its
    five frames, so one call may emit ``5 (1 + missing)`` frames), and a
    frame whose slot is already filled is late: logged and dropped (no
    frames). A hole longer than ``max_hole`` or a timestamp that is not a
    number is logged and the frame taken as the next one. Without
    timestamps every call fills the next slot.
    """
    if state.clock.finished:
        raise ValidationError("controller.step: the session was finished; start a new one with initial_state")
    clock, missing, note = _slot(state, timestamp)
    state = _with(state, clock=clock)
    if missing < 0:
        return state, Output(FrameBlock.empty(state.session.kin.skeleton.n_joints), gaps=(note,))
    outs = []
    for _ in range(missing):
        state, out = _arrive(state, None, hole=True)
        outs.append(out)
    state, out = _arrive(state, pad_frame, notes=() if note is None else (note,))
    outs.append(out)
    return state, Output.join(outs, state.session.kin.skeleton.n_joints)


def finish(state: ControllerState) -> tuple[ControllerState, Output]:
    """End of the stream: decide and emit the last ``k + 1`` pad frames.

    The recognizer's last ``k`` decisions are made by repeating its last
    feature vector (:func:`footsee.recognition.finish`'s edge rule); no new
    pressure ankles are seen. Emission times continue the fixed schedule.
    """
    J = state.session.kin.skeleton.n_joints
    if state.clock.finished:
        return state, Output(FrameBlock.empty(J))
    if state.clock.n == 0:
        return _with(state, clock=_with(state.clock, finished=True)), Output(FrameBlock.empty(J))
    last_x = np.asarray(state.recognizer.frames[-1])
    outs = []
    for _ in range(state.session.timing.k):
        state, out = _advance(state, None, state.features, state.inputs, [], direct=last_x)
        outs.append(out)
    outs.append(Output(state.pending))
    state = _with(state, pending=FrameBlock.empty(J), clock=_with(state.clock, finished=True))
    return state, Output.join(outs, J)


# ---------------------------------------------------------------------------------------
# the batch path
# ---------------------------------------------------------------------------------------
def _as_frames(frames) -> list:
    if isinstance(frames, PressureSequence):
        return list(frames.frames)
    return list(frames)


def _slots(state: ControllerState, frames, timestamps) -> tuple[list, list]:
    """The stream laid out in slots as :func:`step` fills them: ``(frame, hole, notes)`` per slot.

    A late frame fills no slot; its gap goes with the next slot's (as
    streaming logs it, before that frame's), or into the returned tail.
    """
    out = []
    late: list = []
    seq = _as_frames(frames)
    ts = [None] * len(seq) if timestamps is None else list(timestamps)
    if len(ts) != len(seq):
        raise ValidationError(f"run: {len(ts)} timestamps for {len(seq)} frames")
    for fr, t in zip(seq, ts):
        clock, missing, note = _slot(state, t)
        state = _with(state, clock=clock)
        if missing < 0:
            late.append(note)
            continue
        notes = tuple(late) + (() if note is None else (note,))
        late = []
        for _ in range(missing):
            out.append((None, True, notes))
            notes = ()
        out.append((fr, False, notes))
        state = _with(state, clock=_with(state.clock, n=state.clock.n + missing + 1))
    return out, late


def run(db: Database, model, frames, params: ControllerParams | None = None, timestamps=None) -> ControllerRun:
    """Batch path: a whole session, identical to :func:`step` on every frame then :func:`finish`.

    ``frames``: a :class:`~footsee.pressure.PressureSequence`, a ``(T, rows,
    cols)`` array or a sequence of frames (None or garbage where frames are
    missing or bad); ``timestamps``: optional, one per frame (see
    :func:`step`). The frames are classified and substituted first, their
    features extracted in one batch (:func:`footsee.features.batch_step`,
    bitwise equal to streaming), then the recognizer and the playback are
    stepped frame by frame. Late frames' gaps are logged first.
    """
    state = initial_state(db, model, params)
    slots, late = _slots(state, frames, timestamps)
    rec = Recorder()
    inputs = state.inputs
    fed: list[np.ndarray] = []
    plan: list[tuple] = []
    for n, (fr, hole, notes) in enumerate(slots):
        inputs, use, sub, gaps = _input(state, inputs, fr, n, hole)
        if use is not None:
            fed.append(use)
        plan.append((len(fed) - 1 if use is not None else None, inputs, list(notes) + gaps))
    fstate0 = state.features
    fstate_end, fs = fstate0, None
    if fed:
        fstate_end, fs = _features.batch_step(fstate0, np.stack(fed))
    for idx, inp, gaps in plan:
        # the feature state is only read by the next streaming step; the batch's final one is set below
        if idx is None:
            state, out = _advance(state, None, fstate0, inp, gaps, direct=state.session.quiet_mean)
        else:
            state, out = _advance(state, fs.frame(idx), fstate0, inp, gaps)
        rec.add(out)
    state = _with(state, features=fstate_end)
    rec.add(Output(FrameBlock.empty(state.session.kin.skeleton.n_joints), gaps=tuple(late)))
    state, out = finish(state)
    rec.add(out)
    return run_from_state(state, rec)


def run_from_state(state: ControllerState, recorded) -> ControllerRun:
    """Package a session's recorded output (a :class:`Recorder`, or the :class:`Output` s in order) as a run."""
    if not isinstance(recorded, Recorder):
        rec = Recorder()
        for out in recorded:
            rec.add(out)
        recorded = rec
    s = state.session
    J = s.kin.skeleton.n_joints
    return ControllerRun(frames=recorded.frames(J), decisions=recorded.records("decisions"),
                         gaps=recorded.records("gaps"), transitions=recorded.records("transitions"),
                         step_fixes=recorded.records("step_fixes"), skeleton=s.kin.skeleton, rate=s.timing.rate,
                         pad_rate=s.timing.pad_rate, look_ahead=s.timing.k, pad_offset=state.pad_offset,
                         n_pad_frames=state.clock.n, dropped=dict(recorded.dropped))
