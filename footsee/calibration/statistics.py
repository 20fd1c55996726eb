"""Unit-free statistics of a peak-pressure footprint: its axis, regional peaks, area and arch.

The same functions summarise real footprints (F-Scan, MUN104, SpeedPP2DS) and the forward model's
(:mod:`footsee.calibration.forward`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ValidationError

__all__ = ["STAT_NAMES", "EXTRA_STAT_NAMES", "STAT_DESCRIPTIONS", "CONTACT_FRACTION", "FOOT_BANDS",
           "FootprintAxis", "footprint_axis", "footprint_statistics", "statistics_vector"]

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
