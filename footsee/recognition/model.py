"""The recognition model: everything fitted once on a database (§5).

:func:`build_model` computes the covariance of eq. 1, the quiet model, the
onset templates (and their tempo variants) and the matchers of the onset
search, the aligned search and the re-search; :class:`RecognitionModel` holds
them, read only, shared by any number of recognizer states.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Iterable

import numpy as np

from ..errors import ValidationError
from ..labels import QUIET
from ..matchers import Matcher, inverse_variance, make_matcher
from .activity import QuietModel, activity_score, database_variance, quiet_model
from .label import LabelStage, NearestTemplateLabel
from .windows import (OnsetTemplate, cop_direction, feature_window, feature_windows, hat_weights, onset_templates,
                      quiet_template, tempo_variant)
from .params import RecognitionParams
from .takes import LabelledFeatures

__all__ = ["RecognitionModel", "build_model"]


@dataclass(frozen=True, eq=False, kw_only=True)
class RecognitionModel:
    """Everything fitted on a database; read only, shared by recognizer states.

    ``variance``: the database covariance of eq. 1 (``inv_variance`` its
    inverse); ``quiet``: the quiet model (``quiet_inv`` its inverse variance);
    ``takes`` (and their ``activity``) the recorded takes followed by their
    tempo variants, ``take_sources[n] = (recorded take index, rate)`` for each
    (``(n, 1.0)`` for a recorded take). ``templates``: the onset templates;
    ``quiet_window`` the quiet pseudo-template; ``weights`` the hat of eq. 2.
    ``matcher`` holds the onset templates followed by the quiet template (index
    ``len(templates)``); ``research_matcher`` the windows at every position of
    every action segment (``research_index[m] = (template, take frame)``) plus
    the quiet template last (``research_positions = "onset"``: the onset
    templates again). ``position_matcher`` always holds the windows at every
    segment position plus the quiet template, for the aligned onset search;
    ``template_spans[n] = (first row, onset, segment_start, segment_end)``
    locates template ``n``'s rows in it. ``offset_matchers[o - lo]``: the
    windows at ``onset + o`` (clipped to the segment) of every template, quiet
    last, for ``o`` in ``offset_range = (lo, hi)`` -- the offsets the model's
    ``onset_shifts`` and ``max_defer`` reach (empty when they are off).
    ``template_cop``: each template's hat-weighted COP velocity direction (the
    COP pre-filter). ``template_groups[n]``: the recorded action (take and
    segment) template ``n`` was cut from, the same number for its tempo
    variants; ``group_labels`` their labels. ``label_stage``: how the onset
    search chooses a label (:mod:`footsee.recognition.label`).
    """

    params: RecognitionParams
    variance: np.ndarray
    quiet: QuietModel
    takes: tuple[LabelledFeatures, ...]
    activity: tuple[np.ndarray, ...]
    templates: tuple[OnsetTemplate, ...]
    quiet_window: np.ndarray
    weights: np.ndarray
    matcher: Matcher
    research_matcher: Matcher
    research_index: np.ndarray
    template_cop: np.ndarray
    inv_variance: np.ndarray
    quiet_inv: np.ndarray
    position_matcher: Matcher
    template_spans: np.ndarray
    offset_matchers: tuple[Matcher, ...] = ()
    offset_range: tuple[int, int] = (0, -1)
    take_sources: tuple[tuple[int, float], ...] = ()
    template_groups: np.ndarray
    group_labels: tuple[str, ...] = ()
    label_stage: LabelStage = NearestTemplateLabel()

    @property
    def n_features(self) -> int:
        return self.variance.shape[0]

    @property
    def quiet_index(self) -> int:
        return len(self.templates)

    @property
    def n_recorded(self) -> int:
        """How many of ``takes`` are recorded (the rest are tempo variants)."""
        return sum(1 for n, (src, _) in enumerate(self.take_sources) if src == n) if self.take_sources else len(self.takes)

    @cached_property
    def candidate_labels(self) -> tuple[str, ...]:
        """The label of every onset-search candidate: the templates', then ``QUIET``."""
        return tuple(t.label for t in self.templates) + (QUIET,)

    @cached_property
    def research_labels(self) -> tuple[str, ...]:
        """The label of every re-search candidate (``research_index`` rows, then ``QUIET``)."""
        return tuple(self.templates[int(t)].label for t in self.research_index[:, 0]) + (QUIET,)

    @cached_property
    def template_onsets(self) -> np.ndarray:
        """Every template's onset frame (the take frames the paper's onset search aligns with)."""
        a = np.array([t.onset for t in self.templates], dtype=int)
        a.setflags(write=False)
        return a

    @cached_property
    def _source_by_id(self) -> dict[str, tuple[str, float]]:
        return {t.take_id: (self.takes[src].take_id, r) for t, (src, r) in zip(self.takes, self.take_sources)}

    def source_of(self, take_id: str) -> tuple[str, float]:
        """``(recorded take id, its frames per frame of take_id)``: ``(take_id, 1.0)`` unless a tempo variant."""
        return self._source_by_id.get(take_id, (take_id, 1.0))

    @property
    def threshold(self) -> float:
        return self.quiet.threshold


