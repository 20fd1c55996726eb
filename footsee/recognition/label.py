"""Choosing a label among the templates at an onset search (§5), and the label-stage interface.

The onset search measures the user's window against every candidate template
(the quiet pseudo-template last). A *label stage* turns those distances into
a label and a confidence (:class:`LabelStage`: :class:`LabelQuery` in,
:class:`LabelDecision` out); the recognizer then plays the nearest template
of that label (:func:`resolve_template`) and commits once the confidence
reaches ``OnsetParams.commit_ratio``. The paper's stage, and the default, is
:class:`NearestTemplateLabel`: the nearest template decides, or with
``LabelParams.label_neighbours`` > 1 each action label's mean of its nearest
templates (:func:`label_scores`). A learned stage plugs in through
``RecognitionModel.label_stage`` (``build_model(..., label_stage=...)``).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..labels import QUIET
from .params import RecognitionParams

__all__ = ["LabelQuery", "LabelDecision", "LabelStage", "NearestTemplateLabel", "label_scores", "runner_up",
           "margin", "resolve_template"]


@dataclass(frozen=True, eq=False, kw_only=True)
class LabelQuery:
    """What a label stage sees at one onset search.

    ``labels``: the label of every candidate, the model's templates then
    ``QUIET`` (``RecognitionModel.candidate_labels``); ``distances``: the
    search's distance to each (``inf``: excluded by the COP pre-filter);
    ``groups``: the recorded action each template was cut from (its tempo
    variants share it), ``group_labels`` their labels. ``window``: the user's
    window ``X_i`` (l+k+1, D) at the decision frame ``frame``; ``trigger``: the
    frame that started the search (``frame - trigger`` frames of deferral so
    far); ``growing``: the features from ``trigger - l`` (or the oldest
    buffered frame) to ``frame + k``, the window grown since the trigger.
    """

    params: RecognitionParams
    labels: tuple[str, ...]
    distances: np.ndarray
    groups: np.ndarray
    group_labels: tuple[str, ...]
    window: np.ndarray
    trigger: int
    frame: int
    growing: np.ndarray


@dataclass(frozen=True, kw_only=True)
class LabelDecision:
    """A label stage's answer: the label (``QUIET`` rejects) and how clearly it won.

    ``confidence`` is compared with ``OnsetParams.commit_ratio`` (commit when
    at least that; for the nearest-template stage the runner-up's score over
    the chosen one's, :func:`margin`); ``score`` is reported as the event's
    ``distance``; ``runner_up`` / ``runner_up_score`` the best other label.
    """

    label: str
    confidence: float
    score: float
    runner_up: str = ""
    runner_up_score: float = float("inf")


class LabelStage(ABC):
    """Turns an onset search's distances into a label (the interface of a label stage)."""

    @abstractmethod
    def choose(self, query: LabelQuery) -> LabelDecision:
        ...


def margin(score: float, runner_up_score: float) -> float:
    """The runner-up's score over the chosen one's (``inf`` for a perfect match)."""
    return runner_up_score / score if score > 0 else float("inf")


def runner_up(labels: Sequence[str], d: np.ndarray, best: int) -> tuple[str, float]:
    """The nearest finite candidate whose label differs from ``labels[best]``: (label, distance)."""
    other = [n for n in range(d.size) if labels[n] != labels[best] and np.isfinite(d[n])]
    if not other:
        return "", float("inf")
    n = min(other, key=lambda n: d[n])
    return labels[n], float(d[n])


def label_scores(labels: Sequence[str], d, k: int) -> dict[str, float]:
    """Each label's score: the mean of its ``k'`` smallest finite distances (``label_neighbours``).

    ``k' = min(k, the fewest finite distances any label has)``, so that every
    label is scored by as many neighbours: the mean of more neighbours is
    never below the nearest one's, and scoring a sparse label by fewer would
    favour it. Labels without a finite distance get no score.

    >>> label_scores(["a", "a", "b", "b", "b"], [1.0, 3.0, 0.5, 4.0, 6.0], 3)
    {'a': 2.0, 'b': 2.25}
    """
    by: dict[str, list[float]] = {}
    for lab, v in zip(labels, np.asarray(d, dtype=float)):
        if np.isfinite(v):
            by.setdefault(lab, []).append(float(v))
    if not by:
        return {}
    k_eff = max(1, min(int(k), min(len(v) for v in by.values())))
    return {lab: float(np.mean(sorted(v)[:k_eff])) for lab, v in by.items()}


class NearestTemplateLabel(LabelStage):
    """The matcher-based choice (§5): the nearest template's label, or the best label score.

    With ``label_neighbours = 1`` (the paper) the nearest template decides.
    Otherwise, when the nearest template is an action's, every action label is
    scored by :func:`label_scores` over the recorded actions (each once, by its
    nearest tempo variant) and the lowest score wins; its runner-up is the next
    label, or quiet standing if the quiet template is nearer. Quiet against
    action stays the nearest template's call.
    """

    def choose(self, query: LabelQuery) -> LabelDecision:
        d, labels = query.distances, query.labels
        best = int(np.argmin(d))
        if query.params.label_neighbours == 1 or best == d.size - 1:
            ru = runner_up(labels, d, best)
            return LabelDecision(label=labels[best], confidence=margin(float(d[best]), ru[1]), score=float(d[best]),
                                 runner_up=ru[0], runner_up_score=ru[1])
        dg = np.full(len(query.group_labels), np.inf)
        np.minimum.at(dg, query.groups, d[:-1])
        scores = label_scores(query.group_labels, dg, query.params.label_neighbours)
        ranked = sorted(scores, key=lambda lab: (scores[lab], lab))
        top = ranked[0]
        ru = (ranked[1], scores[ranked[1]]) if len(ranked) > 1 else ("", float("inf"))
        if d[-1] < ru[1]:
            ru = (QUIET, float(d[-1]))
        return LabelDecision(label=top, confidence=margin(scores[top], ru[1]), score=scores[top],
                             runner_up=ru[0], runner_up_score=ru[1])


def resolve_template(labels: Sequence[str], d: np.ndarray, label: str) -> int:
    """The candidate a label plays: the nearest one of that label (the last, quiet, for ``QUIET``).

    >>> resolve_template(["a", "b", "a", "quiet/-/-"], np.array([3.0, 1.0, 2.0, 5.0]), "a")
    2
    """
    if label == QUIET:
        return len(labels) - 1
    best = int(np.argmin(d))
    if labels[best] == label:
        return best
    return min((n for n in range(d.size - 1) if labels[n] == label), key=lambda n: d[n])
