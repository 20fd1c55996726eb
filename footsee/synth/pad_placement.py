"""Putting a take on the pad: the floor, the facing, the centre, and the pad-world tracks.

Stage 1 of :func:`footsee.synth.pad_model.simulate_pad`: the floor height is
estimated robustly (:func:`estimate_floor`), the initial facing is turned to
the pad's forward axis +Z and the feet's centre put on the pad's centre
(:func:`estimate_placement`, :class:`PadPlacement`); :func:`foot_tracks`
gives the joints, sole sites and ankles in the pad world.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.signal import butter, sosfiltfilt

from ..errors import ValidationError
from ..motion import Motion
from ..pressure import PAPER_PAD, PadSpec
from ..skeleton import site_positions
from .foot_model import sole_site_indices
from .pad_params import PadModelParams

__all__ = ["PadPlacement", "lowpass", "estimate_floor", "estimate_placement", "foot_tracks"]


@dataclass(frozen=True)
class PadPlacement:
    """Where a take stands on the pad: motion world -> pad world.

    ``pad = R_y(-yaw) (p - (ox, floor, oz)) + (x0, 0, z0)``: the take's facing
    ``yaw`` (radians about +Y, 0 = facing +Z) is turned to +Z, the motion-world
    point ``origin = (ox, oz)`` lands on the pad centre ``(x0, z0)`` and the
    floor height ``floor`` goes to ``y = 0``.
    """

    yaw: float = 0.0
    origin: tuple[float, float] = (0.0, 0.0)
    floor: float = 0.0
    pad_centre: tuple[float, float] = (0.0, 0.0)

    @classmethod
    def identity(cls, spec: PadSpec = PAPER_PAD) -> "PadPlacement":
        """No turn, no shift, floor at 0: the motion world's (x0, z0) is the pad centre."""
        return cls(0.0, (float(spec.x0), float(spec.z0)), 0.0, (float(spec.x0), float(spec.z0)))

    def _rot(self) -> np.ndarray:
        c, s = math.cos(-self.yaw), math.sin(-self.yaw)
        return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])

    def matrix(self) -> np.ndarray:
        """The 4 x 4 homogeneous transform motion world -> pad world."""
        R = self._rot()
        o = np.array([self.origin[0], self.floor, self.origin[1]])
        c = np.array([self.pad_centre[0], 0.0, self.pad_centre[1]])
        M = np.eye(4)
        M[:3, :3] = R
        M[:3, 3] = c - R @ o
        return M

    def apply(self, points) -> np.ndarray:
        """Motion-world points ``(..., 3)`` in pad-world coordinates."""
        p = np.asarray(points, dtype=float)
        M = self.matrix()
        return p @ M[:3, :3].T + M[:3, 3]

    def inverse(self, points) -> np.ndarray:
        """Pad-world points ``(..., 3)`` back in the motion world."""
        p = np.asarray(points, dtype=float)
        M = self.matrix()
        return (p - M[:3, 3]) @ M[:3, :3]

    def is_identity(self, tol: float = 1e-9) -> bool:
        return bool(np.allclose(self.matrix(), np.eye(4), atol=tol))


def lowpass(x: np.ndarray, rate: float, cutoff: float, order: int = 2) -> np.ndarray:
    """Zero-phase Butterworth low-pass along axis 0 (forwards-backwards, odd padding).

    Short signals (fewer than 4 samples) and cutoffs at or above Nyquist pass
    unchanged.
    """
    x = np.asarray(x, dtype=float)
    T = x.shape[0]
    if T < 4 or cutoff >= 0.5 * rate:
        return x.copy()
    sos = butter(int(order), cutoff / (0.5 * rate), output="sos")
    padlen = min(3 * (2 * len(sos) + 1), T - 1)
    return sosfiltfilt(sos, x, axis=0, padtype="odd", padlen=padlen)


def _speeds(points: np.ndarray, rate: float, cutoff: float | None) -> np.ndarray:
    """Speed ``(T, ...)`` of points ``(T, ..., 3)`` (central differences, optional low-pass)."""
    p = points if cutoff is None else lowpass(points, rate, cutoff)
    if p.shape[0] < 2:
        return np.zeros(p.shape[:-1])
    v = np.gradient(p, 1.0 / rate, axis=0)
    return np.linalg.norm(v, axis=-1)


