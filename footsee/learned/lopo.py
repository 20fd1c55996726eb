"""Leave-one-performer-out: settings chosen on the training side only, rates per held-out performer (beyond the paper).

People who use the workbench record other people, so a recognizer's settings
must be chosen without seeing the person it is tested on. This harness:

* fits a recognizer -- the paper's (``learned = None``) or the learned label
  stage (:class:`~footsee.learned.stage.LearnedParams`) -- on a training
  :class:`~footsee.learned.corpus.Corpus` (:func:`fit`) and scores test takes
  as the paper counts (§7, :func:`run`);
* chooses among candidate settings by an inner leave-one-performer-out over
  the *training* performers only (:func:`choose`): the best mean rate among
  the candidates whose false alarms stay within ``max_false_alarms`` per 100
  actions (the fewest false alarms when none does);
* holds each performer out in turn (:func:`leave_one_performer_out`): the
  choice is made on the others, the chosen setting refitted on all of them
  and tested on the held-out one; :func:`spread` reports the rate per held-out
  performer, with its minimum, maximum and mean.

Candidates that differ only in runtime settings (``commit_probability``,
``defer_until_confident``) share one fitted classifier.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Mapping, Sequence

import numpy as np

from ..errors import ValidationError
from ..evaluation import Evaluation, evaluate
from ..labels import kind_of
from ..normalization import NormalizationParams
from ..recognition import RecognitionModel, RecognitionParams, build_model, recognize as hat_recognize
from .corpus import Corpus
from .stage import Labeller, LearnedParams, build_labeller, learned_recognition_params, recognize as learned_recognize

__all__ = ["Fitted", "FoldResult", "fit", "run", "choose", "leave_one_performer_out", "spread", "kind_rate"]

Candidates = Mapping[str, "LearnedParams | None"]


@dataclass(frozen=True, eq=False)
class Fitted:
    """A recognition model and, for the learned stage, its labeller; ``normalization`` of every take."""

    model: RecognitionModel
    labeller: Labeller | None
    normalization: NormalizationParams

    def events(self, features, learned: LearnedParams | None = None):
        """Every event of one take's (normalized) features, with ``learned``'s runtime settings if given."""
        if self.labeller is None:
            return hat_recognize(self.model, features)
        lab = self.labeller if learned is None else replace(self.labeller, params=learned)
        return learned_recognize(lab, features, learned_recognition_params(self.model.params, lab.params))


def _fit_key(lp: LearnedParams | None):
    return None if lp is None else replace(lp, commit_probability=2.0, defer_until_confident=False)


def fit(train: Corpus, rparams: RecognitionParams, learned: LearnedParams | None,
        normalization: NormalizationParams, extra: Corpus | None = None, extra_weight: float = 1.0,
        enrol: Corpus | None = None, enrol_weight: float = 1.0) -> Fitted:
    """The recognizer of ``rparams`` on ``train``'s takes and the labeller of ``learned``.

    ``extra`` takes (virtual performers) join the labeller's training with
    weight ``extra_weight``, ``enrol`` takes (the user's enrolment) with
    ``enrol_weight``; the templates stay ``train``'s.
    """
    tr = train.normalized(normalization)
    model = build_model(tr.takes, rparams)
    if learned is None:
        return Fitted(model, None, normalization)
    ex = () if extra is None else extra.normalized(normalization).takes
    en = () if enrol is None else enrol.normalized(normalization).takes
    lab = build_labeller(model, learned, tuple(ex) + tuple(en), extra_weight,
                         weighted={t.take_id for t in en} if en else None, weight=enrol_weight)
    return Fitted(model, lab, normalization)


def run(fitted: Fitted, test: Corpus, learned: LearnedParams | None = None) -> Evaluation:
    """Recognize every take of ``test`` and score it (§7); ``learned`` overrides the labeller's runtime settings."""
    te = test.normalized(fitted.normalization)
    runs = [(t.take_id, fitted.events(t.features, learned), t.segments) for t in te.takes]
    params = fitted.model.params.to_dict()
    params["label_stage"] = "hat" if fitted.labeller is None else (learned or fitted.labeller.params).to_dict()
    return evaluate(runs, params=params)


def kind_rate(ev: Evaluation, kind: str = "footwork") -> float | None:
    """The rate over the actions of one class kind (``None`` when there are none)."""
    outs = [o for o in ev.outcomes if _kind(o.label) == kind]
    return float(np.mean([o.correct for o in outs])) if outs else None


def _kind(label: str) -> str:
    try:
        return kind_of(label)
    except KeyError:
        return "unknown"


def _per_100(ev: Evaluation) -> float:
    return 100.0 * ev.false_alarms / max(ev.n, 1)


def _evaluate_candidates(train: Corpus, test: Corpus, candidates: Candidates, rparams, normalization,
                         cache: dict) -> dict[str, Evaluation]:
    out = {}
    for name, lp in candidates.items():
        key = _fit_key(lp)
        if key not in cache:
            cache[key] = fit(train, rparams, key, normalization)
        out[name] = run(cache[key], test, lp)
    return out


def choose(train: Corpus, candidates: Candidates, rparams: RecognitionParams, normalization: NormalizationParams,
           inner: Sequence[str] | None = None, max_false_alarms: float = 5.0,
           progress: Callable[[str], None] | None = None) -> tuple[str, dict]:
    """The candidate chosen by leave-one-performer-out over ``train``'s performers (``inner``: which to hold out).

    Returns the chosen name and, per candidate, the pooled inner rate and
    false alarms per 100 actions. One candidate is chosen without fitting.
    """
    names = list(candidates)
    if not names:
        raise ValidationError("choose: no candidates")
    if len(names) == 1:
        return names[0], {}
    held = list(inner) if inner is not None else list(train.performer_names)
    if len(held) < 1 or len(train.performer_names) < 2:
        raise ValidationError("choose: the inner leave-one-out needs at least two training performers")
    pooled: dict[str, list[Evaluation]] = {n: [] for n in names}
    for p in held:
        evs = _evaluate_candidates(train.without([p]), train.of([p]), candidates, rparams, normalization, {})
        for n, ev in evs.items():
            pooled[n].append(ev)
        if progress:
            progress(f"inner {p}: " + ", ".join(f"{n} {ev.rate:.3f}" for n, ev in evs.items()))
    table = {}
    for n, evs in pooled.items():
        total = sum(e.n for e in evs)
        table[n] = {"rate": sum(e.n_correct for e in evs) / max(total, 1),
                    "false_alarms_per_100": 100.0 * sum(e.false_alarms for e in evs) / max(total, 1)}
    ok = [n for n in names if table[n]["false_alarms_per_100"] <= max_false_alarms]
    if ok:
        best = max(ok, key=lambda n: table[n]["rate"])
    else:  # none within the bound: the fewest false alarms, then the best rate
        best = min(names, key=lambda n: (table[n]["false_alarms_per_100"], -table[n]["rate"]))
    return best, table


@dataclass(frozen=True, eq=False)
class FoldResult:
    """One held-out performer: the candidate chosen without it, the inner table, and its evaluations."""

    held_out: str
    chosen: str
    inner: dict
    evaluations: dict = field(default_factory=dict)

    def row(self, name: str) -> dict:
        ev = self.evaluations[name]
        return {"held_out": self.held_out, "setting": name, "rate": ev.rate, "n": ev.n,
                "footwork": kind_rate(ev), "false_alarms": ev.false_alarms}


def leave_one_performer_out(corpus: Corpus, candidates: Candidates, rparams: RecognitionParams,
                            normalization: NormalizationParams, held_out: Sequence[str] | None = None,
                            baselines: Candidates | None = None, inner: Callable | None = None,
                            progress: Callable[[str], None] | None = None) -> list[FoldResult]:
    """Each performer of ``held_out`` (default all) tested on a recognizer chosen and fitted without them.

    ``evaluations["chosen"]`` is the chosen candidate's result; each
    ``baselines`` entry (e.g. ``{"hat": None}``) is fitted on the same
    training side and reported beside it. ``inner(train) -> performers`` picks
    the inner folds (default every training performer).
    """
    out = []
    for p in (list(held_out) if held_out is not None else list(corpus.performer_names)):
        train, test = corpus.without([p]), corpus.of([p])
        if not len(train) or not len(test):
            raise ValidationError(f"leave_one_performer_out: performer {p!r} leaves no training or no test takes")
        name, table = choose(train, candidates, rparams, normalization, None if inner is None else inner(train),
                             progress=progress)
        cache: dict = {}
        evs = _evaluate_candidates(train, test, {"chosen": candidates[name], **(baselines or {})}, rparams,
                                   normalization, cache)
        out.append(FoldResult(p, name, table, evs))
        if progress:
            progress(f"held out {p}: chosen {name}, " + ", ".join(f"{n} {e.rate:.3f}" for n, e in evs.items()))
    return out


def spread(folds: Sequence[FoldResult], name: str = "chosen") -> dict:
    """Per held-out performer rate and footwork rate, with their min, max and the pooled mean."""
    rows = [f.row(name) for f in folds]
    rates = [r["rate"] for r in rows]
    n = sum(r["n"] for r in rows)
    pooled = sum(r["rate"] * r["n"] for r in rows) / max(n, 1)
    fw = [r["footwork"] for r in rows if r["footwork"] is not None]
    return {"per_performer": {r["held_out"]: r for r in rows}, "min": min(rates), "max": max(rates),
            "pooled": pooled, "n": n, "footwork_min": min(fw) if fw else None,
            "footwork_max": max(fw) if fw else None, "false_alarms": sum(r["false_alarms"] for r in rows)}
