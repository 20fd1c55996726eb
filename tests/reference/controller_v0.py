"""Frozen copy of the online controller as it stood before its split into ``footsee.controller/``.

Kept only as the reference the new controller is tested against (same frames to allclose 1e-9,
identical decisions, gaps, transitions and step fixes on sensor-fault-free input). Not part of the
library; do not change its behaviour. Original module docstring follows.

The online loop: pad frames in at 12 Hz, avatar motion frames out at 60 Hz, fixed latency (§5, §6).

Scope: thread one session's state through the pure stages -- features
(:mod:`footsee.features`), recognition (:mod:`footsee.recognition`) and
editing (:mod:`footsee.editing`) -- one pad frame at a time, and turn every
recognizer decision into avatar motion: a transition into the matched database
motion, a timewarp, continued playback, or quiet standing when nothing
happens.

Timing (§5): pad frame ``i`` covers ``[i/12, (i+1)/12)`` s and is
available when it ends. The recognizer decides about frame ``i`` when frame
``i + k`` arrives (``k`` look-ahead frames); the controller then computes the
five 60 Hz frames ``5i .. 5i+4`` that show the user's motion during pad frame
``i`` and puts them in a one-pad-frame output buffer; they are *emitted* when
the next pad frame, ``i + k + 1``, arrives, at ``(i + k + 2)/12`` s: 1 current
+ ``k`` look-ahead + 1 buffer frame (12 frames = 1 s with the paper's
``k = 10``). The buffer starts with five frames of the initial neutral pose,
so from the very first pad frame on every arrival emits exactly five frames:
before the session's first frames are ready the controller emits *pre-roll*
frames of the neutral pose (pad frames ``-k-1 .. -1``, negative output
indices, source ``"hold"``).

What plays (§6):

* **idle** -- a quiet-standing segment of the database, looped with smooth
  transitions (the avatar sways naturally);
* **start / switch** -- a displacement-mapped transition (:mod:`.editing.blend`:
  the pose difference between the avatar's current pose, extrapolated one frame,
  and the database motion at the event's take frame ``x 5``, decaying over
  ``transition_time``) into the database take; or, with an
  :class:`AssociationRule` for the label, into the rule's motion;
* **warp / research** -- playback advances ``warp_rate`` database frames per
  pad frame; joints are slerped at the fractional frame and the planar root is
  *accumulated* from the clip's path (eq. 6, as in :mod:`.editing.timewarp`):
  output frame ``t`` moves by ``P(u_t) - P(u_{t-1})``. A realignment of a few
  frames is absorbed by a brief speed change; a larger one is a transition;
* **end** -- a transition back to idle.

Foot contact (§6.2) is kept through every transition with the streaming form of
:func:`footsee.editing.contact.transition_offsets`: feet planted in the motion
before and after a transition become anchors; both anchored -> the planar
Delta aligns them (composed over transitions); one -> that foot stays fixed;
when the last anchored foot lifts, Delta returns smoothly to zero.

Foot position (§6.1): when the ankle estimated from pressure
(:attr:`footsee.features.FrameFeatures.ankle`) and the avatar's drift apart by
more than ``ik_threshold`` (2 sensels = 25 mm), a step action's landing is
corrected with :func:`footsee.editing.ik.correct_step` (``c`` = the user's
landing ankle relative to the stance ankle minus the database's, seen in the
look-ahead pressure frames), and while idle with both feet in full contact
the avatar is re-centred smoothly. Pressure ankles are the heel region's
centroid, not the ankle joint, so the controller calibrates a per-foot offset
pad -> avatar at the first frame where both feet are in full contact (or uses
``pad_offset``).

Robustness: a missing or bad pad frame (``None``, wrong shape, NaN, out of
range) never stops the output: the last good frame is repeated to the feature
and recognition stages (or, before any good frame, the quiet-standing mean is
fed to the recognizer), playback goes on, and the gap is logged.

Models: a :class:`~footsee.recognition.RecognitionModel` built on the raw
features (:func:`model_from_database`, the paper's), or a bundle carrying one
with its feature and per-user normalization settings
(:class:`footsee.pipeline.FootSeeModel`); then the normalization stage
(:mod:`footsee.normalization`) runs between the features and the recognizer.

All state lives in the frozen :class:`ControllerState`; :func:`step` is pure.
:func:`run` is the batch path (features extracted in one batch), identical to
feeding frames one by one and calling :func:`finish`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from footsee import features as _features
from footsee import normalization as _normalization
from footsee import quat as _quat
from footsee import recognition as _recognition
from footsee.database import Database, Take
from footsee.editing.blend import ease_function
from footsee.editing.contact import detect_contacts
from footsee.editing.ik import correct_step
from footsee.editing.timewarp import path_at
from footsee.errors import ValidationError
from footsee.features import FeatureParams, FeatureSet, FrameFeatures
from footsee.labels import QUIET, parse_class
from footsee.motion import Motion
from footsee.normalization import NormalizationParams
from footsee.pressure import PadSpec, PressureSequence
from footsee.recognition import Event, LabelledFeatures, RecognitionModel, RecognitionParams

__all__ = [
    "AssociationRule",
    "ControllerParams",
    "OutputFrame",
    "Decision",
    "Gap",
    "TransitionRecord",
    "StepFix",
    "ControllerState",
    "ControllerRun",
    "MODES",
    "GAP_REASONS",
    "model_from_database",
    "database_features",
    "check_pad_frame",
    "initial_state",
    "step",
    "finish",
    "run",
]

#: What an output frame shows.
MODES = ("hold", "idle", "action", "rule")
#: Why a pad frame was not used as it came.
GAP_REASONS = ("missing", "shape", "dtype", "non-finite", "out-of-range", "not-whole", "features", "recognition")

_FEET = ("left", "right")


# ---------------------------------------------------------------------------------------
# parameters and records
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class AssociationRule:
    """Play ``motion`` instead of the database's when a decision carries ``label``.

    The paper's example: a recognized *marching in place* drives a *walking*
    avatar. ``loop``: play it again (with a smooth transition) until the
    recognizer ends the action; otherwise the avatar goes idle when the motion
    ends. ``follow_warp``: apply the recognizer's timewarp rate to it.
    """

    label: str
    motion: Motion
    loop: bool = True
    follow_warp: bool = True

    def __post_init__(self) -> None:
        parse_class(self.label)
        if not isinstance(self.motion, Motion):
            raise ValidationError(f"AssociationRule {self.label}: motion must be a Motion, "
                                  f"got {type(self.motion).__name__}")


@dataclass(frozen=True, eq=False)
class ControllerParams:
    """Settings of the online loop (defaults follow the paper where it gives a value).

    Parameters
    ----------
    recognition
        Runtime recognition settings (default: the model's own). The
        look-ahead ``k`` (``look_ahead``) sets the latency.
    features
        Feature settings; must be those the model was built with (default:
        the model's when it carries them, e.g. a
        :class:`footsee.pipeline.FootSeeModel`, else :class:`FeatureParams`).
    normalization
        Per-user feature normalization between the feature stage and the
        recognizer (:mod:`footsee.normalization`); default: the model's when
        it carries one, else none (the paper's raw features).
    transition_time
        Seconds of a displacement-mapped transition (0.25 s = 15 frames at
        60 Hz); 0 makes hard cuts.
    ease
        ``"smoothstep"`` or ``"cosine"``: decay profile of the displacement.
    contacts
        Keep foot contact through transitions (§6.2).
    contact_reset_time
        Seconds over which the contact Delta returns to zero once the contact
        that carried it breaks.
    contact_height, contact_speed
        :func:`footsee.editing.contact.detect_contacts` thresholds for the
        database motions' contacts (metres, m/s).
    ik
        Correct step landings and re-centre while idle from the pressure
        ankles (§6.1). Off for the with/without measurement.
    ik_threshold
        Drift (metres) above which a correction is made: 2 sensels = 25 mm.
    ik_types
        Action types whose landings are corrected.
    ik_max
        Largest landing correction (metres); a larger one is scaled down
        (a pressure ankle far off is more likely an estimation error).
    recentre
        Re-centre the avatar on the user's feet while idle (with ``ik``).
    recentre_time
        Time constant (s) of the idle re-centring.
    pad_offset
        ``(dx, dz)``: avatar world = pad world + offset, for both feet. None
        calibrates a per-foot offset at the first pad frame where both feet
        are in full contact (the pressure "ankle" is the heel region).
    idle_take, idle_segment
        The quiet segment looped while idle (take name, index into that take's
        segments); default the longest quiet segment of the database.
    realign_jump
        A realignment (warp / research) of more motion frames than this is a
        transition; a smaller one is absorbed over ``realign_frames`` frames.
    post_roll
        Seconds of the database take played past an action's segment while the
        recognizer has not yet ended it.
    rules
        Association rules (:class:`AssociationRule`), at most one per label.
    bad_frame
        ``"repeat"``: a bad pad frame is replaced by the last good one;
        ``"quiet"``: the recognizer gets the quiet-standing mean instead (as
        if the user stood still), the feature state is not advanced.
    """

    recognition: RecognitionParams | None = None
    features: FeatureParams | None = None
    normalization: NormalizationParams | None = None
    transition_time: float = 0.25
    ease: str = "smoothstep"
    contacts: bool = True
    contact_reset_time: float = 0.5
    contact_height: float = 0.025
    contact_speed: float = 0.3
    ik: bool = True
    ik_threshold: float = 0.025
    ik_types: tuple[str, ...] = ("step",)
    ik_max: float = 0.3
    recentre: bool = True
    recentre_time: float = 0.5
    pad_offset: tuple[float, float] | None = None
    idle_take: str | None = None
    idle_segment: int | None = None
    realign_jump: float = 15.0
    realign_frames: int = 10
    post_roll: float = 2.0
    rules: tuple[AssociationRule, ...] = ()
    bad_frame: str = "repeat"

    def __post_init__(self) -> None:
        def need(cond: bool, msg: str) -> None:
            if not cond:
                raise ValidationError(f"ControllerParams: {msg}")

        need(self.transition_time >= 0, f"transition_time must be >= 0, got {self.transition_time}")
        ease_function(self.ease)
        need(self.contact_reset_time >= 0, "contact_reset_time must be >= 0")
        need(self.ik_threshold >= 0, "ik_threshold must be >= 0")
        need(self.ik_max > 0, "ik_max must be > 0")
        need(self.recentre_time > 0, "recentre_time must be > 0")
        need(self.realign_jump >= 0 and self.realign_frames >= 1, "realign_jump >= 0 and realign_frames >= 1")
        need(self.post_roll >= 0, "post_roll must be >= 0")
        need(self.bad_frame in ("repeat", "quiet"), f"bad_frame must be 'repeat' or 'quiet', got {self.bad_frame!r}")
        if self.pad_offset is not None:
            off = np.asarray(self.pad_offset, dtype=float)
            need(off.shape == (2,) and np.all(np.isfinite(off)), f"pad_offset must be (dx, dz), got {self.pad_offset!r}")
        rules = tuple(self.rules)
        for r in rules:
            need(isinstance(r, AssociationRule), f"rules must be AssociationRule, got {type(r).__name__}")
        labels = [r.label for r in rules]
        need(len(set(labels)) == len(labels), f"two association rules for one label: {labels}")
        object.__setattr__(self, "rules", rules)
        object.__setattr__(self, "ik_types", tuple(self.ik_types))

    def with_(self, **changes) -> "ControllerParams":
        return replace(self, **changes)


@dataclass(frozen=True, eq=False)
class OutputFrame:
    """One 60 Hz avatar frame.

    Attributes
    ----------
    index
        Output frame index at 60 Hz: ``5 * pad_frame + j``, ``j = 0..4``
        (negative for pre-roll frames).
    pad_frame
        The pad frame whose interval this frame shows.
    emit_time
        When the controller hands it out: ``(pad_frame + k + 2) / pad rate`` s,
        the arrival of pad frame ``pad_frame + k + 1``.
    display_time
        When a 60 Hz display shows it: ``emit_time + j / 60``.
    quats
        ``(J, 4)`` local joint rotations, xyzw.
    root
        ``(3,)`` root position, metres.
    source
        The database take name (an action), the rule motion's name, ``"idle"``
        or ``"hold"``.
    take, take_frame
        The motion sampled (database take, rule motion, or the idle loop's
        take) and the fractional motion frame in it (None for ``"hold"``).
    mode
        One of :data:`MODES`.
    label
        The class key shown (``quiet/-/-`` while idle or holding).
    transition
        Weight of the decaying transition displacement (0 outside transitions).
    """

    index: int
    pad_frame: int
    emit_time: float
    display_time: float
    quats: np.ndarray
    root: np.ndarray
    source: str
    take: str | None
    take_frame: float | None
    mode: str
    label: str
    transition: float = 0.0


@dataclass(frozen=True)
class Decision:
    """A recognizer event and what the controller did with it.

    ``action``: ``"transition"`` (into a database take), ``"rule"`` (into an
    association rule's motion), ``"warp"`` (new rate, small realignment
    absorbed), ``"realign"`` (a jump in the same take, as a transition),
    ``"idle"`` (back to quiet standing), ``"none"`` (logged only).
    ``output_index``: the first output frame it affects (``5 * event.frame``).
    """

    event: Event
    action: str
    output_index: int


@dataclass(frozen=True)
class Gap:
    """A pad frame that was not used as it came: ``reason`` in :data:`GAP_REASONS`.

    ``substitute``: ``"last-good"`` (the last good pad frame was repeated) or
    ``"quiet-mean"`` (the recognizer got the quiet-standing mean).
    """

    pad_frame: int
    reason: str
    detail: str
    substitute: str


@dataclass(frozen=True)
class StepFix:
    """A step landing corrected with the two-leg IK (§6.1).

    Made while rendering pad frame ``pad_frame``, from the user's landing seen
    at pad frame ``user_frame``; ``take_frame``: the database touchdown (motion
    frame of the take); ``c``: the wanted planar correction (x, z), metres;
    ``applied``: what the IK could apply (the rest is the IK's remainder).
    """

    pad_frame: int
    user_frame: int
    foot: str
    take_frame: int
    c_x: float
    c_z: float
    applied_x: float
    applied_z: float


@dataclass(frozen=True)
class TransitionRecord:
    """One displacement-mapped transition: where, from what, to what, how large.

    ``max_angle``: largest joint angle of the displacement (radians); the
    frame-to-frame change it adds is at most ``EASE_MAX_SLOPE * max_angle /
    length`` (:func:`footsee.editing.blend.displacement_map`).
    """

    output_index: int
    pad_frame: int
    from_source: str
    to_source: str
    max_angle: float
    length: int


# ---------------------------------------------------------------------------------------
# model from a database
# ---------------------------------------------------------------------------------------
def database_features(db: Database, fparams: FeatureParams | None = None) -> list[LabelledFeatures]:
    """Each take's pad features (§4.2) with its labelled segments, for :func:`build_model`."""
    fparams = fparams or FeatureParams()
    out = []
    for t in db.takes:
        fs = _features.extract_features(t.pressure, params=fparams)
        out.append(LabelledFeatures(t.name, fs.vector, t.segments))
    return out


def model_from_database(db: Database, rparams: RecognitionParams | None = None,
                        fparams: FeatureParams | None = None) -> RecognitionModel:
    """The recognition model of a database: :func:`footsee.recognition.build_model` on its features."""
    if len(db) == 0:
        raise ValidationError("model_from_database: the database has no takes")
    return _recognition.build_model(database_features(db, fparams), rparams or RecognitionParams())


# ---------------------------------------------------------------------------------------
# internal data: clips, playback, library
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class _Clip:
    """A stretch of motion being played: frames, contacts, where it comes from."""

    motion: Motion
    contacts: np.ndarray      # (T, 2) bool
    kind: str                 # "action" | "rule" | "idle" | "hold"
    source: str               # OutputFrame.source
    take: str | None          # OutputFrame.take
    offset: int               # take motion frame of clip frame 0
    label: str
    loop: bool = False
    segment_end: int = 0      # clip frame where the labelled segment ends
    quats: np.ndarray = None  # (T, J, 4) the motion's rotations, cached

    def __post_init__(self) -> None:
        if self.quats is None:
            object.__setattr__(self, "quats", _frozen(self.motion.quats()))

    @property
    def n(self) -> int:
        return self.motion.n_frames


@dataclass(frozen=True)
class _StepPlan:
    """Database swings of the clip still to be corrected: (foot, takeoff, touchdown) in clip frames."""

    steps: tuple[tuple[int, int, int], ...]
    start_frame: int  # user pad frame the action started at


@dataclass(frozen=True, eq=False)
class _Play:
    clip: _Clip
    mode: str
    label: str
    u: float                      # clip position of the last output frame
    rate: float                   # clip frames per output frame
    extra: float = 0.0            # realignment added per output frame ...
    extra_left: int = 0           # ... for this many frames
    last_q: np.ndarray = None     # (J, 4) last raw pose (displacement included)
    prev_q: np.ndarray = None
    raw_root: np.ndarray = None   # (3,) last raw root (no contact Delta, no re-centring)
    prev_raw_root: np.ndarray = None
    pending_step: np.ndarray | None = None  # planar step of the first frame after a transition
    disp_rv: np.ndarray | None = None       # (J, 3) displacement rotation vectors
    disp_y: float = 0.0
    disp_age: int = 0
    tr_left: int = 0              # frames still inside the transition window (contacts)
    anchors: tuple = ()           # ((foot, x, z), ...) corrected anchor positions
    delta: np.ndarray = None      # (2,) contact Delta of the last frame
    reset: tuple | None = None    # (frames since the break, Delta before it)
    prev_contact: np.ndarray = None   # (2,) source contacts of the last frame
    prev_ankles: np.ndarray = None    # (2, 2) raw planar ankles of the last frame
    shift: np.ndarray = None      # (2,) idle re-centring offset
    shift_target: np.ndarray = None
    ankles_shown: np.ndarray = None   # (2, 2) displayed planar ankles of the last frame
    plan: _StepPlan | None = None


@dataclass(frozen=True, eq=False)
class _Library:
    """Everything fixed for a session: database, model, precomputed contacts, idle clip."""

    db: Database
    model: RecognitionModel
    params: ControllerParams
    rparams: RecognitionParams
    spec: PadSpec
    k: int
    ratio: int
    rate: float
    pad_rate: float
    trans_frames: int
    reset_frames: int
    recentre_alpha: float
    skeleton: object
    contacts: dict
    rules: dict
    idle: _Clip
    neutral_q: np.ndarray
    neutral_root: np.ndarray
    leg_chains: tuple
    quiet_mean: np.ndarray
    fparams: FeatureParams = None
    nparams: NormalizationParams = None


_HISTORY = 128


@dataclass(frozen=True, eq=False)
class ControllerState:
    """The controller's whole state between two pad frames (immutable).

    ``features`` / ``recognizer``: the feature and recognizer states;
    ``pending``: the output buffer (the five frames emitted at the next
    arrival); ``n``: pad frames received; ``ankles``/``ankle_valid``: the last
    :data:`_HISTORY` pad frames' pressure ankle estimates (newest last);
    ``pad_offset``: per-foot pad -> avatar offset ``(2, 2)`` once known;
    ``decisions``, ``gaps``, ``transitions``, ``step_fixes``: the session's logs.
    """

    lib: _Library
    features: _features.FeatureState
    norm: _normalization.NormalizationState
    recognizer: _recognition.RecognizerState
    play: _Play
    pending: tuple
    n: int = 0
    last_good: np.ndarray | None = None
    ankles: np.ndarray = None
    ankle_valid: np.ndarray = None
    pad_offset: np.ndarray | None = None
    decisions: tuple = ()
    gaps: tuple = ()
    transitions: tuple = ()
    step_fixes: tuple = ()
    finished: bool = False

    @property
    def look_ahead(self) -> int:
        return self.lib.k

    @property
    def latency(self) -> float:
        """Seconds from the start of a pad frame to the emission of its motion frames: ``(k + 2) / rate``."""
        return (self.lib.k + 2) / self.lib.pad_rate

    @property
    def mode(self) -> str:
        return self.play.mode


@dataclass(frozen=True, eq=False)
class ControllerRun:
    """A whole session: every output frame; the decision, gap, transition and IK logs."""

    frames: tuple
    decisions: tuple
    gaps: tuple
    transitions: tuple
    step_fixes: tuple
    skeleton: object
    rate: float
    pad_rate: float
    look_ahead: int
    pad_offset: np.ndarray | None
    n_pad_frames: int

    def session_frames(self) -> tuple:
        """The frames that show the session (``pad_frame >= 0``), without the pre-roll."""
        return tuple(f for f in self.frames if f.pad_frame >= 0)

    def motion(self, include_preroll: bool = False, name: str = "avatar") -> Motion:
        """The avatar's motion at 60 Hz; frame ``m`` is output index ``m`` (unless ``include_preroll``)."""
        fr = self.frames if include_preroll else self.session_frames()
        if not fr:
            raise ValidationError("ControllerRun.motion: no frames")
        q = np.stack([f.quats for f in fr])
        root = np.stack([f.root for f in fr])
        return Motion(self.skeleton, Rotation.from_quat(q), root, self.rate, name=name)

    def frame_table(self):
        """One row per output frame (index, pad frame, times, source, mode, label, transition weight)."""
        import pandas as pd

        return pd.DataFrame([{
            "index": f.index, "pad_frame": f.pad_frame, "emit_time": f.emit_time,
            "display_time": f.display_time, "source": f.source, "take": f.take, "take_frame": f.take_frame,
            "mode": f.mode, "label": f.label, "transition": f.transition} for f in self.frames])

    def decision_table(self):
        """The decision log as a DataFrame (one row per recognizer event)."""
        import pandas as pd

        cols = ["frame", "decided_at", "kind", "label", "take", "take_frame", "warp_rate", "distance",
                "normalized", "activity", "action", "output_index", "emit_time"]
        rows = []
        for d in self.decisions:
            e = d.event
            rows.append({"frame": e.frame, "decided_at": e.decided_at, "kind": e.kind, "label": e.label,
                         "take": e.take_id, "take_frame": e.take_frame, "warp_rate": e.warp_rate,
                         "distance": e.distance, "normalized": e.normalized, "activity": e.activity,
                         "action": d.action, "output_index": d.output_index,
                         "emit_time": (e.frame + self.look_ahead + 2) / self.pad_rate})
        return pd.DataFrame(rows, columns=cols)

    def gap_table(self):
        import pandas as pd

        return pd.DataFrame([{"pad_frame": g.pad_frame, "reason": g.reason, "detail": g.detail,
                              "substitute": g.substitute} for g in self.gaps],
                            columns=["pad_frame", "reason", "detail", "substitute"])

    def ankle_drift(self, features: FeatureSet) -> np.ndarray:
        """Per pad frame and foot, the distance (m) between the user's pressure ankle and the avatar's.

        The avatar's ankle is taken at output frame ``5 i + 2`` (the middle of
        pad frame ``i``), the user's is ``features.ankle[i]`` plus the run's
        pad offset; NaN where the foot is not in full contact or the offset is
        unknown.
        """
        m = self.motion()
        T = min(len(features), m.n_frames // 5)
        out = np.full((len(features), 2), np.nan)
        if self.pad_offset is None or T == 0:
            return out
        sk = m.skeleton
        pos = m.positions()
        idx = np.arange(T) * 5 + 2
        idx = np.minimum(idx, m.n_frames - 1)
        for f, side in enumerate(_FEET):
            av = pos[idx, sk.role("ankle", side)][:, [0, 2]]
            us = features.ankle[:T, f] + self.pad_offset[f]
            d = np.linalg.norm(av - us, axis=1)
            out[:T, f] = np.where(features.ankle_valid[:T, f], d, np.nan)
        return out


# ---------------------------------------------------------------------------------------
# small kinematics helpers
# ---------------------------------------------------------------------------------------
def _leg_chains(skeleton) -> tuple:
    """For each foot, the joint path root -> ankle (indices)."""
    chains = []
    for side in _FEET:
        j = skeleton.role("ankle", side)
        path = []
        while j >= 0:
            path.append(j)
            j = skeleton.parents[j]
        chains.append(tuple(reversed(path)))
    return tuple(chains)


def _slerp_frames(quats: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Per-joint slerp of ``(T, J, 4)`` frames at fractional positions ``u`` -> ``(N, J, 4)``.

    The same rule as :func:`footsee.motion.slerp_rotations` (shortest arc,
    ``q0 exp(w log(q0^-1 q1))``), on plain arrays.
    """
    T = quats.shape[0]
    u = np.clip(np.asarray(u, dtype=float), 0.0, T - 1)
    i0 = np.minimum(np.floor(u).astype(int), max(T - 2, 0))
    i1 = np.minimum(i0 + 1, T - 1)
    w = (u - i0)[:, None, None]
    q0, q1 = quats[i0], quats[i1]
    rel = _quat.mul(_quat.inv(q0), q1)
    out = _quat.mul(q0, _quat.from_rotvec(_quat.as_rotvec(rel) * w))
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def _ankles(lib: _Library, quats: np.ndarray, root: np.ndarray) -> np.ndarray:
    """World ankle positions ``(N, 2, 3)`` of poses ``(N, J, 4)`` with roots ``(N, 3)`` (FK on the leg chains)."""
    sk = lib.skeleton
    N = quats.shape[0]
    out = np.empty((N, 2, 3))
    cache: dict[int, tuple] = {}
    for f, chain in enumerate(lib.leg_chains):
        for j in chain:
            if j in cache:
                continue
            p = sk.parents[j]
            if p < 0:
                cache[j] = (quats[:, j], np.asarray(root, dtype=float))
            else:
                qp, pp = cache[p]
                cache[j] = (_quat.mul(qp, quats[:, j]), pp + _quat.rotate(qp, np.broadcast_to(sk.offsets[j], pp.shape)))
        out[:, f] = cache[chain[-1]][1]
    return out


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


# ---------------------------------------------------------------------------------------
# pad frame checks
# ---------------------------------------------------------------------------------------
def check_pad_frame(frame, spec: PadSpec) -> tuple[np.ndarray | None, str, str]:
    """Validate one pad frame: ``(uint8 frame, "", "")`` if good, else ``(None, reason, detail)``.

    Reasons (:data:`GAP_REASONS`): ``missing`` (None), ``shape``, ``dtype``
    (not numeric), ``non-finite``, ``out-of-range`` (below 0 or above the
    pad's top level), ``not-whole`` (fractional levels). Never raises.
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


# ---------------------------------------------------------------------------------------
# initial state
# ---------------------------------------------------------------------------------------
def _pick_idle(db: Database, params: ControllerParams) -> tuple[Take, int]:
    if params.idle_take is not None:
        take = db[params.idle_take]
        quiet = [n for n, s in enumerate(take.segments) if s.is_quiet]
        if params.idle_segment is not None:
            if not (0 <= params.idle_segment < len(take.segments)):
                raise ValidationError(f"idle_segment {params.idle_segment} outside the {len(take.segments)} "
                                      f"segments of take {take.name!r}")
            return take, params.idle_segment
        if not quiet:
            raise ValidationError(f"idle take {take.name!r} has no quiet segment")
        return take, max(quiet, key=lambda n: take.segments[n].end - take.segments[n].start)
    best = None
    for t in db.takes:
        for n, s in enumerate(t.segments):
            if s.is_quiet:
                length = min(s.end, t.motion.n_frames) - s.start
                if best is None or length > best[2]:
                    best = (t, n, length)
    if best is None:
        raise ValidationError("the database has no quiet segment to play while idle")
    return best[0], best[1]


def _unwrap(model, params: ControllerParams):
    """(RecognitionModel, FeatureParams, NormalizationParams) from a model or a model bundle."""
    fparams = params.features
    nparams = params.normalization
    if not isinstance(model, RecognitionModel) and hasattr(model, "recognition"):
        # a bundle such as footsee.pipeline.FootSeeModel: recognition model + its feature settings
        if fparams is None:
            fparams = getattr(model, "features", None)
        if nparams is None:
            nparams = getattr(model, "normalization", None)
        model = model.recognition
    if not isinstance(model, RecognitionModel):
        raise ValidationError(f"initial_state: model must be a RecognitionModel (or carry one as .recognition), "
                              f"got {type(model).__name__}")
    return model, fparams or FeatureParams(), nparams or _normalization.NO_NORMALIZATION


def initial_state(db: Database, model, params: ControllerParams | None = None) -> ControllerState:
    """The controller before the first pad frame: idle, showing the initial neutral pose.

    ``model`` is a :class:`~footsee.recognition.RecognitionModel` (e.g. from
    :func:`model_from_database`) or a bundle that carries one as
    ``.recognition`` with its ``.features`` and ``.normalization`` settings
    (:class:`footsee.pipeline.FootSeeModel`). Precomputes the database
    motions' foot contacts, picks the quiet segment looped while idle, and
    fills the output buffer with five frames of the neutral pose (the idle
    loop's first frame).
    """
    params = params or ControllerParams()
    model, fparams, nparams = _unwrap(model, params)
    if not isinstance(db, Database) or len(db) == 0:
        raise ValidationError("initial_state: need a Database with at least one take")
    rparams = params.recognition or model.params
    rstate = _recognition.initial_state(model, rparams)
    spec = db.spec
    sk = db.takes[0].motion.skeleton
    rate = db.takes[0].motion.rate
    for t in db.takes:
        if t.motion.skeleton.names != sk.names:
            raise ValidationError(f"take {t.name!r} has another skeleton (joint names) than {db.takes[0].name!r}")
        if abs(t.motion.rate - rate) > 1e-9:
            raise ValidationError(f"take {t.name!r} is at {t.motion.rate:g} Hz, {db.takes[0].name!r} at {rate:g} Hz")
    ratio = db.takes[0].ratio
    contacts = {t.name: _frozen_bool(detect_contacts(t.motion, params.contact_height, params.contact_speed))
                for t in db.takes}
    rules = {}
    for r in params.rules:
        m = r.motion
        if m.skeleton.names != sk.names:
            raise ValidationError(f"association rule {r.label}: its motion has another skeleton than the database")
        if abs(m.rate - rate) > 1e-9:
            m = m.resample(rate)
        rules[r.label] = (r, m, _frozen_bool(detect_contacts(m, params.contact_height, params.contact_speed)))
    take, si = _pick_idle(db, params)
    seg = take.segments[si]
    a, b = seg.start, min(seg.end, take.motion.n_frames)
    if b - a < 2 * ratio:
        raise ValidationError(f"the idle segment of take {take.name!r} has only {b - a} frames")
    idle = _Clip(take.motion[a:b], contacts[take.name][a:b], "idle", "idle", take.name, a, QUIET, True, b - a)
    neutral_q = _frozen(idle.quats[0])
    neutral_root = _frozen(idle.motion.root_positions[0])
    lib = _Library(
        db=db, model=model, params=params, rparams=rparams, spec=spec, k=int(rparams.look_ahead), ratio=int(ratio),
        rate=float(rate), pad_rate=float(spec.rate), trans_frames=int(round(params.transition_time * rate)),
        reset_frames=max(1, int(round(params.contact_reset_time * rate))),
        recentre_alpha=float(1.0 - np.exp(-1.0 / (params.recentre_time * rate))),
        skeleton=sk, contacts=contacts, rules=rules, idle=idle, neutral_q=neutral_q, neutral_root=neutral_root,
        leg_chains=_leg_chains(sk), quiet_mean=_frozen(model.quiet.mean), fparams=fparams, nparams=nparams)
    ank = _ankles(lib, neutral_q[None], neutral_root[None])[0][:, [0, 2]]
    z2 = _frozen(np.zeros(2))
    play = _Play(clip=idle, mode="idle", label=QUIET, u=-1.0, rate=1.0, last_q=neutral_q, prev_q=neutral_q,
                 raw_root=neutral_root, prev_raw_root=neutral_root, delta=z2,
                 prev_contact=_frozen_bool(idle.contacts[0]), prev_ankles=_frozen(ank), shift=z2, shift_target=z2,
                 ankles_shown=_frozen(ank))
    offset = None
    if params.pad_offset is not None:
        offset = _frozen(np.repeat(np.asarray(params.pad_offset, dtype=float)[None], 2, axis=0))
    k = lib.k
    pending = _hold_frames(lib, -k - 1)
    return ControllerState(
        lib=lib, features=_features.initial_state(spec, fparams), norm=_normalization.initial_state(nparams),
        recognizer=rstate, play=play,
        pending=pending, n=0, ankles=_frozen(np.full((_HISTORY, 2, 2), np.nan)),
        ankle_valid=_frozen_bool(np.zeros((_HISTORY, 2), dtype=bool)), pad_offset=offset)


def _frozen_bool(a) -> np.ndarray:
    a = np.array(a, dtype=bool)
    a.setflags(write=False)
    return a


def _emit_time(lib: _Library, i: int) -> float:
    return (i + lib.k + 2) / lib.pad_rate


def _hold_frames(lib: _Library, i: int) -> tuple:
    """The five pre-roll frames of pad frame ``i < 0``: the neutral pose."""
    r = lib.ratio
    t = _emit_time(lib, i)
    return tuple(OutputFrame(r * i + j, i, t, t + j / lib.rate, lib.neutral_q, lib.neutral_root, "hold", None, None,
                             "hold", QUIET, 0.0) for j in range(r))


# ---------------------------------------------------------------------------------------
# clips
# ---------------------------------------------------------------------------------------
def _action_clip(lib: _Library, take_id: str, take_frame: float, label: str) -> tuple[_Clip, float]:
    """The database take from the event's motion frame to its segment end plus post-roll; and u0."""
    take = lib.db[take_id]
    T = take.motion.n_frames
    x = float(np.clip(take_frame * lib.ratio, 0.0, T - 1))
    a = int(np.floor(x))
    seg_end = T
    for s in take.segments:
        if s.label == label and s.start <= x < s.end + lib.ratio:
            seg_end = min(s.end, T)
            break
    b = int(min(T, max(seg_end, a + 2) + round(lib.params.post_roll * lib.rate)))
    b = max(b, min(T, a + 2))
    if b - a < 2:
        a = max(0, b - 2)
    clip = _Clip(take.motion[a:b], lib.contacts[take_id][a:b], "action", take.name, take.name, a, label, False,
                 max(1, seg_end - a))
    return clip, x - a


def _rule_clip(lib: _Library, label: str) -> _Clip:
    rule, m, c = lib.rules[label]
    name = m.name or f"rule:{label}"
    return _Clip(m, c, "rule", name, name, 0, label, bool(rule.loop), m.n_frames)


def _plan_steps(lib: _Library, clip: _Clip, u0: float, start_frame: int) -> _StepPlan | None:
    """The clip's single-support swings after ``u0`` within its segment: (foot, takeoff, touchdown)."""
    c = clip.contacts
    end = min(clip.n, clip.segment_end + lib.ratio)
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
    return _StepPlan(tuple(steps), start_frame)


# ---------------------------------------------------------------------------------------
# transitions and events
# ---------------------------------------------------------------------------------------
def _transition(lib: _Library, play: _Play, clip: _Clip, u0: float, rate: float, mode: str, label: str):
    """Start playing ``clip`` at ``u0`` with a displacement-mapped transition from the avatar's pose."""
    L = lib.trans_frames
    u0 = float(np.clip(u0, 0.0, clip.n - 1))
    last, prev = np.asarray(play.last_q), np.asarray(play.prev_q)
    target = _quat.mul(last, _quat.mul(_quat.inv(prev), last))  # extrapolated one frame at the current angular velocity
    src0 = _slerp_frames(clip.quats, np.array([u0]))[0]
    rv = _quat.as_rotvec(_quat.mul(target, _quat.inv(src0)))
    y_t = 2.0 * play.raw_root[1] - play.prev_raw_root[1]
    y_src = float(path_at(clip.motion.root_positions, np.array([u0]))[0, 1])
    step_xz = np.asarray(play.raw_root)[[0, 2]] - np.asarray(play.prev_raw_root)[[0, 2]]
    if L == 0:
        rv = np.zeros_like(rv)
        dy = 0.0
    else:
        dy = y_t - y_src
    new = replace(play, clip=clip, mode=mode, label=label, u=u0 - rate, rate=float(rate), extra=0.0, extra_left=0,
                  pending_step=_frozen(step_xz), disp_rv=_frozen(rv), disp_y=float(dy), disp_age=0,
                  tr_left=max(L, 1), plan=None)
    ang = float(np.max(np.linalg.norm(rv, axis=1))) if L > 0 else 0.0
    return new, ang


def _go_idle(lib: _Library, play: _Play) -> tuple[_Play, float]:
    return _transition(lib, play, lib.idle, 0.0, 1.0, "idle", QUIET)


def _apply_event(state: ControllerState, play: _Play, ev: Event, i: int) -> tuple[_Play, str, list]:
    """Turn one recognizer event into playback; returns (play, action, transition records)."""
    lib = state.lib
    recs = []
    out_index = lib.ratio * i

    def record(p_old: _Play, p_new: _Play, ang: float) -> None:
        recs.append(TransitionRecord(out_index, i, p_old.clip.source, p_new.clip.source, ang, lib.trans_frames))

    if ev.kind in ("start", "switch"):
        if ev.label in lib.rules:
            rule = lib.rules[ev.label][0]
            clip = _rule_clip(lib, ev.label)
            rate = ev.warp_rate if rule.follow_warp else 1.0
            new, ang = _transition(lib, play, clip, 0.0, rate, "rule", ev.label)
            record(play, new, ang)
            return new, "rule", recs
        if ev.take_id is None or ev.take_frame is None:
            return play, "none", recs
        clip, u0 = _action_clip(lib, ev.take_id, ev.take_frame, ev.label)
        new, ang = _transition(lib, play, clip, u0, ev.warp_rate, "action", ev.label)
        if lib.params.ik and _type(ev.label) in lib.params.ik_types:
            new = replace(new, plan=_plan_steps(lib, clip, u0, i))
        record(play, new, ang)
        return new, "transition", recs
    if ev.kind in ("warp", "research"):
        if play.mode == "idle":  # the clip already ran out (segment + post-roll): the recognizer will end it
            return play, "none", recs
        if play.mode == "rule":
            rule = lib.rules[play.label][0]
            if rule.follow_warp:
                return replace(play, rate=float(ev.warp_rate)), "warp", recs
            return play, "none", recs
        if play.mode != "action" or ev.take_id != play.clip.take or ev.take_frame is None:
            if ev.take_id is None or ev.take_frame is None:
                return play, "none", recs
            clip, u0 = _action_clip(lib, ev.take_id, ev.take_frame, ev.label)
            new, ang = _transition(lib, play, clip, u0, ev.warp_rate, "action", ev.label)
            record(play, new, ang)
            return new, "realign", recs
        # the first output frame of pad frame i should show clip frame x; after the n frames of the
        # realignment playback is where it would have been from x at the new rate
        x = ev.take_frame * lib.ratio - play.clip.offset
        err = x - (play.u + ev.warp_rate)
        if abs(err) <= lib.params.realign_jump and 0 <= x < play.clip.n - 1:
            n = lib.params.realign_frames
            return replace(play, rate=float(ev.warp_rate), extra=err / n, extra_left=n), "warp", recs
        clip, u0 = _action_clip(lib, ev.take_id, ev.take_frame, ev.label)
        new, ang = _transition(lib, play, clip, u0, ev.warp_rate, "action", ev.label)
        if lib.params.ik and _type(ev.label) in lib.params.ik_types:
            new = replace(new, plan=_plan_steps(lib, clip, u0, i))
        record(play, new, ang)
        return new, "realign", recs
    if ev.kind == "end":
        if play.mode in ("action", "rule"):
            new, ang = _go_idle(lib, play)
            record(play, new, ang)
            return new, "idle", recs
        return play, "none", recs
    return play, "none", recs


def _type(label: str) -> str:
    try:
        return parse_class(label)[0]
    except ValidationError:
        return ""


# ---------------------------------------------------------------------------------------
# pressure-driven corrections (§6.1)
# ---------------------------------------------------------------------------------------
def _hist_index(state: ControllerState, frame: int) -> int | None:
    """Row of pad frame ``frame`` in the ankle history (None when not held)."""
    h = state.ankles.shape[0]
    pos = h - state.n + frame
    return pos if 0 <= pos < h else None


def _calibrate(state: ControllerState, play: _Play, i: int) -> np.ndarray | None:
    if state.pad_offset is not None:
        return state.pad_offset
    r = _hist_index(state, i)
    if r is None or not np.all(state.ankle_valid[r]):
        return None
    return _frozen(play.ankles_shown - state.ankles[r])


def _recentre(state: ControllerState, play: _Play, offset, i: int) -> _Play:
    """While idle with both feet in full contact, aim the re-centring at the user's feet."""
    lib = state.lib
    if not (lib.params.ik and lib.params.recentre) or play.mode != "idle" or offset is None:
        return play
    r = _hist_index(state, i)
    if r is None or not np.all(state.ankle_valid[r]):
        return play
    drift = np.mean(state.ankles[r] + offset - play.ankles_shown, axis=0)
    if np.linalg.norm(drift) <= lib.params.ik_threshold:
        return play
    return replace(play, shift_target=_frozen(play.shift + drift))


def _user_landing(state: ControllerState, foot: int, lo: int):
    """The user's landing of ``foot`` after pad frame ``lo``: (frame, lead ankle, stance ankle) or None.

    The foot must lose full contact at or after ``lo`` for at least two pad
    frames (shorter dropouts are weight-shift flicker) and regain it; the
    stance ankle is the other foot's estimate at the landing frame, or the
    nearest valid one within three frames before it.
    """
    newest = state.n - 1
    h = state.ankles.shape[0]
    first = max(lo, newest - h + 1)
    if first > newest:
        return None
    rows = np.arange(first, newest + 1) - state.n + h
    valid = np.asarray(state.ankle_valid)[rows, foot]
    x = np.concatenate([[True], valid, [True]]).astype(int)
    d = np.diff(x)
    offs = np.flatnonzero(d == -1)
    ons = np.flatnonzero(d == 1)
    g = None
    for a, b in zip(offs, ons):
        if b - a >= 2 and b < valid.size:
            g = first + int(b)
            break
    if g is None:
        return None
    lead = state.ankles[_hist_index(state, g), foot]
    for f in range(g, max(first, g - 3) - 1, -1):
        rf = _hist_index(state, f)
        if state.ankle_valid[rf, 1 - foot]:
            return g, lead, state.ankles[rf, 1 - foot]
    return None


def _correct_steps(state: ControllerState, play: _Play, offset, i: int) -> tuple[_Play, list]:
    """Correct the next planned landing once the user's landing is in the look-ahead frames (§6.1)."""
    lib = state.lib
    plan = play.plan
    fixes: list = []
    if plan is None or play.mode != "action" or offset is None:
        return play, fixes
    steps = list(plan.steps)
    clip = play.clip
    changed = False
    while steps:
        foot, takeoff, touchdown = steps[0]
        if touchdown <= play.u + 1:  # too late: the landing is (almost) shown
            steps.pop(0)
            continue
        speed = max(play.rate * lib.ratio, 1e-6)  # clip frames per pad frame
        lo = i + int(np.floor((takeoff - play.u) / speed)) - 2
        land = _user_landing(state, foot, max(lo, plan.start_frame - lib.rparams.look_back))
        if land is None:
            break  # not visible yet: try again at the next pad frame
        steps.pop(0)
        g, lead, _stance = land
        side = _FEET[foot]
        # where the avatar's foot would land: the clip's ankle at touchdown carried into the avatar's
        # frame (accumulated raw root, contact Delta, re-centring), with the stance foot where it is now
        m = clip.motion
        ank = _ankles(lib, clip.quats[[touchdown]], m.root_positions[[touchdown]])[0][:, [0, 2]]
        carry = (np.asarray(play.raw_root)[[0, 2]] - path_at(m.root_positions, np.array([max(play.u, 0.0)]))[0, [0, 2]]
                 + play.delta + play.shift_target)
        c = (lead + offset[foot]) - (ank[foot] + carry)
        if np.linalg.norm(c) <= lib.params.ik_threshold:
            continue
        if np.linalg.norm(c) > lib.params.ik_max:
            c = c * (lib.params.ik_max / np.linalg.norm(c))
        t0 = int(max(takeoff, np.ceil(play.u)))
        if t0 >= touchdown:
            continue
        w0 = max(t0 - 1, 0)  # the IK on the swing only; _release carries it on (and keeps it cheap)
        try:
            res = correct_step(clip.motion[w0:touchdown + 1], c, side, t0 - w0, touchdown - w0)
        except Exception:  # noqa: BLE001 - an online loop must not stop: a failed solve leaves the step as it is
            continue
        q = np.array(clip.quats)
        q[w0:touchdown + 1] = res.motion.quats()
        root = np.array(clip.motion.root_positions)
        root[w0:touchdown + 1] = res.motion.root_positions
        q, root = _release(lib, q, root, clip.quats, clip.motion.root_positions, clip.contacts, foot, touchdown)
        m2 = clip.motion.with_(rotations=Rotation.from_quat(q), root_positions=root)
        clip = replace(clip, motion=m2, quats=_frozen(q))
        applied = np.asarray(c, dtype=float) - np.asarray(res.solution.remainder_c)[[0, 2]]
        fixes.append(StepFix(i, g, side, clip.offset + touchdown, float(c[0]), float(c[1]),
                             float(applied[0]), float(applied[1])))
    new_plan = _StepPlan(tuple(steps), plan.start_frame) if steps else None
    return replace(play, clip=clip, plan=new_plan), fixes


def _release(lib: _Library, qc: np.ndarray, rc: np.ndarray, qo: np.ndarray, ro: np.ndarray,
             contacts: np.ndarray, foot: int, touchdown: int) -> tuple[np.ndarray, np.ndarray]:
    """Continue a corrected step past its touchdown, and let the correction go at the foot's next swing.

    ``qc``/``rc`` (quaternions ``(T, J, 4)``, roots ``(T, 3)``) hold the IK's
    frames up to ``touchdown`` (§6.1, :func:`~footsee.editing.ik.correct_step`
    on a window ending there); later frames are rebuilt from the original
    ``qo``/``ro``: the corrected pose's difference to the original at the
    touchdown (per joint, left-multiplied as the IK's hip rotation is) is held
    until the corrected foot lifts again at ``a``, then decays to zero by its
    next touchdown ``b`` (displacement mapping). The root is re-expressed at a
    planted ankle (the stance foot, else the corrected one; held while both
    are in the air), so planted feet do not slide; after ``b`` the original
    motion plays with the translation reached there. Without a later swing
    the correction is held to the end.
    """
    T = qo.shape[0]
    td = int(touchdown)
    if td >= T - 1:
        return qc, rc
    c = contacts
    lifts = np.flatnonzero(~c[td + 1:, foot])
    a = td + 1 + int(lifts[0]) if lifts.size else T
    lands = np.flatnonzero(c[a:, foot]) if a < T else np.array([], dtype=int)
    b = a + int(lands[0]) if lands.size else T
    D = _quat.as_rotvec(_quat.mul(qc[td], _quat.inv(qo[td])))  # (J, 3)
    t = np.arange(td + 1, T)
    ease = ease_function(lib.params.ease)
    w = np.where(t < a, 1.0, np.where(t <= b, 1.0 - ease((t - a) / max(b - a, 1)), 0.0))
    q = np.array(qc)
    q[td + 1:] = _quat.mul(_quat.from_rotvec(w[:, None, None] * D[None]), qo[td + 1:])
    root = np.array(rc)
    root[td + 1:] = ro[td + 1:]
    root[td + 1:, 1] += w * (rc[td, 1] - ro[td, 1])
    # re-root at a planted ankle, frame by frame (the IK's own rule, carried on)
    stop = min(b, T - 1) + 1
    ank = _ankles(lib, q[td:stop], root[td:stop])[:, :, [0, 2]]  # row 0: the touchdown frame (corrected)
    X = np.zeros((stop - td, 2))
    anchor, target = None, None
    for n in range(1, stop - td):
        fr = td + n
        f = (1 - foot) if c[fr, 1 - foot] else (foot if c[fr, foot] else None)
        if f is None:
            X[n] = X[n - 1]
            anchor = None
            continue
        if f != anchor:
            target = ank[n - 1, f] + X[n - 1]
            anchor = f
        X[n] = target - ank[n, f]
    root[td + 1:stop, 0] += X[1:, 0]
    root[td + 1:stop, 2] += X[1:, 1]
    root[stop:, 0] += X[-1, 0]
    root[stop:, 2] += X[-1, 1]
    return q, root


# ---------------------------------------------------------------------------------------
# rendering one pad frame's five output frames
# ---------------------------------------------------------------------------------------
def _ensure_room(lib: _Library, play: _Play) -> tuple[_Play, list]:
    """At a pad-frame boundary: wrap a loop or go idle when the clip cannot fill the next pad frame."""
    need = play.u + lib.ratio * play.rate + (play.extra * min(play.extra_left, lib.ratio))
    if play.mode == "hold" or need <= play.clip.n - 1:
        return play, []
    if play.clip.loop:
        new, ang = _transition(lib, play, play.clip, 0.0, play.rate, play.mode, play.label)
    else:
        new, ang = _go_idle(lib, play)
    return new, [(play.clip.source, new.clip.source, ang)]


def _render(lib: _Library, play: _Play, i: int) -> tuple[_Play, tuple]:
    r = lib.ratio
    clip = play.clip
    us = np.empty(r)
    u = play.u
    extra_left = play.extra_left
    for j in range(r):
        step_u = play.rate
        if extra_left > 0:
            step_u += play.extra
            extra_left -= 1
        u = u + step_u
        us[j] = u
    us = np.clip(us, 0.0, clip.n - 1)
    rots = _slerp_frames(clip.quats, us)
    P = path_at(clip.motion.root_positions, np.concatenate([[max(play.u, 0.0)], us]))
    steps = np.diff(P[:, [0, 2]], axis=0)
    if play.pending_step is not None:
        steps[0] = play.pending_step
    raw_xz = np.asarray(play.raw_root)[[0, 2]] + np.cumsum(steps, axis=0)
    # decaying transition displacement (displacement mapping, §6)
    L = lib.trans_frames
    ages = play.disp_age + np.arange(r)
    if play.disp_rv is not None and L > 0:
        w = np.where(ages <= L, 1.0 - ease_function(lib.params.ease)(ages / L), 0.0)
        q = _quat.mul(_quat.from_rotvec(w[:, None, None] * play.disp_rv[None]), rots)
        y = P[1:, 1] + w * play.disp_y
    else:
        w = np.zeros(r)
        q = rots
        y = P[1:, 1]
    raw_root = np.column_stack([raw_xz[:, 0], y, raw_xz[:, 1]])
    ank = _ankles(lib, q, raw_root)[:, :, [0, 2]]
    cont = clip.contacts[np.clip(np.rint(us).astype(int), 0, clip.n - 1)]
    # contact keeping (streaming transition_offsets, §6.2) and idle re-centring
    anchors = dict((f, np.array([x, z])) for f, x, z in play.anchors)
    delta = np.array(play.delta, dtype=float)
    reset = play.reset
    prev_c = np.array(play.prev_contact, dtype=bool)
    prev_a = np.array(play.prev_ankles, dtype=float)
    tr_left = play.tr_left
    shift = np.array(play.shift, dtype=float)
    ef = ease_function(lib.params.ease)
    N = lib.reset_frames
    frames = []
    t_emit = _emit_time(lib, i)
    src_name = clip.source
    for j in range(r):
        c = cont[j]
        if lib.params.contacts:
            prev = delta.copy()
            lifted = [f for f in anchors if not c[f]]
            if lifted:
                for f in lifted:
                    del anchors[f]
                for f in anchors:
                    anchors[f] = prev_a[f] + prev
                if not anchors:
                    reset = (0, prev.copy())
            if tr_left > 0:
                for f in range(2):
                    if prev_c[f] and c[f] and f not in anchors:
                        anchors[f] = prev_a[f] + prev
                        reset = None
            if anchors:
                delta = np.mean([anchors[f] - ank[j, f] for f in anchors], axis=0)
            elif reset is not None:
                b, d0 = reset
                uu = (b + 1) / N
                delta = d0 * (1.0 - float(ef(min(uu, 1.0))))
                reset = None if uu >= 1 else (b + 1, d0)
            else:
                delta = prev
        tr_left = max(tr_left - 1, 0)
        prev_c = c
        prev_a = ank[j]
        shift = shift + lib.recentre_alpha * (np.asarray(play.shift_target) - shift)
        off = delta + shift
        root = raw_root[j] + np.array([off[0], 0.0, off[1]])
        take_frame = None if clip.kind == "hold" else float(clip.offset + us[j])
        frames.append(OutputFrame(r * i + j, i, t_emit, t_emit + j / lib.rate, _frozen(q[j]), _frozen(root),
                                  src_name, clip.take, take_frame, play.mode, play.label, float(w[j])))
    shown = ank[-1] + (delta + shift)[None, :]
    new = replace(play, u=float(us[-1]), extra_left=extra_left, last_q=_frozen(q[-1]), prev_q=_frozen(q[-2]),
                  raw_root=_frozen(raw_root[-1]), prev_raw_root=_frozen(raw_root[-2]), pending_step=None,
                  disp_age=int(play.disp_age + r), tr_left=tr_left,
                  anchors=tuple((int(f), float(v[0]), float(v[1])) for f, v in sorted(anchors.items())),
                  delta=_frozen(delta), reset=reset, prev_contact=_frozen_bool(prev_c), prev_ankles=_frozen(prev_a),
                  shift=_frozen(shift), ankles_shown=_frozen(shown))
    return new, tuple(frames)


# ---------------------------------------------------------------------------------------
# the loop
# ---------------------------------------------------------------------------------------
def _push_history(state: ControllerState, ff: FrameFeatures | None) -> dict:
    a = np.roll(np.asarray(state.ankles), -1, axis=0)
    v = np.roll(np.asarray(state.ankle_valid), -1, axis=0)
    if ff is None:
        a[-1] = np.nan
        v[-1] = False
    else:
        a[-1] = ff.ankle
        v[-1] = ff.ankle_valid
    return {"ankles": _frozen(a), "ankle_valid": _frozen_bool(v)}


def _advance(state: ControllerState, x: np.ndarray | None, ff: FrameFeatures | None, fstate, last_good,
             gaps: tuple, direct: np.ndarray | None = None) -> tuple[ControllerState, tuple]:
    """Everything after the feature stage for one arrival: normalization, recognizer, playback, output.

    ``x``: the frame's feature vector, normalized here; or ``direct``: a vector
    already in the recognizer's space (the quiet mean for a frame without a
    substitute, the last vector at the end of the stream), fed as it is.
    """
    lib = state.lib
    n = state.n
    hist = _push_history(state, ff)
    nstate = state.norm
    if direct is None:
        nstate, xr = _normalization.step(state.norm, x)
    else:
        xr = direct
    rstate = state.recognizer
    try:
        rstate, events = _recognition.step(rstate, xr)
    except ValidationError as exc:
        gaps = gaps + (Gap(n, "recognition", str(exc), "quiet-mean"),)
        nstate = state.norm
        rstate, events = _recognition.step(state.recognizer, lib.quiet_mean)
    state = replace(state, features=fstate, norm=nstate, recognizer=rstate, n=n + 1, last_good=last_good,
                    gaps=gaps, **hist)
    out = state.pending
    i = n - lib.k  # the pad frame decided now
    if i < 0:
        return replace(state, pending=_hold_frames(lib, i)), out
    play = state.play
    decisions = list(state.decisions)
    trans = list(state.transitions)
    for ev in events:
        play, action, recs = _apply_event(state, play, ev, i)
        decisions.append(Decision(ev, action, lib.ratio * ev.frame))
        trans.extend(recs)
    offset = _calibrate(state, play, i)
    play = _recentre(state, play, offset, i)
    fixes: list = []
    if lib.params.ik:
        play, fixes = _correct_steps(state, play, offset, i)
    play, wraps = _ensure_room(lib, play)
    for a, b, ang in wraps:
        trans.append(TransitionRecord(lib.ratio * i, i, a, b, ang, lib.trans_frames))
    play, frames = _render(lib, play, i)
    state = replace(state, play=play, pending=frames, pad_offset=offset, decisions=tuple(decisions),
                    transitions=tuple(trans), step_fixes=state.step_fixes + tuple(fixes))
    return state, out


def step(state: ControllerState, pad_frame) -> tuple[ControllerState, tuple]:
    """Feed the newest pad frame (or None when it is missing); returns the new state and the frames emitted.

    Pure: ``state`` is not modified. Every call emits exactly five 60 Hz
    frames (the output buffer's): those of pad frame ``n - k - 1`` where ``n``
    is this frame's index (pre-roll frames of the neutral pose while
    ``n <= k``). A bad frame is logged in ``state.gaps`` and substituted; this
    function does not raise on one.
    """
    if state.finished:
        raise ValidationError("controller.step: the session was finished; start a new one with initial_state")
    lib = state.lib
    n = state.n
    good, reason, detail = check_pad_frame(pad_frame, lib.spec)
    gaps = state.gaps
    fstate = state.features
    last_good = state.last_good
    ff = None
    if good is not None:
        try:
            fstate, ff = _features.step(state.features, good)
            last_good = good
        except ValidationError as exc:  # pragma: no cover - check_pad_frame catches what features reject
            good, reason, detail = None, "features", str(exc)
    if good is None:
        if lib.params.bad_frame == "repeat" and state.last_good is not None:
            gaps = gaps + (Gap(n, reason, detail, "last-good"),)
            fstate, ff = _features.step(state.features, state.last_good)
        else:
            gaps = gaps + (Gap(n, reason, detail, "quiet-mean"),)
            ff = None
    if ff is None:
        return _advance(state, None, None, fstate, last_good, gaps, direct=lib.quiet_mean)
    return _advance(state, ff.vector, ff, fstate, last_good, gaps)


def finish(state: ControllerState) -> tuple[ControllerState, tuple]:
    """End of the stream: decide and emit the last ``k + 1`` pad frames.

    The recognizer's last ``k`` decisions are made by repeating its last
    feature vector (:func:`footsee.recognition.finish`'s edge rule); no new
    pressure ankles are seen. Emission times continue the fixed schedule.
    """
    if state.finished:
        return state, ()
    out: list = []
    if state.n == 0:
        return replace(state, finished=True), ()
    last_x = np.asarray(state.recognizer.frames[-1])
    for _ in range(state.lib.k):
        state, fr = _advance(state, None, None, state.features, state.last_good, state.gaps, direct=last_x)
        out.extend(fr)
    out.extend(state.pending)
    return replace(state, pending=(), finished=True), tuple(out)


def _as_frames(frames) -> list:
    if isinstance(frames, PressureSequence):
        return list(frames.frames)
    if isinstance(frames, np.ndarray) and frames.ndim == 3:
        return list(frames)
    return list(frames)


def run(db: Database, model: RecognitionModel, frames, params: ControllerParams | None = None) -> ControllerRun:
    """Batch path: a whole session, identical to :func:`step` on every frame then :func:`finish`.

    ``frames``: a :class:`~footsee.pressure.PressureSequence`, a ``(T, rows,
    cols)`` array or a sequence of frames (None or garbage where frames are
    missing or bad). The pad frames are checked and substituted first, then
    their features are extracted in one batch
    (:func:`footsee.features.batch_step`, bitwise equal to streaming), and the
    recognizer and the playback are stepped frame by frame.
    """
    state = initial_state(db, model, params)
    lib = state.lib
    seq = _as_frames(frames)
    fed: list[np.ndarray] = []       # frames given to the feature stage, in order
    plan: list[tuple] = []           # per pad frame: (index into fed or None, gap or None, last_good after)
    last_good = None
    for n, fr in enumerate(seq):
        good, reason, detail = check_pad_frame(fr, lib.spec)
        if good is not None:
            fed.append(good)
            last_good = good
            plan.append((len(fed) - 1, None, last_good))
        elif lib.params.bad_frame == "repeat" and last_good is not None:
            fed.append(last_good)
            plan.append((len(fed) - 1, Gap(n, reason, detail, "last-good"), last_good))
        else:
            plan.append((None, Gap(n, reason, detail, "quiet-mean"), last_good))
    fstate0 = state.features
    fstate_end = fstate0
    if fed:
        fstate_end, fs = _features.batch_step(fstate0, np.stack(fed))
    out: list = []
    for idx, gap, lg in plan:
        gaps = state.gaps + ((gap,) if gap is not None else ())
        # the feature state is only read by the next streaming step; the batch's final one is set below
        if idx is None:
            state, fr = _advance(state, None, None, fstate0, lg, gaps, direct=lib.quiet_mean)
        else:
            ff = fs.frame(idx)
            state, fr = _advance(state, ff.vector, ff, fstate0, lg, gaps)
        out.extend(fr)
    state = replace(state, features=fstate_end)
    state, fr = finish(state)
    out.extend(fr)
    return run_from_state(state, tuple(out))


def run_from_state(state: ControllerState, frames: Sequence[OutputFrame]) -> ControllerRun:
    """Package a finished (or ongoing) session's frames and logs as a :class:`ControllerRun`."""
    lib = state.lib
    return ControllerRun(frames=tuple(frames), decisions=state.decisions, gaps=state.gaps,
                         transitions=state.transitions, step_fixes=state.step_fixes, skeleton=lib.skeleton, rate=lib.rate, pad_rate=lib.pad_rate,
                         look_ahead=lib.k, pad_offset=state.pad_offset, n_pad_frames=state.n)
