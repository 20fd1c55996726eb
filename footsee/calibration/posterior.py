"""Observed statistics and the posterior: uniform prior, Gaussian likelihood."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import FormatError, ValidationError
from ..paths import PROJECT_ROOT
from .forward import ForwardModel, forward_model, simulate_statistics
from .parameters import LOG_PRIOR_DENSITY, PARAMETERS, PRIOR_HIGH, PRIOR_LOW
from .statistics import STAT_NAMES

__all__ = ["DEFAULT_STATS_PATH", "ObservedStatistics", "load_stats", "log_prior", "log_likelihood",
           "log_posterior", "log_posterior_batch", "in_prior"]

#: Where ``experiments/calibration_stats.py`` writes the real statistics.
DEFAULT_STATS_PATH = PROJECT_ROOT / "figures" / "calibration_stats.json"


@dataclass(frozen=True)
class ObservedStatistics:
    """Observed statistics ``y`` with their observation errors ``σ`` (:data:`STAT_NAMES` order)."""

    values: np.ndarray
    sigma: np.ndarray
    names: tuple = STAT_NAMES
    source: str = ""

    def __post_init__(self) -> None:
        v = np.asarray(self.values, dtype=float)
        s = np.asarray(self.sigma, dtype=float)
        if tuple(self.names) != STAT_NAMES:
            raise ValidationError(f"ObservedStatistics: names must be {STAT_NAMES}, got {tuple(self.names)}")
        if v.shape != (len(STAT_NAMES),) or s.shape != v.shape:
            raise ValidationError(f"ObservedStatistics: values and sigma must be ({len(STAT_NAMES)},), "
                                  f"got {v.shape} and {s.shape}")
        if not (np.all(np.isfinite(v)) and np.all(np.isfinite(s)) and np.all(s > 0)):
            raise ValidationError("ObservedStatistics: values must be finite and sigma finite and positive")
        object.__setattr__(self, "values", v)
        object.__setattr__(self, "sigma", s)
        object.__setattr__(self, "names", tuple(self.names))

    def as_dict(self) -> dict:
        return {n: (float(v), float(s)) for n, v, s in zip(self.names, self.values, self.sigma)}


def load_stats(path=None) -> ObservedStatistics:
    """The calibration target from ``figures/calibration_stats.json`` (or ``path``).

    Reads ``target.values`` and ``target.sigma`` (dicts by statistic name).

    Raises
    ------
    FormatError
        The file is not JSON or lacks a statistic.
    """
    path = Path(path) if path is not None else DEFAULT_STATS_PATH
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as e:
        raise FormatError(path, e.lineno, f"not valid JSON: {e.msg}") from None
    try:
        tgt = doc["target"]
        values = [float(tgt["values"][k]) for k in STAT_NAMES]
        sigma = [float(tgt["sigma"][k]) for k in STAT_NAMES]
    except (KeyError, TypeError, ValueError) as e:
        raise FormatError(path, None, f"target.values / target.sigma must give every statistic of "
                                      f"{STAT_NAMES}: {e!r}") from None
    return ObservedStatistics(np.array(values), np.array(sigma), STAT_NAMES, source=str(tgt.get("source", path.name)))


def in_prior(thetas: np.ndarray) -> np.ndarray:
    return np.all((thetas >= PRIOR_LOW) & (thetas <= PRIOR_HIGH) & np.isfinite(thetas), axis=-1)


def log_prior(theta) -> float:
    """Uniform on the box of :data:`PARAMETERS` (normalised); ``-inf`` outside."""
    th = np.asarray(theta, dtype=float)
    if th.shape != (len(PARAMETERS),):
        raise ValidationError(f"log_prior: θ must have {len(PARAMETERS)} values, got shape {th.shape}")
    return LOG_PRIOR_DENSITY if bool(in_prior(th)) else -np.inf


def _gauss(S: np.ndarray, stats: ObservedStatistics) -> np.ndarray:
    r = (S - stats.values) / stats.sigma
    ll = -0.5 * np.sum(r * r, axis=-1) - np.sum(np.log(stats.sigma)) - 0.5 * len(STAT_NAMES) * math.log(2 * math.pi)
    return np.where(np.all(np.isfinite(S), axis=-1), ll, -np.inf)


def log_likelihood(theta, stats: ObservedStatistics, model: ForwardModel | None = None) -> float:
    """Gaussian log-likelihood ``sum_k log N(y_k | S_k(θ), σ_k²)``; ``-inf`` if S(θ) is undefined."""
    S = simulate_statistics(theta, model)
    return float(_gauss(S, stats))


def log_posterior(theta, stats: ObservedStatistics, model: ForwardModel | None = None) -> float:
    """``log_prior(θ) + log_likelihood(θ)`` (unnormalised); ``-inf`` outside the prior box."""
    lp = log_prior(theta)
    if not np.isfinite(lp):
        return -np.inf
    return lp + log_likelihood(theta, stats, model)


def log_posterior_batch(thetas, stats: ObservedStatistics, model: ForwardModel | None = None) -> np.ndarray:
    """:func:`log_posterior` for ``(B, n_params)`` θ at once (emcee's ``vectorize=True``)."""
    model = model or forward_model()
    th = np.atleast_2d(np.asarray(thetas, dtype=float))
    out = np.full(th.shape[0], -np.inf)
    ok = in_prior(th)
    if ok.any():
        out[ok] = LOG_PRIOR_DENSITY + _gauss(model.statistics(th[ok]), stats)
    return out
