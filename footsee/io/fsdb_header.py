"""The JSON header of a database file (``*.fsdb``): writing it, and reading it back field by field.

The header says everything about a database but its arrays: per take the
name, performer, meta, the motion's rate and skeleton (names, parents,
sites, roles, foot), the pad spec and the labelled segments. Reading checks
every field's type and plausible range (:mod:`footsee.io.limits`) and returns
a :class:`DatabaseHeader`; the arrays are read afterwards
(:mod:`footsee.io.fsdb`), so a reader may look at the header alone.

Schema (version 1)::

    {"format": "footsee-database", "version": 1, "name": str, "meta": [[str, value], ...],
     "takes": [{"name": str, "performer": str, "meta": [[str, value], ...],
                "motion": {"rate": Hz, "name": str, "performer": str,
                           "skeleton": {"names": [str], "parents": [int], "sites": [[str, int, [x, y, z]]],
                                        "roles": [[role, joint name]], "foot": null | {"length": m,
                                        "width": m, "ankle_height": m}, "name": str}},
                "spec": {PadSpec fields},
                "segments": [[label, start, end, pad_start, pad_end, [[str, value], ...]]]}]}

Meta values are strings, finite numbers, booleans, null, or lists of them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

from ..errors import FormatError, ValidationError
from ..labels import Segment
from ..pressure import PadSpec
from ..skeleton import FootGeometry, Site
from . import fields as F
from . import limits as L

__all__ = ["FORMAT_NAME", "FORMAT_VERSION", "TakeHeader", "DatabaseHeader", "header_of", "parse_header"]

FORMAT_NAME = "footsee-database"
FORMAT_VERSION = 1
MAX_TAKES = 100_000
MAX_SEGMENTS = 1_000_000
_SPEC_FIELDS = tuple(f.name for f in fields(PadSpec))


@dataclass(frozen=True)
class TakeHeader:
    """One take as the header describes it (checked); the arrays are not read yet."""

    name: str
    performer: str
    meta: tuple
    rate: float
    motion_name: str
    motion_performer: str
    names: tuple[str, ...]
    parents: tuple[int, ...]
    sites: tuple[Site, ...]
    roles: tuple[tuple[str, str], ...]
    foot: FootGeometry | None
    skeleton_name: str
    spec: PadSpec
    segments: tuple[Segment, ...]


@dataclass(frozen=True)
class DatabaseHeader:
    """A database file's header: its name, meta and :class:`TakeHeader` s."""

    name: str
    meta: tuple
    takes: tuple[TakeHeader, ...]


# -- writing ----------------------------------------------------------------------


def _meta_json(meta: tuple) -> list:
    return [[k, list(v) if isinstance(v, tuple) else v] for k, v in meta]


def _take_json(t) -> dict:
    m, sk = t.motion, t.motion.skeleton
    return {
        "name": t.name, "performer": t.performer, "meta": _meta_json(t.meta),
        "motion": {"rate": m.rate, "name": m.name, "performer": m.performer, "skeleton": {
            "names": list(sk.names), "parents": list(sk.parents),
            "sites": [[s.name, s.joint, list(s.offset)] for s in sk.sites],
            "roles": [list(r) for r in sk.roles], "foot": None if sk.foot is None else asdict(sk.foot),
            "name": sk.name}},
        "spec": asdict(t.pressure.spec),
        "segments": [[s.label, s.start, s.end, s.pad_start, s.pad_end, _meta_json(s.meta)] for s in t.segments],
    }


def header_of(db) -> dict:
    """The header of a :class:`~footsee.database.Database` as JSON-ready data."""
    return {"format": FORMAT_NAME, "version": FORMAT_VERSION, "name": db.name, "meta": _meta_json(db.meta),
            "takes": [_take_json(t) for t in db.takes]}


# -- reading ----------------------------------------------------------------------


def _foot(value, where: str, path) -> FootGeometry | None:
    if value is None:
        return None
    d = F.mapping(value, where, path, ("length", "width", "ankle_height"))
    return FootGeometry(F.number(d["length"], f"{where}.length", path, *L.FOOT_LENGTH, "m"),
                        F.number(d["width"], f"{where}.width", path, *L.FOOT_WIDTH, "m"),
                        F.number(d["ankle_height"], f"{where}.ankle_height", path, *L.ANKLE_HEIGHT, "m"))


def _parents(value, where: str, path, n: int) -> tuple[int, ...]:
    ps = F.seq(value, where, path, length=n)
    out = []
    for j, p in enumerate(ps):
        lo, hi = (-1, -1) if j == 0 else (0, j - 1)
        out.append(F.integer(p, f"{where}[{j}]", path, lo, hi))  # parents come before their children
    return tuple(out)


def _sites(value, where: str, path, n_joints: int) -> tuple[Site, ...]:
    out = []
    for n, item in enumerate(F.seq(value, where, path, max_len=10 * L.MAX_JOINTS)):
        w = f"{where}[{n}]"
        name, joint, off = F.seq(item, w, path, length=3)
        xyz = F.seq(off, f"{w}[2]", path, length=3)
        out.append(Site(F.string(name, f"{w}[0]", path, allow_empty=False),
                        F.integer(joint, f"{w}[1]", path, 0, n_joints - 1),
                        tuple(F.number(v, f"{w}[2][{k}]", path, -L.MAX_OFFSET, L.MAX_OFFSET, "m")
                              for k, v in enumerate(xyz))))
    return tuple(out)


