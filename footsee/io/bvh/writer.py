"""Writing BVH: a :class:`~footsee.motion.Motion` or a :class:`~footsee.io.bvh.take.BvhTake` as text.

Lengths are divided by ``scale``, rotations become Euler angles in each
joint's channel order, and the file is written atomically
(:func:`footsee.io.atomic.atomic_write`).
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path
from typing import Mapping

import numpy as np
from scipy.spatial.transform import Rotation

from ...errors import ValidationError
from ...motion import Motion
from .take import AXIS, CHANNELS, DEFAULT_SCALE, ROTATION_ORDERS, BvhTake

__all__ = ["format_bvh", "write_bvh"]

_END_SITE = re.compile(r"^(?P<joint>.*)_end(?P<n>\d*)$")


def _per_joint(value, names: tuple[str, ...], what: str) -> list:
    """A per-joint list from None, a scalar, a name -> value mapping, or a length-J sequence."""
    J = len(names)
    if value is None:
        return [None] * J
    if isinstance(value, (str, int, np.integer)):
        return [value] * J
    if isinstance(value, Mapping):
        unknown = set(value) - set(names)
        if unknown:
            raise ValidationError(f"write_bvh: {what} names joints the skeleton lacks: {sorted(unknown)}")
        return [value.get(n) for n in names]
    seq = list(value)
    if len(seq) != J:
        raise ValidationError(f"write_bvh: {what} has {len(seq)} entries for {J} joints")
    return seq


def _channel_layout(j: int, name: str, spec, order) -> tuple[str, ...]:
    """Channel names of joint ``j`` from a 3/6 count or explicit names, and a rotation order."""
    if order is not None:
        order = str(order).upper()
        if order not in ROTATION_ORDERS:
            raise ValidationError(f"write_bvh: rotation order {order!r} of joint {name} "
                                  f"is not one of {ROTATION_ORDERS}")
    if spec is None:
        spec = 6 if j == 0 else 3
    if isinstance(spec, (int, np.integer)):
        if spec not in (3, 6):
            raise ValidationError(f"write_bvh: joint {name} must have 3 or 6 channels, got {spec}")
        rot = tuple(f"{a}rotation" for a in (order or "ZXY"))
        return (("Xposition", "Yposition", "Zposition") if spec == 6 else ()) + rot
    chs = []
    for c in spec:
        canon = CHANNELS.get(str(c).lower())
        if canon is None or canon in chs:
            raise ValidationError(f"write_bvh: bad channel list {tuple(spec)} for joint {name}")
        chs.append(canon)
    rot = "".join(c[0] for c in chs if c.endswith("rotation"))
    npos = len(chs) - len(rot)
    if rot not in ROTATION_ORDERS or npos not in (0, 3):
        raise ValidationError(f"write_bvh: joint {name} needs its 3 rotation channels and 0 or 3 position "
                              f"channels, got {tuple(chs)}")
    if order is not None and order != rot:
        raise ValidationError(f"write_bvh: joint {name}: rotation order {order} contradicts channels {tuple(chs)}")
    return tuple(chs)


def _check_args(motion, scale, precision) -> tuple[BvhTake | None, Motion, int]:
    take = motion if isinstance(motion, BvhTake) else None
    m = take.motion if take is not None else motion
    if not isinstance(m, Motion):
        raise ValidationError(f"write_bvh: expected a Motion or BvhTake, got {type(motion).__name__}")
    if not (np.isfinite(scale) and scale > 0):
        raise ValidationError(f"write_bvh: scale must be positive, got {scale!r}")
    precision = int(precision)
    if not 0 <= precision <= 17:
        raise ValidationError(f"write_bvh: precision must be 0..17 decimals, got {precision}")
    return take, m, precision


def _sources(take, m: Motion, channels, rotation_orders, translations):
    """Offsets, root trajectory, per-joint translations and the channel spec to write."""
    if take is not None:
        offsets = np.asarray(take.offsets, dtype=float)
        root = np.asarray(take.root_positions, dtype=float)
        trans = dict(take.translations)
        if channels is None:
            # Keep the file's layout; with new rotation orders keep which joints have positions.
            channels = take.channels if rotation_orders is None else [
                6 if any(c.endswith("position") for c in ch) else 3 for ch in take.channels]
    else:
        offsets = np.asarray(m.skeleton.offsets, dtype=float)
        root = m.root_positions
        trans = {}
    trans.update(translations or {})
    return offsets, root, trans, channels


def _check_translations(sk, layout, trans: dict, T: int) -> None:
    for nm, tr in trans.items():
        if nm not in sk.names:
            raise ValidationError(f"write_bvh: translations for unknown joint {nm!r}")
        j = sk.index(nm)
        if j == 0:
            raise ValidationError("write_bvh: the root's positions come from the motion, not translations")
        if not any(c.endswith("position") for c in layout[j]):
            raise ValidationError(f"write_bvh: translations given for joint {nm}, which has no position channels")
        if np.shape(tr) != (T, 3) or not np.all(np.isfinite(tr)):
            raise ValidationError(f"write_bvh: translations of joint {nm} must be finite with shape ({T}, 3)")


def _rotation_order(chs) -> str:
    return "".join(c[0] for c in chs if c.endswith("rotation"))


def _euler(m: Motion, layout) -> dict[int, np.ndarray]:
    """Per joint, its Euler angles ``(T, 3)`` in degrees in its channel order (one call per order)."""
    quats = m.rotations.as_quat()
    by_order: dict[str, list[int]] = {}
    for j, chs in enumerate(layout):
        by_order.setdefault(_rotation_order(chs), []).append(j)
    out: dict[int, np.ndarray] = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # gimbal lock: the angles still reproduce the rotation
        for order, js in by_order.items():
            ang = Rotation.from_quat(quats[:, js]).as_euler(order, degrees=True)  # (T, k, 3)
            for k, j in enumerate(js):
                out[j] = ang[:, k]
    return out


def _columns(m: Motion, layout, dfs, root, trans, offsets, scale: float) -> np.ndarray:
    """The frame values ``(T, C)`` in file units, joints depth first, channels in their order."""
    names, T = m.skeleton.names, m.n_frames
    euler = _euler(m, layout)
    cols = []
    for j in dfs:
        if j == 0:
            pos = root
        elif names[j] in trans:
            pos = np.asarray(trans[names[j]], dtype=float)
        else:
            pos = np.broadcast_to(offsets[j], (T, 3))
        r = 0
        for c in layout[j]:
            if c.endswith("position"):
                cols.append(pos[:, AXIS[c[0]]] / scale)
            else:
                cols.append(euler[j][:, r])
                r += 1
    return np.stack(cols, axis=1) if cols else np.zeros((T, 0))


def _hierarchy_text(sk, layout, children, offsets, root_offset, vec) -> list[str]:
    """The HIERARCHY lines; each leaf gets an End Site (its ``_end`` site's offset, else zero)."""
    names, J = sk.names, sk.n_joints
    ends: list[list[np.ndarray]] = [[] for _ in range(J)]
    for s in sk.sites:
        mt = _END_SITE.match(s.name)
        if mt and mt.group("joint") == names[s.joint]:
            ends[s.joint].append(np.asarray(s.offset, dtype=float))
    out = ["HIERARCHY"]
    todo: list[tuple[int, int, bool]] = [(0, 0, False)]  # (joint, depth, closing): iterative depth first
    while todo:
        j, depth, closing = todo.pop()
        ind = "\t" * depth
        if closing:
            for so in ends[j] or ([np.zeros(3)] if not children[j] else []):
                out += [f"{ind}\tEnd Site", f"{ind}\t{{", f"{ind}\t\tOFFSET {vec(so)}", f"{ind}\t}}"]
            out.append(f"{ind}}}")
            continue
        out += [f"{ind}{'ROOT' if j == 0 else 'JOINT'} {names[j]}", f"{ind}{{",
                f"{ind}\tOFFSET {vec(root_offset if j == 0 else offsets[j])}",
                f"{ind}\tCHANNELS {len(layout[j])} {' '.join(layout[j])}"]
        todo.append((j, depth, True))
        todo.extend((c, depth + 1, False) for c in reversed(children[j]))
    return out


def format_bvh(motion: Motion | BvhTake, *, rotation_orders=None, channels=None, precision: int = 6,
               scale: float = DEFAULT_SCALE, translations: Mapping[str, np.ndarray] | None = None) -> str:
    """The BVH text of a motion (see :func:`write_bvh`)."""
    take, m, precision = _check_args(motion, scale, precision)
    sk = m.skeleton
    names, J, T = sk.names, sk.n_joints, m.n_frames
    offsets, root, trans, channels = _sources(take, m, channels, rotation_orders, translations)
    specs = _per_joint(channels, names, "channels")
    orders = _per_joint(rotation_orders, names, "rotation_orders")
    layout = [_channel_layout(j, names[j], specs[j], orders[j]) for j in range(J)]
    _check_translations(sk, layout, trans, T)
    root_offset = offsets[0]
    if not any(c.endswith("position") for c in layout[0]):
        if np.max(np.abs(root - root[0])) > 1e-9:
            raise ValidationError("write_bvh: the root moves, so it needs position channels (6 channels)")
        root_offset = root[0]
    children = [[] for _ in range(J)]
    for j in range(1, J):
        children[sk.parents[j]].append(j)
    dfs, todo = [], [0]  # BVH lists joints depth first; the motion lines follow that order
    while todo:
        j = todo.pop()
        dfs.append(j)
        todo.extend(reversed(children[j]))
    data = np.round(_columns(m, layout, dfs, root, trans, offsets, scale), precision) + 0.0  # no "-0.000000"
    fnum = f"%.{precision}f"

    def vec(v) -> str:
        return " ".join(fnum % (float(x) + 0.0) for x in np.round(np.asarray(v, dtype=float) / scale, precision))

    out = _hierarchy_text(sk, layout, children, offsets, root_offset, vec)
    out += ["MOTION", f"Frames: {T}", f"Frame Time: {1.0 / m.rate:.10g}"]
    row = " ".join([fnum] * data.shape[1])
    out.extend(row % tuple(r) for r in data.tolist())
    return "\n".join(out) + "\n"


def write_bvh(motion: Motion | BvhTake, path: str | Path, *, rotation_orders=None, channels=None,
              precision: int = 6, scale: float = DEFAULT_SCALE,
              translations: Mapping[str, np.ndarray] | None = None) -> Path:
    """Write a motion (or a :class:`BvhTake`, faithfully) as a BVH file.

    Parameters
    ----------
    motion
        A :class:`Motion`, or a :class:`BvhTake` (its file channels, OFFSETs,
        root channels and per-frame translations are written back unless
        ``channels``/``rotation_orders`` override the layout).
    path
        The file to write.
    rotation_orders
        Euler order per joint: one of :data:`ROTATION_ORDERS` for all joints,
        a ``{joint name: order}`` mapping, or a sequence of ``J`` orders.
        Default ``"ZXY"``.
    channels
        Channels per joint, in the same forms: ``3`` (rotations) or ``6``
        (positions then rotations), or an explicit list of channel names
        (three rotations and zero or three positions, in any order). Default:
        6 for the root, 3 for the others. A root with 3 channels is only
        allowed when the root does not move (its OFFSET then holds it).
    precision
        Decimals written for every value (6 gives 1e-8 m at ``scale=0.01``).
    scale
        Metres per BVH length unit; lengths are divided by it.
    translations
        Joint name -> ``(T, 3)`` per-frame translations (metres) for 6-channel
        non-root joints; other 6-channel joints write their offset.

    Notes
    -----
    BVH lists joints depth first, so reading the file back gives the joints
    in depth-first order (the same as the skeleton's when its parents are
    listed that way; the common skeleton's are not): match joints by name.
    Each leaf joint gets an End Site: the offset of its site ``f"{joint}_end"``
    if the skeleton has one, else ``0 0 0``. Other sites (heel, ball...) have
    no place in BVH and are not written.
    """
    text = format_bvh(motion, rotation_orders=rotation_orders, channels=channels, precision=precision,
                      scale=scale, translations=translations)
    from ..atomic import write_text

    return write_text(Path(path), text)
