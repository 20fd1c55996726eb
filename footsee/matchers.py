"""Interchangeable window matchers for the onset search (§5, eq. 2).

The recognizer compares the user's feature window ``X_i = (x_{i-l} ... x_{i+k})``
with a set of database windows (the onset templates and the quiet-standing
pseudo-template) and takes the nearest. How "nearest" is measured is a
matcher, one small class per algorithm on the :class:`Matcher` base:

* :class:`HatMahalanobisMatcher` -- the paper's ``D = sum_j w_j d(x_{i+j}, x'_{i'+j})``
  (eq. 2) with the diagonal Mahalanobis ``d`` of eq. 1 and hat weights ``w``
  (the default);
* :class:`DTWMatcher` -- dynamic time warping nearest neighbour
  (``dtaidistance.dtw_ndim``) on the Mahalanobis-whitened windows;
* :class:`SingleFrameMatcher` -- nearest neighbour on the current frame
  (``j = 0``) only: the baseline without any temporal context.

Use::

    m = HatMahalanobisMatcher(variance=var, weights=w).fit(templates)  # (N, L, D)
    index, distance = m.match(window)                                  # (L, D)

A matcher is configured (metric) at construction or with :meth:`Matcher.bind`,
fitted once with :meth:`Matcher.fit`, then read only: :meth:`distances` and
:meth:`match` never change it, so one fitted matcher can be shared by any
number of recognizer states.
"""

from __future__ import annotations

import copy
from abc import ABC, abstractmethod

import numpy as np

from .errors import ValidationError

__all__ = [
    "Matcher",
    "HatMahalanobisMatcher",
    "DTWMatcher",
    "SingleFrameMatcher",
    "MATCHERS",
    "make_matcher",
    "inverse_variance",
]


def inverse_variance(variance: np.ndarray) -> np.ndarray:
    """``1 / variance`` per dimension, 0 where the variance is 0 (eq. 1 guard).

    A feature dimension that never varies carries no information; it is
    ignored instead of being divided by zero.
    """
    v = np.asarray(variance, dtype=float)
    if v.ndim != 1 or np.any(~np.isfinite(v)) or np.any(v < 0):
        raise ValidationError(f"variance must be a finite non-negative 1-D array, got {v!r}")
    out = np.zeros_like(v)
    pos = v > 0
    out[pos] = 1.0 / v[pos]
    return out


class Matcher(ABC):
    """Nearest-window search over a fixed set of templates.

    Parameters
    ----------
    variance : (D,) array, optional
        Diagonal covariance of eq. 1 (0 = ignored dimension); default ones.
    weights : (L,) array, optional
        Per-frame weights (the hat of eq. 2); default uniform ``1/L``.
    center : int, optional
        Index of the current frame ``j = 0`` inside a window (``l``); default
        the middle frame.
    """

    name = "base"

    def __init__(self, variance=None, weights=None, center: int | None = None):
        self.variance = None if variance is None else np.asarray(variance, dtype=float)
        self.weights = None if weights is None else np.asarray(weights, dtype=float)
        self.center = center
        self._templates: np.ndarray | None = None

    # -- configuration -------------------------------------------------------------
    def bind(self, variance=None, weights=None, center: int | None = None) -> "Matcher":
        """A new, unfitted copy of this matcher using the given metric.

        The recognizer calls this with the database covariance, the hat weights
        and ``l``, so a user passes an unconfigured matcher (``DTWMatcher(window=2)``).
        """
        new = copy.copy(self)
        new.variance = None if variance is None else np.asarray(variance, dtype=float)
        new.weights = None if weights is None else np.asarray(weights, dtype=float)
        new.center = center
        new._templates = None
        return new

    def fit(self, templates) -> "Matcher":
        """Store the templates ``(N, L, D)``; returns ``self``."""
        t = np.asarray(templates, dtype=float)
        if t.ndim != 3 or t.shape[0] == 0 or t.shape[1] == 0 or t.shape[2] == 0:
            raise ValidationError(f"{self.name} matcher: templates must have shape (N, L, D) with N, L, D > 0, got {t.shape}")
        if not np.all(np.isfinite(t)):
            raise ValidationError(f"{self.name} matcher: templates contain NaN or inf")
        n, L, D = t.shape
        if self.variance is None:
            self.variance = np.ones(D)
        if self.variance.shape != (D,):
            raise ValidationError(f"{self.name} matcher: variance has shape {self.variance.shape}, templates have D={D}")
        if self.weights is None:
            self.weights = np.full(L, 1.0 / L)
        if self.weights.shape != (L,):
            raise ValidationError(f"{self.name} matcher: weights have shape {self.weights.shape}, templates have L={L}")
        if self.center is None:
            self.center = L // 2
        if not 0 <= self.center < L:
            raise ValidationError(f"{self.name} matcher: center {self.center} outside a window of {L} frames")
        self._inv = inverse_variance(self.variance)
        self._templates = t
        self._prepare(t)
        return self

    # -- queries --------------------------------------------------------------------
    @property
    def n_templates(self) -> int:
        return 0 if self._templates is None else self._templates.shape[0]

    @property
    def templates(self) -> np.ndarray:
        self._check_fitted()
        return self._templates

    def distances(self, window) -> np.ndarray:
        """Distance of ``window`` (L, D) to every template, shape (N,)."""
        self._check_fitted()
        w = np.asarray(window, dtype=float)
        if w.shape != self._templates.shape[1:]:
            raise ValidationError(f"{self.name} matcher: window has shape {w.shape}, templates {self._templates.shape[1:]}")
        return self._distances(w)

    def match(self, window) -> tuple[int, float]:
        """Index and distance of the nearest template (first one on ties)."""
        d = self.distances(window)
        idx = int(np.argmin(d))
        return idx, float(d[idx])

    # -- to implement -----------------------------------------------------------------
    def _prepare(self, templates: np.ndarray) -> None:
        """Precompute from the fitted templates (optional)."""

    @abstractmethod
    def _distances(self, window: np.ndarray) -> np.ndarray:
        ...

    def _check_fitted(self) -> None:
        if self._templates is None:
            raise ValidationError(f"{self.name} matcher is not fitted; call fit(templates) first")

    def __repr__(self) -> str:
        return f"{type(self).__name__}(n_templates={self.n_templates})"


