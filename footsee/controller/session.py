"""Everything fixed for one session of the online loop (:class:`Session`), built once by :func:`open_session`.

Small named pieces: the clock (:class:`Timing`), the legs' kinematics
(:class:`Kinematics`), what can be played (:class:`Library`), the editing
constants derived from the settings (:class:`Editing`), and the models.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import features as _features
from .. import normalization as _normalization
from .. import recognition as _recognition
from ..database import Database, Take
from ..editing.contact import detect_contacts
from ..errors import ValidationError
from ..features import FeatureParams
from ..labels import QUIET
from ..normalization import NormalizationParams
from ..pressure import PadSpec
from ..recognition import LabelledFeatures, RecognitionModel, RecognitionParams
from ..skeleton import fk_arrays
from .clips import Clip, TakeData, clip_of, frozen, take_data
from .params import ControllerParams

__all__ = ["Timing", "Kinematics", "Library", "Editing", "Session", "open_session", "database_features",
           "model_from_database"]


@dataclass(frozen=True, eq=False)
class Timing:
    """The fixed schedule (§5): ``k`` look-ahead pad frames, ``ratio`` output frames per pad frame, the rates."""

    k: int
    ratio: int
    rate: float
    pad_rate: float

    def emit_time(self, i: int) -> float:
        """When the frames of pad frame ``i`` are emitted: at the arrival of pad frame ``i + k + 1``."""
        return (i + self.k + 2) / self.pad_rate

    @property
    def latency(self) -> float:
        return (self.k + 2) / self.pad_rate


@dataclass(frozen=True, eq=False)
class Kinematics:
    """The skeleton, its two ankles (left, right) and the neutral pose the output starts from."""

    skeleton: object
    ankles: tuple[int, int]
    neutral_q: np.ndarray
    neutral_root: np.ndarray

    def ankle_positions(self, quats: np.ndarray, root: np.ndarray) -> np.ndarray:
        """World ankle positions ``(N, 2, 3)`` of poses ``(N, J, 4)`` with roots ``(N, 3)``: FK of the two legs."""
        return fk_arrays(self.skeleton, quats, root, self.ankles)


@dataclass(frozen=True, eq=False)
class Library:
    """What can be played: the database takes by name, the association rules by label, the idle loop."""

    takes: dict
    rules: dict
    idle: Clip


@dataclass(frozen=True, eq=False)
class Editing:
    """Constants of the edits, in output frames: transition length, contact reset, re-centring gain, root step."""

    trans_frames: int
    reset_frames: int
    recentre_alpha: float
    max_root_step: float
    post_roll_frames: int


@dataclass(frozen=True, eq=False)
class Session:
    """The fixed part of a session: settings, models, pad, clock, kinematics, library, editing constants."""

    params: ControllerParams
    model: RecognitionModel
    rparams: RecognitionParams
    fparams: FeatureParams
    nparams: NormalizationParams
    spec: PadSpec
    timing: Timing
    kin: Kinematics
    library: Library
    editing: Editing
    quiet_mean: np.ndarray


def database_features(db: Database, fparams: FeatureParams | None = None) -> list[LabelledFeatures]:
    """Each take's pad features (§4.2) with its labelled segments, for :func:`footsee.recognition.build_model`."""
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


def _library(db: Database, params: ControllerParams, sk, rate: float) -> Library:
    def contacts(m):
        return detect_contacts(m, params.contact_height, params.contact_speed)

    takes = {t.name: take_data(t.motion, contacts(t.motion), t.name, t.segments) for t in db.takes}
    rules = {}
    for r in params.rules:
        m = r.motion
        if m.skeleton.names != sk.names:
            raise ValidationError(f"association rule {r.label}: its motion has another skeleton than the database")
        if abs(m.rate - rate) > 1e-9:
            m = m.resample(rate)
        rules[r.label] = (r, take_data(m, contacts(m), m.name or f"rule:{r.label}"))
    take, si = _pick_idle(db, params)
    seg = take.segments[si]
    a, b = seg.start, min(seg.end, take.motion.n_frames)
    if b - a < 2 * db.takes[0].ratio:
        raise ValidationError(f"the idle segment of take {take.name!r} has only {b - a} frames")
    idle = clip_of(takes[take.name], a, b, "idle", "idle", QUIET, True, b - a)
    return Library(takes, rules, idle)


def _check_database(db: Database):
    if not isinstance(db, Database) or len(db) == 0:
        raise ValidationError("initial_state: need a Database with at least one take")
    sk = db.takes[0].motion.skeleton
    rate = db.takes[0].motion.rate
    for t in db.takes:
        if t.motion.skeleton.names != sk.names:
            raise ValidationError(f"take {t.name!r} has another skeleton (joint names) than {db.takes[0].name!r}")
        if abs(t.motion.rate - rate) > 1e-9:
            raise ValidationError(f"take {t.name!r} is at {t.motion.rate:g} Hz, {db.takes[0].name!r} at {rate:g} Hz")
    return sk, float(rate)


def open_session(db: Database, model, params: ControllerParams | None = None) -> Session:
    """Check the database and the model, precompute contacts, clips and constants: the fixed part of a session."""
    params = params or ControllerParams()
    if not isinstance(params, ControllerParams):
        raise ValidationError(f"initial_state: params must be ControllerParams, got {type(params).__name__}")
    model, fparams, nparams = _unwrap(model, params)
    sk, rate = _check_database(db)
    rparams = params.recognition or model.params
    spec = db.spec
    lib = _library(db, params, sk, rate)
    timing = Timing(int(rparams.look_ahead), int(db.takes[0].ratio), rate, float(spec.rate))
    kin = Kinematics(sk, (sk.role("ankle", "left"), sk.role("ankle", "right")), frozen(lib.idle.quats[0]),
                     frozen(lib.idle.root[0]))
    speed = params.max_root_speed
    editing = Editing(trans_frames=int(round(params.transition_time * rate)),
                      reset_frames=max(1, int(round(params.contact_reset_time * rate))),
                      recentre_alpha=float(1.0 - np.exp(-1.0 / (params.recentre_time * rate))),
                      max_root_step=float("inf") if speed is None else float(speed) / rate,
                      post_roll_frames=int(round(params.post_roll * rate)))
    return Session(params, model, rparams, fparams, nparams, spec, timing, kin, lib, editing, frozen(model.quiet.mean))
