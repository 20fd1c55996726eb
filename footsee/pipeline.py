"""Glue from takes to recognition: features of a take, a model from a database, sessions recognized.

The offline path of §5 and §7 in three calls::

    model = model_from_database(db)                  # features + templates
    events = recognize_take(model, session.takes[0]) # the online recognizer, batch path
    result = evaluate_sessions(model, sessions)      # rate, confusion, error kinds

Feature parameters travel with the model so that database and sessions are
always seen through the same features.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .database import Database, Take
from .evaluation import Evaluation, evaluate
from .features import FeatureParams, FeatureSet, extract_features
from .matchers import Matcher
from .normalization import NormalizationParams, normalize
from .recognition import Event, LabelledFeatures, RecognitionModel, RecognitionParams, build_model, recognize

__all__ = ["FootSeeModel", "take_features", "labelled_features", "model_from_database", "recognize_take",
           "evaluate_sessions"]


@dataclass(frozen=True, eq=False)
class FootSeeModel:
    """A recognition model together with the feature parameters it was built with."""

    recognition: RecognitionModel
    features: FeatureParams
    database: Database
    normalization: NormalizationParams = NormalizationParams()

    def vectors(self, fs: FeatureSet) -> np.ndarray:
        """The recognizer's input for a take's features: its feature vectors, normalized per user."""
        return normalize(fs.vector, self.normalization)

    @property
    def params(self) -> RecognitionParams:
        return self.recognition.params


def take_features(take: Take, params: FeatureParams | None = None) -> FeatureSet:
    """Batch features of a take's pad frames."""
    return extract_features(take.pressure.frames, take.pressure.spec, params or FeatureParams())


def labelled_features(take: Take, params: FeatureParams | None = None,
                      features: FeatureSet | None = None,
                      normalization: NormalizationParams | None = None) -> LabelledFeatures:
    fs = features if features is not None else take_features(take, params)
    X = normalize(fs.vector, normalization or NormalizationParams())
    return LabelledFeatures(take.name, X, tuple(take.segments))


def model_from_database(db: Database, rparams: RecognitionParams | None = None,
                        fparams: FeatureParams | None = None, matcher: Matcher | str | None = None,
                        features: Sequence[FeatureSet] | None = None,
                        normalization: NormalizationParams | None = None) -> FootSeeModel:
    """Features of every take, then the recognition model (quiet model, onset templates, matcher)."""
    fparams = fparams or FeatureParams()
    normalization = normalization or NormalizationParams()
    rparams = rparams or RecognitionParams()
    if features is None:
        features = [take_features(t, fparams) for t in db.takes]
    lf = [labelled_features(t, fparams, f, normalization) for t, f in zip(db.takes, features)]
    if matcher is not None and isinstance(matcher, str):
        rparams = rparams.with_(matcher=matcher)
        matcher = None
    kw = {} if matcher is None else {"matcher": matcher}
    return FootSeeModel(build_model(lf, rparams, **kw), fparams, db, normalization)


def recognize_take(model: FootSeeModel, take: Take, features: FeatureSet | None = None,
                   rparams: RecognitionParams | None = None) -> list[Event]:
    fs = features if features is not None else take_features(take, model.features)
    return recognize(model.recognition, model.vectors(fs), rparams)


def evaluate_sessions(model: FootSeeModel, sessions: Sequence[Database],
                      features: Sequence[Sequence[FeatureSet]] | None = None,
                      rparams: RecognitionParams | None = None) -> Evaluation:
    """Recognize every take of every session and score it as the paper counts (§7)."""
    runs = []
    for n, s in enumerate(sessions):
        for m, take in enumerate(s.takes):
            fs = None if features is None else features[n][m]
            ev = recognize_take(model, take, fs, rparams)
            runs.append((take.name if len(s.takes) == 1 else f"{s.name}/{take.name}", ev, take.segments))
    p = rparams or model.params
    return evaluate(runs, params=p)