class HatMahalanobisMatcher(Matcher):
    """The paper's window distance, eq. 2 (§5).

    ``D(X, X') = sum_j w_j (x_j - x'_j)^T diag(variance)^-1 (x_j - x'_j)``; with
    the hat weights of :func:`footsee.recognition.hat_weights` this is FootSee's
    onset matcher. Vectorized over all templates (whitened once at fit time).
    """

    name = "hat"

    def _prepare(self, templates: np.ndarray) -> None:
        self._scale = np.sqrt(self._inv)
        self._white = templates * self._scale

    def _distances(self, window: np.ndarray) -> np.ndarray:
        diff = self._white - window * self._scale          # (N, L, D)
        per_frame = np.einsum("nld,nld->nl", diff, diff)   # eq. 1 per frame
        return per_frame @ self.weights                    # eq. 2


class SingleFrameMatcher(Matcher):
    """Nearest neighbour on the current frame only: ``d(x_i, x'_{i'})`` (eq. 1).

    The baseline without temporal context: the window's frame ``j = 0``
    (index ``center`` = ``l``) is compared, the rest of the window is ignored.
    """

    name = "frame"

    def _prepare(self, templates: np.ndarray) -> None:
        self._scale = np.sqrt(self._inv)
        self._white = templates[:, self.center, :] * self._scale

    def _distances(self, window: np.ndarray) -> np.ndarray:
        diff = self._white - window[self.center] * self._scale
        return np.einsum("nd,nd->n", diff, diff)


class DTWMatcher(Matcher):
    """Dynamic-time-warping nearest neighbour on whitened windows.

    Each window is whitened per dimension by ``1/sqrt(variance)`` (so the
    squared Euclidean inner distance of ``dtaidistance.dtw_ndim`` is eq. 1's
    ``d``); the returned distance is the *squared* DTW distance, i.e. the sum of
    ``d`` along the optimal warping path (0 for an exact copy). The hat weights
    are not used: DTW aligns the frames itself.

    Parameters
    ----------
    window : int, optional
        Sakoe-Chiba band half-width in frames (``None``: unconstrained).
    """

    name = "dtw"

    def __init__(self, variance=None, weights=None, center: int | None = None, window: int | None = None):
        super().__init__(variance, weights, center)
        if window is not None and int(window) < 1:
            raise ValidationError(f"DTW window must be >= 1 or None, got {window}")
        self.window = None if window is None else int(window)

    def _prepare(self, templates: np.ndarray) -> None:
        from dtaidistance import dtw_ndim  # imported here: only this matcher needs it

        self._matrix = dtw_ndim.distance_matrix_fast
        self._scale = np.sqrt(self._inv)
        self._white = [np.ascontiguousarray(t * self._scale) for t in templates]

    def _distances(self, window: np.ndarray) -> np.ndarray:
        w = np.ascontiguousarray(window * self._scale)
        n = len(self._white)
        # One block of dtaidistance's distance matrix: every template (rows) against the window (the
        # last column), in C; single-threaded, as a query is small (threads cost more than they save).
        d = np.asarray(self._matrix(self._white + [w], window=self.window, block=((0, n), (n, n + 1)),
                                    compact=True, parallel=False))
        return d * d


MATCHERS = {
    "hat": HatMahalanobisMatcher,
    "dtw": DTWMatcher,
    "frame": SingleFrameMatcher,
}


def make_matcher(name: str, **options) -> Matcher:
    """An unconfigured matcher by name (``"hat"``, ``"dtw"``, ``"frame"``)."""
    try:
        cls = MATCHERS[name]
    except KeyError:
        raise ValidationError(f"unknown matcher {name!r}; choose one of {sorted(MATCHERS)}") from None
    return cls(**options)
