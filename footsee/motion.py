"""Motion: a root trajectory and joint rotations at a frame rate.

Rotations are ``scipy.spatial.transform.Rotation`` of shape ``(T, J)`` (local,
in the parent's frame); root positions are ``(T, 3)`` metres in the world
(Y up, facing +Z). Operations return new objects: slicing, concatenation,
resampling to any rate (slerp per joint), mirroring by joint names, and the
paper's relative planar root (§4.1: x, z stored as frame-to-frame differences).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from . import quat as _quat
from .errors import ValidationError
from .skeleton import Skeleton, forward_kinematics, site_positions

__all__ = [
    "Motion",
    "concatenate",
    "encode_relative_root",
    "decode_relative_root",
    "slerp_rotations",
    "mirror_rotations",
]


@dataclass(frozen=True, eq=False)
class Motion:
    """Joint rotations and root positions of a skeleton sampled at ``rate`` Hz.

    Parameters
    ----------
    skeleton
        The skeleton the rotations drive.
    rotations
        Local joint rotations, ``Rotation`` of shape ``(T, J)``.
    root_positions
        ``(T, 3)`` world position of the root joint, metres.
    rate
        Frames per second.
    name, performer
        Labels: the take's name and who performed it.
    """

    skeleton: Skeleton
    rotations: Rotation
    root_positions: np.ndarray
    rate: float
    name: str = ""
    performer: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.rotations, Rotation):
            raise ValidationError(f"Motion: rotations must be a scipy Rotation, got {type(self.rotations).__name__}")
        J = self.skeleton.n_joints
        shp = self.rotations.shape
        if len(shp) != 2 or shp[1] != J:
            raise ValidationError(f"Motion {self.name!r}: rotations must have shape (T, {J}), got {shp}")
        T = shp[0]
        if T < 1:
            raise ValidationError(f"Motion {self.name!r}: no frames")
        root = np.asarray(self.root_positions, dtype=float)
        if root.shape != (T, 3):
            raise ValidationError(f"Motion {self.name!r}: root_positions must have shape ({T}, 3), got {root.shape}")
        if not np.all(np.isfinite(root)):
            bad = int(np.flatnonzero(~np.all(np.isfinite(root), axis=1))[0])
            raise ValidationError(f"Motion {self.name!r}: root position of frame {bad} is not finite")
        q = self.rotations.as_quat()
        if not np.all(np.isfinite(q)):
            bad = int(np.flatnonzero(~np.all(np.isfinite(q), axis=(1, 2)))[0])
            raise ValidationError(f"Motion {self.name!r}: rotation of frame {bad} is not finite")
        off_unit = np.abs(np.einsum("tjk,tjk->tj", q, q) - 1.0) > 2e-3  # |q| = 1 +- 1e-3
        if off_unit.any():
            t, j = (int(i) for i in np.argwhere(off_unit)[0])
            raise ValidationError(f"Motion {self.name!r}: rotation of frame {t}, joint {j} is not a unit "
                                  f"quaternion (norm {np.linalg.norm(q[t, j]):.6g})")
        if not (np.isfinite(self.rate) and self.rate > 0):
            raise ValidationError(f"Motion {self.name!r}: rate must be positive, got {self.rate!r}")
        root = root.copy()
        root.setflags(write=False)
        object.__setattr__(self, "root_positions", root)
        object.__setattr__(self, "rate", float(self.rate))

    # -- basics ----------------------------------------------------------------
    @property
    def n_frames(self) -> int:
        return int(self.rotations.shape[0])

    def __len__(self) -> int:
        return self.n_frames

    @property
    def duration(self) -> float:
        """Time from the first to the last frame, seconds."""
        return (self.n_frames - 1) / self.rate

    @property
    def times(self) -> np.ndarray:
        return np.arange(self.n_frames) / self.rate

    def quats(self) -> np.ndarray:
        """Local rotations as ``(T, J, 4)`` quaternions, scalar last (xyzw)."""
        return self.rotations.as_quat()

    def with_(self, **changes) -> "Motion":
        return replace(self, **changes)

    def __getitem__(self, item) -> "Motion":
        """Frames by slice (or one frame by int, kept as a 1-frame motion)."""
        if isinstance(item, (int, np.integer)):
            i = int(item) % self.n_frames
            item = slice(i, i + 1)
        if not isinstance(item, slice):
            raise TypeError("Motion indexing takes an int or a slice")
        if item.step not in (None, 1):
            raise ValueError("Motion slicing with a step changes the rate: use resample()")
        idx = np.arange(self.n_frames)[item]
        if idx.size == 0:
            raise ValidationError(f"Motion {self.name!r}: slice {item} selects no frames")
        return replace(self, rotations=self.rotations[idx], root_positions=self.root_positions[idx])

    # -- kinematics ------------------------------------------------------------
    def fk(self):
        """World joint positions ``(T, J, 3)`` and world rotations ``Rotation (T, J)``."""
        return forward_kinematics(self.skeleton, self.rotations, self.root_positions)

    def positions(self) -> np.ndarray:
        """World joint positions ``(T, J, 3)``."""
        return self.fk()[0]

    def site_positions(self) -> np.ndarray:
        """World positions of the skeleton's sites ``(T, S, 3)`` (heel, ball, toe tip...)."""
        pos, rw = self.fk()
        return site_positions(self.skeleton, pos, rw)

    def joint(self, role: str, side: str | None = None) -> int:
        """Index of a joint by role (``"hip"``, ``"knee"``, ``"ankle"``, ``"toe"``, ``"pelvis"``...)."""
        return self.skeleton.role(role, side)

    def joint_positions(self, role: str, side: str | None = None) -> np.ndarray:
        """World positions ``(T, 3)`` of the joint that plays ``role`` on ``side``."""
        return self.positions()[:, self.joint(role, side)]

    # -- time ------------------------------------------------------------------
    def sample(self, times: np.ndarray) -> "Motion":
        """The motion at arbitrary times (seconds from frame 0), slerp per joint.

        Times outside the motion are clamped to its first and last frames. The
        result's rate is ``self.rate`` unless the times are evenly spaced.
        """
        t = np.asarray(times, dtype=float)
        if t.ndim != 1 or t.size == 0:
            raise ValidationError("Motion.sample: times must be a non-empty 1-D array")
        u = np.clip(t * self.rate, 0.0, self.n_frames - 1)
        rots = slerp_rotations(self.rotations, u)
        i0 = np.floor(u).astype(int)
        i1 = np.minimum(i0 + 1, self.n_frames - 1)
        w = (u - i0)[:, None]
        root = (1 - w) * self.root_positions[i0] + w * self.root_positions[i1]
        rate = self.rate
        if t.size > 1:
            d = np.diff(t)
            if np.allclose(d, d[0], rtol=1e-9, atol=1e-12) and d[0] > 0:
                rate = 1.0 / d[0]
        return replace(self, rotations=rots, root_positions=root, rate=rate)

    def resample(self, rate: float) -> "Motion":
        """The motion at another frame rate over the same time span (slerp per joint)."""
        if not (rate > 0):
            raise ValidationError(f"Motion.resample: rate must be positive, got {rate!r}")
        n = int(np.floor(self.duration * rate + 1e-9)) + 1
        out = self.sample(np.arange(n) / rate)
        return replace(out, rate=float(rate))

    # -- space -----------------------------------------------------------------
    def mirror(self) -> "Motion":
        """Left/right mirror image (x -> -x), names swapped by the skeleton's mirror map.

        FK of the result equals the reflected FK of the original with left and
        right joints swapped.
        """
        m = self.skeleton.mirror_map()
        q = mirror_rotations(self.quats()[:, m])
        root = self.root_positions * np.array([-1.0, 1.0, 1.0])
        return replace(self, skeleton=self.skeleton.mirrored(), rotations=Rotation.from_quat(q),
                       root_positions=root, name=(self.name + "_mirror") if self.name else "")

    def relative_root(self) -> np.ndarray:
        """The root as the paper stores it (§4.1): ``(T, 3)`` of (dx, y, dz); row 0 absolute."""
        return encode_relative_root(self.root_positions)

    @classmethod
    def from_relative_root(cls, skeleton: Skeleton, rotations: Rotation, relative_root: np.ndarray,
                           rate: float, **kw) -> "Motion":
        return cls(skeleton, rotations, decode_relative_root(relative_root), rate, **kw)


