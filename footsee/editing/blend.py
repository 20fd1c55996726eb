"""Transitions between motions: per-joint slerp blends and displacement mapping (§6).

The paper moves the avatar from the motion it is playing into the next one
without a visible jump. Two tools are here:

* :func:`blend_transition` cross-fades the two motions over ``length`` frames
  with a C1 ease-in/out weight, slerping every joint's local rotation.
* :func:`displacement_map` / :func:`displacement_transition` (the paper's
  transition method): the pose difference between the end of the current
  motion and the start of the next is added to the next motion as a smoothly
  decaying displacement, so the next motion starts exactly where the current
  one leaves off and returns to its own poses after ``length`` frames.

In both, the planar root is handled through the relative root (§4.1): the new
motion's planar root path continues from where the avatar is (its frame-to-
frame differences are accumulated from the avatar's position), optionally
turned about the vertical so its facing matches the avatar's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.spatial.transform import Rotation

from .. import quat as _quat
from ..errors import ValidationError
from ..motion import Motion

__all__ = [
    "smoothstep",
    "cosine_ease",
    "ease_function",
    "EASE_MAX_SLOPE",
    "slerp_poses",
    "heading",
    "yaw_rotation",
    "align_heading",
    "planar_velocities",
    "transition_weights",
    "blend_transition",
    "PoseDelta",
    "pose_difference",
    "displacement_weights",
    "displacement_map",
    "displacement_transition",
]


# --------------------------------------------------------------------------- weights
def smoothstep(t):
    """``3 t^2 - 2 t^3`` on ``[0, 1]`` (clamped outside): C1, zero slope at both ends, max slope 1.5."""
    t = np.clip(np.asarray(t, dtype=float), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def cosine_ease(t):
    """``(1 - cos(pi t)) / 2`` on ``[0, 1]`` (clamped outside): C1, max slope pi/2."""
    t = np.clip(np.asarray(t, dtype=float), 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(np.pi * t)


_EASES: dict[str, Callable] = {"smoothstep": smoothstep, "cosine": cosine_ease}
#: Largest derivative of each ease profile on [0, 1] (for per-frame change bounds).
EASE_MAX_SLOPE = {"smoothstep": 1.5, "cosine": np.pi / 2}


def ease_function(ease: str) -> Callable:
    """The ease profile named ``"smoothstep"`` or ``"cosine"``."""
    try:
        return _EASES[ease]
    except KeyError:
        raise ValidationError(f"unknown ease {ease!r}; choose one of {sorted(_EASES)}") from None


# --------------------------------------------------------------------------- rotations
def slerp_poses(a: Rotation, b: Rotation, w) -> Rotation:
    """Per-joint spherical interpolation ``a -> b`` with weight ``w`` (0 gives ``a``, 1 gives ``b``).

    ``a`` and ``b`` are rotations of one shape (e.g. ``(J,)`` poses or ``(T, J)``
    motions); ``w`` broadcasts against that shape (a scalar, ``(T, 1)`` per
    frame, ``(J,)`` per joint...). :func:`footsee.quat.slerp` (``a exp(w
    log(a^-1 b))`` along the shortest arc) on their quaternions.
    """
    if a.shape != b.shape:
        raise ValidationError(f"slerp_poses: shapes differ, {a.shape} vs {b.shape}")
    w = np.broadcast_to(np.asarray(w, dtype=float), a.shape)
    return Rotation.from_quat(_quat.slerp(a.as_quat(), b.as_quat(), w))


def heading(rotations: Rotation) -> np.ndarray:
    """Facing angle about +Y of rotations (radians): ``atan2(f_x, f_z)`` of the rotated +Z axis."""
    f = rotations.apply(np.array([0.0, 0.0, 1.0]))
    return np.arctan2(f[..., 0], f[..., 2])


def yaw_rotation(angle) -> Rotation:
    """Rotation(s) by ``angle`` radians about +Y (turns +Z towards +X for positive angles)."""
    ang = np.asarray(angle, dtype=float)
    return Rotation.from_rotvec(ang[..., None] * np.array([0.0, 1.0, 0.0]))


def _turned(motion: Motion, yaw: float, pivot: np.ndarray) -> Motion:
    """The motion turned by ``yaw`` about the vertical through ``pivot`` (x, z)."""
    if yaw == 0.0:
        return motion
    R = yaw_rotation(yaw)
    q = motion.quats().copy()
    q[:, 0] = (R * Rotation.from_quat(q[:, 0])).as_quat()
    root = motion.root_positions.copy()
    rel = root - np.array([pivot[0], 0.0, pivot[1]])
    rel[:, 1] = 0.0
    root[:, [0, 2]] = R.apply(rel)[:, [0, 2]] + np.asarray(pivot)[None, :]
    return motion.with_(rotations=Rotation.from_quat(q), root_positions=root)


def align_heading(motion: Motion, frame: int, target: float) -> Motion:
    """The motion turned about the vertical through its root at ``frame`` so that its heading there is ``target``."""
    h = _root_heading(motion, frame)
    pivot = motion.root_positions[int(frame), [0, 2]]
    return _turned(motion, _wrap(target - h), pivot)


def _wrap(a: float) -> float:
    return float((a + np.pi) % (2 * np.pi) - np.pi)


def _root_heading(motion: Motion, frame: int) -> float:
    q = motion.quats()[int(frame), 0]
    return float(heading(Rotation.from_quat(q)))


def planar_velocities(root_positions: np.ndarray) -> np.ndarray:
    """Per-frame planar root steps ``(T, 2)`` (dx, dz), the relative root of §4.1.

    Row ``i >= 1`` is ``p_i - p_{i-1}``; row 0 (which has no predecessor) repeats
    row 1; a single frame gives zeros.
    """
    p = np.asarray(root_positions, dtype=float)[:, [0, 2]]
    v = np.zeros_like(p)
    if len(p) > 1:
        v[1:] = np.diff(p, axis=0)
        v[0] = v[1]
    return v


# --------------------------------------------------------------------------- cross-fade
def transition_weights(length: int, ease: str = "smoothstep") -> np.ndarray:
    """Weights of the ``length`` transition frames: ``ease((k + 1) / (length + 1))``, k = 0..length-1.

    Strictly between 0 and 1, so the last frame before the transition is pure
    ``a`` and the first after it pure ``b``; consecutive weights differ by at
    most ``EASE_MAX_SLOPE[ease] / (length + 1)``.
    """
    if length < 0:
        raise ValidationError(f"transition length must be >= 0, got {length}")
    return ease_function(ease)((np.arange(length) + 1.0) / (length + 1.0))


def _join(pieces: list[Rotation]) -> Rotation:
    """Rotations one after another along the frame axis (exact: no renormalization)."""
    return pieces[0] if len(pieces) == 1 else Rotation.concatenate(pieces)


def _check_same(a: Motion, b: Motion, what: str) -> None:
    if a.skeleton.names != b.skeleton.names:
        raise ValidationError(f"{what}: motions {a.name!r} and {b.name!r} have different skeletons")
    if abs(a.rate - b.rate) > 1e-9:
        raise ValidationError(f"{what}: rates differ ({a.rate} vs {b.rate}); resample first")


def blend_transition(a: Motion, b: Motion, at_a: int, at_b: int, length: int, *,
                     ease: str = "smoothstep", align_facing: bool = False) -> Motion:
    """Cross-fade from ``a`` (at frame ``at_a``) into ``b`` (from frame ``at_b``) over ``length`` frames.

    The output holds ``a[:at_a]``, then ``length`` blended frames, then
    ``b[at_b + length:]``. Transition frame ``k`` slerps every joint between
    ``a[at_a + k]`` and ``b[at_b + k]`` with weight ``w_k`` of
    :func:`transition_weights` (C1 ease-in/out); ``a`` frames past its end hold
    its last frame. The root height is blended linearly with the same weight;
    the planar root is built from blended planar steps (relative root),
    accumulated from ``a``'s root at ``at_a - 1``, so the path continues from
    where the avatar is, and ``b``'s remaining steps follow.

    Parameters
    ----------
    a, b
        Motions with the same skeleton and rate.
    at_a
        First frame of ``a`` replaced by the transition, ``0 <= at_a <= len(a)``.
    at_b
        Frame of ``b`` the transition starts from; ``at_b + length <= len(b)``.
    length
        Number of transition frames (0 is a hard cut with root continuity).
    ease
        ``"smoothstep"`` or ``"cosine"``.
    align_facing
        Turn ``b`` about the vertical so that its root heading at ``at_b``
        matches ``a``'s at ``at_a - 1`` (or ``at_a`` when ``at_a == 0``).
    """
    _check_same(a, b, "blend_transition")
    Ta, Tb = a.n_frames, b.n_frames
    at_a, at_b, length = int(at_a), int(at_b), int(length)
    if not (0 <= at_a <= Ta):
        raise ValidationError(f"blend_transition: at_a={at_a} outside 0..{Ta}")
    if not (0 <= at_b and at_b + length <= Tb):
        raise ValidationError(f"blend_transition: at_b={at_b} + length={length} exceeds b's {Tb} frames")
    if at_a == 0 and at_b + length == Tb and length == 0:
        raise ValidationError("blend_transition: the result would have no frames")
    ref = max(at_a - 1, 0)
    if align_facing:
        b = align_heading(b, at_b, _root_heading(a, min(ref, Ta - 1)))
    w = transition_weights(length, ease)
    ia = np.minimum(at_a + np.arange(length), Ta - 1)
    ib = at_b + np.arange(length)
    pieces = []
    if at_a > 0:
        pieces.append(a.rotations[:at_a])
    if length > 0:
        pieces.append(slerp_poses(a.rotations[ia], b.rotations[ib], w[:, None]))
    if at_b + length < Tb:
        pieces.append(b.rotations[at_b + length:])
    rots = _join(pieces)

    va = planar_velocities(a.root_positions)
    va_tr = np.where((at_a + np.arange(length) < Ta)[:, None], va[ia], 0.0)
    vb = planar_velocities(b.root_positions)
    v_tr = (1 - w)[:, None] * va_tr + w[:, None] * vb[ib]
    v_rest = vb[at_b + length:]
    y_tr = (1 - w) * a.root_positions[ia, 1] + w * b.root_positions[ib, 1]

    n_out = at_a + length + (Tb - at_b - length)
    root = np.empty((n_out, 3))
    root[:at_a] = a.root_positions[:at_a]
    start = a.root_positions[at_a - 1, [0, 2]] if at_a > 0 else a.root_positions[0, [0, 2]]
    steps = np.concatenate([v_tr, v_rest], axis=0)
    if at_a == 0 and len(steps):
        steps = steps.copy()
        steps[0] = 0.0  # nothing to step from: the first frame sits at a's start
    root[at_a:, [0, 2]] = start[None, :] + np.cumsum(steps, axis=0)
    root[at_a:at_a + length, 1] = y_tr
    root[at_a + length:, 1] = b.root_positions[at_b + length:, 1]
    name = f"{a.name}->{b.name}" if (a.name or b.name) else ""
    return a.with_(rotations=rots, root_positions=root, name=name)


# --------------------------------------------------------------------------- displacement mapping
@dataclass(frozen=True, eq=False)
class PoseDelta:
    """A pose displacement: per-joint rotations ``(J,)`` left-multiplied onto local rotations, and a root offset.

    Applied with weight ``w``: ``q_j <- exp(w log D_j) q_j`` and
    ``root <- root + w * root_offset``.
    """

    rotations: Rotation
    root_offset: np.ndarray

    def __post_init__(self) -> None:
        if len(self.rotations.shape) != 1:
            raise ValidationError(f"PoseDelta: rotations must have shape (J,), got {self.rotations.shape}")
        r = np.asarray(self.root_offset, dtype=float)
        if r.shape != (3,):
            raise ValidationError(f"PoseDelta: root_offset must be a 3-vector, got shape {r.shape}")
        object.__setattr__(self, "root_offset", r)

    @property
    def angles(self) -> np.ndarray:
        """Per-joint magnitude of the displacement (radians)."""
        return self.rotations.magnitude()


def pose_difference(target: Rotation, pose: Rotation, target_root=None, pose_root=None) -> PoseDelta:
    """The displacement taking ``pose`` onto ``target``: ``D_j = target_j pose_j^-1``.

    Rotations are ``(J,)`` local poses; the root offset is ``target_root -
    pose_root`` (zeros when not given).
    """
    if target.shape != pose.shape or len(target.shape) != 1:
        raise ValidationError(f"pose_difference: poses must both be (J,), got {target.shape} and {pose.shape}")
    D = target * pose.inv()
    if target_root is None or pose_root is None:
        off = np.zeros(3)
    else:
        off = np.asarray(target_root, dtype=float) - np.asarray(pose_root, dtype=float)
    return PoseDelta(D, off)


def displacement_weights(n_frames: int, start: int, length: int, ease: str = "smoothstep") -> np.ndarray:
    """Weight of the displacement per frame: 0 before ``start``, ``1 - ease((t - start) / length)`` after.

    It is 1 at ``start`` and reaches 0 at ``start + length`` with zero slope
    at both ends (C1); ``length = 0`` applies the displacement at ``start`` only.
    """
    t = np.arange(n_frames, dtype=float) - start
    if length <= 0:
        return (t == 0).astype(float)
    w = 1.0 - ease_function(ease)(t / length)
    w[t < 0] = 0.0
    return w


def displacement_map(motion: Motion, target_pose_delta: PoseDelta, start: int, length: int, *,
                     ease: str = "smoothstep") -> Motion:
    """Add a smoothly decaying displacement to a motion (displacement mapping, §6).

    Frame ``t`` gets ``q_j <- exp(w_t log D_j) q_j`` and ``root <- root + w_t
    offset`` with ``w_t`` from :func:`displacement_weights`: the full delta at
    frame ``start``, decaying to nothing at ``start + length``; frames before
    ``start`` are untouched. The per-frame joint change grows by at most
    ``EASE_MAX_SLOPE[ease] * |D_j| / length``.
    """
    J = motion.skeleton.n_joints
    if target_pose_delta.rotations.shape != (J,):
        raise ValidationError(f"displacement_map: delta has {target_pose_delta.rotations.shape} rotations, motion {J} joints")
    if not (0 <= start < motion.n_frames):
        raise ValidationError(f"displacement_map: start={start} outside 0..{motion.n_frames - 1}")
    w = displacement_weights(motion.n_frames, int(start), int(length), ease)
    on = np.flatnonzero(w > 0)
    lo, hi = int(on[0]), int(on[-1]) + 1  # frames outside [lo, hi) are kept bit for bit
    rv = target_pose_delta.rotations.as_rotvec()  # (J, 3)
    Dw = Rotation.from_rotvec(w[lo:hi, None, None] * rv[None])
    pieces = [motion.rotations[:lo]] if lo > 0 else []
    pieces.append(Dw * motion.rotations[lo:hi])
    if hi < motion.n_frames:
        pieces.append(motion.rotations[hi:])
    root = motion.root_positions + w[:, None] * target_pose_delta.root_offset[None, :]
    return motion.with_(rotations=_join(pieces), root_positions=root)


def displacement_transition(current: Motion, nxt: Motion, length: int, *, at_next: int = 0,
                            ease: str = "smoothstep", align_facing: bool = False,
                            extrapolate: bool = True) -> Motion:
    """Play ``nxt[at_next:]`` after ``current`` with displacement mapping (the paper's transition).

    1. The planar root of ``nxt`` is re-expressed to continue from
       ``current``'s last frame: its first frame is one step (``current``'s
       last planar step) ahead, then its own steps accumulate (relative root).
       With ``align_facing`` it is first turned so its heading at ``at_next``
       matches ``current``'s last heading.
    2. The target for ``nxt``'s first frame is ``current``'s last pose,
       extrapolated one frame at its last angular velocity (``q_last
       (q_prev^-1 q_last)``; the root height likewise) when ``extrapolate``,
       so the junction moves at ``current``'s own speed rather than freezing.
    3. :func:`pose_difference` gives the delta, and :func:`displacement_map`
       decays it over ``length`` frames.

    The result has ``len(current) + len(nxt) - at_next`` frames.
    """
    _check_same(current, nxt, "displacement_transition")
    at_next = int(at_next)
    if not (0 <= at_next < nxt.n_frames):
        raise ValidationError(f"displacement_transition: at_next={at_next} outside 0..{nxt.n_frames - 1}")
    nx = nxt[at_next:]
    if align_facing:
        nx = align_heading(nx, 0, _root_heading(current, current.n_frames - 1))
    qc = current.quats()
    last = Rotation.from_quat(qc[-1])
    y_last = current.root_positions[-1, 1]
    if extrapolate and current.n_frames > 1:
        prev = Rotation.from_quat(qc[-2])
        target = last * (prev.inv() * last)
        y_target = 2 * y_last - current.root_positions[-2, 1]
    else:
        target = last
        y_target = y_last
    step = planar_velocities(current.root_positions)[-1] if current.n_frames > 1 else np.zeros(2)
    start_xz = current.root_positions[-1, [0, 2]] + (step if extrapolate else 0.0)
    root = nx.root_positions.copy()
    root[:, [0, 2]] = start_xz[None, :] + (root[:, [0, 2]] - root[0, [0, 2]][None, :])
    nx = nx.with_(root_positions=root)
    delta = pose_difference(target, Rotation.from_quat(nx.quats()[0]),
                            np.array([0.0, y_target, 0.0]), np.array([0.0, root[0, 1], 0.0]))
    nx = displacement_map(nx, delta, 0, length, ease=ease)
    r = np.concatenate([current.root_positions, nx.root_positions], axis=0)
    name = f"{current.name}->{nxt.name}" if (current.name or nxt.name) else ""
    return current.with_(rotations=_join([current.rotations, nx.rotations]), root_positions=r, name=name)
