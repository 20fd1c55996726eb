"""A take's pose made to stand quietly: feet flat on the floor below where they are, COM over the feet.

The take's first (last) frame, with both feet put flat on the floor straight
below where they are (a foot lifted in that frame -- the HDM05 "cut" takes
start and end mid-motion -- is set down), the foot's own heading kept; the
root is shifted horizontally so that the whole-body COM (Winter's segment
table, :func:`footsee.synth.anthropometry.center_of_mass`) lies on the
segment between the two feet's centres, and lowered where a leg could not
reach its foot; the legs then follow by analytic two-bone IK
(:func:`~footsee.synth.real_sessions.leg_ik.leg_ik`). The upper body keeps
the take's posture.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ...motion import Motion
from ...skeleton import site_positions
from ..anthropometry import center_of_mass
from ..pad_model import estimate_floor
from .leg_ik import SIDES, leg_ik, swing_rotation, unit

__all__ = ["FootPlan", "sole_index", "take_floor", "flat_foot_rotation", "standing_pose"]

_SOLE = ("heel", "ball", "toetip")

#: A standing leg stops this share of its length short of straight (design choice: the IK's
#: knee stays off its singular straight pose).
REACH_FRACTION = 0.98

#: A foot's centre (the sole's middle) lies this share of the foot length ahead of the ankle: the
#: ankle stands about a quarter of the foot length ahead of the heel (design choice, as the common
#: skeleton's foot); the fallback foot length (m) where the skeleton has none.
FOOT_CENTRE_FRACTION = 0.25
FALLBACK_FOOT_LENGTH = 0.25


def sole_index(sk) -> dict:
    """Site indices of the heel, ball and toe tip of each foot: ``{"l": [...], "r": [...]}``."""
    return {s: [sk.site_index(f"{n}_{s}") for n in _SOLE] for s in SIDES}


def flat_foot_rotation(motion: Motion, side: str, positions, world_q, sites) -> Rotation:
    """The ankle's world rotation with the foot flat and heading +Z (from the take's flattest frame).

    The frame where the foot's heel and ball are lowest together gives the
    foot's orientation; its heading is removed and the residual pitch of the
    heel -> ball line levelled.
    """
    sk = motion.skeleton
    si = sole_index(sk)[side]
    h = sites[:, si[0], 1]
    b = sites[:, si[1], 1]
    f = int(np.argmin(np.maximum(h, b) + 0.5 * np.abs(h - b)))
    Ra = Rotation.from_quat(world_q[f, sk.index(f"ankle_{side}")])
    hb = sites[f, si[1]] - sites[f, si[0]]
    yaw = np.arctan2(hb[0], hb[2])
    Ry = Rotation.from_rotvec([0.0, -yaw, 0.0])
    Ra = Ry * Ra
    hb = Ry.apply(hb)
    pitch = swing_rotation(hb[None], np.array([[hb[0], 0.0, hb[2]]]))
    return pitch[0] * Ra


def _foot_heading(sites_f: np.ndarray, si: list) -> float:
    """A foot's heading (rad about Y) from its heel -> toe-tip line."""
    hb = sites_f[si[2]] - sites_f[si[0]]
    return float(np.arctan2(hb[0], hb[2]))


@dataclass(frozen=True)
class FootPlan:
    """Where a standing foot goes: its ankle (world) and the ankle joint's world rotation."""

    ankle: np.ndarray  # (3,) world
    rotation: Rotation  # world rotation of the ankle joint


def _flat_ankle_height(motion: Motion, side: str, Rf: Rotation, floor: float) -> float:
    """Ankle height above the floor that puts heel and ball of a foot in rotation ``Rf`` on the floor."""
    sk = motion.skeleton
    heel = sk.sites[sk.site_index(f"heel_{side}")]
    ball = sk.sites[sk.site_index(f"ball_{side}")]
    it = sk.index(f"toe_{side}")
    # with the toe joint at its rest (identity) local rotation relative to the foot
    heel_w = Rf.apply(np.asarray(heel.offset))
    ball_w = Rf.apply(np.array(sk.offsets[it]) + np.asarray(ball.offset))
    return float(floor - 0.5 * (heel_w[1] + ball_w[1]))



def _standing_feet(motion: Motion, f: int, pos, sites, floor: float, flat: dict) -> dict:
    """Each foot flat on the floor below where it is at frame ``f``, its own heading kept."""
    sk = motion.skeleton
    si = sole_index(sk)
    feet = {}
    for s in SIDES:
        yaw = _foot_heading(sites[f], si[s])
        Rf = Rotation.from_rotvec([0.0, yaw, 0.0]) * flat[s]
        a = pos[f, sk.index(f"ankle_{s}")].copy()
        a[1] = _flat_ankle_height(motion, s, Rf, floor)
        feet[s] = FootPlan(a, Rf)
    return feet


