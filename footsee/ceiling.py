"""How much the pad features can tell: offline ceilings of recognition, nearest neighbours and classifiers (beyond the paper).

The online recognizer (:mod:`footsee.recognition`) must decide from ``k``
frames of look-ahead while the action unfolds; it also has to find the onset
itself. To tell a weak recognizer from weak features, this module classifies
each labelled test action *offline with perfect segmentation*: its labelled
segment is known. Nearest neighbours: it takes the label of its nearest
database action under

* ``window k``: the window ``[onset - l, onset + k]`` at the activity onset
  (the first frame of the segment whose activity exceeds the quiet
  threshold, as :func:`footsee.recognition.onset_templates` places the
  templates), the hat-weighted eq. 2 distance, the user's window shifted by
  ``shifts`` frames (the best shift counts); ``k = 10`` is what the paper's
  recognizer sees, larger ``k`` what a later decision could see;
* ``segment dtw``: the whole labelled segment under dynamic time warping of
  the whitened features (squared eq. 1 ``d`` along the path) -- everything
  the pad shows of the action, at any speed;
* ``segment dtw, 3 per label``: the same distances, each label scored by the
  mean of its 3 nearest database actions (as
  ``RecognitionParams.label_neighbours = 3`` scores labels online).

Classifiers (scikit-learn, the optional ``experiments`` extra): each whole
segment is described by :func:`segment_summary` (every feature at 8 evenly
spaced instants of the segment, its maximum, minimum and standard deviation,
and the segment's length), and a model trained on the database actions'
summaries predicts the label (:func:`classifier_labels`) -- how far a
discriminative model of whole actions gets with the same features:

* ``segment summary, forest``: a random forest of 300 trees on the raw
  summaries;
* ``segment summary, logistic``: L2-regularized multinomial logistic
  regression on the standardized summaries.

The rate under ``segment dtw`` is what a nearest-neighbour match of whole
database actions by these features reaches; the gap between ``window 10``
and the online rate is the recognizer's own loss (or gain: the online
recognizer defers its decision past ``k``). Measured in
``experiments/recognition_ceiling.py`` (``figures/recognition_ceiling.csv``).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from .errors import ValidationError
from .recognition import (LabelledFeatures, QuietModel, activity_score, feature_window, hat_weights,
                          label_scores, onset_frame)

__all__ = ["ActionSample", "action_samples", "window_distances", "segment_dtw_distances", "nearest_labels",
           "segment_summary", "CLASSIFIERS", "classifier_labels", "ceiling_rates"]


@dataclass(frozen=True, eq=False)
class ActionSample:
    """One labelled action of a take: its label, where it lies, and the take's features."""

    label: str
    take_id: str
    onset: int
    start: int
    end: int
    features: np.ndarray

    @property
    def segment(self) -> np.ndarray:
        return self.features[self.start:self.end]


def action_samples(takes: Sequence[LabelledFeatures], quiet: QuietModel) -> list[ActionSample]:
    """Every action segment of the takes, with its activity onset under ``quiet`` (module docstring)."""
    out = []
    for t in takes:
        act = activity_score(t.features, quiet)
        for s in t.segments:
            if s.is_quiet:
                continue
            a, b = t.pad_range(s)
            if b <= a:
                continue
            out.append(ActionSample(s.label, t.take_id, onset_frame(act, a, b, quiet.threshold), a, b, t.features))
    return out


def _inv(variance: np.ndarray) -> np.ndarray:
    v = np.asarray(variance, dtype=float)
    return np.where(v > 0, 1.0 / np.where(v > 0, v, 1.0), 0.0)


def window_distances(test: Sequence[ActionSample], train: Sequence[ActionSample], variance,
                     look_back: int = 6, look_ahead: int = 10, shifts: tuple[int, int] = (-2, 4)) -> np.ndarray:
    """``(n_test, n_train)`` eq. 2 distances between onset windows, the best of the test window's shifts."""
    lo, hi = (int(v) for v in shifts)
    if lo > 0 or hi < 0:
        raise ValidationError(f"shifts must satisfy lo <= 0 <= hi, got {shifts}")
    if not train:
        raise ValidationError("window_distances: no train samples")
    w = hat_weights(look_back, look_ahead)
    inv = _inv(variance)
    W = np.stack([feature_window(s.features, s.onset, look_back, look_ahead) for s in train])  # (N, L, D)
    out = np.full((len(test), len(train)), np.inf)
    for n, s in enumerate(test):
        for delta in range(lo, hi + 1):
            u = feature_window(s.features, s.onset + delta, look_back, look_ahead)
            d = np.einsum("nld,nld,d->nl", W - u, W - u, inv) @ w
            out[n] = np.minimum(out[n], d)
    return out


def segment_dtw_distances(test: Sequence[ActionSample], train: Sequence[ActionSample], variance,
                          band: int | None = None) -> np.ndarray:
    """``(n_test, n_train)`` squared DTW distances of the whitened whole segments."""
    from dtaidistance import dtw_ndim

    if not train:
        raise ValidationError("segment_dtw_distances: no train samples")
    scale = np.sqrt(_inv(variance))
    A = [np.ascontiguousarray(s.segment * scale, dtype=np.double) for s in test]
    B = [np.ascontiguousarray(s.segment * scale, dtype=np.double) for s in train]
    if not A:
        return np.empty((0, len(B)))
    # The test x train block of dtaidistance's distance matrix over test + train, in C (row-major).
    nA, nB = len(A), len(B)
    d = dtw_ndim.distance_matrix_fast(A + B, window=band, block=((0, nA), (nA, nA + nB)), compact=True,
                                      parallel=False)
    out = np.asarray(d).reshape(nA, nB)
    return out * out


