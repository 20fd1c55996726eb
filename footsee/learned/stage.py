"""The learned label stage: a classifier labels the growing window the recognizer commits (beyond the paper).

The paper's recognizer (:mod:`footsee.recognition`, §5) keeps its structure --
quiet model and activity (eq. 1), triggering, the onset search with the quiet
pseudo-template, deferred commitment, monitoring ``D / (s_i + s_i')``,
timewarp and re-search. What changes is the label of a committed window:

* when the recognizer emits a ``start`` about frame ``i``, triggered at ``t``
  (``i - t = m`` frames of deferral), the growing window ``x_{t-l} ..
  x_{i+k}`` (:mod:`footsee.learned.samples`) is classified
  (:class:`~footsee.learned.classifiers.WindowClassifier`, trained on the
  database's actions and rejections, :func:`build_labeller`);
* the classifier's label replaces the template's: the take to play and the
  place in it come from the nearest window of that label among the database
  actions' segment windows (eq. 2, the recognizer's own ``position_matcher``),
  so the avatar side works unchanged; a window classified as quiet standing
  becomes a ``rejected`` event (no false alarm);
* early commitment (``LearnedParams.commit_probability``): while the
  recognizer defers a weak onset match, the growing window is classified at
  every frame, and a label of at least this probability commits at once;
  ``defer_until_confident`` makes the recognizer itself always wait up to
  ``max_defer`` (its margin rule off), so the classifier alone decides how
  early to commit.

:func:`initial_state` / :func:`step` / :func:`finish` are the streaming stage
(pure, as the recognizer's), :func:`recognize` the batch path (identical events).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

from .. import recognition as rec
from ..recognition import monitor as _monitor, stream as _stream
from ..errors import ValidationError
from ..labels import QUIET
from ..recognition import Event, LabelledFeatures, RecognitionModel, RecognitionParams
from .classifiers import CLASSIFIERS, SUMMARIES, WindowClassifier, fit_classifier
from .compiled import compile_estimator
from .samples import WindowSamples, WindowSpec, training_samples

__all__ = ["LearnedParams", "Labeller", "LearnedState", "learned_recognition_params", "build_labeller",
           "initial_state", "step", "finish", "recognize"]


@dataclass(frozen=True)
class LearnedParams:
    """Settings of the learned label stage (module docstring).

    ``classifier`` / ``summary`` / ``n_trees``: the candidate and window
    summary (:mod:`footsee.learned.classifiers`); ``shifts``: onset shifts of
    the training windows; ``tempo_augment``: also train on the database takes
    performed at these rates (:func:`footsee.recognition.tempo_variant`);
    ``rejections``: train a quiet-standing class on triggers outside actions;
    ``commit_probability``: early commitment (> 1: never early);
    ``defer_until_confident``: the recognizer waits up to ``max_defer``
    before committing by itself; ``max_windows``: at most this many training
    windows, drawn at random (seeded) when there are more (virtual performers
    multiply them; the build time grows with their number); ``seed``: the
    classifier's and that draw's seed.
    """

    classifier: str = "extra"
    summary: str = "both"
    n_trees: int = 100
    shifts: tuple[int, ...] = (-2, 0, 2, 4)
    tempo_augment: tuple[float, ...] = (0.8, 1.25)
    rejections: bool = True
    commit_probability: float = 2.0
    defer_until_confident: bool = False
    max_windows: int = 30000
    seed: int = 0

    def __post_init__(self) -> None:
        if self.classifier not in CLASSIFIERS:
            raise ValidationError(f"LearnedParams: classifier must be one of {CLASSIFIERS}, got {self.classifier!r}")
        if self.summary not in SUMMARIES:
            raise ValidationError(f"LearnedParams: summary must be one of {SUMMARIES}, got {self.summary!r}")
        if int(self.n_trees) < 1:
            raise ValidationError(f"LearnedParams: n_trees must be >= 1, got {self.n_trees}")
        if int(self.max_windows) < 1:
            raise ValidationError(f"LearnedParams: max_windows must be >= 1, got {self.max_windows}")
        if not self.commit_probability > 0:
            raise ValidationError(f"LearnedParams: commit_probability must be > 0, got {self.commit_probability}")
        object.__setattr__(self, "shifts", tuple(int(v) for v in self.shifts))
        object.__setattr__(self, "tempo_augment", tuple(float(r) for r in self.tempo_augment))

    def to_dict(self) -> dict:
        return {"classifier": self.classifier, "summary": self.summary, "n_trees": self.n_trees,
                "shifts": list(self.shifts), "tempo_augment": list(self.tempo_augment),
                "rejections": self.rejections, "commit_probability": self.commit_probability,
                "defer_until_confident": self.defer_until_confident, "max_windows": self.max_windows,
                "seed": self.seed}


def learned_recognition_params(rparams: RecognitionParams, params: LearnedParams) -> RecognitionParams:
    """The recognizer's settings under the learned stage: ``defer_until_confident`` turns its margin rule off."""
    if params.defer_until_confident and rparams.max_defer > 0:
        return rparams.with_(commit_ratio=float("inf"))
    return rparams


