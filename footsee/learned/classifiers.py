"""Window summaries and the candidate classifiers of the learned label stage (beyond the paper).

A padded growing window (:mod:`footsee.learned.samples`) becomes one vector
(:func:`summarize`):

* ``"frames"`` -- the padded window itself, frame by frame, and ``m``: the
  action on the pad's clock, as eq. 2 compares windows;
* ``"stats"`` -- the frames seen so far (``l + m + k + 1``) resampled at
  ``n_points`` evenly spaced instants (the action on a normalized clock), each
  feature's maximum, minimum, mean and standard deviation over them, and ``m``
  (the summary of :func:`footsee.ceiling.segment_summary`, for a window);
* ``"both"`` -- the two side by side.

Candidates (:data:`CLASSIFIERS`; scikit-learn unless noted): ``forest``
(random forest), ``extra`` (extremely randomized trees), ``hgb`` (histogram
gradient boosting), ``logistic`` (multinomial logistic regression on
standardized summaries), ``ridge`` (ridge classifier on standardized
summaries, scores through a softmax) and ``minirocket`` (aeon's MiniRocket
random convolutional kernels on the padded window, then logistic regression;
the ``summary`` is ignored). :func:`fit_classifier` returns a
:class:`WindowClassifier`, read only once fitted.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ValidationError
from .samples import WindowSamples, WindowSpec

__all__ = ["SUMMARIES", "CLASSIFIERS", "summarize", "make_estimator", "WindowClassifier", "fit_classifier"]

SUMMARIES = ("frames", "stats", "both")
CLASSIFIERS = ("forest", "extra", "hgb", "logistic", "ridge", "minirocket")


def _stats(X: np.ndarray, m: np.ndarray, spec: WindowSpec, n_points: int) -> np.ndarray:
    n, _, d = X.shape
    out = np.empty((n, d * (n_points + 4)))
    for length in np.unique(spec.length(0) + m):
        rows = np.flatnonzero(spec.length(0) + m == length)
        W = X[rows, :length]  # (r, L, D)
        t = np.linspace(0.0, length - 1.0, n_points)
        i0 = np.floor(t).astype(int)
        i1 = np.minimum(i0 + 1, length - 1)
        f = (t - i0)[None, :, None]
        res = W[:, i0] * (1.0 - f) + W[:, i1] * f
        out[rows] = np.concatenate([res.reshape(len(rows), -1), W.max(axis=1), W.min(axis=1), W.mean(axis=1),
                                    W.std(axis=1)], axis=1)
    return out


def summarize(X, m, spec: WindowSpec, summary: str = "frames", n_points: int = 8) -> np.ndarray:
    """Fixed-length vectors ``(n, F)`` of padded growing windows ``X`` (n, max_length, D) (module docstring).

    >>> spec = WindowSpec(1, 1, 1)
    >>> summarize(np.ones((2, 4, 3)), [0, 1], spec, "frames").shape
    (2, 13)
    """
    X = np.asarray(X, dtype=float)
    m = np.asarray(m, dtype=int).reshape(-1)
    if X.ndim != 3 or X.shape[1] != spec.max_length or X.shape[0] != m.size:
        raise ValidationError(f"summarize: windows must be (n, {spec.max_length}, D) with one m each, got {X.shape}")
    if summary not in SUMMARIES:
        raise ValidationError(f"summary must be one of {SUMMARIES}, got {summary!r}")
    parts = []
    if summary in ("frames", "both"):
        parts.append(X.reshape(X.shape[0], -1))
    if summary in ("stats", "both"):
        parts.append(_stats(X, m, spec, int(n_points)))
    parts.append(m[:, None].astype(float))
    return np.concatenate(parts, axis=1)


class _Softmax:
    """A linear classifier's decision scores as probabilities (for the ridge classifier)."""

    def __init__(self, est):
        self.est = est

    def fit(self, X, y):
        self.est.fit(X, y)
        self.classes_ = self.est.classes_
        return self

    def predict_proba(self, X):
        s = np.atleast_2d(self.est.decision_function(X))
        if s.shape[1] == 1:  # two classes: one score
            s = np.hstack([-s, s])
        s = (s - s.max(axis=1, keepdims=True)) * 10.0
        e = np.exp(s)
        return e / e.sum(axis=1, keepdims=True)


