"""The sampler run: emcee's affine-invariant ensemble over the posterior, with its diagnostics."""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from ..errors import ValidationError
from .forward import ForwardModel, forward_model
from .parameters import DEFAULT_THETA, PARAMETER_NAMES, PARAMETERS, PRIOR_HIGH, PRIOR_LOW
from .posterior import ObservedStatistics, log_posterior_batch

__all__ = ["CalibrationResult", "run_mcmc"]


@dataclass(frozen=True, eq=False)
class CalibrationResult:
    """An MCMC run and its diagnostics.

    Attributes
    ----------
    chain
        ``(nsteps, nwalkers, n_params)`` every position of every walker.
    log_prob
        ``(nsteps, nwalkers)`` their log-posteriors.
    acceptance_fraction
        ``(nwalkers,)`` share of accepted proposals per walker (0.2-0.5 is healthy).
    autocorr_time
        ``(n_params,)`` integrated autocorrelation time (steps) of the post-burn chain.
    autocorr_reliable
        False when the chain is shorter than ``50 τ`` (emcee's criterion) and
        the estimate came from the ``quiet=True`` fallback.
    burn
        Steps discarded at the start of every walker.
    names, defaults
        Parameter names and the simulator's defaults.
    seed
        The seed of the run.
    """

    chain: np.ndarray
    log_prob: np.ndarray
    acceptance_fraction: np.ndarray
    autocorr_time: np.ndarray
    autocorr_reliable: bool
    burn: int
    names: tuple = PARAMETER_NAMES
    defaults: np.ndarray = field(default_factory=lambda: DEFAULT_THETA.copy())
    seed: int = 0

    @property
    def samples(self) -> np.ndarray:
        """``(n, n_params)`` post-burn samples of all walkers."""
        return self.chain[self.burn:].reshape(-1, self.chain.shape[-1])

    @property
    def median(self) -> np.ndarray:
        return np.median(self.samples, axis=0)

    def interval(self, level: float = 0.68) -> tuple[np.ndarray, np.ndarray]:
        """Central credible interval ``(low, high)`` per parameter (default 68 %)."""
        if not (0 < level < 1):
            raise ValidationError(f"interval: level must be in (0, 1), got {level}")
        q = 50.0 * (1.0 - level), 50.0 * (1.0 + level)
        lo, hi = np.percentile(self.samples, q, axis=0)
        return lo, hi

    @property
    def n_effective(self) -> np.ndarray:
        """Effective sample size per parameter: post-burn samples / τ."""
        n = (self.chain.shape[0] - self.burn) * self.chain.shape[1]
        return n / np.maximum(self.autocorr_time, 1.0)

    def summary(self) -> list[dict]:
        """One row per parameter: default, median, 68 % and 95 % intervals, τ, and where the default falls."""
        lo, hi = self.interval(0.68)
        lo95, hi95 = self.interval(0.95)
        rows = []
        for j, n in enumerate(self.names):
            d = float(self.defaults[j])
            rows.append({
                "parameter": n, "default": d, "median": float(self.median[j]),
                "low68": float(lo[j]), "high68": float(hi[j]), "low95": float(lo95[j]), "high95": float(hi95[j]),
                "tau": float(self.autocorr_time[j]),
                "default_quantile": float(np.mean(self.samples[:, j] < d)),
            })
        return rows


def run_mcmc(stats: ObservedStatistics, nwalkers: int = 24, nsteps: int = 400, seed: int = 0,
             model: ForwardModel | None = None, burn: int | None = None, initial=None) -> CalibrationResult:
    """Sample the posterior of θ with :class:`emcee.EnsembleSampler` (stretch move).

    Parameters
    ----------
    stats
        The observed statistics and their errors.
    nwalkers, nsteps
        Ensemble size (at least twice the number of parameters) and steps per walker.
    seed
        Seeds the walkers' start and the sampler's proposals: the run is
        reproducible.
    model
        The forward model (default :func:`forward_model`).
    burn
        Steps discarded before the diagnostics and the posterior summaries;
        default a third of ``nsteps``.
    initial
        ``(nwalkers, n_params)`` start; default: uniform draws from the prior box
        (the sampler has to find the posterior by itself).

    Returns
    -------
    CalibrationResult
        The autocorrelation time is :func:`emcee.autocorr.integrated_time` of
        the post-burn chain; if the chain is shorter than 50 τ it is the
        ``quiet=True`` estimate and ``autocorr_reliable`` is False.
    """
    import emcee

    model = model or forward_model()
    ndim = len(PARAMETERS)
    if int(nwalkers) < 2 * ndim:
        raise ValidationError(f"run_mcmc: need at least {2 * ndim} walkers, got {nwalkers}")
    if int(nsteps) < 2:
        raise ValidationError(f"run_mcmc: need at least 2 steps, got {nsteps}")
    nwalkers, nsteps = int(nwalkers), int(nsteps)
    burn = nsteps // 3 if burn is None else int(burn)
    if not (0 <= burn < nsteps):
        raise ValidationError(f"run_mcmc: burn must be in [0, nsteps), got {burn}")
    rng = np.random.default_rng(seed)
    if initial is None:
        p0 = PRIOR_LOW + (PRIOR_HIGH - PRIOR_LOW) * rng.random((nwalkers, ndim))
        lp = log_posterior_batch(p0, stats, model)
        # walkers must start where the posterior is defined
        for _ in range(20):
            bad = ~np.isfinite(lp)
            if not bad.any():
                break
            p0[bad] = PRIOR_LOW + (PRIOR_HIGH - PRIOR_LOW) * rng.random((int(bad.sum()), ndim))
            lp[bad] = log_posterior_batch(p0[bad], stats, model)
    else:
        p0 = np.array(initial, dtype=float)
        if p0.shape != (nwalkers, ndim):
            raise ValidationError(f"run_mcmc: initial must be ({nwalkers}, {ndim}), got {p0.shape}")
    sampler = emcee.EnsembleSampler(nwalkers, ndim, log_posterior_batch, args=(stats, model), vectorize=True)
    sampler.random_state = np.random.RandomState(int(rng.integers(2**31 - 1))).get_state()
    sampler.run_mcmc(p0, nsteps, progress=False)
    chain = sampler.get_chain()
    post = chain[burn:]
    try:
        tau = emcee.autocorr.integrated_time(post, quiet=False)
        reliable = True
    except emcee.autocorr.AutocorrError:
        # the quiet estimate logs a warning; autocorr_reliable carries it instead
        log = logging.getLogger("emcee.autocorr")
        level = log.level
        log.setLevel(logging.ERROR)
        try:
            tau = emcee.autocorr.integrated_time(post, quiet=True)
        finally:
            log.setLevel(level)
        reliable = False
    return CalibrationResult(chain=chain, log_prob=sampler.get_log_prob(),
                             acceptance_fraction=np.asarray(sampler.acceptance_fraction, dtype=float),
                             autocorr_time=np.asarray(tau, dtype=float), autocorr_reliable=reliable, burn=burn,
                             seed=int(seed))