@dataclass(frozen=True, eq=False)
class Labeller:
    """A fitted window classifier bound to a recognition model (its templates, window and quiet model).

    ``predictor`` is the classifier's fast one-sample form
    (:func:`footsee.learned.compiled.compile_estimator`); ``rows_of`` maps each
    label to the rows of the model's ``position_matcher`` cut from its actions.
    """

    model: RecognitionModel
    classifier: WindowClassifier
    params: LearnedParams
    predictor: object
    rows_of: dict = field(default_factory=dict)
    n_samples: int = 0

    @property
    def spec(self) -> WindowSpec:
        return self.classifier.spec

    def proba(self, window: np.ndarray, m: int) -> np.ndarray:
        """Class probabilities of one padded growing window decided ``m`` frames after its trigger."""
        if self.classifier.name == "minirocket":
            return self.classifier.proba(window[None], [m])[0]
        return self.predictor.predict_proba(self.classifier.features(window[None], [m]))[0]


def _training_takes(model: RecognitionModel, params: LearnedParams, extra: Sequence[LabelledFeatures]):
    rec_takes = list(model.takes[:model.n_recorded]) + list(extra)
    takes, groups = list(rec_takes), [t.take_id for t in rec_takes]
    for r in params.tempo_augment:
        takes += [rec.tempo_variant(t, r, model.params.cop_dims) for t in rec_takes]
        groups += [t.take_id for t in rec_takes]
    return takes, groups


def build_labeller(model: RecognitionModel, params: LearnedParams = LearnedParams(),
                   extra: Sequence[LabelledFeatures] = (), extra_weight: float = 1.0,
                   weighted: set | None = None, weight: float = 1.0) -> Labeller:
    """Fit the label stage on the model's recorded takes and ``extra`` takes.

    Growing windows of every action at every decision length ``m = 0 ..
    max_defer`` of the model's settings, at each onset shift, for each
    tempo of ``tempo_augment``, plus the rejections (:func:`footsee.learned.samples.training_samples`).
    The windows of ``extra`` weigh ``extra_weight``; those of the takes whose
    ids are in ``weighted`` weigh ``weight`` (an enrolment).
    """
    p = model.params
    if model.position_matcher is None:
        raise ValidationError("build_labeller: the model has no segment windows (position_matcher)")
    spec = WindowSpec(p.look_back, p.look_ahead, p.max_defer)
    takes, groups = _training_takes(model, params, extra)
    samples = training_samples(takes, model.quiet, spec, params.shifts, params.rejections, groups)
    if len(samples) > params.max_windows:  # the enrolment's windows are all kept
        mine = np.isin(samples.groups, sorted(weighted or ()))
        rest = np.flatnonzero(~mine)
        n = max(params.max_windows - int(mine.sum()), 0)
        keep = np.random.default_rng(params.seed).choice(rest, min(n, rest.size), replace=False)
        samples = samples.select(np.sort(np.concatenate([np.flatnonzero(mine), keep])))
    w = np.ones(len(samples))
    if extra and extra_weight != 1.0:
        w[np.isin(samples.groups, [t.take_id for t in extra])] = float(extra_weight)
    if weighted:
        w[np.isin(samples.groups, sorted(weighted))] = float(weight)
    kw = {"n_trees": int(params.n_trees)} if params.classifier in ("forest", "extra") else {}
    clf = fit_classifier(samples, params.classifier, params.summary, params.seed,
                         sample_weight=None if np.all(w == 1.0) else w, **kw)
    rows_of: dict[str, np.ndarray] = {}
    labels = np.array([model.templates[int(t)].label for t in _position_templates(model)])
    for lab in set(labels.tolist()):
        rows_of[lab] = np.flatnonzero(labels == lab)
    return Labeller(model, clf, params, compile_estimator(clf.estimator), rows_of, len(samples))


def _position_templates(model: RecognitionModel) -> np.ndarray:
    """The template of each row of ``position_matcher`` (the quiet row excluded)."""
    sp = model.template_spans
    out = np.empty(int(sp[-1, 0] + sp[-1, 3] - sp[-1, 2]), dtype=int)
    for n, (row, _, a, b) in enumerate(sp):
        out[row:row + b - a] = n
    return out


@dataclass(frozen=True, eq=False)
class LearnedState:
    """The recognizer's state, the last ``max_length`` frames, and the labeller (read only)."""

    inner: rec.RecognizerState
    labeller: Labeller
    recent: np.ndarray | None = None

    @property
    def n(self) -> int:
        return self.inner.n


def initial_state(labeller: Labeller, params: RecognitionParams | None = None) -> LearnedState:
    """Before the first pad frame; ``params`` as :func:`footsee.recognition.initial_state` takes them."""
    p = learned_recognition_params(params or labeller.model.params, labeller.params)
    if p.max_defer != labeller.spec.max_defer or p.look_ahead != labeller.spec.look_ahead \
            or p.look_back != labeller.spec.look_back:
        raise ValidationError("the recognizer's look-back, look-ahead and max_defer must be the labeller's")
    return LearnedState(rec.initial_state(labeller.model, p), labeller)