def _com_between_feet(sk, feet: dict, pos_f: np.ndarray, root: np.ndarray) -> None:
    """Shift ``root`` horizontally so that the COM lies on the segment between the feet's centres."""
    centres = []
    for s in SIDES:
        fwd = feet[s].rotation.apply(np.array(sk.offsets[sk.index(f"toe_{s}")]))
        fwd[1] = 0.0
        length = sk.foot.length if sk.foot else FALLBACK_FOOT_LENGTH
        centres.append(feet[s].ankle + FOOT_CENTRE_FRACTION * length * unit(fwd))
    c0, c1 = centres[0][[0, 2]], centres[1][[0, 2]]
    com = center_of_mass(pos_f, sk)[[0, 2]]
    seg = c1 - c0
    lam = float(np.clip(np.dot(com - c0, seg) / max(float(np.dot(seg, seg)), 1e-12), 0.0, 1.0))
    target = c0 + lam * seg
    root[0, [0, 2]] += target - com


def _reach_drop(sk, feet: dict, ppos: np.ndarray) -> float:
    """How far the root must come down so that each leg reaches its foot (``REACH_FRACTION`` of its length)."""
    drop = 0.0
    for s in SIDES:
        ih, ik, ia = sk.index(f"hip_{s}"), sk.index(f"knee_{s}"), sk.index(f"ankle_{s}")
        reach = REACH_FRACTION * (np.linalg.norm(sk.offsets[ik]) + np.linalg.norm(sk.offsets[ia]))
        d = feet[s].ankle - ppos[ih]
        horiz = np.hypot(d[0], d[2])
        if np.linalg.norm(d) > reach:
            need = -d[1] - np.sqrt(max(reach * reach - horiz * horiz, 0.0))
            drop = max(drop, need)
    return drop


def standing_pose(motion: Motion, frame: int, floor: float | None = None, flat: dict | None = None):
    """The take's pose at ``frame`` made to stand: feet flat on the floor, COM over the feet, legs by IK.

    Returns ``(pose, feet)``: a 1-frame :class:`Motion` and ``{"l": FootPlan, "r": ...}``
    (module docstring).
    """
    sk = motion.skeleton
    pos, rw = motion.fk()
    Wq = rw.as_quat()
    sites = site_positions(sk, pos, rw)
    if floor is None:
        floor = take_floor(motion, sites)
    if flat is None:
        flat = {s: flat_foot_rotation(motion, s, pos, Wq, sites) for s in SIDES}
    si = sole_index(sk)
    f = int(frame) % motion.n_frames
    feet = _standing_feet(motion, f, pos, sites, floor, flat)
    pose = motion[f]
    root = pose.root_positions.copy()
    _com_between_feet(sk, feet, pos[f], root)
    pose = pose.with_(root_positions=root)
    drop = _reach_drop(sk, feet, pose.positions()[0])
    if drop > 0:
        root = root.copy()
        root[0, 1] -= drop
        pose = pose.with_(root_positions=root)
    rots = {s: Rotation.from_quat(feet[s].rotation.as_quat()[None]) for s in SIDES}
    pose = leg_ik(pose, {s: feet[s].ankle[None] for s in SIDES}, rots)
    # level: the lower of heel and ball of each foot exactly on the floor (the toe keeps the take's flexion)
    sp = pose.site_positions()[0]
    for s in SIDES:
        low = min(sp[si[s][0], 1], sp[si[s][1], 1])
        a = feet[s].ankle.copy()
        a[1] += floor - low
        feet[s] = FootPlan(a, feet[s].rotation)
    pose = leg_ik(pose, {s: feet[s].ankle[None] for s in SIDES}, rots)
    return pose, feet


def take_floor(motion: Motion, sites: np.ndarray) -> float:
    """The floor height of a take (:func:`~footsee.synth.pad_model.estimate_floor` on its sole sites)."""
    sk = motion.skeleton
    idx = [i for s in SIDES for i in sole_index(sk)[s]]
    sole = sites[:, idx]
    if sole.shape[0] >= 2:
        v = np.linalg.norm(np.gradient(sole, 1.0 / motion.rate, axis=0), axis=-1)
    else:
        v = np.zeros(sole.shape[:2])
    return estimate_floor(sole[..., 1], v)
