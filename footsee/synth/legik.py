"""Small analytic two-bone IK for the procedural behaviours.

The behaviours (:mod:`footsee.synth.behaviours`) choose where the pelvis,
the feet and the wrists go, and these functions turn that into joint
rotations in closed form, batched over frames. A planted foot is then fixed
*exactly* (to rounding) and flat, which is what the pad simulator needs: no
footskate by construction.

Both limbs of the common skeleton are two bones that point along ``-Y`` in
the rest pose (hip -> knee -> ankle, shoulder -> elbow -> wrist), with the
hinge about the bones' local ``X`` axis. :func:`two_bone` places the middle
joint by the law of cosines in the plane that contains the root-target line
and is perpendicular to a *hinge hint* (the desired direction of the hinge
axis, e.g. the foot's lateral axis for the knee), and returns the world
rotations of both bones with their local ``X`` on the hinge. The knee's
local rotation is then a pure rotation about ``X`` (flexion positive), the
elbow's likewise (flexion negative, the joint bends the other way).

This is the textbook analytic solution (e.g. Kulpa, Multon & Arnaldi,
*Morphology-independent representation of motions for interactive
human-like animation*, Eurographics 2005; Tolani, Goswami & Badler,
*Real-time inverse kinematics techniques for anthropomorphic limbs*, 2000),
not the paper's stepping IK (that one, eqs. 3-5 and appendix A, edits
database motion online and lives in :mod:`footsee.editing.ik`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import quat as _quat
from ..errors import ValidationError

__all__ = [
    "TwoBoneSolution",
    "two_bone",
    "reach_for_flexion",
    "planar_leg",
    "planar_leg_angles",
    "hip_drop_for_reach",
]


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-12, n, 1.0)


def reach_for_flexion(l1: float, l2: float, flexion: float) -> float:
    """Root-to-end distance of a two-bone chain whose middle joint is flexed by ``flexion`` (rad).

    Law of cosines: ``d^2 = l1^2 + l2^2 + 2 l1 l2 cos(flexion)``.

    >>> round(reach_for_flexion(1.0, 1.0, 0.0), 6)
    2.0
    >>> round(reach_for_flexion(1.0, 1.0, np.pi / 2), 6)
    1.414214
    """
    return float(np.sqrt(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * np.cos(flexion)))


@dataclass(frozen=True, eq=False)
class TwoBoneSolution:
    """World rotations of both bones (unit quaternions, xyzw), the middle and end joint positions, the flexion.

    ``flexion`` is the middle joint's bend (0 straight, radians); ``end`` is
    where the chain actually reaches (equal to the target when ``reached``).
    """

    upper: np.ndarray
    lower: np.ndarray
    middle: np.ndarray
    end: np.ndarray
    flexion: np.ndarray
    reached: np.ndarray


def _frames(n: np.ndarray, bone_dir: np.ndarray) -> np.ndarray:
    """Quaternion of the frame whose X is ``n`` and whose Y is ``-bone_dir`` (bones point along -Y at rest)."""
    y = -bone_dir
    x = _unit(n - np.sum(n * y, axis=-1, keepdims=True) * y)
    z = _quat.cross(x, y)
    return _quat.from_matrix(np.stack([x, y, z], axis=-1))  # columns


def two_bone(root: np.ndarray, target: np.ndarray, l1: float, l2: float, hinge_hint: np.ndarray,
             bend: float = 1.0, max_flexion: float = np.radians(175.0),
             min_flexion: float = 0.0) -> TwoBoneSolution:
    """Analytic two-bone IK, batched over any leading shape.

    Parameters
    ----------
    root, target
        ``(..., 3)`` world positions of the chain's root (hip, shoulder) and
        the wanted end (ankle, wrist).
    l1, l2
        Bone lengths (metres).
    hinge_hint
        ``(..., 3)`` desired world direction of the hinge axis (the bones'
        local ``X``). Only its component perpendicular to the root-target
        line is used; it must not be parallel to that line.
    bend
        ``+1`` puts the middle joint on the ``cross(u, n)`` side (a knee: in
        front for a leg pointing down with ``n`` = +X), ``-1`` on the other
        (an elbow).
    max_flexion, min_flexion
        The flexion range; a target nearer than ``max_flexion`` allows or
        farther than ``min_flexion`` allows is not reached: the end stops on
        the root-target line (``reached`` is False there).

    Returns
    -------
    TwoBoneSolution
    """
    root = np.asarray(root, dtype=float)
    target = np.asarray(target, dtype=float)
    hint = np.broadcast_to(np.asarray(hinge_hint, dtype=float), target.shape)
    if root.shape != target.shape or root.shape[-1] != 3:
        raise ValidationError(f"two_bone: root and target must both be (..., 3), got {root.shape}, {target.shape}")
    if not (l1 > 0 and l2 > 0):
        raise ValidationError(f"two_bone: bone lengths must be positive, got {l1}, {l2}")
    v = target - root
    d_want = np.linalg.norm(v, axis=-1)
    u = _unit(v)
    d_max = reach_for_flexion(l1, l2, min_flexion)
    d_min = reach_for_flexion(l1, l2, max_flexion)
    d = np.clip(d_want, d_min, d_max)
    reached = np.abs(d - d_want) <= 1e-9
    # Hinge axis: the hint made perpendicular to the root-target line.
    n = hint - np.sum(hint * u, axis=-1, keepdims=True) * u
    nn = np.linalg.norm(n, axis=-1)
    if np.any(nn < 1e-9):
        raise ValidationError("two_bone: hinge hint is parallel to the root-target line")
    n = n / nn[..., None]
    # Middle joint by the law of cosines: distance a along u, height h off it.
    a = (l1 * l1 - l2 * l2 + d * d) / (2.0 * d)
    h = np.sqrt(np.maximum(l1 * l1 - a * a, 0.0))
    side = _quat.cross(u, n) * float(np.sign(bend) or 1.0)
    middle = root + a[..., None] * u + h[..., None] * side
    end = root + d[..., None] * u
    upper_dir = (middle - root) / l1
    lower_dir = (end - middle) / l2
    upper = _frames(n, upper_dir)
    lower = _frames(n, lower_dir)
    flex = np.arccos(np.clip(np.sum(upper_dir * lower_dir, axis=-1), -1.0, 1.0))
    return TwoBoneSolution(upper, lower, middle, end, flex, reached)


def planar_leg(hip_flexion, knee_flexion, l1: float, l2: float) -> np.ndarray:
    """Ankle relative to the hip, ``(..., 3)``, for a leg moving in the sagittal plane.

    ``hip_flexion`` is the thigh's angle from straight down (positive
    forward), ``knee_flexion`` the knee bend (positive), both radians and
    measured in the world's sagittal (Y-Z) plane; x is 0.

    >>> [round(float(v), 6) + 0.0 for v in planar_leg(np.pi / 2, 0.0, 0.4, 0.4)]
    [0.0, 0.0, 0.8]
    """
    phi = np.asarray(hip_flexion, dtype=float)
    kap = np.asarray(knee_flexion, dtype=float)
    y = -l1 * np.cos(phi) - l2 * np.cos(phi - kap)
    z = l1 * np.sin(phi) + l2 * np.sin(phi - kap)
    return np.stack([np.zeros_like(y), y, z], axis=-1)


def planar_leg_angles(rel_y, rel_z, l1: float, l2: float):
    """Inverse of :func:`planar_leg`: (hip flexion, knee flexion) putting the ankle at (y, z) from the hip.

    The knee bends forward (positive flexion). Targets out of reach are
    clamped to the straight leg.

    >>> phi, kap = planar_leg_angles(-0.6, 0.2, 0.4, 0.4)
    >>> np.round(planar_leg(phi, kap, 0.4, 0.4)[1:], 6)
    array([-0.6,  0.2])
    """
    y = np.asarray(rel_y, dtype=float)
    z = np.asarray(rel_z, dtype=float)
    d = np.clip(np.hypot(y, z), abs(l1 - l2) + 1e-9, l1 + l2)
    kap = np.pi - np.arccos(np.clip((l1 * l1 + l2 * l2 - d * d) / (2 * l1 * l2), -1.0, 1.0))
    # Direction of the hip-ankle line from straight down, and the thigh's lead over it.
    line = np.arctan2(z, -y)
    lead = np.arccos(np.clip((l1 * l1 + d * d - l2 * l2) / (2 * l1 * d), -1.0, 1.0))
    return line + lead, kap


def hip_drop_for_reach(hip: np.ndarray, ankle: np.ndarray, max_reach: float) -> np.ndarray:
    """How far the hip must come down (>= 0) so that the ankle is within ``max_reach``.

    Moving the hip straight down keeps its horizontal offset ``r`` from the
    ankle, so the hip may be at most ``sqrt(max_reach^2 - r^2)`` above it.
    """
    hip = np.asarray(hip, dtype=float)
    ankle = np.asarray(ankle, dtype=float)
    r2 = (hip[..., 0] - ankle[..., 0]) ** 2 + (hip[..., 2] - ankle[..., 2]) ** 2
    allowed = np.sqrt(np.maximum(max_reach * max_reach - r2, 0.0))
    return np.maximum(hip[..., 1] - ankle[..., 1] - allowed, 0.0)
