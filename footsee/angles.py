"""Clinical joint angles of the legs from joint positions (paper Fig. 4).

Computed geometrically from world joint positions, so they mean the same on
any skeleton whatever its joint-frame convention (the common procedural
skeleton, retargeted HDM05 or Bandai takes):

* knee flexion: angle between thigh (hip -> knee) and shank (knee -> ankle),
  0 when straight, positive when bent;
* ankle flexion: how much the angle between the shank (ankle -> knee) and the
  foot (ankle -> toe joint) has closed from the skeleton's rest pose (its
  offsets, every rotation the identity), positive in dorsiflexion (toes toward
  the shin), negative in plantarflexion: 0 in the rest pose, whatever height
  the skeleton's toe joint has above the sole;
* hip flexion-extension, abduction-adduction and axial rotation: the thigh in
  the pelvis frame (lateral axis from the right to the left hip, up from the
  hips' midpoint to the spine, forward = lateral x up); flexion positive
  forward, abduction positive away from the midline, axial rotation positive
  internal (the foot turned toward the midline), measured about the thigh.
All angles in radians.
"""

from __future__ import annotations

import numpy as np

__all__ = ["pelvis_frame", "knee_flexion", "ankle_flexion", "hip_angles", "leg_angles"]


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-12, n, 1.0)


def pelvis_frame(positions: np.ndarray, skeleton) -> np.ndarray:
    """``(T, 3, 3)`` rotation matrices whose columns are the pelvis's (left, up, forward) axes."""
    hl = positions[:, skeleton.role("hip", "left")]
    hr = positions[:, skeleton.role("hip", "right")]
    x = _unit(hl - hr)
    mid = 0.5 * (hl + hr)
    up = positions[:, skeleton.role("spine")] - mid
    if np.all(np.linalg.norm(up, axis=-1) < 1e-9):
        up = np.broadcast_to([0.0, 1.0, 0.0], x.shape)
    up = _unit(up - np.sum(up * x, axis=-1, keepdims=True) * x)
    z = np.cross(x, up)
    return np.stack([x, up, z], axis=-1)


def knee_flexion(positions: np.ndarray, skeleton, side: str) -> np.ndarray:
    """Knee flexion angle ``(T,)``: 0 for a straight leg."""
    h = positions[:, skeleton.role("hip", side)]
    k = positions[:, skeleton.role("knee", side)]
    a = positions[:, skeleton.role("ankle", side)]
    u, v = _unit(k - h), _unit(a - k)
    return np.arccos(np.clip(np.sum(u * v, axis=-1), -1.0, 1.0))


def _shank_foot_angle(knee, ankle, toe) -> np.ndarray:
    u, v = _unit(knee - ankle), _unit(toe - ankle)
    return np.arccos(np.clip(np.sum(u * v, axis=-1), -1.0, 1.0))


def ankle_flexion(positions: np.ndarray, skeleton, side: str) -> np.ndarray:
    """Ankle flexion ``(T,)``: the rest pose's shank-foot angle minus this one, positive in dorsiflexion."""
    kj, aj, tj = (skeleton.role(r, side) for r in ("knee", "ankle", "toe"))
    rp = _rest_positions(skeleton)
    rest = float(_shank_foot_angle(rp[kj], rp[aj], rp[tj]))
    return rest - _shank_foot_angle(positions[:, kj], positions[:, aj], positions[:, tj])


def _rest_positions(skeleton) -> np.ndarray:
    """Joint positions ``(J, 3)`` of the rest pose (every rotation the identity): the offsets summed down the tree."""
    off = np.asarray(skeleton.offsets, dtype=float)
    pos = np.zeros_like(off)
    for j, p in enumerate(skeleton.parents):  # parents come before their children
        pos[j] = off[j] + (pos[p] if p >= 0 else 0.0)
    return pos


def hip_angles(positions: np.ndarray, skeleton, side: str):
    """Hip (flexion, abduction, rotation), each ``(T,)``, of the thigh in the pelvis frame."""
    R = pelvis_frame(positions, skeleton)
    h = positions[:, skeleton.role("hip", side)]
    k = positions[:, skeleton.role("knee", side)]
    a = positions[:, skeleton.role("ankle", side)]
    t = positions[:, skeleton.role("toe", side)]
    d = np.einsum("tji,tj->ti", R, _unit(k - h))  # thigh in pelvis coordinates (left, up, fwd)
    sgn = 1.0 if side.lower().startswith("l") else -1.0
    flex = np.arctan2(d[:, 2], -d[:, 1])
    abd = np.arctan2(sgn * d[:, 0], np.hypot(d[:, 1], d[:, 2]))
    # Axial rotation: the foot's forward direction vs the pelvis forward, both
    # projected on the plane perpendicular to the thigh.
    axis = _unit(k - h)
    foot = t - a
    fwd = R[:, :, 2]

    def proj(v):
        return _unit(v - np.sum(v * axis, axis=-1, keepdims=True) * axis)

    pf, pp = proj(foot), proj(fwd)
    s = np.sum(np.cross(pp, pf) * axis, axis=-1)
    c = np.sum(pp * pf, axis=-1)
    # The thigh points down, so a positive turn about it turns the toes toward
    # -X: internal rotation for the left leg, external for the right.
    rot = sgn * np.arctan2(s, c)
    return flex, abd, rot


def leg_angles(motion, side: str) -> dict[str, np.ndarray]:
    """All Fig. 4 angles of one leg of a motion, in degrees, keyed by name."""
    pos = motion.positions()
    flex, abd, rot = hip_angles(pos, motion.skeleton, side)
    return {
        "knee flexion": np.degrees(knee_flexion(pos, motion.skeleton, side)),
        "hip flexion": np.degrees(flex),
        "hip abduction": np.degrees(abd),
        "hip rotation": np.degrees(rot),
        "ankle flexion": np.degrees(ankle_flexion(pos, motion.skeleton, side)),
    }