def _window(state: LearnedState, trigger: int, m: int) -> np.ndarray:
    """The padded growing window of the trigger, from the recent frames (edge rule before the stream)."""
    spec = state.labeller.spec
    n, R = state.inner.n, state.recent.shape[0]
    first = trigger - spec.look_back
    idx = np.arange(first, first + spec.length(m)) - (n - R)
    rows = state.recent[np.clip(idx, 0, R - 1)]
    return np.concatenate([rows, np.repeat(rows[-1:], spec.max_length - rows.shape[0], axis=0)])


def _classify(state: LearnedState, trigger: int, i: int) -> tuple[str, float, str, float]:
    lab = state.labeller
    m = min(max(i - trigger, 0), lab.spec.max_defer)
    p = lab.proba(_window(state, trigger, m), m)
    order = np.argsort(-p)
    c = lab.classifier.classes
    second = (c[order[1]], float(p[order[1]])) if p.size > 1 else ("", 0.0)
    return c[order[0]], float(p[order[0]]), second[0], second[1]


def _nearest_of(state: LearnedState, i: int, label: str) -> tuple[int, int, float] | None:
    """The template and take frame of the nearest segment window of ``label`` to the user's window at ``i``."""
    rows = state.labeller.rows_of.get(label)
    if rows is None or rows.size == 0:
        return None
    m = state.labeller.model
    win, _ = state.inner.window(i)
    d = m.position_matcher.distances(win)[rows]
    best = int(rows[int(np.argmin(d))])
    tmpl = int(np.searchsorted(m.template_spans[:, 0], best, side="right") - 1)
    row0, _, a, _ = m.template_spans[tmpl]
    return tmpl, int(a + best - row0), float(np.min(d))


def _commit(state: LearnedState, i: int, trigger: int, label: str, prob: float, second: tuple[str, float],
            original: Event | None) -> tuple[LearnedState, Event]:
    """Play the nearest action of ``label`` from frame ``i``, or reject when ``label`` is quiet standing."""
    inner, p = state.inner, state.inner.params
    s_i = float(inner.activity_at(i))
    near = None if label == QUIET else _nearest_of(state, i, label)
    if near is None:
        inner = replace(inner, play=None, pending=None, cooldown=p.refractory_frames)
        ev = Event(frame=i, kind="rejected", label=QUIET, take_id=None, take_frame=None, warp_rate=1.0,
                   distance=1.0 - prob, normalized=0.0, activity=s_i, decided_at=inner.n - 1, runner_up=second[0],
                   runner_up_distance=1.0 - second[1])
        return replace(state, inner=inner), ev
    tmpl, pos, dist = near
    if original is not None and original.label == label:  # agreement: the recognizer's decision as it is
        return state, original
    play = _monitor.new_playback(inner.model, tmpl, pos, trigger)
    inner = replace(inner, play=play, pending=None)
    ev = _monitor.start_event(inner, i, "start", play, dist, s_i, (second[0], 1.0 - second[1]))
    if inner.params.tempo_variants:
        ev = _stream._in_source_clock(inner.model, ev)
    return replace(state, inner=inner), ev


def step(state: LearnedState, x_new) -> tuple[LearnedState, tuple[Event, ...]]:
    """Feed one pad frame's feature vector: the recognizer's step, its ``start`` relabelled (module docstring)."""
    before = state.inner
    inner, events = rec.step(before, x_new)
    x = inner.frames[-1][None]
    R = state.labeller.spec.max_length
    recent = np.repeat(x, R, axis=0) if state.recent is None else np.concatenate([state.recent[1:], x])
    state = replace(state, inner=inner, recent=recent)
    out = []
    for ev in events:
        if ev.kind == "start" and state.inner.play is not None:
            trigger = state.inner.play.start
            label, prob, l2, p2 = _classify(state, trigger, ev.frame)
            state, ev = _commit(state, ev.frame, trigger, label, prob, (l2, p2), ev)
        out.append(ev)
    lp = state.labeller.params
    if not events and inner.pending is not None and lp.commit_probability <= 1.0:
        i = inner.n - 1 - inner.params.look_ahead
        label, prob, l2, p2 = _classify(state, inner.pending, i)
        if label != QUIET and prob >= lp.commit_probability:
            state, ev = _commit(state, i, inner.pending, label, prob, (l2, p2), None)
            out.append(ev)
    return state, tuple(out)


def finish(state: LearnedState) -> tuple[LearnedState, tuple[Event, ...]]:
    """End of stream: the last ``k`` frames decided by repeating the last frame (the recognizer's edge rule)."""
    if state.inner.n == 0:
        return state, ()
    last = state.inner.frames[-1]
    events: list[Event] = []
    for _ in range(state.inner.params.look_ahead):
        state, ev = step(state, last)
        events.extend(ev)
    return state, tuple(events)


def recognize(labeller: Labeller, features, params: RecognitionParams | None = None) -> list[Event]:
    """Batch path: every event of a feature stream (T, D), identical to streaming + :func:`finish`."""
    return _stream.run_stream(lambda: initial_state(labeller, params), step, finish, features)