def _readonly(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.setflags(write=False)


def _with_variants(db: tuple[LabelledFeatures, ...], params: RecognitionParams):
    """The recorded takes followed by their tempo variants, and each one's (recorded index, rate)."""
    variants = [(n, r, tempo_variant(t, r, params.cop_dims)) for r in params.tempo_variants for n, t in enumerate(db)]
    sources = tuple((n, 1.0) for n in range(len(db))) + tuple((n, r) for n, r, _ in variants)
    takes = db + tuple(v for _, _, v in variants)
    ids = [t.take_id for t in takes]
    if len(set(ids)) != len(ids):
        dup = next(i for i in ids if ids.count(i) > 1)
        raise ValidationError(f"database take ids must be unique (tempo variants included), {dup!r} is not")
    return takes, sources


def _position_windows(takes, templates, l: int, k: int):
    """The windows at every position of every action segment, their (template, frame) index and spans."""
    spans = np.array([[0, t.onset, t.segment_start, t.segment_end] for t in templates], dtype=int)
    index, wins = [], []
    row = 0
    for n, t in enumerate(templates):
        pos = np.arange(t.segment_start, t.segment_end)
        wins.append(feature_windows(takes[t.take_index].features, pos, l, k))
        index.append(np.column_stack([np.full(pos.size, n), pos]))
        spans[n, 0] = row
        row += pos.size
    return wins, np.concatenate(index), spans


def _offset_matchers(proto: Matcher, takes, templates, qwin, var, w, params: RecognitionParams):
    """One matcher per offset from the onset that the model's shifts and deferral reach."""
    if not params.aligned_search:
        return (0, -1), ()
    l, k = params.look_back, params.look_ahead
    orange = (params.onset_shifts[0], params.onset_shifts[1] + (params.max_defer if params.defers else 0))
    offs = []
    for o in range(orange[0], orange[1] + 1):
        stack = [feature_window(takes[t.take_index].features,
                                min(max(t.onset + o, t.segment_start), t.segment_end - 1), l, k) for t in templates]
        offs.append(proto.bind(var, w, l).fit(np.stack(stack + [qwin])))
    return orange, tuple(offs)


def _groups(templates, sources) -> tuple[np.ndarray, tuple[str, ...]]:
    group_of: dict[tuple[int, int], int] = {}
    groups = np.array([group_of.setdefault((sources[t.take_index][0], t.segment_index), len(group_of))
                       for t in templates], dtype=int)
    glabels = [""] * len(group_of)
    for t, g in zip(templates, groups):
        glabels[g] = t.label
    groups.setflags(write=False)
    return groups, tuple(glabels)


def build_model(database: Iterable[LabelledFeatures], params: RecognitionParams = RecognitionParams(),
                matcher: Matcher | None = None, label_stage: LabelStage | None = None) -> RecognitionModel:
    """Fit the recognizer on a database (§5): covariance, quiet model, templates, matchers.

    Parameters
    ----------
    database : iterable of LabelledFeatures
    params : RecognitionParams
    matcher : Matcher, optional
        An (unconfigured) matcher instance; default ``params.matcher`` by name.
        It is bound to the database covariance, the hat weights and ``l``, and
        fitted on the onset templates, on all segment positions (re-search and
        aligned onset search) and on the windows at each onset offset.
    label_stage : LabelStage, optional
        How the onset search chooses a label; default :class:`~footsee.recognition.label.NearestTemplateLabel`.
    """
    db = tuple(database)
    for t in db:
        if not isinstance(t, LabelledFeatures):
            raise ValidationError(f"database entries must be LabelledFeatures, got {type(t).__name__}")
    var = database_variance(db, params.min_variance)
    if not np.any(var > 0):
        raise ValidationError("every feature dimension is constant over the database")
    quiet = quiet_model(db, var, params)
    # the metric and quiet standing come from the recorded takes; tempo variants add templates only
    takes, sources = _with_variants(db, params)
    l, k = params.look_back, params.look_ahead
    w = hat_weights(l, k)
    templates = onset_templates(takes, quiet, params)
    if not templates:
        raise ValidationError("the database has no labelled action segments (only quiet standing)")
    qwin = quiet_template(quiet.mean, l, k)
    qwin.setflags(write=False)
    if matcher is None:
        proto = make_matcher(params.matcher, **({"window": params.dtw_window} if params.matcher == "dtw" else {}))
    else:
        proto = matcher
    onset_stack = np.stack([t.window for t in templates] + [qwin])
    m = proto.bind(var, w, l).fit(onset_stack)
    wins, index, spans = _position_windows(takes, templates, l, k)
    pm = proto.bind(var, w, l).fit(np.concatenate(wins + [qwin[None]]))
    orange, omatchers = _offset_matchers(proto, takes, templates, qwin, var, w, params)
    if params.research_positions == "segment":
        rindex, rm = index, pm
    else:
        rindex, rm = np.array([[n, t.onset] for n, t in enumerate(templates)], dtype=int), m
    acts = tuple(activity_score(t.features, quiet) for t in takes)
    cop = cop_direction(onset_stack[:-1], var, w, params.cop_dims)  # always: runtime params may enable the filter
    inv, qinv = inverse_variance(var), inverse_variance(quiet.variance)
    _readonly(rindex, spans, *acts, var, w, cop, inv, qinv, quiet.mean, quiet.variance)
    groups, glabels = _groups(templates, sources)
    return RecognitionModel(
        params=params, variance=var, quiet=quiet, takes=takes, activity=acts, templates=templates,
        quiet_window=qwin, weights=w, matcher=m, research_matcher=rm, research_index=rindex, template_cop=cop,
        inv_variance=inv, quiet_inv=qinv, position_matcher=pm, template_spans=spans, offset_matchers=omatchers,
        offset_range=orange, take_sources=sources, template_groups=groups, group_labels=glabels,
        label_stage=label_stage if label_stage is not None else NearestTemplateLabel())