class _MiniRocket:
    """aeon's MiniRocket kernels on the padded window (channels = features), then logistic regression."""

    def __init__(self, seed: int, n_kernels: int = 2000):
        self.seed, self.n_kernels = seed, n_kernels

    def _transform(self, X):
        return np.asarray(self.rocket.transform(np.ascontiguousarray(X.transpose(0, 2, 1))))

    def fit(self, X, y):
        try:
            from aeon.transformations.collection.convolution_based import MiniRocket
        except ImportError as exc:  # pragma: no cover - depends on the installation
            raise ImportError("the minirocket candidate needs aeon: pip install 'footsee[experiments]'") from exc
        from sklearn.linear_model import LogisticRegression
        from sklearn.pipeline import make_pipeline
        from sklearn.preprocessing import StandardScaler

        self.rocket = MiniRocket(n_kernels=self.n_kernels, random_state=self.seed)
        self.rocket.fit(np.ascontiguousarray(X.transpose(0, 2, 1)))
        self.head = make_pipeline(StandardScaler(), LogisticRegression(C=0.1, max_iter=2000))
        self.head.fit(self._transform(X), y)
        self.classes_ = self.head.classes_
        return self

    def predict_proba(self, X):
        return self.head.predict_proba(self._transform(X))


def make_estimator(name: str, seed: int = 0, n_trees: int = 100) -> Any:
    """An unfitted candidate by name (:data:`CLASSIFIERS`)."""
    from sklearn.ensemble import ExtraTreesClassifier, HistGradientBoostingClassifier, RandomForestClassifier
    from sklearn.linear_model import LogisticRegression, RidgeClassifier
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    if name == "forest":
        return RandomForestClassifier(n_estimators=n_trees, max_features="sqrt", random_state=seed)
    if name == "extra":
        return ExtraTreesClassifier(n_estimators=n_trees, max_features="sqrt", random_state=seed)
    if name == "hgb":
        return HistGradientBoostingClassifier(max_iter=60, learning_rate=0.15, max_leaf_nodes=15,
                                              early_stopping=False, random_state=seed)
    if name == "logistic":
        return make_pipeline(StandardScaler(), LogisticRegression(C=0.1, max_iter=3000))
    if name == "ridge":
        return _Softmax(make_pipeline(StandardScaler(), RidgeClassifier(alpha=10.0)))
    if name == "minirocket":
        return _MiniRocket(seed)
    raise ValidationError(f"classifier must be one of {CLASSIFIERS}, got {name!r}")


@dataclass(frozen=True, eq=False)
class WindowClassifier:
    """A fitted classifier of growing windows: ``proba(X, m)`` over ``classes``."""

    name: str
    summary: str
    spec: WindowSpec
    estimator: Any
    classes: tuple[str, ...]

    def features(self, X, m) -> np.ndarray:
        return summarize(X, m, self.spec, self.summary)

    def proba(self, X, m) -> np.ndarray:
        """``(n, len(classes))`` class probabilities of padded windows ``X`` decided ``m`` frames after the trigger."""
        X = np.asarray(X, dtype=float)
        if self.name == "minirocket":
            return np.asarray(self.estimator.predict_proba(X))
        return np.asarray(self.estimator.predict_proba(self.features(X, m)))

    def predict(self, X, m) -> list[str]:
        p = self.proba(X, m)
        return [self.classes[j] for j in np.argmax(p, axis=1)]


def fit_classifier(samples: WindowSamples, name: str = "forest", summary: str = "frames", seed: int = 0,
                   sample_weight=None, **kw) -> WindowClassifier:
    """Fit candidate ``name`` on the samples' summaries (``minirocket``: on the windows)."""
    if len(samples) == 0:
        raise ValidationError("fit_classifier: no samples")
    if summary not in SUMMARIES:
        raise ValidationError(f"summary must be one of {SUMMARIES}, got {summary!r}")
    y = np.asarray(samples.labels, dtype=str)
    est = make_estimator(name, seed, **kw)
    Xf = samples.X if name == "minirocket" else summarize(samples.X, samples.m, samples.spec, summary)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=UserWarning)
        if sample_weight is not None and name not in ("minirocket", "ridge"):
            last = est.steps[-1][0] + "__sample_weight" if hasattr(est, "steps") else "sample_weight"
            est.fit(Xf, y, **{last: np.asarray(sample_weight, float)})
        else:
            est.fit(Xf, y)
    return WindowClassifier(name, summary, samples.spec, est, tuple(str(c) for c in est.classes_))
