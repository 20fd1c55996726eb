"""Acclaim AMC motion files: :func:`read_amc` for an :class:`~footsee.io.asf_amc.asf.AsfSkeleton`.

The reader is vectorized: the whole file is split into tokens at once and
the common layout (every frame lists the same bones in the same order) is
checked and converted in bulk per bone. Any file that does not fit that fast
path is re-read line by line, which either accepts an irregular but valid
file (bones listed in another order) or raises a :class:`FormatError` naming
the offending line. Values are then checked against the plausible ranges of
:mod:`footsee.io.limits` (angles within 100,000 degrees, root positions
within 1,000 m once converted).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from ... import quat
from ...errors import FormatError, ValidationError
from ...motion import Motion
from .. import limits as L
from ..source import read_bytes
from .asf import AsfSkeleton, axis_rotation, number

__all__ = ["read_amc"]

_MAX_FRAME_DIGITS = 12
_WS = np.zeros(256, dtype=bool)
_WS[[9, 10, 11, 12, 13, 32]] = True  # exactly what bytes.split() splits on
_MAX_TOKEN = 64


def _channel_counts(skeleton: AsfSkeleton) -> dict[bytes, int]:
    """Number of AMC values of each joint (root: its order; bones: their dofs)."""
    counts = {b"root": len(skeleton.root_order)}
    for bone in skeleton.bones:
        counts[bone.name.encode("latin-1")] = len(bone.dofs)
    return counts

def _parse_fast(raw: bytes, skeleton: AsfSkeleton):
    """Bulk parse of the regular layout; ``None`` when the file does not fit it.

    Returns ``(values, frame_numbers, degrees_override)`` with ``values`` a
    dict from joint name (bytes) to a ``(T, n)`` float array.
    """
    if not raw:
        return None
    b = np.frombuffer(raw, dtype=np.uint8)
    ws = _WS[b]
    starts = np.flatnonzero(~ws & np.concatenate(([True], ws[:-1])))
    toks = raw.split()
    if len(toks) != starts.size or not toks:
        return None
    line_of = np.cumsum(b == 10)[starts]  # 0-based line of each token
    first = np.concatenate(([True], line_of[1:] != line_of[:-1]))
    first_idx = np.flatnonzero(first)
    first_byte = b[starts[first_idx]]
    # Header (':') and comment ('#') lines come first, all of them.
    is_head = (first_byte == ord(":")) | (first_byte == ord("#"))
    n_head = int(np.argmin(is_head)) if not is_head.all() else is_head.size
    if is_head[n_head:].any() or n_head == is_head.size:
        return None
    degrees = None
    for i in first_idx[:n_head]:
        key = toks[i].upper()
        if key == b":RADIANS":
            degrees = False
        elif key == b":DEGREES":
            degrees = True
    body = int(first_idx[n_head])
    if max(map(len, toks[body:]), default=0) > _MAX_TOKEN:
        return None  # a numpy array of tokens would take that length for every token
    toks = np.array(toks[body:])
    tok_line_first = first_idx[n_head:] - body  # token index of each body line's first token
    per_line = np.diff(np.concatenate((tok_line_first, [toks.size])))
    # Frame-number lines: a single token of digits.
    line_first = toks[tok_line_first]
    is_frame = (per_line == 1) & np.strings.isdigit(line_first)
    fl = np.flatnonzero(is_frame)
    if fl.size == 0 or fl[0] != 0:
        return None
    n_lines = per_line.size
    step = int(fl[1]) if fl.size > 1 else n_lines
    T = fl.size
    if step * T != n_lines or not np.array_equal(fl, np.arange(T) * step):
        return None
    counts = _channel_counts(skeleton)
    names0 = [bytes(x) for x in line_first[1:step]]
    if len(set(names0)) != len(names0) or any(n not in counts for n in names0):
        return None
    if {n for n, c in counts.items() if c > 0} - set(names0):
        return None
    expect = np.array([1] + [1 + counts[n] for n in names0])
    grid = per_line.reshape(T, step)
    if not (grid == expect).all():
        return None
    if not (line_first.reshape(T, step)[:, 1:] == line_first[1:step]).all():
        return None
    if np.strings.str_len(line_first[::step]).max() > _MAX_FRAME_DIGITS:
        return None
    nums = np.array([int(x) for x in line_first[::step]])
    if not np.array_equal(nums, nums[0] + np.arange(T)):
        return None
    K = int(expect.sum())
    cols, spans = [], []
    col = 1
    for n in names0:
        c = counts[n]
        spans.append((n, len(cols), c))
        cols.extend(range(col + 1, col + 1 + c))
        col += 1 + c
    try:
        allv = toks.reshape(T, K)[:, cols].astype(float)
    except ValueError:
        return None
    if not np.isfinite(allv).all():
        return None
    values = {n: allv[:, a:a + c] for n, a, c in spans}
    return values, nums, degrees



def _parse_slow(raw: bytes, skeleton: AsfSkeleton, path):
    """Line-by-line parse that names the first offending line."""
    counts = _channel_counts(skeleton)
    need = {n for n, c in counts.items() if c > 0}
    lines = raw.split(b"\n")
    degrees = None
    frames: list[dict] = []
    nums: list[int] = []
    cur: dict | None = None
    cur_line = 0
    in_header = True

    def close(frame, line):
        missing = need - set(frame)
        if missing:
            name = sorted(missing)[0].decode("latin-1")
            raise FormatError(path, line, f"frame {nums[-1]} has no values for joint {name!r}")

    for ln, rawline in enumerate(lines, start=1):
        toks = rawline.split()
        if not toks:
            continue
        head = toks[0]
        if head.startswith(b"#"):
            if not in_header:
                raise FormatError(path, ln, "comment line among the frames")
            continue
        if head.startswith(b":"):
            if not in_header:
                raise FormatError(path, ln, f"header keyword {head.decode('latin-1')!r} after the first frame")
            key = head.upper()
            if key == b":RADIANS":
                degrees = False
            elif key == b":DEGREES":
                degrees = True
            continue
        if len(toks) == 1 and head.isdigit():
            if len(head) > _MAX_FRAME_DIGITS:
                raise FormatError(path, ln, f"frame number {head.decode()} is too large")
            num = int(head)
            if cur is not None:
                close(cur, cur_line)
                if num != nums[-1] + 1:
                    raise FormatError(path, ln, f"frame number {num} does not follow {nums[-1]}")
            in_header = False
            cur = {}
            cur_line = ln
            frames.append(cur)
            nums.append(num)
            continue
        name = head.decode("latin-1")
        if cur is None:
            raise FormatError(path, ln, f"expected a frame number, got {name!r}")
        if head not in counts:
            raise FormatError(path, ln, f"unknown joint {name!r} in frame {nums[-1]} (not in skeleton {skeleton.name!r})")
        if head in cur:
            raise FormatError(path, ln, f"joint {name!r} appears twice in frame {nums[-1]}")
        n = counts[head]
        if len(toks) - 1 != n:
            raise FormatError(path, ln, f"joint {name!r} needs {n} values, got {len(toks) - 1}")
        cur[head] = [number(path, ln, t.decode("latin-1"), f"joint {name!r}") for t in toks[1:]]
    if cur is None:
        raise FormatError(path, len(lines), "no frames")
    close(cur, cur_line)
    values = {n: np.array([f[n] for f in frames], dtype=float).reshape(len(frames), counts[n]) for n in need}
    return values, np.array(nums), degrees


def _check_values(values: dict, skeleton: AsfSkeleton, path) -> None:
    """Angles within +-100,000 degrees (or the same in radians), root positions within 1,000 m."""
    for name, v in values.items():
        bound = np.full(v.shape[1], L.MAX_ANGLE_DEG)
        if name == b"root":
            for k, ch in enumerate(skeleton.root_order):
                if ch[0] == "t":
                    bound[k] = L.MAX_COORDINATE / skeleton.length_scale
        bad = np.abs(v) > bound
        if bad.any():
            t, k = (int(i) for i in np.argwhere(bad)[0])
            raise FormatError(path, None, f"frame {t + 1}, joint {name.decode('latin-1')!r}, value {k + 1}: "
                                          f"{v[t, k]:g} is beyond the plausible +-{bound[k]:g}")
    T = next(iter(values.values())).shape[0] if values else 0
    if T > L.MAX_FRAMES:
        raise FormatError(path, None, f"{T} frames, more than {L.MAX_FRAMES:,}")


def _root(values: dict, skeleton: AsfSkeleton, T: int, degrees: bool):
    """Root positions ``(T, 3)`` in metres and the root's local rotation ``(T, 4)`` xyzw, or ``None``."""
    rv = values[b"root"] if b"root" in values else np.zeros((T, 0))
    order = skeleton.root_order
    root_pos = np.tile(np.asarray(skeleton.root_position, dtype=float), (T, 1))
    for k, ch in enumerate(order):
        if ch[0] == "t":
            root_pos[:, "xyz".index(ch[1])] = rv[:, k]
    rot_idx = [k for k, ch in enumerate(order) if ch[0] == "r"]
    if not rot_idx:
        return root_pos * skeleton.length_scale, None
    seq = "".join(order[k][1] for k in rot_idx)
    M = Rotation.from_euler(seq, rv[:, rot_idx], degrees=degrees)
    C = axis_rotation(skeleton.root_orientation, skeleton.root_axis, skeleton.degrees)
    return root_pos * skeleton.length_scale, (C * M * C.inv()).as_quat()