def estimate_floor(sole_heights: np.ndarray, sole_speeds: np.ndarray,
                   params: PadModelParams | None = None) -> float:
    """Robust floor height of a take from its sole sites.

    Per frame, the lowest sole site among those slower than
    ``params.floor_slow_speed`` (planted); the floor is the median of the
    densest band of width ``params.floor_band`` of these per-frame lows (a
    mode). A raw minimum would follow the sites that dip below the floor
    (real foot joints do in squats); a mean or a plain percentile would be
    pulled by steps, hops and takes that start mid-step. Frames with no slow
    site are ignored; with none at all, every frame's lowest site counts.

    Parameters
    ----------
    sole_heights, sole_speeds
        ``(T, S)`` heights (m) and speeds (m/s) of the sole sites.
    """
    params = params or PadModelParams()
    h = np.asarray(sole_heights, dtype=float)
    v = np.asarray(sole_speeds, dtype=float)
    if h.ndim != 2 or h.shape != v.shape or h.shape[0] == 0:
        raise ValidationError(f"estimate_floor: heights and speeds must be equal (T, S) arrays, got {h.shape}, {v.shape}")
    slow = v < params.floor_slow_speed
    low = np.where(slow, h, np.inf).min(axis=1)
    vals = low[np.isfinite(low)]
    if vals.size == 0:
        vals = h.min(axis=1)
    vals = np.sort(vals)
    ends = np.searchsorted(vals, vals + params.floor_band, side="right")
    counts = ends - np.arange(vals.size)
    i = int(np.argmax(counts))  # first (lowest) densest band
    return float(np.median(vals[i:ends[i]]))


def estimate_placement(motion: Motion, spec: PadSpec = PAPER_PAD, params: PadModelParams | None = None,
                       positions: np.ndarray | None = None, sites: np.ndarray | None = None) -> PadPlacement:
    """Put a take on the pad as a performer stands on it.

    * floor: :func:`estimate_floor` of the sole sites;
    * facing: the hips' left-right axis ``hip_l - hip_r`` averaged over the
      first ``params.placement_seconds`` (forward = left x up); without hip
      roles, the feet's heel -> toe-tip direction;
    * centre: the mean of the two feet's centres (heel-toe-tip midpoints) over
      the same frames goes to the pad centre.

    A procedural motion on the common skeleton standing at the origin facing
    +Z gets yaw 0, floor 0 and a shift of a quarter foot length backwards (its
    ankles are at z = 0, its feet's centres 0.25 L in front).

    ``positions`` / ``sites`` (world joint and site positions) may be passed
    to avoid recomputing forward kinematics.
    """
    params = params or PadModelParams()
    sk = motion.skeleton
    if positions is None or sites is None:
        positions, rw = motion.fk()
        sites = site_positions(sk, positions, rw)
    idx = sole_site_indices(sk)
    sole = sites[:, idx.ravel()]  # (T, 6, 3)
    speeds = _speeds(sole, motion.rate, params.sole_velocity_cutoff_hz)
    floor = estimate_floor(sole[..., 1], speeds, params)
    n0 = max(1, min(motion.n_frames, int(round(params.placement_seconds * motion.rate))))
    if sk.has_role("hip_l") and sk.has_role("hip_r"):
        left = positions[:n0, sk.role("hip_l")] - positions[:n0, sk.role("hip_r")]
        left = left.mean(axis=0)
        fwd = np.cross(left, [0.0, 1.0, 0.0])
    else:
        s = sites[:n0][:, idx]  # (n0, 2, 3, 3)
        fwd = (s[:, :, 2] - s[:, :, 0]).mean(axis=(0, 1))
    fwd[1] = 0.0
    if np.linalg.norm(fwd) < 1e-9:
        yaw = 0.0
    else:
        yaw = float(math.atan2(fwd[0], fwd[2]))
    s = sites[:n0][:, idx]  # (n0, 2, 3, 3)
    centre = (0.5 * (s[:, :, 0] + s[:, :, 2])).mean(axis=(0, 1))
    return PadPlacement(yaw, (float(centre[0]), float(centre[2])), floor, (float(spec.x0), float(spec.z0)))



def foot_tracks(motion: Motion, placement: PadPlacement | None = None, spec: PadSpec = PAPER_PAD,
                params: PadModelParams | None = None):
    """Pad-world joints, sole sites ``(T, 2, 3, 3)`` and ankles ``(T, 2, 3)`` of a motion.

    Returns ``(positions, sole_sites, ankles, placement)``.
    """
    params = params or PadModelParams()
    sk = motion.skeleton
    pos, rw = motion.fk()
    sites = site_positions(sk, pos, rw)
    if placement is None:
        placement = estimate_placement(motion, spec, params, pos, sites)
    idx = sole_site_indices(sk)
    P = placement.apply(pos)
    S = placement.apply(sites[:, idx.ravel()]).reshape(motion.n_frames, 2, 3, 3)
    A = P[:, [sk.role("ankle", "left"), sk.role("ankle", "right")]]
    return P, S, A, placement

