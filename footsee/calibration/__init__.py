"""Bayesian calibration of the pad simulator's plantar shape against real pressure statistics.

Scope: the posterior of a few plantar-shape parameters of
:mod:`footsee.synth.pad_model` given unit-free peak-pressure statistics of
real feet, by MCMC (emcee's affine-invariant ensemble sampler). One forward
model, one Gaussian likelihood, uniform priors, one sampler run.

**Question.** The simulator spreads each foot's load over a plantar shape
(:data:`~footsee.synth.pad_model.DEFAULT_PLANTAR_REGIONS`: heel, lateral
midfoot band, metatarsal heads, toes), chosen from anatomy and the literature,
not fitted. Which values of its free parameters are consistent with the
peak-pressure footprints of real barefoot walking, and do the defaults lie
inside that posterior?

**Parameters** θ (:data:`PARAMETERS`, defaults read from the simulator):
``heel_scale`` and ``forefoot_scale`` (the semi-axes of the heel bump and of
the metatarsal-head bumps relative to the defaults), ``midfoot_amplitude``
and ``midfoot_half_width`` (the lateral midfoot band: its relative peak and
its width, i.e. the footprint's arch). Region *amplitudes* of the heel and
the toes are not among them: under a rolling stance the heel carries the
load alone at loading response and the toes at toe-off, so their peaks
follow their areas, not their amplitudes relative to the other regions
(:func:`sensitivity` measures it).

**Forward model** S(θ) (:class:`ForwardModel`): one left foot rolls over a
plate through a canonical stance (:class:`StanceProfile`: heel rocker, foot
flat, heel rise, toe rocker; the vertical force and the centre-of-pressure
progression along the foot measured on the real F-Scan stances). Every stage
is the simulator's own function: the sole samples (:func:`foot_model`,
:func:`sole_samples`), soft contact (:func:`contact_weight`), the support
polygon (:func:`clip_to_hull`, shrunk by ``support_margin``; the toes extend
it only when nothing else is down, as in :func:`simulate_pad`), the load
spread over the plantar shape (:func:`plantar_shape`, :func:`tilt_to_cop`)
and area integration onto sensels (:func:`render_forces`). The plate's pitch
is the foot length over a whole number of samples (about 5.1 mm, like the
real sensors), so each sensel holds one sole sample of a flat foot: no
aliasing of the supersampling. The peak-pressure image (maximum over the
stance) goes through :func:`footprint_statistics`, the same function that
summarises the real footprints. What it leaves out: the mocap-driven COM
dynamics and two-foot load split of :func:`simulate_pad` (the stance is one
foot in single support with a prescribed COP path), sensor noise and the
8-bit levels (the statistics are ratios of continuous pressures).

**Statistics** (:data:`STAT_NAMES`, unit-free, on a peak-pressure image):
regional peaks along the footprint's principal axis (heel < 30 % of the
length, arch band 35-55 %, metatarsal heads 60-82.5 %, toes beyond) as
``heel_meta`` (heel / metatarsal-head peak) and ``midfoot_heel`` (arch band /
heel); ``area_ratio`` (contact area over length x width of the footprint)
and ``arch_index`` (the middle third's share of the toeless footprint area,
after Cavanagh & Rodgers 1987, J Biomech 20:547). Contact is a pressure above
5 % of the image's peak. ``toes_meta`` (toes / metatarsal heads) is computed
and reported but not fitted (:data:`EXTRA_STAT_NAMES`).

**Likelihood** (:func:`log_likelihood`): independent Gaussians,
``S_k(θ) ~ N(y_k, σ_k²)``, with ``y`` and ``σ`` from
``figures/calibration_stats.json`` (:func:`load_stats`, written by
``experiments/calibration_stats.py``): ``y`` the MUN104 template (mean peak
pressure of 104 barefoot subjects, Pataky et al. 2011), ``σ`` the
between-subject spread of barefoot feet and the step-to-step spread of one
subject's stances, added in quadrature (the JSON says which data gave them).
**Priors** (:func:`log_prior`): uniform boxes around the simulator's defaults
(:data:`PARAMETERS`, each range documented). **Sampler**
(:func:`run_mcmc`): :class:`emcee.EnsembleSampler` with a vectorised
log-posterior; diagnostics are the acceptance fractions and the integrated
autocorrelation times (:func:`emcee.autocorr.integrated_time`).

Modules: :mod:`.statistics` (the footprint statistics), :mod:`.parameters`
(θ and its prior box), :mod:`.forward` (the forward model S(θ)),
:mod:`.posterior` (observed statistics, likelihood, posterior), :mod:`.mcmc`
(the sampler run) and :mod:`.corner` (the corner plot).
"""

from __future__ import annotations

from .corner import corner_plot
from .forward import ForwardModel, StanceProfile, forward_model, sensitivity, simulate_statistics
from .mcmc import CalibrationResult, run_mcmc
from .parameters import DEFAULT_THETA, PARAMETER_NAMES, PARAMETERS, Parameter, plantar_regions_for
from .posterior import (DEFAULT_STATS_PATH, ObservedStatistics, load_stats, log_likelihood, log_posterior,
                        log_posterior_batch, log_prior)
from .statistics import (CONTACT_FRACTION, EXTRA_STAT_NAMES, FOOT_BANDS, STAT_DESCRIPTIONS, STAT_NAMES, FootprintAxis,
                         footprint_axis, footprint_statistics, statistics_vector)

__all__ = [
    "STAT_NAMES",
    "EXTRA_STAT_NAMES",
    "STAT_DESCRIPTIONS",
    "CONTACT_FRACTION",
    "FOOT_BANDS",
    "Parameter",
    "PARAMETERS",
    "PARAMETER_NAMES",
    "DEFAULT_THETA",
    "FootprintAxis",
    "footprint_axis",
    "footprint_statistics",
    "statistics_vector",
    "plantar_regions_for",
    "StanceProfile",
    "ForwardModel",
    "forward_model",
    "simulate_statistics",
    "sensitivity",
    "ObservedStatistics",
    "load_stats",
    "DEFAULT_STATS_PATH",
    "log_prior",
    "log_likelihood",
    "log_posterior",
    "log_posterior_batch",
    "CalibrationResult",
    "run_mcmc",
    "corner_plot",
]

