"""Analytic two-bone leg IK on a motion of the common skeleton: ankles on targets, feet in given rotations."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ...motion import Motion

__all__ = ["SIDES", "unit", "swing_rotation", "leg_ik"]

SIDES = ("l", "r")


def unit(v: np.ndarray) -> np.ndarray:
    """``v`` over its length along the last axis (zero vectors stay zero)."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-12, n, 1.0)


def swing_rotation(a: np.ndarray, b: np.ndarray) -> Rotation:
    """Smallest rotations taking directions ``a`` to ``b`` (``(N, 3)`` each)."""
    a, b = unit(a), unit(b)
    cross = np.cross(a, b)
    s = np.linalg.norm(cross, axis=-1, keepdims=True)
    c = np.sum(a * b, axis=-1, keepdims=True)
    axis = np.where(s > 1e-12, cross / np.where(s > 1e-12, s, 1.0), 0.0)
    return Rotation.from_rotvec(axis * np.arctan2(s, c))


def leg_ik(motion: Motion, ankle_targets: dict, foot_rotations: dict, hint: dict | None = None) -> Motion:
    """Analytic two-bone leg IK: put each ankle on its target and the foot in its world rotation.

    Parameters
    ----------
    motion
        On the common skeleton (``hip_l``, ``knee_l``, ``ankle_l`` ...).
    ankle_targets
        ``{"l": (T, 3), "r": (T, 3)}`` world ankle positions (a side may be absent).
    foot_rotations
        ``{"l": Rotation (T,), ...}`` world rotations of the ankle joint (the foot).
    hint
        Optional ``{"l": (T, 3)}`` bend directions for straight legs (default:
        the foot's forward direction).

    The knee stays in the plane through hip, target and its current position
    (law of cosines for the knee angle), the thigh and the shank are swung by
    the smallest rotations, the ankle's local rotation gives the foot its
    world rotation; the toe keeps its local rotation. A target out of reach is
    approached along the hip -> target line. Everything is batched over frames.
    """
    sk = motion.skeleton
    pos, rw = motion.fk()
    q = motion.quats().copy()
    W = rw.as_quat()
    for s in SIDES:
        if s not in ankle_targets:
            continue
        ih, ik, ia = sk.index(f"hip_{s}"), sk.index(f"knee_{s}"), sk.index(f"ankle_{s}")
        ip = sk.parents[ih]
        off_k, off_a = np.array(sk.offsets[ik]), np.array(sk.offsets[ia])
        l1, l2 = float(np.linalg.norm(off_k)), float(np.linalg.norm(off_a))
        H, K = pos[:, ih], pos[:, ik]
        tgt = np.asarray(ankle_targets[s], dtype=float)
        D = tgt - H
        dist = np.linalg.norm(D, axis=-1)
        u = unit(D)
        d = np.clip(dist, abs(l1 - l2) + 1e-6, (l1 + l2) * (1.0 - 1e-6))
        Rf = foot_rotations[s]
        v = (K - H) - np.sum((K - H) * u, axis=-1, keepdims=True) * u
        if hint is not None and s in hint:
            fb = np.asarray(hint[s], dtype=float)
        else:
            fb = Rf.apply(np.array(sk.offsets[sk.index(f"toe_{s}")]))
        fb = fb - np.sum(fb * u, axis=-1, keepdims=True) * u
        straight = np.linalg.norm(v, axis=-1) < 1e-3 * l1
        v = np.where(straight[:, None], fb, v)
        v = unit(v)
        cos_a = np.clip((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d), -1.0, 1.0)
        sin_a = np.sqrt(1.0 - cos_a * cos_a)
        K2 = H + l1 * (cos_a[:, None] * u + sin_a[:, None] * v)
        sw1 = swing_rotation(K - H, K2 - H)
        Rh = sw1 * Rotation.from_quat(W[:, ih])
        Rk_tmp = sw1 * Rotation.from_quat(W[:, ik])
        A_tmp = K2 + Rk_tmp.apply(off_a)
        A2 = H + d[:, None] * u
        sw2 = swing_rotation(A_tmp - K2, A2 - K2)
        Rk = sw2 * Rk_tmp
        Rp = Rotation.from_quat(W[:, ip])
        q[:, ih] = (Rp.inv() * Rh).as_quat()
        q[:, ik] = (Rh.inv() * Rk).as_quat()
        q[:, ia] = (Rk.inv() * Rf).as_quat()
    return motion.with_(rotations=Rotation.from_quat(q))
