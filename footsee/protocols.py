"""Recognition measured on real motion: the same-subject and cross-subject protocols (§7).

Every real take becomes a one-take session (:mod:`footsee.synth.real_sessions`:
quiet standing, the take, quiet standing, the pad simulated). A database is a
set of such sessions; a test session is another one. Two protocols:

* **same subject** (the paper's, §7: database and test sessions by the same
  performer) -- leave one take out within each performer: for each session,
  the database is that performer's other sessions; the held-out take's mirror
  image (built from the same recording) is left out with it. The features of
  every session are computed once (:func:`prepare`); per held-out take only
  the recognition model is refitted on the remaining sessions'
  precomputed features (database variance, quiet model, templates: cheap)
  instead of rebuilding sessions, pads and features -- the result is exactly
  that of a full rebuild.
* **cross subject** (beyond the paper) -- each performer held out in turn:
  the database holds every session of the other performers, the test
  sessions are the held-out performer's.

Both report the rate per class and per class kind (:func:`footsee.labels.kind_of`:
footwork / upper-body / off-pad / not-standing) through
:class:`footsee.evaluation.Evaluation`, for any matcher of
:mod:`footsee.matchers` (``"hat"``: the paper's eq. 2; ``"dtw"`` and
``"frame"``: the baselines).

Feature transforms (:class:`FeatureTransform`), applied to every session's
features before a model is built or a session recognized:

* ``"none"`` -- the feature vector (the paper's 10 + the load and COP-offset features) as
  :func:`footsee.features.extract_features` gives it (the pipeline's
  normalization switched off);
* ``"quiet"`` -- *per-user quiet-stance normalization*
  (:mod:`footsee.normalization`, the pipeline's default): each session's own
  first ``calibration`` seconds of quiet standing (the user steps on the pad
  and stands still, as every session here begins) are the user's reference;
  contact areas become ratios to it, Hu moments differences from it;
* ``"+size"`` (either of the above) -- the size-dependent features (COP
  velocities and offsets, contact areas) re-expressed in a reference body's
  units by the size the pad measured on the session's own first seconds
  of quiet stance (:mod:`footsee.body_size`), before the normalization;
* ``"+coplog"`` (any of the above) -- the COP velocity compressed as
  ``sign(v) log(1 + |v| / 0.1 m/s)``: its distribution over real takes is
  heavy-tailed (kurtosis ~50: a foot that lifts moves the COP by a foot's
  width within one pad frame), so a few frames would dominate eq. 1's
  diagonal Mahalanobis distance.

Measured on all 188 HDM05 takes (+ 89 mirrors) by ``experiments/real_mocap.py``
(``figures/real_mocap_table.csv``). Without a transform given, a protocol
uses :func:`default_transform`: ``"none"`` same subject, ``"quiet"`` where the
database's performers are not the user (cross subject, train/test).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Callable, Iterable, Sequence

import numpy as np

from .database import Database, Take
from .errors import ValidationError
from .evaluation import Evaluation, evaluate
from .features import FeatureParams, FeatureSet, extract_features
from .labels import register_class
from .normalization import NormalizationParams
from .pipeline import model_from_database, recognize_take
from .pressure import PAPER_PAD, PadSpec
from .recognition import RecognitionParams
from .synth.pad_model import PadModelParams
from .synth.real_sessions import CompositionParams, RealTake, real_session

__all__ = [
    "PROTOCOLS",
    "TRANSFORMS",
    "FeatureTransform",
    "PreparedSession",
    "prepare",
    "same_subject",
    "cross_subject",
    "run_protocol",
    "train_test",
    "same_subject_splits",
    "cross_subject_splits",
    "ProtocolResult",
    "CROSS_SUBJECT_LABEL_NEIGHBOURS",
    "default_params",
    "default_transform",
]

PROTOCOLS = ("same-subject", "cross-subject")
TRANSFORMS = ("none", "quiet")  #: kinds; "+coplog" may follow (FeatureTransform.parse)


# ---------------------------------------------------------------------------
# Feature transforms
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class FeatureTransform:
    """How the feature vector is prepared before a model is built or a session recognized (module docstring).

    ``kind``: ``"none"`` (raw features) or ``"quiet"`` (per-user quiet-stance
    normalization, :mod:`footsee.normalization`, calibrated on the first
    ``calibration`` seconds of each session). ``cop``: ``"raw"`` or ``"log"``
    -- the COP velocity compressed as ``sign(v) log(1 + |v| / cop_scale)``
    (module docstring). ``size``: normalize by the body size read off the
    pad first (:func:`footsee.body_size.size_features`).
    """

    kind: str = "none"
    calibration: float = 1.0
    cop: str = "raw"
    cop_scale: float = 0.1
    size: bool = False

    def __post_init__(self) -> None:
        if self.kind not in TRANSFORMS:
            raise ValidationError(f"FeatureTransform: kind must be one of {TRANSFORMS}, got {self.kind!r}")
        if not (self.calibration > 0):
            raise ValidationError(f"FeatureTransform: calibration must be > 0 s, got {self.calibration}")
        if self.cop not in ("raw", "log"):
            raise ValidationError(f"FeatureTransform: cop must be 'raw' or 'log', got {self.cop!r}")
        if not (self.cop_scale > 0):
            raise ValidationError(f"FeatureTransform: cop_scale must be > 0 m/s, got {self.cop_scale}")

    @classmethod
    def parse(cls, text: str) -> "FeatureTransform":
        """``"none"`` or ``"quiet"``, then optionally ``"+size"`` and / or ``"+coplog"`` (``"quiet+size+coplog"``)."""
        parts = str(text).split("+")
        cop = "log" if "coplog" in parts[1:] else "raw"
        bad = [x for x in parts[1:] if x not in ("coplog", "size")]
        if bad:
            raise ValidationError(f"FeatureTransform: unknown part {bad[0]!r} in {text!r}")
        return cls(parts[0], cop=cop, size="size" in parts[1:])

    @property
    def name(self) -> str:
        return self.kind + ("+size" if self.size else "") + ("+coplog" if self.cop == "log" else "")

    def normalization(self, pad_rate: float = 12.0) -> NormalizationParams:
        """The pipeline's per-user normalization this transform asks for."""
        if self.kind == "none":
            return NormalizationParams(mode="none")
        return NormalizationParams(mode="quiet", calibration_frames=max(1, int(round(self.calibration * pad_rate))))

    def __call__(self, fs: FeatureSet) -> FeatureSet:
        """The part applied to the features themselves (body size, COP compression); normalization follows in the pipeline."""
        if self.size:
            from .body_size import size_features

            fs = size_features(fs)
        if self.cop == "raw":
            return fs
        x = np.array(fs.vector, dtype=float)
        v = x[:, 0:2]
        x[:, 0:2] = np.sign(v) * np.log1p(np.abs(v) / self.cop_scale)
        return replace(fs, vector=x)

    def to_dict(self) -> dict:
        return {"kind": self.kind, "calibration": self.calibration, "cop": self.cop, "cop_scale": self.cop_scale,
                "size": self.size, "name": self.name}


