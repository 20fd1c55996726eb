"""Eq. 1, quiet standing and the activity score (§5).

``d(x, y)`` of eq. 1 is the squared Mahalanobis distance with the diagonal
covariance of all database features (:func:`database_variance`). Quiet
standing is ``N(mu, sigma^2)`` of the frames of the QUIET segments
(:func:`quiet_model`); the activity ``s_i`` of frame ``i`` is its distance to
``mu`` under the quiet variances (:func:`activity_score`); above the threshold
(:func:`activity_threshold`) something happens.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.stats import chi2

from ..errors import ValidationError
from ..matchers import inverse_variance
from .params import ActivityParams, RecognitionParams
from .takes import LabelledFeatures

__all__ = ["QuietModel", "mahalanobis_sq", "database_variance", "activity_threshold", "quiet_model",
           "activity_score"]


@dataclass(frozen=True, eq=False)
class QuietModel:
    """Quiet standing as N(mean, diag(variance)); ``threshold`` on the activity score (§5)."""

    mean: np.ndarray
    variance: np.ndarray
    threshold: float
    dof: int


def _activity_params(params: RecognitionParams | ActivityParams) -> ActivityParams:
    return params.activity if isinstance(params, RecognitionParams) else params


def mahalanobis_sq(x, y, variance) -> np.ndarray:
    """Squared Mahalanobis distance with a diagonal covariance (eq. 1).

    ``d(x, y) = sum_k (x_k - y_k)^2 / variance_k``, broadcast over leading
    axes; dimensions of zero variance are ignored (contribute 0).

    >>> float(mahalanobis_sq([1.0, 2.0], [0.0, 0.0], [1.0, 4.0]))
    2.0
    """
    inv = inverse_variance(np.asarray(variance, dtype=float))
    diff = np.asarray(x, dtype=float) - np.asarray(y, dtype=float)
    return np.einsum("...d,...d,d->...", diff, diff, inv)


def _all_frames(database: Sequence[LabelledFeatures]) -> np.ndarray:
    if len(database) == 0:
        raise ValidationError("the database holds no takes")
    dims = {t.features.shape[1] for t in database}
    if len(dims) != 1:
        raise ValidationError(f"database takes have different feature dimensions: {sorted(dims)}")
    return np.concatenate([t.features for t in database], axis=0)


def database_variance(database: Sequence[LabelledFeatures], min_variance: float = 0.0) -> np.ndarray:
    """Per-dimension variance over all frames of all takes (the covariance of eq. 1).

    Dimensions whose variance is ``<= min_variance`` are set to 0, which
    :func:`mahalanobis_sq` treats as "ignore".
    """
    x = _all_frames(database)
    var = x.var(axis=0)
    var[var <= min_variance] = 0.0
    return var


def activity_threshold(params: RecognitionParams | ActivityParams, dof: int) -> float:
    """``activity_threshold`` or the ``activity_quantile`` of chi-square(dof) (§5).

    >>> round(activity_threshold(ActivityParams(), 10), 2)
    29.59
    """
    p = _activity_params(params)
    if p.activity_threshold is not None:
        return float(p.activity_threshold)
    return float(chi2.ppf(p.activity_quantile, max(int(dof), 1)))


def quiet_model(database: Sequence[LabelledFeatures], variance: np.ndarray | None = None,
                params: RecognitionParams | ActivityParams = ActivityParams()) -> QuietModel:
    """Quiet standing as N(mu, sigma^2) from the frames of all QUIET segments (§5).

    ``variance`` is the database variance (computed when omitted); the quiet
    variance is floored at ``quiet_variance_floor * variance`` and is 0
    exactly where the database variance is 0 (ignored dimension).
    """
    p = _activity_params(params)
    if variance is None:
        variance = database_variance(database, p.min_variance)
    rows = []
    for t in database:
        for s in t.segments:
            if s.is_quiet:
                a, b = t.pad_range(s)
                rows.append(t.features[a:b])
    if not rows:
        raise ValidationError("the database has no QUIET segment: the quiet-standing model needs some")
    q = np.concatenate(rows, axis=0)
    mu = q.mean(axis=0)
    var = np.maximum(q.var(axis=0), p.quiet_variance_floor * variance)
    var[variance == 0] = 0.0
    if np.any(var[variance > 0] <= 0):
        raise ValidationError("quiet-standing variance is 0 in a used dimension; set quiet_variance_floor > 0")
    dof = int(np.count_nonzero(var))
    return QuietModel(mu, var, activity_threshold(p, dof), dof)


def activity_score(x, quiet: QuietModel) -> np.ndarray:
    """Activity ``s_i``: squared Mahalanobis distance of frame(s) ``x`` to the quiet mean (§5)."""
    return mahalanobis_sq(x, quiet.mean, quiet.variance)
