"""The foot's geometry: the plantar shape, the sole's samples and their soft contact with the floor.

A foot is sampled once in its own frame (:func:`foot_model`: positions along
and across the sole, the relative plantar pressure of
:func:`plantar_shape`, parts and support hulls); per instant the samples are
placed in the pad world between the heel, ball and toe-tip sites
(:func:`sole_samples`) and weighted by a soft contact from their height and
speed (:func:`contact_weight`). Stage 3 of :func:`footsee.synth.pad_model.simulate_pad`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from ..errors import ValidationError
from ..skeleton import Skeleton, forward_kinematics, site_positions
from ..sole import sole_site_table
from .pad_params import DEFAULT_PLANTAR_REGIONS, PadModelParams, PlantarRegion

__all__ = ["contact_weight", "plantar_shape", "FootModel", "foot_model", "sole_samples", "sample_speeds",
           "sole_site_indices"]


def sole_site_indices(skeleton: Skeleton) -> np.ndarray:
    """(2, 3) site indices: side (l, r) x (heel, ball, toetip)."""
    return sole_site_table(skeleton, "simulate_pad")


def _smooth_ramp(x: np.ndarray, full: float, zero: float) -> np.ndarray:
    """1 at ``x <= full``, 0 at ``x >= zero``, smoothstep between."""
    t = np.clip((np.asarray(x, dtype=float) - full) / (zero - full), 0.0, 1.0)
    return 1.0 - t * t * (3.0 - 2.0 * t)


def contact_weight(height, speed, params: PadModelParams | None = None) -> np.ndarray:
    """Soft contact of sole points: a smooth ramp in height times one in speed.

    1 for a point at most ``contact_full_height`` above the floor (below it
    too: sites that dip under the floor are in contact) moving slower than
    ``contact_full_speed``; 0 above ``contact_zero_height`` or faster than
    ``contact_zero_speed``; smoothstep in between.

    >>> contact_weight([0.0, 0.015, 0.05], [0.0, 0.0, 0.0]).round(2)
    array([1. , 0.5, 0. ])
    """
    params = params or PadModelParams()
    return (_smooth_ramp(height, params.contact_full_height, params.contact_zero_height)
            * _smooth_ramp(speed, params.contact_full_speed, params.contact_zero_speed))


def plantar_shape(s, u, regions: tuple[PlantarRegion, ...] = DEFAULT_PLANTAR_REGIONS,
                  exponent: float = 0.5):
    """Relative plantar pressure at foot coordinates (s along, u across, medial +).

    The sum of the regions' bumps ``a (1 - r^2)_+^k`` with
    ``r^2 = ((s - s0) / hl)^2 + ((u - u0) / hw)^2``. Returns ``(shape, part_index)`` where
    ``part_index`` names the region that contributes most (index into
    ``regions``, -1 outside every region).
    """
    s = np.asarray(s, dtype=float)
    u = np.asarray(u, dtype=float)
    total = np.zeros(np.broadcast(s, u).shape)
    best = np.full(total.shape, -1, dtype=int)
    best_val = np.zeros(total.shape)
    for k, r in enumerate(regions):
        r2 = ((s - r.s) / r.half_length) ** 2 + ((u - r.u) / r.half_width) ** 2
        b = r.amplitude * np.clip(1.0 - r2, 0.0, None) ** exponent
        total = total + b
        better = b > best_val
        best = np.where(better, k, best)
        best_val = np.where(better, b, best_val)
    return total, best


@dataclass(frozen=True, eq=False)
class FootModel:
    """A foot's sole samples in its own frame (the same for every frame).

    ``s`` (fraction of length from the heel), ``u`` (metres across, medial
    positive), ``base`` (relative plantar pressure), ``area`` (m^2 per sample),
    ``part`` (0 heel, 1 midfoot, 2 forefoot, 3 toes), ``hull`` (indices of
    the samples on the convex hull of the sole, counter-clockwise, at most
    12), ``s_ball`` (ball site's position along the foot), the foot's
    ``length`` and ``width``, ``segment`` (0 rearfoot, 1 forefoot: behind or
    in front of ``params.midtarsal_split``) and the hulls of the two
    segments (``segment_hulls``, at most 10 vertices each).
    """

    s: np.ndarray
    u: np.ndarray
    base: np.ndarray
    area: float
    part: np.ndarray
    hull: np.ndarray
    s_ball: float
    length: float
    width: float
    segment: np.ndarray = None  # type: ignore[assignment]
    segment_hulls: tuple = ()


_PARTS = ("heel", "midfoot", "forefoot", "toes")


def foot_model(skeleton: Skeleton, spacing: float, params: PadModelParams | None = None) -> FootModel:
    """Sample the plantar shape of the skeleton's foot at ``spacing`` metres.

    Length and the ball's position come from the rest-pose distances of the
    heel, ball and toe-tip sites; width from ``skeleton.foot``.
    """
    params = params or PadModelParams()
    if skeleton.foot is None:
        raise ValidationError(f"simulate_pad: skeleton {skeleton.name!r} has no FootGeometry (skeleton.foot)")
    idx = sole_site_indices(skeleton)
    pos, rw = forward_kinematics(skeleton, Rotation.identity(shape=(1, skeleton.n_joints)), np.zeros((1, 3)))
    st = site_positions(skeleton, pos, rw)[0][idx[0]]  # left heel, ball, toe tip
    hb = float(np.linalg.norm(st[1] - st[0]))
    bt = float(np.linalg.norm(st[2] - st[1]))
    length = hb + bt
    if not (length > 0 and hb > 0):
        raise ValidationError("simulate_pad: degenerate foot sites (heel, ball, toe tip coincide)")
    width = float(skeleton.foot.width)
    ns = max(8, int(math.ceil(length / spacing)))
    nu = max(4, int(math.ceil(width / spacing)))
    s = (np.arange(ns) + 0.5) / ns
    u = (np.arange(nu) + 0.5) / nu - 0.5
    S, U = np.meshgrid(s, u, indexing="ij")
    base, best = plantar_shape(S, U, params.plantar_regions, params.bump_exponent)
    keep = base > 0
    S, U, base, best = S[keep], U[keep], base[keep], best[keep]
    part_of = np.array([_PARTS.index(r.part) for r in params.plantar_regions])
    part = part_of[best]
    area = (length / ns) * (width / nu)
    xy = np.column_stack([U * width, S * length])
    def hull_of(idx, kmax):
        h = list(idx[ConvexHull(xy[idx]).vertices])  # counter-clockwise
        # Visvalingam-Whyatt: drop the vertex spanning the smallest triangle
        # with its neighbours until kmax remain (keeps the outline's shape)
        while len(h) > kmax:
            P = xy[h]
            a, b = np.roll(P, 1, axis=0) - P, np.roll(P, -1, axis=0) - P
            h.pop(int(np.argmin(np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]))))
        return np.asarray(h)

    allidx = np.arange(S.size)
    segment = (S >= params.midtarsal_split).astype(int)
    seg_hulls = (hull_of(allidx[segment == 0], 10), hull_of(allidx[segment == 1], 10))
    return FootModel(S, U * width, base, area, part, hull_of(allidx, 12), hb / length, length, width,
                     segment, seg_hulls)


def _sole_frames(sites: np.ndarray, ankles: np.ndarray):
    """Medial unit vectors per foot from heel, ball and ankle: ``(..., 2, 3)``.

    The foot's left-pointing normal is ``(A - H) x (B - H)`` (ankle above the
    heel-ball line), so foot roll tilts the sole; medial is -left for the left
    foot and +left for the right one. A degenerate frame falls back to the
    horizontal perpendicular of the heel-ball axis.
    """
    H, B = sites[..., 0, :], sites[..., 1, :]
    left = np.cross(ankles - H, B - H)
    n = np.linalg.norm(left, axis=-1, keepdims=True)
    axis = B - H
    fb = np.cross(np.array([0.0, 1.0, 0.0]), axis)
    fbn = np.linalg.norm(fb, axis=-1, keepdims=True)
    fb = fb / np.where(fbn > 1e-12, fbn, 1.0)
    left = np.where(n > 1e-9, left / np.where(n > 1e-12, n, 1.0), fb)
    sign = np.array([-1.0, 1.0])[:, None]  # left foot: medial = -left
    return left * sign


def sole_weights(foot: FootModel) -> np.ndarray:
    """Interpolation weights ``(P, 3)`` of each sole sample on the heel, ball and toe-tip sites."""
    s = foot.s
    sb = foot.s_ball
    rear = s <= sb
    w = np.zeros((s.size, 3))
    t_rear = np.where(rear, s / sb, 0.0)
    t_front = np.where(rear, 0.0, (s - sb) / max(1.0 - sb, 1e-9))
    w[:, 0] = np.where(rear, 1.0 - t_rear, 0.0)
    w[:, 1] = np.where(rear, t_rear, 1.0 - t_front)
    w[:, 2] = np.where(rear, 0.0, t_front)
    return w


def sole_samples(foot: FootModel, sites: np.ndarray, ankles: np.ndarray) -> np.ndarray:
    """World positions ``(N, 2, P, 3)`` of the sole samples of both feet.

    ``sites`` ``(N, 2, 3, 3)``: per instant, side (l, r) and site (heel, ball,
    toe tip); ``ankles`` ``(N, 2, 3)``. The sole is piecewise linear along the
    foot (heel -> ball rigid with the ankle, ball -> toe tip with the toes)
    and straight across it along the medial vector of :func:`_sole_frames`.
    """
    w = sole_weights(foot)
    med = _sole_frames(sites, ankles)  # (N, 2, 3)
    axis_pts = np.matmul(w, sites)  # (P, 3) @ (N, 2, 3, 3) -> (N, 2, P, 3)
    return axis_pts + foot.u[None, None, :, None] * med[:, :, None, :]


def sample_speeds(foot: FootModel, site_speed_vec: np.ndarray) -> np.ndarray:
    """Speeds ``(N, 2, P)`` of the samples from the sites' velocities ``(N, 2, 3, 3)``."""
    w = sole_weights(foot)
    v = np.matmul(w, site_speed_vec)
    return np.linalg.norm(v, axis=-1)