# ---------------------------------------------------------------------------
# Sessions with cached features
# ---------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PreparedSession:
    """A real-take session with its features computed once.

    ``group`` is the recording the session comes from (a take and its mirror
    image share it): leave-one-out leaves a whole group out.
    """

    session: Database
    features: FeatureSet
    performer: str
    group: str
    label: str
    kind: str
    mirrored: bool

    @property
    def take(self) -> Take:
        return self.session.takes[0]

    @property
    def name(self) -> str:
        return self.take.name


def _prepare_one(args) -> PreparedSession:
    t, seed, spec, pad_params, composition, fparams = args
    s = real_session(t, seed, spec, pad_params, composition)
    fs = extract_features(s.takes[0].pressure, spec, fparams)
    return PreparedSession(s, fs, t.performer, t.source, t.label, t.kind, t.mirrored)


def prepare(takes: Iterable[RealTake], seed: int = 0, spec: PadSpec = PAPER_PAD,
            pad_params: PadModelParams | None = None, composition: CompositionParams | None = None,
            fparams: FeatureParams | None = None, progress: bool = False,
            workers: int = 1) -> list[PreparedSession]:
    """Compose, simulate and extract features of every take once (the protocols' cache).

    ``workers > 1`` spreads the takes over that many processes (results are
    identical: every session is seeded from its take's name).
    """
    fparams = fparams or FeatureParams()
    jobs = [(t, seed, spec, pad_params, composition, fparams) for t in takes]
    from tqdm.auto import tqdm

    bar = tqdm(total=len(jobs), desc="sessions", unit="take", disable=not progress)
    out = []
    if workers > 1 and len(jobs) > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=int(workers)) as ex:
            for r in ex.map(_prepare_one, jobs, chunksize=4):
                out.append(r)
                bar.update(1)
    else:
        for j in jobs:
            out.append(_prepare_one(j))
            bar.update(1)
    bar.close()
    return out


# ---------------------------------------------------------------------------
# Splits
# ---------------------------------------------------------------------------
def same_subject_splits(sessions: Sequence[PreparedSession]) -> list[tuple[list[int], int]]:
    """``(database indices, test index)`` per session: the same performer's sessions of other recordings.

    Test sessions whose performer has no other recording are skipped.
    """
    out = []
    for i, s in enumerate(sessions):
        db = [j for j, o in enumerate(sessions) if o.performer == s.performer and o.group != s.group]
        if db:
            out.append((db, i))
    return out


