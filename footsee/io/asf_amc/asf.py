"""Acclaim ASF skeleton files: :func:`read_asf` (see the package docstring for the mapping).

The file is read line by line into a small parser state, one handler per
section (``:units``, ``:root``, ``:bonedata``, ``:hierarchy``); the bone tree
is then checked (every bone reachable from the root, one parent each) and
turned into an :class:`AsfSkeleton`. Numbers are checked against the
plausible ranges of :mod:`footsee.io.limits`: directions within +-1e6 (then
normalized), bone lengths and root positions within 10 m and 1,000 m once
converted, angles within 100,000 degrees, ``:units length`` in 1e-3..1e3.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from ...errors import FormatError, ValidationError
from ...skeleton import Site, Skeleton
from .. import limits as L
from ..source import read_bytes

__all__ = ["AsfBone", "AsfSkeleton", "read_asf", "INCH", "axis_rotation", "number"]

#: One inch in metres.
INCH = 0.0254

_ROT_DOFS = ("rx", "ry", "rz")
_ROOT_CHANNELS = ("tx", "ty", "tz", "rx", "ry", "rz")
_ORDER_RE = re.compile(r"^[XYZxyz]{1,3}$")

# Common-skeleton roles of the usual CMU/HDM05 bone names: the joint named
# here sits at the start of that bone (the femur starts at the hip, ...).
_CMU_ROLES = {
    "pelvis": "root", "spine": "lowerback", "chest": "thorax", "neck": "lowerneck", "head": "head",
    "hip_l": "lfemur", "knee_l": "ltibia", "ankle_l": "lfoot", "toe_l": "ltoes",
    "hip_r": "rfemur", "knee_r": "rtibia", "ankle_r": "rfoot", "toe_r": "rtoes",
    "clavicle_l": "lclavicle", "shoulder_l": "lhumerus", "elbow_l": "lradius", "wrist_l": "lwrist",
    "clavicle_r": "rclavicle", "shoulder_r": "rhumerus", "elbow_r": "rradius", "wrist_r": "rwrist",
}


@dataclass(frozen=True)
class AsfBone:
    """One ASF bone, in file units and degrees/radians as read.

    ``direction`` is a unit vector in the global rest frame, ``length`` in
    file units, ``axis`` the Euler angles of the bone's local frame in the
    order given by ``axis_order`` (e.g. ``"XYZ"``), ``dofs`` the rotational
    DOFs (``"rx"``, ``"ry"``, ``"rz"``) in the order the AMC lists them.
    """

    name: str
    direction: tuple[float, float, float]
    length: float
    axis: tuple[float, float, float]
    axis_order: str
    dofs: tuple[str, ...]
    line: int


@dataclass(frozen=True, eq=False)
class AsfSkeleton(Skeleton):
    """A :class:`~footsee.skeleton.Skeleton` read from an ASF file, with what the AMC reader needs.

    Extra fields: ``bones`` (per joint after the root, the :class:`AsfBone`),
    ``root_order`` (the root's AMC channels, e.g. ``("tx", ..., "rz")``),
    ``root_axis`` (order of the root orientation), ``root_position`` and
    ``root_orientation`` (file units / angle units), ``length_scale``
    (metres per file unit), ``degrees`` (angle unit of the ASF) and ``path``.
    """

    bones: tuple[AsfBone, ...] = ()
    root_order: tuple[str, ...] = _ROOT_CHANNELS
    root_axis: str = "XYZ"
    root_position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    root_orientation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    length_scale: float = INCH
    degrees: bool = True
    path: str = ""

    @cached_property
    def axis_quats(self) -> np.ndarray:
        """``(J, 4)`` xyzw quaternions of each joint's ASF axis ``C`` (root: its orientation)."""
        q = np.zeros((self.n_joints, 4))
        q[0] = axis_rotation(self.root_orientation, self.root_axis, self.degrees).as_quat()
        for j, bone in enumerate(self.bones, start=1):
            q[j] = axis_rotation(bone.axis, bone.axis_order, self.degrees).as_quat()
        q.setflags(write=False)
        return q



#: Largest ASF direction component (directions are normalized; 1e308 would overflow the norm).
MAX_DIRECTION = 1e6
#: ``:units length`` range: file units per inch.
UNITS_LENGTH = (1e-3, 1e3)


def _floats(path, line: int, toks: list[str], n: int, what: str, bound: float = L.MAX_ANGLE_DEG) -> tuple[float, ...]:
    if len(toks) != n:
        raise FormatError(path, line, f"{what}: expected {n} numbers, got {len(toks)}")
    return tuple(number(path, line, t, what, bound) for t in toks)


def number(path, line: int, tok: str, what: str, bound: float = np.inf) -> float:
    """``tok`` as a finite float with ``|value| <= bound``, else a :class:`FormatError` naming the line."""
    try:
        v = float(tok)
    except ValueError:
        raise FormatError(path, line, f"{what}: {tok[:40]!r} is not a number") from None
    if not np.isfinite(v):
        raise FormatError(path, line, f"{what}: value {tok[:40]!r} is not finite")
    if abs(v) > bound:
        raise FormatError(path, line, f"{what}: value {tok[:40]!r} is beyond the plausible +-{bound:g}")
    return v


def axis_rotation(angles, order: str, degrees: bool) -> Rotation:
    """The rotation of Euler ``angles`` applied in ``order`` (first letter first, fixed axes)."""
    return Rotation.from_euler(order.lower(), np.asarray(angles, dtype=float)[: len(order)], degrees=degrees)


@dataclass
class _State:
    """What the line handlers have read so far."""

    path: Path
    section: str | None = None
    seen: set = field(default_factory=set)
    units: dict = field(default_factory=lambda: {"length": 1.0, "angle": "deg"})
    root: dict = field(default_factory=lambda: {"order": None, "axis": "XYZ", "position": (0.0, 0.0, 0.0),
                                                "orientation": (0.0, 0.0, 0.0), "line": None})
    bones: dict = field(default_factory=dict)
    bone: dict | None = None
    hierarchy: list = field(default_factory=list)
    hier_state: str | None = None  # None, "open", "closed"


def _units_line(st: _State, ln: int, toks: list[str]) -> None:
    key = toks[0].lower()
    if key in ("length", "mass"):
        if len(toks) != 2:
            raise FormatError(st.path, ln, f":units {key}: expected one number")
        st.units[key] = number(st.path, ln, toks[1], f":units {key}")
        if key == "length" and not UNITS_LENGTH[0] <= st.units[key] <= UNITS_LENGTH[1]:
            raise FormatError(st.path, ln, f":units length {toks[1][:40]} is outside the plausible range "
                                           f"{UNITS_LENGTH[0]:g}..{UNITS_LENGTH[1]:g}")
    elif key == "angle":
        if len(toks) != 2 or toks[1].lower() not in ("deg", "rad", "degree", "degrees", "radian", "radians"):
            raise FormatError(st.path, ln, ":units angle must be 'deg' or 'rad'")
        st.units["angle"] = toks[1].lower()


def _root_line(st: _State, ln: int, toks: list[str]) -> None:
    key = toks[0].lower()
    if key == "order":
        chans = tuple(t.lower() for t in toks[1:])
        bad = [c for c in chans if c not in _ROOT_CHANNELS]
        if bad or len(set(chans)) != len(chans) or not chans:
            raise FormatError(st.path, ln, f":root order: channels must be distinct TX TY TZ RX RY RZ, "
                                           f"got {' '.join(toks[1:])[:60]!r}")
        st.root["order"] = chans
    elif key == "axis":
        if len(toks) != 2 or not _ORDER_RE.match(toks[1]) or len(set(toks[1].upper())) != len(toks[1]):
            raise FormatError(st.path, ln, f":root axis: expected an axis order like XYZ, got "
                                           f"{' '.join(toks[1:])[:60]!r}")
        st.root["axis"] = toks[1].upper()
    elif key == "position":
        st.root[key] = _floats(st.path, ln, toks[1:], 3, ":root position", 1e9)
        st.root["line"] = ln
    elif key == "orientation":
        st.root[key] = _floats(st.path, ln, toks[1:], 3, ":root orientation")


def _close_bone(st: _State) -> None:
    bone = st.bone
    for req in ("name", "direction", "length"):
        if req not in bone:
            raise FormatError(st.path, bone["line"], f"bone block has no {req}")
    if bone["name"] in st.bones:
        raise FormatError(st.path, bone["line"], f"bone {bone['name']!r} defined twice")
    if len(st.bones) >= L.MAX_JOINTS - 1:
        raise FormatError(st.path, bone["line"], f"more than {L.MAX_JOINTS - 1} bones")
    d = np.asarray(bone["direction"])
    n = float(np.linalg.norm(d))
    if n < 1e-12:
        raise FormatError(st.path, bone["line"], f"bone {bone['name']!r} has a zero direction")
    st.bones[bone["name"]] = AsfBone(bone["name"], tuple(float(v) for v in d / n), bone["length"],
                                     bone["axis"], bone["axis_order"], bone["dofs"], bone["line"])
    st.bone = None


def _dofs(st: _State, ln: int, toks: list[str]) -> tuple[str, ...]:
    dofs = tuple(t.lower() for t in toks[1:])
    for dname in dofs:
        if dname not in _ROT_DOFS:
            if dname in ("tx", "ty", "tz", "l"):
                raise FormatError(st.path, ln, f"translation dof {dname!r} is not supported (only rx ry rz)")
            raise FormatError(st.path, ln, f"unknown dof {dname[:40]!r} (expected rx, ry, rz)")
    if len(set(dofs)) != len(dofs) or not dofs:
        raise FormatError(st.path, ln, f"dof list {' '.join(toks[1:])!r} is empty or repeats a dof")
    return dofs


def _bone_key(st: _State, ln: int, toks: list[str]) -> None:
    """One ``key values`` line inside a ``begin`` / ``end`` bone block."""
    key, bone, path = toks[0].lower(), st.bone, st.path
    if key == "name":
        if len(toks) != 2:
            raise FormatError(path, ln, "bone name: expected one name")
        if toks[1].lower() == "root":
            raise FormatError(path, ln, "a bone may not be called 'root'")
        bone["name"] = toks[1]
    elif key == "direction":
        bone["direction"] = _floats(path, ln, toks[1:], 3, "bone direction", MAX_DIRECTION)
    elif key == "length":
        (length,) = _floats(path, ln, toks[1:], 1, "bone length", 1e9)
        if length < 0:
            raise FormatError(path, ln, f"bone length must not be negative, got {toks[1][:40]}")
        bone["length"] = length
    elif key == "axis":
        if len(toks) != 5 or not _ORDER_RE.match(toks[4]) or len(toks[4]) != 3 or len(set(toks[4].upper())) != 3:
            raise FormatError(path, ln, "bone axis: expected three angles and an order like XYZ")
        bone["axis"] = _floats(path, ln, toks[1:4], 3, "bone axis")
        bone["axis_order"] = toks[4].upper()
    elif key == "dof":
        bone["dofs"] = _dofs(st, ln, toks)
    elif key not in ("id", "limits", "bodymass", "cofmass") and not key.startswith("("):
        raise FormatError(path, ln, f"unknown bone keyword {toks[0][:40]!r}")  # limits and masses are not used


def _bonedata_line(st: _State, ln: int, toks: list[str]) -> None:
    key = toks[0].lower()
    if key == "begin":
        if st.bone is not None:
            raise FormatError(st.path, ln, f"'begin' inside the bone block opened at line {st.bone['line']}")
        st.bone = {"line": ln, "axis": (0.0, 0.0, 0.0), "axis_order": "XYZ", "dofs": ()}
    elif st.bone is None:
        raise FormatError(st.path, ln, f"{toks[0][:40]!r} outside a begin/end bone block")
    elif key == "end":
        _close_bone(st)
    else:
        _bone_key(st, ln, toks)


def _hierarchy_line(st: _State, ln: int, toks: list[str], text: str) -> None:
    key = toks[0].lower()
    if key == "begin":
        if st.hier_state is not None:
            raise FormatError(st.path, ln, "second 'begin' in :hierarchy")
        st.hier_state = "open"
    elif key == "end":
        if st.hier_state != "open":
            raise FormatError(st.path, ln, "'end' without 'begin' in :hierarchy")
        st.hier_state = "closed"
    elif st.hier_state != "open":
        raise FormatError(st.path, ln, f"hierarchy line outside begin/end: {text[:60]!r}")
    else:
        st.hierarchy.append((ln, toks))


def _section(st: _State, ln: int, toks: list[str]) -> list[str] | None:
    """A ``:section`` line: switch sections; returns the tokens left to handle (``:units length 0.45``)."""
    head = toks[0]
    if st.bone is not None:
        raise FormatError(st.path, st.bone["line"], f"bone block opened here is not closed by 'end' before {head[:40]}")
    if st.section == "hierarchy" and st.hier_state == "open":
        raise FormatError(st.path, ln, f"{head[:40]}: the :hierarchy block is not closed by 'end'")
    st.section = head[1:].lower()
    st.seen.add(st.section)
    return toks[1:] if st.section == "units" and toks[1:] else None


def _parse_lines(path: Path, lines: list[str]) -> _State:
    st = _State(path)
    for ln, raw in enumerate(lines, start=1):
        s = raw.split("#", 1)[0].strip()
        if not s:
            continue
        toks = s.split()
        if toks[0].startswith(":"):
            toks = _section(st, ln, toks)
            if toks is None:
                continue
        if st.section == "units":
            _units_line(st, ln, toks)
        elif st.section == "root":
            _root_line(st, ln, toks)
        elif st.section == "bonedata":
            _bonedata_line(st, ln, toks)
        elif st.section == "hierarchy":
            _hierarchy_line(st, ln, toks, s)
        # :version, :name, :documentation and unknown sections: free text.
    return st


def _check_complete(st: _State, nlines: int) -> None:
    if st.bone is not None:
        raise FormatError(st.path, st.bone["line"], "file ends inside this bone block (truncated?)")
    for sec, what in (("root", "no :root section"), ("bonedata", "no :bonedata section"),
                      ("hierarchy", "no :hierarchy section (truncated?)")):
        if sec not in st.seen:
            raise FormatError(st.path, nlines, what)
    if st.hier_state != "closed":
        raise FormatError(st.path, nlines, "the :hierarchy block is not closed by 'end' (truncated?)")
    if not st.bones:
        raise FormatError(st.path, nlines, ":bonedata holds no bones")


def _tree(st: _State) -> tuple[list[str], dict[str, str], dict[str, list[str]]]:
    """Bones depth first from the root (children in file order), each bone's parent, each bone's children."""
    parent_of: dict[str, str] = {}
    children: dict[str, list[str]] = {"root": []}
    for ln, toks in st.hierarchy:
        par = toks[0]
        if par != "root" and par not in st.bones:
            raise FormatError(st.path, ln, f"hierarchy: unknown parent {par[:40]!r}")
        if len(toks) < 2:
            raise FormatError(st.path, ln, f"hierarchy: {par[:40]!r} lists no children")
        for c in toks[1:]:
            if c not in st.bones:
                raise FormatError(st.path, ln, f"hierarchy: unknown bone {c[:40]!r} (child of {par[:40]!r})")
            if c in parent_of:
                raise FormatError(st.path, ln, f"hierarchy: bone {c!r} has two parents ({parent_of[c]!r} and {par!r})")
            parent_of[c] = par
            children.setdefault(par, []).append(c)
    order: list[str] = []
    stack = list(reversed(children.get("root", [])))
    while stack:
        b = stack.pop()
        order.append(b)
        stack.extend(reversed(children.get(b, [])))
    reached = set(order)
    missing = [b for b in st.bones if b not in reached]
    if missing:
        b = missing[0]
        how = "is in a cycle" if b in parent_of else "has no parent"
        raise FormatError(st.path, st.bones[b].line, f"bone {b!r} {how}: not reachable from the root in :hierarchy")
    return order, parent_of, children


def _bone_vector(st: _State, b: str, scale: float) -> np.ndarray:
    bone = st.bones[b]
    v = np.asarray(bone.direction) * bone.length * scale
    if not np.all(np.abs(v) <= L.MAX_OFFSET):
        raise FormatError(st.path, bone.line, f"bone {b!r}: length {bone.length:g} is {bone.length * scale:g} m, "
                                              f"beyond the plausible {L.MAX_OFFSET:g} m")
    return v


def _build(st: _State) -> AsfSkeleton:
    order, parent_of, children = _tree(st)
    scale = INCH / st.units["length"]
    names = ("root",) + tuple(order)
    index = {n: i for i, n in enumerate(names)}
    parents = [-1] + [index[parent_of[b]] for b in order]
    offsets = [np.zeros(3)] + [np.zeros(3) if parent_of[b] == "root" else _bone_vector(st, parent_of[b], scale)
                               for b in order]
    sites = tuple(Site(f"{b}_end", index[b], tuple(float(v) for v in _bone_vector(st, b, scale)))
                  for b in order if not children.get(b))
    if np.max(np.abs(np.asarray(st.root["position"]) * scale)) > L.MAX_COORDINATE:
        raise FormatError(st.path, st.root["line"], f":root position is beyond the plausible "
                                                    f"+-{L.MAX_COORDINATE:g} m")
    roles = tuple((r, n) for r, n in _CMU_ROLES.items() if n in index)
    try:
        return AsfSkeleton(
            names, tuple(parents), np.array(offsets), sites, roles, None, st.path.stem,
            bones=tuple(st.bones[b] for b in order),
            root_order=st.root["order"] if st.root["order"] is not None else _ROOT_CHANNELS,
            root_axis=st.root["axis"], root_position=st.root["position"],
            root_orientation=st.root["orientation"], length_scale=scale,
            degrees=not str(st.units["angle"]).startswith("rad"), path=str(st.path))
    except ValidationError as e:
        raise FormatError(st.path, None, f"invalid skeleton: {e}") from None


def read_asf(path) -> AsfSkeleton:
    """Read an ASF skeleton file.

    Parameters
    ----------
    path
        The ``.asf`` file (text; Latin-1 accepted, any line ends).

    Returns
    -------
    AsfSkeleton
        A skeleton in metres with joint ``"root"`` and one joint per bone at
        the bone's start (see the module docstring), leaf-bone end sites
        ``f"{bone}_end"`` and common-skeleton roles where the bones have the
        usual CMU names.

    Raises
    ------
    FormatError
        If the file is missing or malformed: no ``:bonedata`` or
        ``:hierarchy`` section, a bone without name/direction/length, a
        non-numeric value, an unknown DOF, a hierarchy naming an unknown bone
        or giving a bone two parents, a bone not reachable from the root.
    """
    path = Path(path)
    lines = read_bytes(path).decode("latin-1").split("\n")
    st = _parse_lines(path, lines)
    _check_complete(st, len(lines))
    return _build(st)
