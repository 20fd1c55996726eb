"""The BVH reader's result, :class:`BvhTake`, and the format's constants."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
from scipy.spatial.transform import Rotation

from ...motion import Motion
from ...skeleton import site_positions

__all__ = ["BvhTake", "ROTATION_ORDERS", "DEFAULT_SCALE", "BANDAI_ROLES", "CHANNELS", "AXIS"]

#: The six proper Euler orders a joint may use (intrinsic, in channel order).
ROTATION_ORDERS = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")
#: BVH length unit to metres: the Bandai takes are in centimetres.
DEFAULT_SCALE = 0.01

#: Role -> joint name for the Bandai-Namco takes (a BVH joint sits where its
#: segment starts: ``UpperLeg_L`` is the left hip). Pass as ``roles=`` to the readers.
BANDAI_ROLES: dict[str, str] = {
    "pelvis": "Hips", "spine": "Spine", "chest": "Chest", "neck": "Neck", "head": "Head",
    **{f"{role}_{s}": f"{name}_{s.upper()}" for s in ("l", "r") for role, name in (
        ("hip", "UpperLeg"), ("knee", "LowerLeg"), ("ankle", "Foot"), ("toe", "Toes"),
        ("clavicle", "Shoulder"), ("shoulder", "UpperArm"), ("elbow", "LowerArm"), ("wrist", "Hand"))},
}


#: Canonical channel names by their lower-case spelling.
CHANNELS = {f"{a}{k}".lower(): f"{a}{k}" for a in "XYZ" for k in ("position", "rotation")}
AXIS = {"X": 0, "Y": 1, "Z": 2}


@dataclass(frozen=True, eq=False)
class BvhTake:
    """A BVH file's contents, faithfully, next to the :class:`Motion` built from it.

    Attributes
    ----------
    motion
        The take as a Motion (metres, radians); see the module docstring for
        how translating non-root joints are represented.
    channels
        Per joint, the channel names in file order (``("Xposition", ...,
        "Yrotation")``).
    offsets
        ``(J, 3)`` the file's OFFSETs in metres (the skeleton's may differ for
        translating joints).
    root_positions
        ``(T, 3)`` the root's position per frame as the file has it, metres.
    translations
        Joint name -> ``(T, 3)`` per-frame translation (metres) of every
        non-root joint whose position channels are not just its OFFSET.
    folded
        Name of the joint whose translation was folded into the motion's root
        trajectory, or ``None``.
    path
        The file read, if any.
    """

    motion: Motion
    channels: tuple[tuple[str, ...], ...]
    offsets: np.ndarray
    root_positions: np.ndarray
    translations: Mapping[str, np.ndarray] = field(default_factory=dict)
    folded: str | None = None
    path: str | None = None

    @property
    def rotation_orders(self) -> tuple[str, ...]:
        """Per joint, the rotation axes in channel order (``"ZXY"``; ``""`` if none)."""
        return tuple("".join(c[0] for c in ch if c.endswith("rotation")) for ch in self.channels)

    def fk(self):
        """Exact FK with the per-frame translations: positions ``(T, J, 3)``, world ``Rotation (T, J)``."""
        sk = self.motion.skeleton
        T, J = self.motion.n_frames, sk.n_joints
        offs = np.broadcast_to(self.offsets, (T, J, 3)).copy()
        for name, tr in self.translations.items():
            offs[:, sk.index(name)] = tr
        q_local = self.motion.rotations.as_quat()
        q_world = np.empty_like(q_local)
        pos = np.empty((T, J, 3))
        q_world[:, 0] = q_local[:, 0]
        pos[:, 0] = self.root_positions
        for j in range(1, J):
            p = sk.parents[j]
            rp = Rotation.from_quat(q_world[:, p])
            pos[:, j] = pos[:, p] + rp.apply(offs[:, j])
            q_world[:, j] = (rp * Rotation.from_quat(q_local[:, j])).as_quat()
        return pos, Rotation.from_quat(q_world)

    def positions(self) -> np.ndarray:
        """Exact world joint positions ``(T, J, 3)`` (metres), per-frame translations included."""
        return self.fk()[0]

    def site_positions(self) -> np.ndarray:
        """Exact world positions ``(T, S, 3)`` of the skeleton's sites (the End Sites)."""
        pos, rw = self.fk()
        return site_positions(self.motion.skeleton, pos, rw)