def cross_subject_splits(sessions: Sequence[PreparedSession]) -> list[tuple[list[int], list[int]]]:
    """``(database indices, test indices)`` per performer: database from every other performer."""
    performers = sorted({s.performer for s in sessions})
    out = []
    for p in performers:
        test = [i for i, s in enumerate(sessions) if s.performer == p]
        db = [i for i, s in enumerate(sessions) if s.performer != p]
        if db and test:
            out.append((db, test))
    return out


# ---------------------------------------------------------------------------
# Running
# ---------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ProtocolResult:
    """One protocol's evaluation with how it was run."""

    protocol: str
    matcher: str
    transform: FeatureTransform
    evaluation: Evaluation
    seconds: float
    n_models: int
    performers: tuple[str, ...] = ()
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        d = self.evaluation.to_dict()
        d["params"] = dict(d.get("params", {}))
        d["params"].update({"protocol": self.protocol, "matcher": self.matcher,
                            "transform": self.transform.to_dict(), "n_models": self.n_models,
                            "performers": list(self.performers), "seconds": round(self.seconds, 3)})
        d["params"].update(self.extra)
        return d


def _database(sessions: Sequence[PreparedSession], idx: Sequence[int], name: str) -> Database:
    return Database(tuple(sessions[i].take for i in idx), name=name)


def _model(sessions, idx, feats, rparams, fparams, name, normalization=None):
    db = _database(sessions, idx, name)
    return model_from_database(db, rparams, fparams, None, [feats[i] for i in idx],
                               normalization=normalization or NormalizationParams(mode="none"))


#: ``RecognitionParams.label_neighbours`` of the evaluations whose database holds other performers than
#: the user (cross subject, train/test) when no parameters are given (measured: docs/decisions.md)
CROSS_SUBJECT_LABEL_NEIGHBOURS = 3


def default_params(protocol: str) -> RecognitionParams:
    """The recognizer's parameters a protocol uses when none are given.

    ``"same-subject"``: the defaults (the nearest template decides);
    ``"cross-subject"`` and ``"train-test"`` (the database's performers are
    not the user): a label scored by its :data:`CROSS_SUBJECT_LABEL_NEIGHBOURS`
    nearest templates.
    """
    if _user_not_in_database(protocol):
        return RecognitionParams().with_(label_neighbours=CROSS_SUBJECT_LABEL_NEIGHBOURS)
    return RecognitionParams()


def _user_not_in_database(protocol: str) -> bool:
    """Whether the database's performers are not the user (cross subject, train/test); checks the name."""
    if protocol in ("cross-subject", "train-test"):
        return True
    if protocol == "same-subject":
        return False
    raise ValidationError(f"protocol must be one of {PROTOCOLS + ('train-test',)}, got {protocol!r}")


def default_transform(protocol: str) -> str:
    """The feature transform a protocol uses when none is given.

    ``"none"`` for ``"same-subject"`` (the database is the user's own, and
    normalizing each session by its own quiet stance measured worse), and
    ``"quiet"`` for ``"cross-subject"`` and ``"train-test"`` (another
    performer's feet and stance). Measured (hat matcher, the committed
    defaults; ``figures/real_mocap_table.csv``): same subject 0.610 none /
    0.556 quiet; cross subject 0.394 none / 0.422 quiet (footwork 0.609 /
    0.622, false alarms 62 / 40), DTW 0.419 / 0.433. Before the COP-offset
    features: same subject 0.592 / 0.523, cross subject 0.372 / 0.404
    (false alarms 59 / 33), DTW 0.350 / 0.412; before the tempo variants
    too, cross subject 0.354 / 0.354 (hat, false alarms 56 / 38) and 0.350
    / 0.394 (DTW).
    """
    return "quiet" if _user_not_in_database(protocol) else "none"


def _transform(transform, protocol: str) -> FeatureTransform:
    t = default_transform(protocol) if transform is None else transform
    return FeatureTransform.parse(t) if isinstance(t, str) else t


def _params(matcher: str, rparams: RecognitionParams | None, protocol: str = "same-subject") -> RecognitionParams:
    rp = rparams or default_params(protocol)
    return rp.with_(matcher=matcher) if rp.matcher != matcher else rp


def same_subject(sessions: Sequence[PreparedSession], matcher: str = "hat",
                 transform: FeatureTransform | str | None = None, rparams: RecognitionParams | None = None,
                 fparams: FeatureParams | None = None, progress: Callable[[str], None] | None = None) -> ProtocolResult:
    """The paper's protocol on real takes: leave one recording out within each performer (module docstring)."""
    return run_protocol("same-subject", sessions, matcher, transform, rparams, fparams, progress)


