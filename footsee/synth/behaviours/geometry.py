"""A subject's skeleton as the behaviours' solve sees it, and the small rotations they compose.

:func:`geometry` reads the bone lengths and the foot's sole sites of a
common skeleton (§4.1's 21 joints) once per skeleton; :class:`Q` is a
batch of unit quaternions (xyzw, :mod:`footsee.quat`) with the few
``Rotation`` methods the solve needs, in plain numpy. World frame: Y up,
the subject faces +Z, +X is the subject's left.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ... import quat
from ...skeleton import COMMON_JOINTS, Skeleton
from ..legik import reach_for_flexion
from .params import SOLVE

__all__ = ["SIDES", "SIDE_INDEX", "SIDE_SIGN", "JOINT", "X_AXIS", "Y_AXIS", "Z_AXIS", "Geometry", "geometry",
           "Q", "rx", "ry", "euler", "foot_rotation", "sole_middle"]

SIDES = ("left", "right")
SIDE_INDEX = {"left": 0, "right": 1}
SIDE_SIGN = {"left": 1.0, "right": -1.0}  # +X is the subject's left
JOINT = {n: i for i, n in enumerate(COMMON_JOINTS)}
X_AXIS = np.array([1.0, 0.0, 0.0])
Y_AXIS = np.array([0.0, 1.0, 0.0])
Z_AXIS = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True, eq=False)
class Geometry:
    """Bone offsets and lengths of a common skeleton, the foot's sites in the ankle frame (metres)."""

    sk: Skeleton
    H: float
    hip_off: np.ndarray  # (2, 3) pelvis -> hip
    l1: float
    l2: float
    toe_off: np.ndarray  # ankle -> toe joint (ankle frame)
    heel: np.ndarray  # heel site, ankle frame
    ball: np.ndarray  # ball site, ankle frame (toe flat)
    mtp: np.ndarray  # toe joint (metatarsophalangeal), ankle frame: the forefoot's rolling axis
    toetip: np.ndarray  # toe tip, ankle frame (toe flat)
    centre: np.ndarray  # sole middle, ankle frame
    ankle_h: float
    spine_off: np.ndarray
    chest_off: np.ndarray
    neck_off: np.ndarray
    head_off: np.ndarray
    clav_off: np.ndarray  # (2, 3)
    sh_off: np.ndarray  # (2, 3)
    lu: float
    lf: float
    stance_max_reach: float  # planted legs keep the knee bent at least this much


@lru_cache(maxsize=16)
def geometry(sk: Skeleton) -> Geometry:
    """The :class:`Geometry` of a common skeleton (cached per skeleton)."""
    off = np.array(sk.offsets)
    H = float(sk.height())
    site = {s.name: np.asarray(s.offset, float) for s in sk.sites}
    toe_off = off[JOINT["toe_l"]].copy()
    toe_off[0] = 0.0
    heel = site["heel_l"].copy()
    ball = toe_off + site["ball_l"]
    toetip = toe_off + site["toetip_l"]
    centre = np.array([0.0, heel[1], 0.5 * (heel[2] + toetip[2])])
    l1 = float(np.linalg.norm(off[JOINT["knee_l"]]))
    l2 = float(np.linalg.norm(off[JOINT["ankle_l"]]))
    return Geometry(
        sk=sk, H=H,
        hip_off=np.stack([off[JOINT["hip_l"]], off[JOINT["hip_r"]]]),
        l1=l1, l2=l2, toe_off=toe_off, heel=heel, ball=ball, mtp=toe_off.copy(), toetip=toetip, centre=centre,
        ankle_h=float(-heel[1]),
        spine_off=off[JOINT["spine"]], chest_off=off[JOINT["chest"]], neck_off=off[JOINT["neck"]],
        head_off=off[JOINT["head"]],
        clav_off=np.stack([off[JOINT["clavicle_l"]], off[JOINT["clavicle_r"]]]),
        sh_off=np.stack([off[JOINT["shoulder_l"]], off[JOINT["shoulder_r"]]]),
        lu=float(np.linalg.norm(off[JOINT["elbow_l"]])), lf=float(np.linalg.norm(off[JOINT["wrist_l"]])),
        stance_max_reach=reach_for_flexion(l1, l2, np.radians(SOLVE.stance_min_knee_flexion_deg)),
    )


class Q:
    """Batched unit quaternions (xyzw) with the few ``Rotation`` methods the solve needs, in plain numpy."""

    __slots__ = ("q",)

    def __init__(self, q):
        self.q = np.asarray(q, dtype=float)

    def __mul__(self, other: "Q") -> "Q":
        return Q(quat.mul(self.q, other.q))

    def inv(self) -> "Q":
        return Q(quat.inv(self.q))

    def apply(self, v) -> np.ndarray:
        return quat.rotate(self.q, np.asarray(v, dtype=float))

    def as_quat(self) -> np.ndarray:
        return self.q


def rx(a) -> Q:
    """Rotations by ``a`` (rad) about X (pitch: + leans forward, + flexes a toe up)."""
    return Q(quat.from_axis_angle(X_AXIS, a))


def ry(a) -> Q:
    """Rotations by ``a`` (rad) about Y (yaw: + turns toward +X, the subject's left)."""
    return Q(quat.from_axis_angle(Y_AXIS, a))


def euler(e) -> Q:
    """yaw (about Y), pitch (about X, + leans forward), roll (about Z, + tilts the top to -X): R_y R_x R_z."""
    e = np.asarray(e, dtype=float)
    return ry(e[..., 0]) * rx(e[..., 1]) * Q(quat.from_axis_angle(Z_AXIS, e[..., 2]))


def foot_rotation(yaw, pitch) -> Q:
    """A foot's world rotation from its yaw and pitch (no roll: the sole stays level across)."""
    return ry(yaw) * rx(pitch)


def sole_middle(g: Geometry, ankle, yaw) -> np.ndarray:
    """The middle of a flat sole (xz) for a foot's ankle position and yaw."""
    c = np.asarray(ankle, dtype=float) + foot_rotation(np.array([float(yaw)]), np.zeros(1)).apply(g.centre)[0]
    return c[[0, 2]]
