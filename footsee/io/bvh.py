"""BVH (Biovision Hierarchy) motion files: read and write.

The one place where BVH meets the project's data types. Everything is converted
at this boundary: lengths by ``scale`` (default 0.01, the centimetres of the
Bandai-Namco takes to metres; writing divides by it again), degrees to radians,
Euler channels to ``scipy.spatial.transform.Rotation``.

Conventions
-----------
* Rotation channels are *intrinsic* rotations in the order the channels are
  listed: ``CHANNELS 3 Zrotation Xrotation Yrotation`` gives the local rotation
  ``Rz @ Rx @ Ry``, i.e. ``Rotation.from_euler("ZXY", [z, x, y], degrees=True)``
  (upper-case axes are intrinsic in scipy). Any of the six orders may be used,
  joint by joint.
* Position channels *replace* the joint's OFFSET in that frame (the Bandai takes
  write the offset itself into every non-root joint's position channels). A
  joint may list any subset of the six channels in any order; a missing
  position axis keeps the OFFSET's component, a missing rotation axis is 0.
* ``End Site`` blocks become :class:`~footsee.skeleton.Site` ``f"{joint}_end"``
  (``_end2``, ``_end3``... should a joint hold several).
* ``Frame Time`` is snapped to an exact ``1/N`` s when within 0.01 % of one
  (``0.0333333`` -> 30 Hz), as pybvh does; the rate is ``1 / Frame Time``.
* ``skeleton.name`` is the ROOT joint's name (BVH names no skeleton);
  ``motion.name`` is the file stem.

Per-frame translations of non-root joints
-----------------------------------------
:class:`~footsee.skeleton.Skeleton` has one fixed offset per joint, so a
non-root joint whose position channels vary cannot be held by the
:class:`~footsee.motion.Motion` alone. :func:`read_bvh_take` returns a
:class:`BvhTake` holding the file's values faithfully (``translations`` per
joint, the root channels, the channel layout, the file OFFSETs), and a Motion
built as follows:

* position channels constant over the take and equal to the OFFSET (within
  ``translation_tol`` metres) are just the offset -- the case of every
  non-root joint of the Bandai takes but one (measured deviation <= 9e-8 m);
* a translating joint that is the root's *only* child (Bandai's ``Hips`` below
  a ``joint_Root`` that stays at the origin or slides along the floor) is
  *folded* into the root trajectory: ``root' = root + R_root (t_j - offset_j)``.
  FK of every joint but the root is then exact; the root joint's own
  position moves with the folded joint (``take.folded`` names it);
* any other translating joint gets the *mean* of its translations as the
  skeleton offset, so Motion's FK is approximate there. ``BvhTake.positions()``
  is always exact.

Why not pybvh
-------------
The project installs pybvh (0.9.0), but its reader refuses position channels on
non-root joints ("pybvh does not model position channels on non-root joints"),
so it cannot read a single Bandai take (every joint has 6 channels); it also
requires exactly 3 position + 3 rotation channels on the root, writes a fixed
6 decimals and reports problems as bare ``ValueError``. The parser and writer
here are therefore our own; they handle mixed 3/6-channel joints, all six
rotation orders per joint and End Sites, and raise
:class:`~footsee.errors.FormatError` naming file, line and problem.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import FormatError, ValidationError
from ..motion import Motion
from ..skeleton import Site, Skeleton, site_positions

__all__ = [
    "BvhTake",
    "read_bvh",
    "read_bvh_take",
    "parse_bvh",
    "format_bvh",
    "write_bvh",
    "ROTATION_ORDERS",
    "DEFAULT_SCALE",
    "BANDAI_ROLES",
]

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

_CHANNELS = {f"{a}{k}".lower(): f"{a}{k}" for a in "XYZ" for k in ("position", "rotation")}
_KEYWORDS = {"ROOT", "JOINT", "End", "OFFSET", "CHANNELS", "{", "}", "MOTION", "HIERARCHY"}
_AXIS = {"X": 0, "Y": 1, "Z": 2}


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


# ---------------------------------------------------------------------------
# Reading
# ---------------------------------------------------------------------------

def read_bvh(path: str | Path, *, scale: float = DEFAULT_SCALE, roles: Mapping[str, str] | None = None,
             translation_tol: float = 1e-6) -> Motion:
    """Read a BVH file as a :class:`Motion` (metres, radians, Hz).

    Parameters
    ----------
    path
        The ``.bvh`` file.
    scale
        Metres per BVH length unit (0.01 for centimetres).
    roles
        Optional role -> joint-name map for the skeleton (``{"pelvis": "Hips", ...}``).
    translation_tol
        Position channels within this many metres of the OFFSET in every frame
        count as the offset.

    Raises
    ------
    FormatError
        Malformed file, naming the file, the line and the problem.

    See Also
    --------
    read_bvh_take : the same, with the file's channels and per-frame translations.
    """
    return read_bvh_take(path, scale=scale, roles=roles, translation_tol=translation_tol).motion


def read_bvh_take(path: str | Path, *, scale: float = DEFAULT_SCALE, roles: Mapping[str, str] | None = None,
                  translation_tol: float = 1e-6) -> BvhTake:
    """Read a BVH file as a :class:`BvhTake` (Motion plus the file's channels and translations)."""
    path = Path(path)
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    return parse_bvh(text, path=path, name=path.stem, scale=scale, roles=roles,
                     translation_tol=translation_tol)


def _q(token: str) -> str:
    """A token quoted for a message, cut to a readable length."""
    return repr(token) if len(token) <= 40 else repr(token[:40]) + "..."


class _Tokens:
    """The hierarchy's tokens with their 1-based line numbers."""

    def __init__(self, lines: list[str], path):
        self.path = path
        self.toks: list[str] = []
        self.nums: list[int] = []
        for i, line in enumerate(lines, start=1):
            parts = line.split()
            self.toks.extend(parts)
            self.nums.extend([i] * len(parts))
            if parts and parts[0] == "MOTION":
                break
        self.last_line = max(_n_lines(lines), 1)
        self.i = 0

    def error(self, message: str, line: int | None = None):
        if line is None:
            line = self.nums[self.i] if self.i < len(self.toks) else self.last_line
        return FormatError(self.path, line, message)

    def peek(self) -> str | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    @property
    def line(self) -> int:
        return self.nums[self.i] if self.i < len(self.toks) else self.last_line

    def next(self, what: str) -> str:
        if self.i >= len(self.toks):
            raise self.error(f"file ends where {what} was expected")
        t = self.toks[self.i]
        self.i += 1
        return t

    def expect(self, tok: str, context: str) -> None:
        line = self.line
        t = self.next(f"{tok!r} {context}")
        if t != tok:
            raise self.error(f"expected {tok!r} {context}, found {_q(t)}", line)

    def rest_of_line(self) -> list[str]:
        """The remaining tokens on the current token's line (for names holding spaces)."""
        if self.i >= len(self.toks):
            return []
        ln = self.nums[self.i - 1] if self.i > 0 else self.nums[0]
        out = []
        while self.i < len(self.toks) and self.nums[self.i] == ln:
            out.append(self.toks[self.i])
            self.i += 1
        if out and out[-1] == "{" and len(out) > 1:  # "JOINT name {" on one line
            out.pop()
            self.i -= 1
        return out


def _parse_hierarchy(tk: _Tokens):
    """Names, parents, offsets (file units), channels, end sites [(joint, offset)]."""
    names: list[str] = []
    parents: list[int] = []
    offsets: list[tuple[float, float, float]] = []
    channels: list[tuple[str, ...]] = []
    ends: list[tuple[int, tuple[float, float, float]]] = []

    t = tk.peek()
    if t != "HIERARCHY":
        raise tk.error("missing HIERARCHY: a BVH file starts with the keyword HIERARCHY"
                       + ("" if t is None else f", found {_q(t)}"))
    tk.next("HIERARCHY")
    if tk.peek() != "ROOT":
        raise tk.error("expected ROOT after HIERARCHY" + ("" if tk.peek() is None else f", found {_q(tk.peek())}"))

    def offset(owner: str):
        line = tk.line
        tk.expect("OFFSET", f"in {owner}")
        vals = tk.rest_of_line()
        if len(vals) != 3:
            raise tk.error(f"OFFSET of {owner} needs 3 values on its line, found {len(vals)}", line)
        out = []
        for v in vals:
            try:
                x = float(v)
            except ValueError:
                raise tk.error(f"OFFSET of {owner}: {v[:40]!r} is not a number", line) from None
            if not np.isfinite(x):
                raise tk.error(f"OFFSET of {owner}: {v!r} is not finite", line)
            out.append(x)
        return tuple(out)

    # Iterative descent: a stack of open joints (index, name, line opened).
    stack: list[tuple[int, str, int]] = []
    seen: set[str] = set()
    while True:
        line = tk.line
        kw = tk.next("a joint, an End Site or '}'")
        if kw in ("ROOT", "JOINT"):
            if kw == "ROOT" and names:
                raise tk.error("a second ROOT: only one skeleton per file is supported", line)
            if kw == "JOINT" and not stack:
                raise tk.error("JOINT outside the ROOT's braces", line)
            name_toks = tk.rest_of_line()
            if not name_toks or name_toks[0] in _KEYWORDS:
                raise tk.error(f"{kw} without a name", line)
            name = " ".join(name_toks)
            if name in seen:
                raise tk.error(f"duplicate joint name {name!r}", line)
            seen.add(name)
            tk.expect("{", f"after {kw} {name}")
            off = offset(f"joint {name}")
            ch_line = tk.line
            if tk.peek() != "CHANNELS":
                raise tk.error(f"bad CHANNELS declaration: joint {name} has no CHANNELS line", ch_line)
            tk.next("CHANNELS")
            n_tok = tk.next(f"the channel count of joint {name}")
            try:
                n = int(n_tok)
            except ValueError:
                raise tk.error(f"bad CHANNELS declaration of joint {name}: count {_q(n_tok)} is not an integer",
                               ch_line) from None
            if not 0 <= n <= 6:
                raise tk.error(f"bad CHANNELS declaration of joint {name}: {n} channels (0 to 6 allowed)", ch_line)
            chs: list[str] = []
            for k in range(n):
                c = tk.peek()
                canon = _CHANNELS.get(c.lower()) if c is not None else None
                if canon is None:
                    found = "the end of the file" if c is None else _q(c)
                    raise tk.error(f"bad CHANNELS declaration of joint {name}: declares {n} channels, "
                                   f"channel {k + 1} is {found} (expected Xposition ... Zrotation)", ch_line)
                if canon in chs:
                    raise tk.error(f"bad CHANNELS declaration of joint {name}: {canon} listed twice", ch_line)
                tk.next("a channel")
                chs.append(canon)
            if tk.peek() is not None and tk.peek().lower() in _CHANNELS:
                raise tk.error(f"bad CHANNELS declaration of joint {name}: declares {n} channels but lists more",
                               ch_line)
            names.append(name)
            parents.append(stack[-1][0] if stack else -1)
            offsets.append(off)
            channels.append(tuple(chs))
            stack.append((len(names) - 1, name, line))
        elif kw == "End":
            if not stack:
                raise tk.error("End Site outside the ROOT's braces", line)
            owner = stack[-1][1]
            site_tok = tk.next("'Site' after 'End'")
            if site_tok != "Site":
                raise tk.error(f"expected 'End Site', found 'End' {_q(site_tok)}", line)
            tk.expect("{", f"after End Site of joint {owner}")
            off = offset(f"End Site of joint {owner}")
            tk.expect("}", f"closing the End Site of joint {owner}")
            ends.append((stack[-1][0], off))
        elif kw == "}":
            if not stack:
                raise tk.error("unmatched '}'", line)
            stack.pop()
            if not stack:
                break
        elif kw == "MOTION":
            j_name, j_line = stack[-1][1], stack[-1][2]
            raise tk.error(f"a missing '}}': joint {j_name} opened on line {j_line} is not closed", line)
        else:
            raise tk.error(f"unexpected {_q(kw)} inside joint {stack[-1][1]} (expected JOINT, End Site or '}}')",
                           line)
    t = tk.peek()
    if t != "MOTION":
        raise tk.error("missing MOTION section after the hierarchy"
                       + ("" if t is None else f", found {_q(t)}"))
    tk.next("MOTION")
    if tk.peek() is not None:
        raise tk.error(f"unexpected {_q(tk.peek())} after MOTION")
    return names, parents, offsets, channels, ends


def _n_lines(lines: list[str]) -> int:
    """Lines as an editor counts them (a final newline opens no new line)."""
    return len(lines) - 1 if lines and lines[-1] == "" else len(lines)


def _snap_rate(frame_time: float) -> float:
    rate = 1.0 / frame_time
    n = round(rate)
    if n >= 1 and abs(n - rate) / rate < 1e-4:
        return float(n)
    return rate


def _parse_motion_header(lines: list[str], start: int, path):
    """(n_frames, rate, index of the first frame line) from 'Frames:' / 'Frame Time:'."""
    i = start
    n = _n_lines(lines)

    def next_nonblank(i):
        while i < n and not lines[i].strip():
            i += 1
        return i

    i = next_nonblank(i)
    if i >= n:
        raise FormatError(path, n, "file ends after MOTION: expected 'Frames: <count>'")
    parts = lines[i].split()
    if len(parts) != 2 or parts[0] != "Frames:":
        raise FormatError(path, i + 1, f"expected 'Frames: <count>', found {lines[i].strip()[:60]!r}")
    try:
        n_frames = int(parts[1])
    except ValueError:
        raise FormatError(path, i + 1, f"frame count {parts[1]!r} is not an integer") from None
    if n_frames < 1:
        raise FormatError(path, i + 1, f"Frames: {n_frames}: a take needs at least one frame")
    frames_line = i + 1
    i = next_nonblank(i + 1)
    if i >= n:
        raise FormatError(path, n, "file ends after 'Frames:': expected 'Frame Time: <seconds>'")
    parts = lines[i].split()
    if len(parts) != 3 or parts[:2] != ["Frame", "Time:"]:
        raise FormatError(path, i + 1, f"expected 'Frame Time: <seconds>', found {lines[i].strip()[:60]!r}")
    try:
        ft = float(parts[2])
    except ValueError:
        raise FormatError(path, i + 1, f"frame time {parts[2]!r} is not a number") from None
    if not (np.isfinite(ft) and ft > 0 and np.isfinite(1.0 / ft)):
        raise FormatError(path, i + 1, f"frame time {parts[2]!r} must be a positive number of seconds")
    return n_frames, _snap_rate(ft), i + 1, frames_line


def _parse_frames(lines: list[str], first: int, n_frames: int, n_channels: int, frames_line: int, path) -> np.ndarray:
    """The ``(T, C)`` frame values; every error names its line.

    A well-formed block is read by numpy's C parser in one call; anything it
    rejects, or a shape it gets wrong, goes through the line-by-line reader
    below, which is authoritative and says which line is bad.
    """
    if n_channels > 0:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                data = np.loadtxt(lines[first:], dtype=float, comments=None, ndmin=2)
        except Exception:  # noqa: BLE001 -- any refusal: the line reader below names the problem
            data = None
        if data is not None and data.shape == (n_frames, n_channels) and np.all(np.isfinite(data)):
            return data
    return _parse_frames_by_line(lines, first, n_frames, n_channels, frames_line, path)


def _parse_frames_by_line(lines, first, n_frames, n_channels, frames_line, path) -> np.ndarray:
    rows: list[list[str]] = []
    line_nos: list[int] = []
    for k in range(first, len(lines)):
        parts = lines[k].split()
        if not parts:
            continue
        if len(rows) == n_frames:
            raise FormatError(path, k + 1, f"more frame lines than the {n_frames} declared by 'Frames:' "
                                           f"on line {frames_line}")
        if len(parts) != n_channels:
            raise FormatError(path, k + 1, f"frame {len(rows) + 1} of {n_frames} has {len(parts)} values, "
                                           f"the hierarchy declares {n_channels} channels")
        rows.append(parts)
        line_nos.append(k + 1)
    if len(rows) < n_frames:
        raise FormatError(path, max(_n_lines(lines), 1),
                          f"truncated: the file ends after {len(rows)} of the {n_frames} "
                          f"frames declared by 'Frames:' on line {frames_line}")
    if n_channels == 0:
        return np.zeros((n_frames, 0))
    flat = [t for r in rows for t in r]
    try:
        data = np.array(flat, dtype=float).reshape(n_frames, n_channels)
    except ValueError:
        for r, ln in zip(rows, line_nos):
            for t in r:
                try:
                    float(t)
                except ValueError:
                    raise FormatError(path, ln, f"value {t[:40]!r} is not a number") from None
        raise FormatError(path, line_nos[0], "frame values could not be read as numbers") from None
    bad = ~np.isfinite(data)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise FormatError(path, line_nos[r], f"value {rows[r][c]!r} (channel {c + 1}) is not finite")
    return data


def parse_bvh(text: str, *, path: str | Path | None = None, name: str | None = None,
              scale: float = DEFAULT_SCALE, roles: Mapping[str, str] | None = None,
              translation_tol: float = 1e-6) -> BvhTake:
    """Parse BVH text into a :class:`BvhTake` (see :func:`read_bvh` for the parameters).

    ``path`` is only used in error messages; ``name`` becomes the motion's
    name (default: the stem of ``path``, else ``""``).

    Examples
    --------
    A root turned 90 degrees about Z carries its child from +Y (10 cm) to -X:

    >>> text = '''HIERARCHY
    ... ROOT r
    ... {
    ...   OFFSET 0 0 0
    ...   CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
    ...   End Site
    ...   {
    ...     OFFSET 0 10 0
    ...   }
    ... }
    ... MOTION
    ... Frames: 1
    ... Frame Time: 0.0333333
    ... 0 100 0 90 0 0
    ... '''
    >>> take = parse_bvh(text)
    >>> take.motion.rate, take.motion.skeleton.sites[0].name
    (30.0, 'r_end')
    >>> take.motion.site_positions()[0, 0].round(6) + 0.0
    array([-0.1,  1. ,  0. ])
    """
    if not (np.isfinite(scale) and scale > 0):
        raise ValidationError(f"parse_bvh: scale must be positive, got {scale!r}")
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    tk = _Tokens(lines, path)
    names, parents, offs_file, channels, ends = _parse_hierarchy(tk)
    motion_line = tk.nums[-1]  # MOTION's line (1-based)
    n_frames, rate, first, frames_line = _parse_motion_header(lines, motion_line, path)
    n_channels = sum(len(c) for c in channels)
    data = _parse_frames(lines, first, n_frames, n_channels, frames_line, path)

    J = len(names)
    T = n_frames
    offsets = np.asarray(offs_file, dtype=float) * scale
    # Per-frame translation of every joint: the OFFSET, position channels replacing components.
    trans = np.broadcast_to(offsets, (T, J, 3)).copy()
    has_pos = np.zeros(J, dtype=bool)
    pj, pa, pc = [], [], []
    groups: dict[str, tuple[list[int], list[list[int]]]] = {}
    col = 0
    for j, chs in enumerate(channels):
        rot_cols, order = [], ""
        for c in chs:
            if c.endswith("position"):
                pj.append(j)
                pa.append(_AXIS[c[0]])
                pc.append(col)
                has_pos[j] = True
            else:
                order += c[0]
                rot_cols.append(col)
            col += 1
        if order:
            g = groups.setdefault(order, ([], []))
            g[0].append(j)
            g[1].append(rot_cols)
    if pc:
        trans[:, pj, pa] = data[:, pc] * scale
    quats = np.zeros((T, J, 4))
    quats[..., 3] = 1.0
    for order, (js, cols) in groups.items():
        ang = data[:, np.asarray(cols)]  # (T, len(js), len(order))
        quats[:, js] = Rotation.from_euler(order, ang, degrees=True).as_quat()
    rotations = Rotation.from_quat(quats)

    root_file = trans[:, 0].copy()
    root = root_file.copy()
    sk_offsets = offsets.copy()
    translations: dict[str, np.ndarray] = {}
    folded = None
    root_children = [j for j in range(1, J) if parents[j] == 0]
    root_has_site = any(j == 0 for j, _ in ends)
    for j in range(1, J):
        if not has_pos[j]:
            continue
        tj = trans[:, j]
        if np.max(np.abs(tj - offsets[j])) <= translation_tol:
            continue
        translations[names[j]] = tj.copy()
        translations[names[j]].setflags(write=False)
        if root_children == [j] and not root_has_site:
            # Exact for every joint below the root: joint j's world position is
            # root + R_root t_j = root' + R_root offset_j.
            root = root + Rotation.from_quat(quats[:, 0]).apply(tj - offsets[j])
            folded = names[j]
        else:
            sk_offsets[j] = tj.mean(axis=0)

    sites = []
    count: dict[int, int] = {}
    for j, off in ends:
        count[j] = count.get(j, 0) + 1
        suffix = "_end" if count[j] == 1 else f"_end{count[j]}"
        sites.append(Site(f"{names[j]}{suffix}", j, tuple(float(v) * scale for v in off)))

    if name is None:
        name = Path(path).stem if path is not None else ""
    try:
        sk = Skeleton(tuple(names), tuple(parents), sk_offsets, tuple(sites),
                      tuple((roles or {}).items()), None, names[0])
        motion = Motion(sk, rotations, root, rate, name=name)
    except ValidationError as e:  # e.g. values so large that the folded root overflows
        raise FormatError(path, None, f"the file's values do not make a valid motion: {e}") from None
    root_file.setflags(write=False)
    offsets.setflags(write=False)
    return BvhTake(motion, tuple(channels), offsets, root_file, translations, folded,
                   None if path is None else str(path))


# ---------------------------------------------------------------------------
# Writing
# ---------------------------------------------------------------------------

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
        canon = _CHANNELS.get(str(c).lower())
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


def format_bvh(motion: Motion | BvhTake, *, rotation_orders=None, channels=None, precision: int = 6,
               scale: float = DEFAULT_SCALE, translations: Mapping[str, np.ndarray] | None = None) -> str:
    """The BVH text of a motion (see :func:`write_bvh`)."""
    take = motion if isinstance(motion, BvhTake) else None
    m = take.motion if take is not None else motion
    if not isinstance(m, Motion):
        raise ValidationError(f"write_bvh: expected a Motion or BvhTake, got {type(motion).__name__}")
    if not (np.isfinite(scale) and scale > 0):
        raise ValidationError(f"write_bvh: scale must be positive, got {scale!r}")
    precision = int(precision)
    if not 0 <= precision <= 17:
        raise ValidationError(f"write_bvh: precision must be 0..17 decimals, got {precision}")
    sk = m.skeleton
    names, J, T = sk.names, sk.n_joints, m.n_frames
    if take is not None:
        offsets = np.asarray(take.offsets, dtype=float)
        root = np.asarray(take.root_positions, dtype=float)
        trans = dict(take.translations)
        if channels is None:
            # Keep the file's layout; with new rotation orders keep which joints have positions.
            channels = take.channels if rotation_orders is None else [
                6 if any(c.endswith("position") for c in ch) else 3 for ch in take.channels]
    else:
        offsets = np.asarray(sk.offsets, dtype=float)
        root = m.root_positions
        trans = {}
    trans.update(translations or {})
    specs = _per_joint(channels, names, "channels")
    orders = _per_joint(rotation_orders, names, "rotation_orders")
    layout = [_channel_layout(j, names[j], specs[j], orders[j]) for j in range(J)]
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

    # Frame values, column by column, in file units.
    cols = []
    quats = m.rotations.as_quat()
    euler_cache: dict[tuple[int, str], np.ndarray] = {}
    by_order: dict[str, list[int]] = {}
    for j in range(J):
        by_order.setdefault("".join(c[0] for c in layout[j] if c.endswith("rotation")), []).append(j)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # gimbal lock: the angles still reproduce the rotation
        for order, js in by_order.items():
            ang = Rotation.from_quat(quats[:, js]).as_euler(order, degrees=True)  # (T, k, 3)
            for k, j in enumerate(js):
                euler_cache[(j, order)] = ang[:, k]
    for j in dfs:
        order = "".join(c[0] for c in layout[j] if c.endswith("rotation"))
        ang = euler_cache[(j, order)]
        if j == 0:
            pos = root
        elif names[j] in trans:
            pos = np.asarray(trans[names[j]], dtype=float)
        else:
            pos = np.broadcast_to(offsets[j], (T, 3))
        r = 0
        for c in layout[j]:
            if c.endswith("position"):
                cols.append(pos[:, _AXIS[c[0]]] / scale)
            else:
                cols.append(ang[:, r])
                r += 1
    data = np.stack(cols, axis=1) if cols else np.zeros((T, 0))
    data = np.round(data, precision) + 0.0  # no "-0.000000"

    fnum = f"%.{precision}f"

    def vec(v) -> str:
        return " ".join(fnum % (float(x) + 0.0) for x in np.round(np.asarray(v, dtype=float) / scale, precision))

    ends: list[list[np.ndarray]] = [[] for _ in range(J)]
    for s in sk.sites:
        mt = _END_SITE.match(s.name)
        if mt and mt.group("joint") == names[s.joint]:
            ends[s.joint].append(np.asarray(s.offset, dtype=float))
    out = ["HIERARCHY"]

    def emit(j: int, depth: int) -> None:
        ind = "\t" * depth
        out.append(f"{ind}{'ROOT' if j == 0 else 'JOINT'} {names[j]}")
        out.append(f"{ind}{{")
        out.append(f"{ind}\tOFFSET {vec(root_offset if j == 0 else offsets[j])}")
        out.append(f"{ind}\tCHANNELS {len(layout[j])} {' '.join(layout[j])}")
        for c in children[j]:
            emit(c, depth + 1)
        site_offs = ends[j] or ([np.zeros(3)] if not children[j] else [])
        for so in site_offs:
            out.append(f"{ind}\tEnd Site")
            out.append(f"{ind}\t{{")
            out.append(f"{ind}\t\tOFFSET {vec(so)}")
            out.append(f"{ind}\t}}")
        out.append(f"{ind}}}")

    # Iterative would be safer for absurdly deep trees; skeletons are < 100 deep.
    emit(0, 0)
    out.append("MOTION")
    out.append(f"Frames: {T}")
    out.append(f"Frame Time: {1.0 / m.rate:.10g}")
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
    from .atomic import write_text

    return write_text(Path(path), text)