def nearest_labels(distances: np.ndarray, train_labels: Sequence[str],
                   allowed: np.ndarray | None = None, neighbours: int = 1) -> list[str | None]:
    """The label of each test row's nearest allowed train column (``None`` when none is allowed).

    ``neighbours`` k > 1: the label whose k nearest allowed columns have the
    smallest mean distance (:func:`footsee.recognition.label_scores`: as
    many for every label), as ``RecognitionParams.label_neighbours`` scores
    action labels online.
    """
    D = np.array(distances, dtype=float)
    if allowed is not None:
        D = np.where(np.asarray(allowed, dtype=bool), D, np.inf)
    if int(neighbours) < 1:
        raise ValidationError(f"neighbours must be >= 1, got {neighbours}")
    if neighbours == 1:
        j = np.argmin(D, axis=1)
        ok = np.isfinite(D[np.arange(len(D)), j])
        return [train_labels[k] if good else None for k, good in zip(j, ok)]
    out = []
    for row in D:
        scores = label_scores(train_labels, row, int(neighbours))
        out.append(min(sorted(scores), key=scores.get) if scores else None)
    return out


def segment_summary(sample: ActionSample, n_points: int = 8) -> np.ndarray:
    """A fixed-length description of a sample's whole labelled segment (``T`` frames, ``D`` features).

    Each feature sampled at ``n_points`` evenly spaced instants from the
    segment's first to its last frame (linear interpolation: the action on a
    normalized clock), then each feature's maximum, minimum and standard
    deviation over the segment, then ``T``: ``D * (n_points + 3) + 1`` values.
    A one-frame segment reads as constant.
    """
    n_points = int(n_points)
    if n_points < 2:
        raise ValidationError(f"segment_summary: n_points must be >= 2, got {n_points}")
    X = np.asarray(sample.segment, dtype=float)
    if X.ndim != 2 or len(X) == 0:
        raise ValidationError(f"segment_summary: {sample.label} in {sample.take_id} has an empty segment")
    t = np.linspace(0.0, len(X) - 1.0, n_points)
    resampled = np.stack([np.interp(t, np.arange(len(X)), X[:, d]) for d in range(X.shape[1])], axis=1)
    return np.concatenate([resampled.ravel(), X.max(axis=0), X.min(axis=0), X.std(axis=0), [float(len(X))]])


#: Classifiers of :func:`classifier_labels`.
CLASSIFIERS = ("forest", "logistic")


def classifier_labels(train: Sequence[ActionSample], test: Sequence[ActionSample], classifier: str = "forest",
                      n_points: int = 8, seed: int = 0) -> list[str]:
    """Each test sample's label as predicted by a classifier fitted on the train samples' summaries.

    ``"forest"``: a random forest of 300 trees (``random_state=seed``) on the
    raw :func:`segment_summary` values; ``"logistic"``: multinomial logistic
    regression (L2, C = 1) on standardized summaries. Needs scikit-learn
    (a core dependency).
    """
    if classifier not in CLASSIFIERS:
        raise ValidationError(f"classifier must be one of {CLASSIFIERS}, got {classifier!r}")
    if not train:
        raise ValidationError("classifier_labels: no train samples")
    labels = sorted({s.label for s in train})
    if not test:
        return []
    if len(labels) == 1:
        return [labels[0]] * len(test)
    try:
        from sklearn.ensemble import RandomForestClassifier
        from sklearn.linear_model import LogisticRegression
        from sklearn.pipeline import make_pipeline
        from sklearn.preprocessing import StandardScaler
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ImportError("classifier_labels needs scikit-learn: pip install scikit-learn") from exc
    Xtr = np.stack([segment_summary(s, n_points) for s in train])
    Xte = np.stack([segment_summary(s, n_points) for s in test])
    ytr = [s.label for s in train]
    if classifier == "forest":
        model = RandomForestClassifier(n_estimators=300, random_state=int(seed))
    else:
        model = make_pipeline(StandardScaler(), LogisticRegression(C=1.0, max_iter=5000))
    with warnings.catch_warnings():  # few actions per class is the point here, not a mistake
        warnings.filterwarnings("ignore", message="The number of unique classes", category=UserWarning)
        model.fit(Xtr, ytr)
    return [str(p) for p in model.predict(Xte)]


def ceiling_rates(true: Sequence[str], predicted: Sequence[str | None],
                  kind: Callable[[str], str] | None = None) -> dict:
    """``{"overall": {"rate", "n"}, "by_kind": {...}}``: the share of exact labels (type, side, extent)."""
    from .labels import parse_class

    if len(true) != len(predicted):
        raise ValidationError(f"{len(true)} true labels but {len(predicted)} predictions")
    hit = np.array([p is not None and parse_class(p) == parse_class(t) for t, p in zip(true, predicted)], dtype=bool)
    out = {"overall": {"rate": float(hit.mean()) if hit.size else None, "n": int(hit.size)}, "by_kind": {}}
    if kind is not None:
        kinds = np.array([kind(t) for t in true])
        for k in sorted(set(kinds)):
            m = kinds == k
            out["by_kind"][k] = {"rate": float(hit[m].mean()), "n": int(m.sum())}
    return out