def cross_subject(sessions: Sequence[PreparedSession], matcher: str = "hat",
                  transform: FeatureTransform | str | None = None, rparams: RecognitionParams | None = None,
                  fparams: FeatureParams | None = None, progress: Callable[[str], None] | None = None) -> ProtocolResult:
    """Each performer held out in turn; the database from all the others (module docstring)."""
    return run_protocol("cross-subject", sessions, matcher, transform, rparams, fparams, progress)


def run_protocol(protocol: str, sessions: Sequence[PreparedSession], matcher: str = "hat",
                 transform: FeatureTransform | str | None = None, rparams: RecognitionParams | None = None,
                 fparams: FeatureParams | None = None,
                 progress: Callable[[str], None] | None = None) -> ProtocolResult:
    """Run ``"same-subject"`` or ``"cross-subject"`` with one matcher and feature transform."""
    if protocol not in PROTOCOLS:
        raise ValidationError(f"protocol must be one of {PROTOCOLS}, got {protocol!r}")
    tr = _transform(transform, protocol)
    sessions = list(sessions)
    if not sessions:
        raise ValidationError(f"{protocol}: no sessions")
    for s in sessions:  # kinds travel with the sessions (also into worker processes)
        register_class(s.label, s.kind)
    fparams = fparams or sessions[0].features.params
    rp = _params(matcher, rparams, protocol)
    feats = [tr(s.features) for s in sessions]
    norm = tr.normalization(sessions[0].features.spec.rate)
    t0 = time.perf_counter()
    runs = []
    n_models = 0
    if protocol == "same-subject":
        splits = same_subject_splits(sessions)
        if not splits:
            raise ValidationError("same-subject: no performer has two or more recordings")
        for db_idx, i in splits:
            model = _model(sessions, db_idx, feats, rp, fparams, f"{sessions[i].performer}-without-{sessions[i].name}",
                           norm)
            n_models += 1
            ev = recognize_take(model, sessions[i].take, feats[i])
            runs.append((sessions[i].name, ev, sessions[i].take.segments))
            if progress:
                progress(sessions[i].name)
    else:
        splits = cross_subject_splits(sessions)
        if not splits:
            raise ValidationError("cross-subject: needs sessions of at least two performers")
        for db_idx, test in splits:
            held = sessions[test[0]].performer
            model = _model(sessions, db_idx, feats, rp, fparams, f"without-{held}", norm)
            n_models += 1
            for i in test:
                ev = recognize_take(model, sessions[i].take, feats[i])
                runs.append((sessions[i].name, ev, sessions[i].take.segments))
                if progress:
                    progress(sessions[i].name)
    evaluation = evaluate(runs, params=rp)
    dt = time.perf_counter() - t0
    performers = tuple(sorted({s.performer for s in sessions}))
    return ProtocolResult(protocol, matcher, tr, evaluation, dt, n_models, performers)


def train_test(train: Sequence[PreparedSession], test: Sequence[PreparedSession], matcher: str = "hat",
               transform: FeatureTransform | str | None = None, rparams: RecognitionParams | None = None,
               fparams: FeatureParams | None = None,
               progress: Callable[[str], None] | None = None) -> ProtocolResult:
    """A database from the ``train`` sessions, every ``test`` session recognized against it.

    The cross-subject protocol with an explicit split (``footsee evaluate
    --train-mocap DIR --test-mocap DIR``). Test sessions built from a
    recording that is also in ``train`` are refused (that would test on
    training data).
    """
    tr = _transform(transform, "train-test")
    train, test = list(train), list(test)
    if not train or not test:
        raise ValidationError("train_test: needs training and test sessions")
    overlap = {s.group for s in train} & {s.group for s in test}
    if overlap:
        raise ValidationError(f"train_test: {len(overlap)} recordings are in both sets, e.g. {sorted(overlap)[0]}")
    for s in train + test:
        register_class(s.label, s.kind)
    fparams = fparams or train[0].features.params
    rp = _params(matcher, rparams, "train-test")
    ftrain = [tr(s.features) for s in train]
    t0 = time.perf_counter()
    model = _model(train, list(range(len(train))), ftrain, rp, fparams, "train",
                   tr.normalization(train[0].features.spec.rate))
    runs = []
    for s in test:
        ev = recognize_take(model, s.take, tr(s.features))
        runs.append((s.name, ev, s.take.segments))
        if progress:
            progress(s.name)
    evaluation = evaluate(runs, params=rp)
    performers = tuple(sorted({s.performer for s in train + test}))
    return ProtocolResult("train-test", matcher, tr, evaluation, time.perf_counter() - t0, 1, performers,
                          {"train_performers": sorted({s.performer for s in train}),
                           "test_performers": sorted({s.performer for s in test})})
