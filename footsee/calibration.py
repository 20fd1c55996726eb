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
"""

from __future__ import annotations

import json
import logging
import math
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

from .errors import FormatError, ValidationError
from .paths import PROJECT_ROOT
from .pressure import PadSpec
from .synth.pad_model import (
    DEFAULT_PLANTAR_REGIONS,
    PadModelParams,
    PlantarRegion,
    clip_to_hull,
    contact_weight,
    foot_model,
    plantar_shape,
    render_forces,
    sole_samples,
    tilt_to_cop,
)
from .synth.subject import subject_skeleton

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


# ---------------------------------------------------------------------------
# Summary statistics of a peak-pressure footprint
# ---------------------------------------------------------------------------

#: The statistics, in the order of every statistics vector.
STAT_NAMES = ("heel_meta", "midfoot_heel", "area_ratio", "arch_index")
#: Computed and reported, not fitted: the toes' peak forms in the last few per cent of
#: stance, where the toes alone carry the load, so it follows the stance's late kinematics
#: (when the ball lifts) far more than the plantar shape (:class:`StanceProfile`).
EXTRA_STAT_NAMES = ("toes_meta",)

STAT_DESCRIPTIONS = {
    "heel_meta": "peak pressure of the heel (< 30 % of the footprint length from the heel) "
                 "over that of the metatarsal heads (60-82.5 %)",
    "midfoot_heel": "peak pressure of the arch band (35-55 %) over the heel's",
    "toes_meta": "peak pressure of the toes (>= 82.5 %) over the metatarsal heads'",
    "area_ratio": "contact area over footprint length x width (extents along and across the principal axis)",
    "arch_index": "contact area of the middle third of the toeless footprint (< 82.5 %) over the "
                  "toeless area (Cavanagh & Rodgers 1987)",
}

#: A sensel is in contact when its peak pressure exceeds this fraction of the image's peak
#: (unit-free; also above F-Scan's ~18 kPa noise floor for its ~400 kPa peaks).
CONTACT_FRACTION = 0.05

#: Bands along the footprint (fraction of its length from the heel). The
#: metatarsal-head/toe boundary sits in the gap of every real footprint here
#: (F-Scan: 0.83-0.85, MUN104: 0.825-0.85); the arch band keeps clear of the
#: heel's and the lateral metatarsal heads' slopes.
FOOT_BANDS = {"heel": (0.0, 0.30), "arch": (0.35, 0.55), "meta": (0.60, 0.825), "toes": (0.825, 1.0 + 1e-9)}


@dataclass(frozen=True)
class FootprintAxis:
    """A footprint's long axis: ``xi = ((p - origin) . direction - a0) / length`` runs 0 (heel) to 1 (toes).

    Points ``p`` are ``(row * row_pitch, col * col_pitch)`` in metres;
    ``normal`` is ``direction`` turned by +90 degrees (across the foot).
    ``mask`` is the contact footprint, ``points`` ``(n, 2)`` its sensel centres
    (in ``np.nonzero(mask)`` order).
    """

    origin: np.ndarray
    direction: np.ndarray
    a0: float
    length: float
    width: float
    mask: np.ndarray
    points: np.ndarray

    @property
    def normal(self) -> np.ndarray:
        return np.array([-self.direction[1], self.direction[0]])

    def along(self, points) -> np.ndarray:
        """Fraction of the footprint length from the heel of ``(..., 2)`` metric points."""
        return ((np.asarray(points, dtype=float) - self.origin) @ self.direction - self.a0) / self.length

    def across(self, points) -> np.ndarray:
        """Signed distance across the axis, as a fraction of the footprint width."""
        return ((np.asarray(points, dtype=float) - self.origin) @ self.normal) / self.width


def _pitches(pitch) -> tuple[float, float]:
    return (float(pitch), float(pitch)) if np.ndim(pitch) == 0 else (float(pitch[0]), float(pitch[1]))


def footprint_axis(peak, pitch) -> FootprintAxis:
    """The contact footprint (> :data:`CONTACT_FRACTION` of the peak) and its principal axis.

    The axis is the major axis of the second moments of the contact sensels'
    centres, oriented towards row 0 (the toes in the project's orientation).

    Raises
    ------
    ValidationError
        No load, or a footprint of fewer than 10 sensels.
    """
    p = np.nan_to_num(np.asarray(peak, dtype=float), nan=0.0)
    if p.ndim != 2:
        raise ValidationError(f"footprint_axis: expected a (rows, cols) image, got shape {p.shape}")
    pr, pc = _pitches(pitch)
    top = float(p.max()) if p.size else 0.0
    if not top > 0:
        raise ValidationError("footprint_axis: the image carries no load")
    mask = p > CONTACT_FRACTION * top
    r, c = np.nonzero(mask)
    if r.size < 10:
        raise ValidationError(f"footprint_axis: footprint of {r.size} sensels is too small (< 10)")
    pts = np.column_stack([r * pr, c * pc])
    mu = pts.mean(axis=0)
    d = pts - mu
    syy, sxx, sxy = (d[:, 0] ** 2).mean(), (d[:, 1] ** 2).mean(), (d[:, 0] * d[:, 1]).mean()
    ang = 0.5 * math.atan2(2.0 * sxy, syy - sxx)  # major axis of the 2 x 2 covariance
    e = np.array([math.cos(ang), math.sin(ang)])
    if e[0] > 0:  # "along" grows towards row 0
        e = -e
    along = d @ e
    across = d @ np.array([-e[1], e[0]])
    a0 = float(along.min() - 0.5 * pr)
    length = float(along.max() + 0.5 * pr - a0)
    width = float(across.max() - across.min() + pc)
    return FootprintAxis(mu, e, a0, length, width, mask, pts)


def footprint_statistics(peak, pitch) -> dict:
    """Unit-free statistics of one peak-pressure image (:data:`STAT_NAMES` and more).

    Parameters
    ----------
    peak
        ``(rows, cols)`` peak pressure over a stance (any unit; NaN counts as
        0), toes towards row 0 (the project's orientation: F-Scan, MUN104 as
        read, the simulator's pads).
    pitch
        ``(row_pitch, col_pitch)`` in metres (or one number for square sensels).

    Returns
    -------
    dict
        :data:`STAT_NAMES`, :data:`EXTRA_STAT_NAMES` and the ``length`` and
        ``width`` (m) of the footprint. A ratio whose denominator region is
        empty is NaN.

    The footprint and its axis come from :func:`footprint_axis`; a contact
    sensel's position along the foot is ``xi`` in [0, 1] from the heel end,
    and the bands are :data:`FOOT_BANDS`.

    Raises
    ------
    ValidationError
        No load, or a footprint of fewer than 10 sensels.
    """
    p = np.nan_to_num(np.asarray(peak, dtype=float), nan=0.0)
    ax = footprint_axis(p, pitch)
    pr, pc = _pitches(pitch)
    xi = ax.along(ax.points)
    v = p[ax.mask]

    def band_peak(name):
        lo, hi = FOOT_BANDS[name]
        m = (xi >= lo) & (xi < hi)
        return float(v[m].max()) if m.any() else 0.0

    heel, arch, meta, toes = (band_peak(n) for n in ("heel", "arch", "meta", "toes"))
    toe_start = FOOT_BANDS["toes"][0]
    toeless = xi < toe_start
    third = toe_start / 3.0
    middle = (xi >= third) & (xi < 2.0 * third)
    nan = float("nan")
    return {
        "heel_meta": heel / meta if meta > 0 else nan,
        "midfoot_heel": arch / heel if heel > 0 else nan,
        "area_ratio": float(ax.mask.sum() * pr * pc / (ax.length * ax.width)),
        "arch_index": float(middle.sum() / toeless.sum()) if toeless.any() else nan,
        "toes_meta": toes / meta if meta > 0 else nan,
        "length": ax.length,
        "width": ax.width,
    }


def statistics_vector(peak, pitch) -> np.ndarray:
    """:func:`footprint_statistics` as a ``(K,)`` array in :data:`STAT_NAMES` order."""
    d = footprint_statistics(peak, pitch)
    return np.array([d[k] for k in STAT_NAMES])


# ---------------------------------------------------------------------------
# Parameters and priors
# ---------------------------------------------------------------------------

def _region(name: str, regions=DEFAULT_PLANTAR_REGIONS) -> PlantarRegion:
    for r in regions:
        if r.name == name:
            return r
    raise ValidationError(f"calibration: the plantar shape has no region {name!r} "
                          f"(regions: {', '.join(r.name for r in regions)})")


def _midfoot(regions=DEFAULT_PLANTAR_REGIONS) -> PlantarRegion:
    mids = [r for r in regions if r.part == "midfoot"]
    if len(mids) != 1:
        raise ValidationError(f"calibration: expected one midfoot region, found {len(mids)}")
    return mids[0]


@dataclass(frozen=True)
class Parameter:
    """One calibrated parameter: its default (the simulator's), uniform prior box and meaning."""

    name: str
    default: float
    low: float
    high: float
    description: str

    def __post_init__(self) -> None:
        if not (self.low < self.default < self.high):
            raise ValidationError(f"Parameter {self.name}: need low < default < high, got "
                                  f"{self.low} < {self.default} < {self.high}")


#: θ: the calibrated parameters, defaults read from the simulator's plantar shape.
#: Prior boxes are uniform and wide around the defaults: plausible anatomy, not data.
PARAMETERS: tuple[Parameter, ...] = (
    Parameter("heel_scale", 1.0, 0.6, 1.4,
              "heel bump semi-axes relative to the default (half_length "
              f"{_region('heel').half_length:g} of the foot length, half_width {_region('heel').half_width:g} "
              "of its width); +-40 % spans small to large heel pads"),
    Parameter("forefoot_scale", 1.0, 0.6, 1.4,
              "semi-axes of the metatarsal-head bumps (every 'forefoot' region) relative to the defaults; "
              "+-40 %"),
    Parameter("midfoot_amplitude", _midfoot().amplitude, 0.02, 0.7,
              "relative peak of the lateral midfoot band (heel and central metatarsal heads 1.0): "
              "from a barely loaded arch (high arch) to 0.7 (flat foot)"),
    Parameter("midfoot_half_width", _midfoot().half_width, 0.08, 0.40,
              "half-width of the lateral midfoot band as a fraction of the foot width: from a "
              "narrow band (high arch) to most of the width (flat foot)"),
)

PARAMETER_NAMES = tuple(p.name for p in PARAMETERS)
#: The simulator's defaults as a θ vector.
DEFAULT_THETA = np.array([p.default for p in PARAMETERS])
_LOW = np.array([p.low for p in PARAMETERS])
_HIGH = np.array([p.high for p in PARAMETERS])
_LOG_PRIOR_DENSITY = -float(np.sum(np.log(_HIGH - _LOW)))


def plantar_regions_for(theta, regions: tuple[PlantarRegion, ...] = DEFAULT_PLANTAR_REGIONS
                        ) -> tuple[PlantarRegion, ...]:
    """The simulator's plantar regions with θ applied (see :data:`PARAMETERS`).

    >>> r = plantar_regions_for(DEFAULT_THETA)
    >>> r == DEFAULT_PLANTAR_REGIONS
    True
    """
    theta = np.asarray(theta, dtype=float)
    if theta.shape != (len(PARAMETERS),):
        raise ValidationError(f"plantar_regions_for: θ must have {len(PARAMETERS)} values "
                              f"({', '.join(PARAMETER_NAMES)}), got shape {theta.shape}")
    heel_scale, fore_scale, mid_amp, mid_hw = (float(t) for t in theta)
    mid_name = _midfoot(regions).name
    out = []
    for r in regions:
        if r.name == "heel":
            r = replace(r, half_length=r.half_length * heel_scale, half_width=r.half_width * heel_scale)
        elif r.part == "forefoot":
            r = replace(r, half_length=r.half_length * fore_scale, half_width=r.half_width * fore_scale)
        elif r.name == mid_name:
            r = replace(r, amplitude=mid_amp, half_width=mid_hw)
        out.append(r)
    return tuple(out)


# ---------------------------------------------------------------------------
# Forward model: a canonical stance through the simulator's stages
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class StanceProfile:
    """The canonical stance of the forward model (fixed, not calibrated).

    Times are fractions of stance; curves are piecewise linear through
    ``(time, value)`` knots.

    Attributes
    ----------
    n_instants
        Snapshots per stance, at the centres of equal intervals. The fitted
        statistics change by less than 0.1 of their observation errors
        between 10 and 40 instants (the toes' peak, not fitted, by far more).
    duration
        Stance duration (s), for the sole's speeds in :func:`contact_weight`
        (F-Scan: 0.67-0.77 s).
    strike_angle_deg, foot_flat
        Heel rocker: the foot meets the floor toes-up by this angle and turns
        about the heel until flat at ``foot_flat`` (Perry & Burnfield 2010:
        foot flat at ~12 % of stance).
    heel_rise
        ``(time, angle_deg)`` knots of the hindfoot's rotation about the ball
        (the toes stay flat): heel-off at ~50-55 % of stance (terminal stance,
        Perry & Burnfield 2010).
    toe_rocker
        ``(time, angle_deg)`` knots of the toes' rotation about the toe tip
        (the ball lifts, pre-swing).
    force
        ``(time, F / F_max)`` knots of the vertical force: the median of the
        five real F-Scan stances (``FrasP01L``) at 0, 10, ..., 100 % of stance
        (``experiments/calibration_stats.py`` records it as ``stance.force``).
    cop_along
        ``(time, s)`` knots of the centre of pressure's target along the foot
        (fraction of the foot length from the heel): the median F-Scan COP
        progression at the same times (0.08 at initial contact, 0.80 at
        toe-off). It is clipped to the contacting sole's support polygon
        before the load is spread, so it is a target, not the outcome.
    """

    n_instants: int = 12
    duration: float = 0.70
    strike_angle_deg: float = 15.0
    foot_flat: float = 0.12
    heel_rise: tuple = ((0.0, 0.0), (0.55, 0.0), (0.80, 15.0), (1.0, 35.0))
    toe_rocker: tuple = ((0.0, 0.0), (0.88, 0.0), (1.0, 25.0))
    force: tuple = ((0.0, 0.13), (0.1, 0.51), (0.2, 0.83), (0.3, 0.90), (0.4, 0.81), (0.5, 0.75),
                    (0.6, 0.81), (0.7, 0.94), (0.8, 0.98), (0.9, 0.64), (1.0, 0.18))
    cop_along: tuple = ((0.0, 0.076), (0.1, 0.107), (0.2, 0.166), (0.3, 0.22), (0.4, 0.323), (0.5, 0.458),
                        (0.6, 0.576), (0.7, 0.665), (0.8, 0.725), (0.9, 0.776), (1.0, 0.803))

    def __post_init__(self) -> None:
        if int(self.n_instants) < 4:
            raise ValidationError("StanceProfile: n_instants must be >= 4")
        if not self.duration > 0:
            raise ValidationError("StanceProfile: duration must be positive")
        if not (0 < self.foot_flat < 1):
            raise ValidationError("StanceProfile: foot_flat must be in (0, 1)")
        for name in ("heel_rise", "toe_rocker", "force", "cop_along"):
            k = np.asarray(getattr(self, name), dtype=float)
            if k.ndim != 2 or k.shape[1] != 2 or k.shape[0] < 2 or np.any(np.diff(k[:, 0]) <= 0):
                raise ValidationError(f"StanceProfile: {name} must be >= 2 (time, value) knots with increasing times")

    def times(self) -> np.ndarray:
        """Instants (fractions of stance) at the centres of ``n_instants`` equal intervals."""
        n = int(self.n_instants)
        return (np.arange(n) + 0.5) / n

    def curve(self, name: str, t) -> np.ndarray:
        k = np.asarray(getattr(self, name), dtype=float)
        return np.interp(t, k[:, 0], k[:, 1])


def _stance_sites(profile: StanceProfile, length: float, s_ball: float, ankle_height: float):
    """Heel, ball, toe-tip sites ``(N, 2, 3, 3)`` and ankles ``(N, 2, 3)`` of the rolling left foot.

    The foot points along +Z with its heel site at ``z = -length / 2``, on
    ``x = 0``; the second (right) foot is parked 1 m away, off the plate.
    """
    t = profile.times()
    n = t.size
    d2r = math.pi / 180.0
    strike = np.where(t < profile.foot_flat, profile.strike_angle_deg * (1.0 - t / profile.foot_flat), 0.0) * d2r
    rise = profile.curve("heel_rise", t) * d2r
    toe = profile.curve("toe_rocker", t) * d2r
    hb, bt = s_ball * length, (1.0 - s_ball) * length
    z_heel = -0.5 * length
    yz = np.zeros((n, 3, 2))  # (instant, site, (y, z))
    pitch_up = np.zeros(n)  # hindfoot angle, toes up positive
    for i in range(n):
        if strike[i] > 0:  # heel rocker: the rigid foot turns about the heel
            e = np.array([math.sin(strike[i]), math.cos(strike[i])])
            heel = np.array([0.0, z_heel])
            yz[i] = [heel, heel + hb * e, heel + length * e]
            pitch_up[i] = strike[i]
        else:  # toe tip on the floor; toes turn about it, the hindfoot about the ball
            tip = np.array([0.0, z_heel + length])
            ball = tip + bt * np.array([math.sin(toe[i]), -math.cos(toe[i])])
            a = max(rise[i], toe[i])
            heel = ball + hb * np.array([math.sin(a), -math.cos(a)])
            yz[i] = [heel, ball, tip]
            pitch_up[i] = -a
    sites = np.zeros((n, 2, 3, 3))
    sites[..., 1] = yz[:, None, :, 0]
    sites[..., 2] = yz[:, None, :, 1]
    sites[:, 1, :, 0] = 1.0
    fwd = np.stack([np.sin(pitch_up), np.cos(pitch_up)], axis=-1)
    up = np.stack([np.cos(pitch_up), -np.sin(pitch_up)], axis=-1)
    ank_yz = yz[:, 0] + 0.25 * length * fwd + ankle_height * up  # ankle above a quarter of the foot
    ankles = np.zeros((n, 2, 3))
    ankles[..., 1] = ank_yz[:, None, 0]
    ankles[..., 2] = ank_yz[:, None, 1]
    ankles[:, 1, 0] = 1.0
    return sites, ankles


@dataclass(frozen=True, eq=False)
class ForwardModel:
    """θ -> peak-pressure image -> statistics, through the simulator's stages.

    Build it with :func:`forward_model` (cached for the defaults). Everything
    that does not depend on θ (the rolling sole's sample positions, their
    contact weights, the COP targets clipped to the support) is computed once;
    per θ only the plantar shape, the load spread (:func:`tilt_to_cop`) and
    the rendering run. Vectorised over a batch of θ.

    Attributes
    ----------
    profile, params
        The stance and the simulator parameters (contact ramps, support
        margin, bump exponent, tilt iterations; their plantar regions are the
        base shape θ modifies).
    spec
        The plate (pitch = foot length / number of sole samples along it).
    s, u
        ``(P,)`` sole samples: fraction of the foot length from the heel, and
        fraction of the width (medial positive) -- the samples of
        :func:`foot_model` for the largest shape the prior allows, so one set
        serves every θ (the others carry zero plantar pressure).
    xz, contact
        ``(N, P, 2)`` sample positions on the plate and ``(N, P)`` contact weights.
    targets, force
        ``(N, 2)`` COP targets (clipped to the default sole's shrunk support)
        and ``(N,)`` relative vertical force.
    """

    profile: StanceProfile
    params: PadModelParams
    spec: PadSpec
    s: np.ndarray
    u: np.ndarray
    xz: np.ndarray
    contact: np.ndarray
    targets: np.ndarray
    force: np.ndarray

    @property
    def pitch(self) -> float:
        return float(self.spec.pitch)

    @property
    def n_instants(self) -> int:
        return int(self.force.size)

    def plantar_base(self, thetas) -> np.ndarray:
        """``(B, P)`` plantar shape at θ on the sole samples."""
        th = np.atleast_2d(np.asarray(thetas, dtype=float))
        return np.stack([plantar_shape(self.s, self.u, plantar_regions_for(t, self.params.plantar_regions),
                                       self.params.bump_exponent)[0] for t in th])

    def frames(self, thetas) -> np.ndarray:
        """``(B, N, rows, cols)`` relative pressure (force / sensel area, force in units of F_max)."""
        th = np.atleast_2d(np.asarray(thetas, dtype=float))
        B, N = th.shape[0], self.n_instants
        base = self.plantar_base(th)
        # samples no θ of the batch loads carry nothing: leave them out (speed only)
        keep = np.flatnonzero(base.any(axis=0))
        w = (base[:, None, keep] * self.contact[None][:, :, keep]).reshape(B * N, -1)
        P = keep.size
        xz = np.broadcast_to(self.xz[None][:, :, keep], (B, N, P, 2)).reshape(B * N, P, 2)
        tg = np.broadcast_to(self.targets[None], (B, N, 2)).reshape(B * N, 2)
        frac, _ = tilt_to_cop(w, xz, tg, iterations=self.params.tilt_iterations)
        forces = frac * np.tile(self.force, B)[:, None]
        fidx = np.broadcast_to(np.arange(B * N)[:, None], forces.shape).ravel()
        grid = render_forces(xz.reshape(-1, 2), forces.ravel(), fidx, B * N, self.spec)[:, 0]
        return grid.reshape(B, N, *self.spec.shape) / self.spec.sensel_area

    def peak_images(self, thetas) -> np.ndarray:
        """``(B, rows, cols)`` peak pressure over the stance."""
        return self.frames(thetas).max(axis=1)

    def statistics(self, thetas) -> np.ndarray:
        """``(B, K)`` statistics (:data:`STAT_NAMES`) of the peak images; NaN where undefined."""
        out = []
        for img in self.peak_images(thetas):
            try:
                out.append(statistics_vector(img, self.pitch))
            except ValidationError:
                out.append(np.full(len(STAT_NAMES), np.nan))
        return np.array(out)


def _build_forward_model(profile: StanceProfile, params: PadModelParams, body_height: float,
                         target_pitch: float) -> ForwardModel:
    sk = subject_skeleton(float(body_height))
    L = float(sk.foot.length)
    ns = max(8, int(round(L / target_pitch)))
    pitch = L / ns
    spacing = pitch * (1.0 + 1e-9)  # foot_model takes ceil(L / spacing): exactly ns samples along
    # the largest sole any θ of the prior box can load: every size parameter at its upper bound
    widest = replace(params, plantar_regions=plantar_regions_for(_HIGH, params.plantar_regions))
    foot = foot_model(sk, spacing, widest)
    foot0 = foot_model(sk, spacing, params)
    sites, ankles = _stance_sites(profile, foot.length, foot.s_ball, float(sk.foot.ankle_height))
    dt = profile.duration / profile.n_instants

    def rolled(f):
        X = sole_samples(f, sites, ankles)[:, 0]  # (N, P, 3), left foot
        speed = np.linalg.norm(np.gradient(X, dt, axis=0), axis=-1)
        return X[..., [0, 2]], contact_weight(X[..., 1], speed, params)

    xz, c = rolled(foot)
    # COP targets: along the foot's axis (heel -> ball -> toe tip sites) at cop_along, clipped to the
    # default sole's support polygon as simulate_pad clips the COP: hull shrunk by support_margin towards
    # the contact-weighted centre, vertices in contact >= support_contact, toes only when nothing else is down.
    xz0, c0 = rolled(foot0)
    t = profile.times()
    s_cop = profile.curve("cop_along", t)
    sb = foot.s_ball
    H, Bl, T = (sites[:, 0, k][:, [0, 2]] for k in range(3))
    rear = s_cop <= sb
    f_rear = np.where(rear, s_cop / sb, 0.0)[:, None]
    f_front = np.where(rear, 0.0, (s_cop - sb) / (1.0 - sb))[:, None]
    target = np.where(rear[:, None], H + f_rear * (Bl - H), Bl + f_front * (T - Bl))
    w0 = foot0.base[None] * c0
    W0 = w0.sum(axis=1)
    centre = np.einsum("np,npi->ni", w0, xz0) / np.where(W0 > 0, W0, 1.0)[:, None]
    hv = foot0.hull
    hverts = xz0[:, hv]
    dv = hverts - centre[:, None]
    dn = np.linalg.norm(dv, axis=-1, keepdims=True)
    hverts = centre[:, None] + dv * np.clip(1.0 - params.support_margin / np.where(dn > 0, dn, 1.0), 0.0, None)
    act = c0[:, hv] >= params.support_contact
    toe_v = foot0.part[hv] == 3
    act = act & ~(toe_v & (act & ~toe_v).any(axis=-1, keepdims=True))
    target = clip_to_hull(target, hverts, act)

    # the plate: pitch L / ns, rows - ns and cols - nu even, so a flat foot's samples sit on sensel centres
    nu = max(4, int(math.ceil(foot.width / spacing)))  # foot_model's samples across
    rows, cols = ns + 8, nu + 8
    spec = PadSpec(rows=rows, cols=cols, pitch=pitch, rate=profile.n_instants / profile.duration,
                   saturation_kpa=1e9, threshold_kpa=0.0, x0=0.0, z0=0.0, name="calibration plate")
    force = profile.curve("force", t)
    arrays = [foot.s.copy(), foot.u / foot.width, xz, c, target, force]
    for a in arrays:
        a.setflags(write=False)  # the model is cached and shared
    s_, u_, xz, c, target, force = arrays
    return ForwardModel(profile=profile, params=params, spec=spec, s=s_, u=u_, xz=xz, contact=c, targets=target,
                        force=force)


@lru_cache(maxsize=8)
def _cached_model(profile: StanceProfile, params: PadModelParams, body_height: float, target_pitch: float):
    return _build_forward_model(profile, params, body_height, target_pitch)


def forward_model(profile: StanceProfile | None = None, params: PadModelParams | None = None,
                  body_height: float = 1.75, target_pitch: float = 0.00508) -> ForwardModel:
    """The forward model for a stance, simulator parameters and foot (cached).

    ``body_height`` picks the common skeleton's foot (1.75 m: 0.266 m x
    0.096 m); ``target_pitch`` the plate's approximate pitch (F-Scan's
    5.08 mm; the actual pitch is the foot length over a whole number of
    samples).
    """
    return _cached_model(profile or StanceProfile(), params or PadModelParams(), float(body_height),
                         float(target_pitch))


def simulate_statistics(theta, model: ForwardModel | None = None) -> np.ndarray:
    """S(θ): the ``(K,)`` statistics of the simulated peak-pressure footprint.

    >>> s = simulate_statistics(DEFAULT_THETA)
    >>> s.shape == (len(STAT_NAMES),)
    True
    """
    model = model or forward_model()
    return model.statistics(np.asarray(theta, dtype=float)[None])[0]


def sensitivity(theta=None, model: ForwardModel | None = None, rel_step: float = 0.1):
    """How much each statistic moves per quarter of each parameter's prior box.

    Central differences ``dS/dθ_j x (high_j - low_j) / 4`` at θ (default the
    simulator's defaults), step ``rel_step`` of the box width. Two extra rows
    vary region *amplitudes* that θ leaves out -- the heel's and the toes'
    (by 0.25 around the default, relative) -- to show that they hardly move
    any statistic: a region that carries the load alone (the heel at loading
    response, the toes at toe-off) has the same peak whatever its amplitude
    relative to the others.

    Returns
    -------
    rows : list of str
        Parameter names, then ``"heel amplitude (fixed)"``, ``"toe amplitudes (fixed)"``.
    table : (n_params + 2, K + 1) ndarray
        Columns :data:`STAT_NAMES` then :data:`EXTRA_STAT_NAMES`.
    """
    model = model or forward_model()
    theta = DEFAULT_THETA if theta is None else np.asarray(theta, dtype=float)
    width = _HIGH - _LOW
    names = STAT_NAMES + EXTRA_STAT_NAMES

    def all_stats(m, thetas):
        out = []
        for img in m.peak_images(thetas):
            d = footprint_statistics(img, m.pitch)
            out.append([d[k] for k in names])
        return np.array(out)

    table = []
    for j in range(theta.size):
        h = rel_step * width[j]
        tp, tm = theta.copy(), theta.copy()
        tp[j] += h
        tm[j] -= h
        sp, sm = all_stats(model, np.stack([tp, tm]))
        table.append((sp - sm) / (2 * h) * width[j] / 4)
    base = model.params.plantar_regions
    for which in (lambda r: r.name == "heel", lambda r: r.part == "toes"):
        st = []
        for a in (1.1, 0.9):
            regs = tuple(replace(r, amplitude=r.amplitude * a) if which(r) else r for r in base)
            st.append(all_stats(forward_model(model.profile, replace(model.params, plantar_regions=regs)),
                                theta[None])[0])
        table.append((st[0] - st[1]) / 0.2 * 0.25)
    return list(PARAMETER_NAMES) + ["heel amplitude (fixed)", "toe amplitudes (fixed)"], np.array(table)


# ---------------------------------------------------------------------------
# Observed statistics
# ---------------------------------------------------------------------------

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


# ---------------------------------------------------------------------------
# Posterior
# ---------------------------------------------------------------------------

def _in_prior(thetas: np.ndarray) -> np.ndarray:
    return np.all((thetas >= _LOW) & (thetas <= _HIGH) & np.isfinite(thetas), axis=-1)


def log_prior(theta) -> float:
    """Uniform on the box of :data:`PARAMETERS` (normalised); ``-inf`` outside."""
    th = np.asarray(theta, dtype=float)
    if th.shape != (len(PARAMETERS),):
        raise ValidationError(f"log_prior: θ must have {len(PARAMETERS)} values, got shape {th.shape}")
    return _LOG_PRIOR_DENSITY if bool(_in_prior(th)) else -np.inf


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
    ok = _in_prior(th)
    if ok.any():
        out[ok] = _LOG_PRIOR_DENSITY + _gauss(model.statistics(th[ok]), stats)
    return out


# ---------------------------------------------------------------------------
# MCMC
# ---------------------------------------------------------------------------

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
        p0 = _LOW + (_HIGH - _LOW) * rng.random((nwalkers, ndim))
        lp = log_posterior_batch(p0, stats, model)
        # walkers must start where the posterior is defined
        for _ in range(20):
            bad = ~np.isfinite(lp)
            if not bad.any():
                break
            p0[bad] = _LOW + (_HIGH - _LOW) * rng.random((int(bad.sum()), ndim))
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


def corner_plot(samples, names=PARAMETER_NAMES, truths=None, truth_label: str = "simulator default",
                bins: int = 24, smooth: float = 1.0, fig=None):
    """A corner plot with matplotlib: 1-D histograms on the diagonal, 2-D density contours below.

    ``truths`` (``(n_params,)``, e.g. the defaults) are drawn as lines and
    points. The 2-D histograms (``bins`` per axis) are smoothed by a Gaussian
    of ``smooth`` bins; their contours enclose about 39 % and 86 % of the
    samples (the 1 and 2 σ regions of a 2-D Gaussian). Returns the figure.
    """
    import matplotlib.pyplot as plt
    from scipy.ndimage import gaussian_filter

    x = np.asarray(samples, dtype=float)
    n = x.shape[1]
    if fig is None:
        fig = plt.figure(figsize=(1.9 * n + 0.6, 1.9 * n + 0.6))
    axes = fig.subplots(n, n, squeeze=False)
    lo_all, hi_all = x.min(axis=0), x.max(axis=0)
    if truths is not None:
        lo_all = np.minimum(lo_all, truths)
        hi_all = np.maximum(hi_all, truths)
    pad = 0.03 * np.where(hi_all > lo_all, hi_all - lo_all, 1.0)
    span = np.column_stack([lo_all - pad, hi_all + pad])
    for i in range(n):
        for j in range(n):
            ax = axes[i, j]
            if j > i:
                ax.set_visible(False)
                continue
            if i == j:
                ax.hist(x[:, j], bins=bins, histtype="stepfilled", color="0.75", edgecolor="0.2")
                lo, md, hi = np.percentile(x[:, j], [16, 50, 84])
                for v, ls in ((lo, ":"), (md, "-"), (hi, ":")):
                    ax.axvline(v, color="0.2", ls=ls, lw=1)
                ax.set_yticks([])
                ax.set_title(f"{names[j]}\n{md:.3g} (+{hi - md:.2g} / -{md - lo:.2g})", fontsize=8)
            else:
                H, xe, ye = np.histogram2d(x[:, j], x[:, i], bins=bins)
                Hs = gaussian_filter(H.T, smooth)  # a light smoothing: contours of a density, not of noise
                flat = np.sort(Hs.ravel())[::-1]
                cum = np.cumsum(flat) / flat.sum()
                levels = sorted({float(flat[min(np.searchsorted(cum, q), flat.size - 1)]) for q in (0.86, 0.39)})
                xc, yc = 0.5 * (xe[1:] + xe[:-1]), 0.5 * (ye[1:] + ye[:-1])
                ax.plot(x[::max(1, x.shape[0] // 2000), j], x[::max(1, x.shape[0] // 2000), i], ".",
                        ms=1.0, color="0.6", alpha=0.5, rasterized=True)
                if len(levels) >= 1 and flat[0] > 0:
                    ax.contour(xc, yc, Hs, levels=levels + [flat[0] + 1], colors="0.1", linewidths=0.8)
            if truths is not None:
                ax.axvline(truths[j], color="tab:red", lw=1)
                if i != j:
                    ax.axhline(truths[i], color="tab:red", lw=1)
                    ax.plot(truths[j], truths[i], "s", color="tab:red", ms=3)
            if i == n - 1:
                ax.set_xlabel(names[j], fontsize=9)
            else:
                ax.set_xticklabels([])
            if j == 0 and i != 0:
                ax.set_ylabel(names[i], fontsize=9)
            elif j != 0:
                ax.set_yticklabels([])
            ax.tick_params(labelsize=8)
            ax.locator_params(nbins=4)
            for t in ax.get_xticklabels():
                t.set_rotation(40)
                t.set_horizontalalignment("right")
            ax.set_xlim(span[j])
            if i != j:
                ax.set_ylim(span[i])
    if truths is not None:
        axes[0, 0].plot([], [], color="tab:red", label=truth_label)
        axes[0, 0].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.05, 1.0), frameon=False)
    fig.subplots_adjust(wspace=0.08, hspace=0.08, bottom=0.12, left=0.1)
    return fig