def encode_relative_root(root_positions: np.ndarray) -> np.ndarray:
    """Planar root (x, z) as frame-to-frame differences, height y absolute (§4.1).

    Row 0 keeps the absolute start so that decoding is exact.

    >>> p = np.array([[1.0, 0.9, 2.0], [1.5, 0.9, 2.0], [1.5, 0.8, 3.0]])
    >>> encode_relative_root(p)
    array([[1. , 0.9, 2. ],
           [0.5, 0.9, 0. ],
           [0. , 0.8, 1. ]])
    """
    p = np.asarray(root_positions, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValidationError(f"encode_relative_root: expected (T, 3), got {p.shape}")
    out = p.copy()
    out[1:, 0] = np.diff(p[:, 0])
    out[1:, 2] = np.diff(p[:, 2])
    return out


def decode_relative_root(relative: np.ndarray) -> np.ndarray:
    """Inverse of :func:`encode_relative_root`: accumulate the (dx, dz) differences."""
    r = np.asarray(relative, dtype=float)
    if r.ndim != 2 or r.shape[1] != 3:
        raise ValidationError(f"decode_relative_root: expected (T, 3), got {r.shape}")
    out = r.copy()
    out[:, 0] = np.cumsum(r[:, 0])
    out[:, 2] = np.cumsum(r[:, 2])
    return out


def slerp_rotations(rotations: Rotation, u: np.ndarray) -> Rotation:
    """Per-joint slerp of ``(T, J)`` rotations at fractional frame indices ``u`` -> ``(len(u), J)``.

    :func:`footsee.quat.interpolate_frames` (the project's one slerp) on the
    rotations' quaternions: shortest arc, ``u`` clamped to ``[0, T - 1]``.
    """
    return Rotation.from_quat(_quat.interpolate_frames(rotations.as_quat(), u))


def mirror_rotations(q: np.ndarray) -> np.ndarray:
    """Reflect xyzw quaternions across the YZ plane (x -> -x): (x, y, z, w) -> (x, -y, -z, w)."""
    q = np.array(q, dtype=float, copy=True)
    q[..., 1] *= -1
    q[..., 2] *= -1
    return q


def concatenate(motions: Sequence[Motion], name: str | None = None) -> Motion:
    """Frames of several motions one after another (same skeleton and rate)."""
    if not motions:
        raise ValidationError("concatenate: no motions")
    first = motions[0]
    for m in motions[1:]:
        if m.skeleton.names != first.skeleton.names or not np.allclose(m.skeleton.offsets, first.skeleton.offsets):
            raise ValidationError(f"concatenate: motion {m.name!r} has another skeleton than {first.name!r}")
        if abs(m.rate - first.rate) > 1e-9:
            raise ValidationError(f"concatenate: rates differ ({first.rate} vs {m.rate}); resample first")
    q = np.concatenate([m.quats() for m in motions], axis=0)
    root = np.concatenate([m.root_positions for m in motions], axis=0)
    return replace(first, rotations=Rotation.from_quat(q), root_positions=root,
                   name=first.name if name is None else name)
