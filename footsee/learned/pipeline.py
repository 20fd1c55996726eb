"""The learned label stage from databases and sessions, with its labeller cached on disk (beyond the paper).

``footsee evaluate --matcher learned`` runs through here:

* :func:`learned_model` -- the recognition model of a database (the paper's
  templates, :func:`footsee.pipeline.model_from_database`) and its labeller
  (:func:`footsee.learned.stage.build_labeller`), trained on the database's
  takes, on ``n_virtual`` virtual performers' re-simulations of them
  (:func:`footsee.synth.augment.augment`) and on an enrolment take of the
  user (:func:`enrolment_takes`), weighted ``enrol_weight``. The labeller is
  pickled under ``data/cache/labellers`` keyed by everything it depends on;
* :func:`evaluate_learned` -- every session recognized (:func:`footsee.learned.stage.recognize`)
  and scored as the paper counts (§7);
* :func:`evaluate_corpus_protocol` -- the real-mocap protocols (same subject,
  cross subject, train/test) for the learned stage, on a
  :class:`~footsee.learned.corpus.Corpus`.

Enrolment (beyond the paper): the user performs each class once in a
labelled take; its growing windows join the classifier's training set with
weight ``enrol_weight`` (the templates the avatar plays stay the database's).
"""

from __future__ import annotations

import hashlib
import json
import pickle
from dataclasses import replace
from pathlib import Path
from typing import Sequence

import numpy as np

from ..database import Database
from ..errors import ValidationError
from ..evaluation import Evaluation, evaluate
from ..normalization import NormalizationParams
from ..pipeline import FootSeeModel, labelled_features, model_from_database, take_features
from ..recognition import LabelledFeatures, RecognitionParams
from .corpus import Corpus
from .stage import Labeller, LearnedParams, build_labeller, learned_recognition_params, recognize

__all__ = ["DEFAULT_LEARNED", "DEFAULT_VIRTUAL", "DEFAULT_ENROL_WEIGHT", "default_matcher", "enrolment_takes",
           "learned_model", "evaluate_learned", "evaluate_corpus_protocol"]

#: The learned stage's setting (chosen by leave-one-performer-out: docs/decisions.md).
DEFAULT_LEARNED = LearnedParams("extra", "both")
#: Virtual performers added to the classifier's training set by default.
DEFAULT_VIRTUAL = 8
#: Weight of an enrolment take's windows against the database's (chosen on a held-out virtual
#: performer, docs/decisions.md).
DEFAULT_ENROL_WEIGHT = 5.0


def default_matcher(protocol: str) -> str:
    """The label stage a real-mocap protocol uses when none is asked for.

    ``"learned"`` where the database's performers are not the user
    (``"cross-subject"``, ``"train-test"``): under leave-one-performer-out
    on the three HDM05 actors it beat the paper's matcher pooled and on the
    worst held-out actor, though not on every one (``figures/learned_lopo.csv``,
    ``docs/decisions.md``); ``"hat"`` same subject, where the two were not
    compared.
    """
    return "learned" if protocol in ("cross-subject", "train-test") else "hat"


def _key(*parts) -> str:
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()[:24]


def enrolment_takes(model: FootSeeModel, enrol: Sequence[Database]) -> list[LabelledFeatures]:
    """The enrolment takes through the model's features and normalization (ids prefixed ``enrol:``)."""
    out = []
    for db in enrol:
        for t in db.takes:
            lf = labelled_features(t, model.features, normalization=model.normalization)
            out.append(LabelledFeatures(f"enrol:{db.name}/{t.name}", lf.features, lf.segments))
    if not any(not s.is_quiet for t in out for s in t.segments):
        raise ValidationError("enrolment: the takes have no labelled action")
    return out


def _virtual_takes(model: FootSeeModel, n: int, workers: int) -> list[LabelledFeatures]:
    if n <= 0:
        return []
    from ..synth.augment import augment

    aug = augment(model.database, n=n, seed=0, workers=workers, include_database=False)
    return [LabelledFeatures(f"virtual:{t.name}", model.vectors(take_features(t, model.features)), tuple(t.segments))
            for t in aug.takes]