def _bone_quats(values: dict, skeleton: AsfSkeleton, quats: np.ndarray, degrees: bool) -> None:
    """Fill ``quats[:, j]`` with ``C M C^-1`` of every bone with DOFs.

    One ``from_euler`` per distinct completed DOF order (a missing axis gets
    angle 0, which leaves the composition unchanged), then ``C M C^-1`` for
    all of them at once.
    """
    T = quats.shape[0]
    groups: dict[str, list[int]] = {}
    for j, bone in enumerate(skeleton.bones, start=1):
        if bone.dofs:
            seq = "".join(d[1] for d in bone.dofs)
            seq += "".join(a for a in "xyz" if a not in seq)
            groups.setdefault(seq, []).append(j)
    for seq, joints in groups.items():
        ang = np.zeros((T, len(joints), 3))
        for k, j in enumerate(joints):
            v = values[skeleton.bones[j - 1].name.encode("latin-1")]
            ang[:, k, : v.shape[1]] = v
        M = Rotation.from_euler(seq, ang, degrees=degrees).as_quat()
        C = skeleton.axis_quats[joints]
        quats[:, joints] = quat.mul(quat.mul(C, M), quat.inv(C))


def read_amc(path, skeleton: AsfSkeleton, rate: float = 120.0, performer: str = "") -> Motion:
    """Read an AMC motion for an ASF skeleton.

    Parameters
    ----------
    path
        The ``.amc`` file (Latin-1 text, CRLF or LF line ends).
    skeleton
        The :class:`AsfSkeleton` from :func:`read_asf` for the same actor.
    rate
        Frame rate in Hz (AMC files do not store it; HDM05 is 120 Hz).
    performer
        Stored in the motion.

    Returns
    -------
    Motion
        Local rotations ``L = C M C^-1`` per joint (identity for bones without
        DOFs), root positions in metres; named after the file's stem.

    Raises
    ------
    FormatError
        Missing file; a line before the first frame number; an unknown joint;
        a wrong number of values for a joint; a non-numeric or non-finite
        value; a joint listed twice or missing from a frame; frame numbers
        that do not count up by one; no frames.
    """
    path = Path(path)
    if not isinstance(skeleton, AsfSkeleton):
        raise ValidationError("read_amc: skeleton must be an AsfSkeleton from read_asf")
    if not (np.isfinite(rate) and L.MOTION_RATE[0] <= rate <= L.MOTION_RATE[1]):
        raise ValidationError(f"read_amc: rate must be {L.MOTION_RATE[0]:g}..{L.MOTION_RATE[1]:g} Hz, got {rate!r}")
    raw = read_bytes(path)
    parsed = _parse_fast(raw, skeleton)
    if parsed is None:
        parsed = _parse_slow(raw, skeleton, path)
    values, _nums, degrees = parsed
    _check_values(values, skeleton, path)
    if degrees is None:
        degrees = skeleton.degrees
    T = next(iter(values.values())).shape[0]
    quats = np.zeros((T, skeleton.n_joints, 4))
    quats[..., 3] = 1.0
    root_pos, root_q = _root(values, skeleton, T, degrees)
    if root_q is not None:
        quats[:, 0] = root_q
    _bone_quats(values, skeleton, quats, degrees)
    try:
        return Motion(skeleton, Rotation.from_quat(quats), root_pos, rate, name=path.stem, performer=performer)
    except ValidationError as e:
        raise FormatError(path, None, str(e)) from None