def _skeleton(value, where: str, path) -> dict:
    d = F.mapping(value, where, path, ("names", "parents", "sites", "roles", "foot", "name"))
    names = tuple(F.string(v, f"{where}.names[{j}]", path, allow_empty=False)
                  for j, v in enumerate(F.seq(d["names"], f"{where}.names", path, 1, L.MAX_JOINTS)))
    if len(set(names)) != len(names):
        raise F.fail(path, f"{where}.names", "a joint name is given twice")
    roles = []
    for n, item in enumerate(F.seq(d["roles"], f"{where}.roles", path, max_len=10 * L.MAX_JOINTS)):
        role, joint = F.seq(item, f"{where}.roles[{n}]", path, length=2)
        role = F.string(role, f"{where}.roles[{n}][0]", path, allow_empty=False)
        if F.string(joint, f"{where}.roles[{n}][1]", path) not in names:
            raise F.fail(path, f"{where}.roles[{n}][1]", f"role {role!r} names no joint of the skeleton")
        roles.append((role, joint))
    return {"names": names, "parents": _parents(d["parents"], f"{where}.parents", path, len(names)),
            "sites": _sites(d["sites"], f"{where}.sites", path, len(names)), "roles": tuple(roles),
            "foot": _foot(d["foot"], f"{where}.foot", path), "skeleton_name": F.string(d["name"], f"{where}.name", path)}


def _spec(value, where: str, path) -> PadSpec:
    d = F.mapping(value, where, path, _SPEC_FIELDS)
    rows = F.integer(d["rows"], f"{where}.rows", path, 1, L.MAX_GRID_SIDE)
    cols = F.integer(d["cols"], f"{where}.cols", path, 1, L.MAX_GRID_SIDE)
    if rows * cols > L.MAX_SENSELS:
        raise F.fail(path, where, f"{rows} x {cols} sensels is more than the cap of {L.MAX_SENSELS:,}")
    sat = F.number(d["saturation_kpa"], f"{where}.saturation_kpa", path, *L.SATURATION_KPA, "kPa")
    kw = dict(rows=rows, cols=cols, pitch=F.number(d["pitch"], f"{where}.pitch", path, *L.PITCH, "m"),
              rate=F.number(d["rate"], f"{where}.rate", path, *L.PAD_RATE, "Hz"),
              levels=F.integer(d["levels"], f"{where}.levels", path, 1, 255), saturation_kpa=sat,
              threshold_kpa=F.number(d["threshold_kpa"], f"{where}.threshold_kpa", path, 0.0, sat, "kPa"),
              x0=F.number(d["x0"], f"{where}.x0", path, -L.MAX_COORDINATE, L.MAX_COORDINATE, "m"),
              z0=F.number(d["z0"], f"{where}.z0", path, -L.MAX_COORDINATE, L.MAX_COORDINATE, "m"),
              name=F.string(d["name"], f"{where}.name", path))
    try:
        return PadSpec(**kw)
    except ValidationError as exc:
        raise F.fail(path, where, str(exc)) from None


def _segments(value, where: str, path) -> tuple[Segment, ...]:
    out = []
    for n, item in enumerate(F.seq(value, where, path, max_len=MAX_SEGMENTS)):
        w = f"{where}[{n}]"
        label, *frames, meta = F.seq(item, w, path, length=6)
        ints = [F.integer(v, f"{w}[{k + 1}]", path, 0, L.MAX_FRAMES) for k, v in enumerate(frames)]
        try:
            out.append(Segment(F.string(label, f"{w}[0]", path), *ints, F.meta_pairs(meta, f"{w}[5]", path)))
        except ValidationError as exc:
            raise F.fail(path, w, str(exc)) from None
    return tuple(out)


def _take(value, where: str, path) -> TakeHeader:
    d = F.mapping(value, where, path, ("name", "performer", "meta", "motion", "spec", "segments"))
    m = F.mapping(d["motion"], f"{where}.motion", path, ("rate", "name", "performer", "skeleton"))
    return TakeHeader(
        name=F.string(d["name"], f"{where}.name", path), performer=F.string(d["performer"], f"{where}.performer", path),
        meta=F.meta_pairs(d["meta"], f"{where}.meta", path),
        rate=F.number(m["rate"], f"{where}.motion.rate", path, *L.MOTION_RATE, "Hz"),
        motion_name=F.string(m["name"], f"{where}.motion.name", path),
        motion_performer=F.string(m["performer"], f"{where}.motion.performer", path),
        **_skeleton(m["skeleton"], f"{where}.motion.skeleton", path),
        spec=_spec(d["spec"], f"{where}.spec", path), segments=_segments(d["segments"], f"{where}.segments", path))


def parse_header(data, path) -> DatabaseHeader:
    """Check a parsed header (any JSON value) field by field; a :class:`FormatError` names the first bad field."""
    if not isinstance(data, dict):
        raise FormatError(path, None, "not a footsee database (the header is not a JSON object)")
    if data.get("format") != FORMAT_NAME:
        raise FormatError(path, None, f"not a footsee database (format {F.show(data.get('format'))})")
    if data.get("version") != FORMAT_VERSION or isinstance(data.get("version"), bool):
        raise FormatError(path, None, f"database version {F.show(data.get('version'))} is not supported "
                                      f"(this footsee reads version {FORMAT_VERSION})")
    d = F.mapping(data, "header", path, ("format", "version", "takes"), optional=("name", "meta"))
    takes = tuple(_take(t, f"takes[{i}]", path) for i, t in enumerate(F.seq(d["takes"], "takes", path,
                                                                             max_len=MAX_TAKES)))
    names = [t.name for t in takes]
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise F.fail(path, "takes", f"take name {dup!r} is given twice")
    return DatabaseHeader(F.string(d.get("name", ""), "name", path), F.meta_pairs(d.get("meta", []), "meta", path),
                          takes)