def learned_model(db: Database, rparams: RecognitionParams | None = None, learned: LearnedParams = DEFAULT_LEARNED,
                  n_virtual: int = DEFAULT_VIRTUAL, enrol: Sequence[Database] = (),
                  enrol_weight: float = DEFAULT_ENROL_WEIGHT, cache: bool = True,
                  workers: int = 1) -> tuple[FootSeeModel, Labeller]:
    """The database's recognition model and a labeller trained on it, virtual performers and the enrolment."""
    rp = (rparams or RecognitionParams()).with_(matcher="hat")
    model = model_from_database(db, rp)
    enrolled = enrolment_takes(model, enrol) if enrol else []
    path = None
    if cache:
        from ..paths import data_dir
        from ..synth.augment import database_key

        fit_params = replace(learned, commit_probability=2.0, defer_until_confident=False)
        key = _key(database_key(db), rp.to_dict(), fit_params.to_dict(), n_virtual, enrol_weight,
                   [hashlib.sha256(t.features.tobytes()).hexdigest() for t in enrolled], model.features.to_dict()
                   if hasattr(model.features, "to_dict") else repr(model.features), repr(model.normalization))
        path = data_dir() / "cache" / "labellers" / f"labeller-{key}.pkl"
        if path.is_file():
            try:
                with open(path, "rb") as fh:
                    lab = pickle.load(fh)
                return model, replace(lab, model=model.recognition, params=learned)
            except (OSError, pickle.UnpicklingError, EOFError, AttributeError):
                pass  # a stale cache entry is rebuilt
    extra = _virtual_takes(model, n_virtual, workers) + enrolled
    weight = 1.0
    if enrolled:  # only the enrolment is weighted: the virtual takes count as the database's
        weight = float(enrol_weight)
        lab = build_labeller(model.recognition, learned, extra, 1.0, weighted={t.take_id for t in enrolled},
                             weight=weight)
    else:
        lab = build_labeller(model.recognition, learned, extra)
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        with open(tmp, "wb") as fh:
            pickle.dump(replace(lab, model=None), fh)
        tmp.replace(path)
    return model, lab


def evaluate_learned(model: FootSeeModel, labeller: Labeller, sessions: Sequence[Database]) -> Evaluation:
    """Recognize every take of every session with the learned stage and score it (§7)."""
    rp = learned_recognition_params(model.params, labeller.params)
    runs = []
    for s in sessions:
        for t in s.takes:
            ev = recognize(labeller, model.vectors(take_features(t, model.features)), rp)
            runs.append((t.name if len(s.takes) == 1 else f"{s.name}/{t.name}", ev, t.segments))
    params = rp.to_dict()
    params["matcher"] = "learned"
    params["label_stage"] = labeller.params.to_dict()
    return evaluate(runs, params=params)


def _pooled(evals: Sequence[Evaluation], params: dict) -> Evaluation:
    return Evaluation(tuple(s for e in evals for s in e.sessions), params)


def evaluate_corpus_protocol(protocol: str, corpus: Corpus, rparams: RecognitionParams,
                             normalization: NormalizationParams, learned: LearnedParams = DEFAULT_LEARNED,
                             test: Corpus | None = None, folds: int = 5) -> Evaluation:
    """A real-mocap protocol with the learned stage: ``same-subject`` (grouped folds within each performer),
    ``cross-subject`` (each performer held out) or ``train-test`` (``corpus`` trains, ``test`` is tested)."""
    from .experiments import grouped_folds
    from .lopo import fit, run

    fit_params = replace(learned, commit_probability=2.0, defer_until_confident=False)
    evals = []
    if protocol == "train-test":
        if test is None:
            raise ValidationError("train-test: no test corpus")
        evals.append(run(fit(corpus, rparams, fit_params, normalization), test, learned))
    elif protocol == "cross-subject":
        if len(corpus.performer_names) < 2:
            raise ValidationError("cross-subject: needs takes of at least two performers")
        for p in corpus.performer_names:
            evals.append(run(fit(corpus.without([p]), rparams, fit_params, normalization), corpus.of([p]), learned))
    elif protocol == "same-subject":
        for p in corpus.performer_names:
            c = corpus.of([p])
            if len(set(c.groups)) < 2:
                continue
            for idx in grouped_folds(c.groups, folds):
                keep = set(idx.tolist())
                train = c.subset(i for i in range(len(c)) if i not in keep)
                evals.append(run(fit(train, rparams, fit_params, normalization), c.subset(idx), learned))
        if not evals:
            raise ValidationError("same-subject: no performer has two or more recordings")
    else:
        raise ValidationError(f"protocol must be same-subject, cross-subject or train-test, got {protocol!r}")
    params = dict(evals[0].params)
    params.update({"matcher": "learned", "protocol": protocol, "folds": folds if protocol == "same-subject" else None})
    return _pooled(evals, params)
