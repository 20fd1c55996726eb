"""The database file format (``*.fsdb``): save and load a :class:`~footsee.database.Database`.

A database file is an ``.npz`` archive (a zip of ``.npy`` arrays, readable by
any NumPy without pickle): first a ``header`` member, UTF-8 JSON as ``uint8``
(:mod:`footsee.io.fsdb_header`), then per take ``i`` the arrays

=================  =========  =================  ================================================
member             dtype      shape              meaning
=================  =========  =================  ================================================
``t{i}_offsets``   float      (J, 3)             the skeleton's rest offsets, metres
``t{i}_quats``     float      (T, J, 4)          local joint rotations, xyzw unit quaternions
``t{i}_root``      float      (T, 3)             root positions, metres
``t{i}_frames``    uint8      (T // r, R, C)     pad frames (r = motion rate / pad rate)
``t{i}_timestamps`` float     (T // r,)          pad frame start times, seconds
=================  =========  =================  ================================================

Saving goes through :func:`footsee.io.atomic.atomic_write` (a kill mid-save
leaves the old file) and writes the same bytes for the same database.
Loading reads the header, checks it field by field, then reads each array
after checking its declared dtype and shape against the header (so a zip
bomb fails on its first few hundred bytes) and its values (finite, in the
plausible ranges of :mod:`footsee.io.limits`, unit quaternions) before the
data types' own validation; every problem is a
:class:`~footsee.errors.FormatError` naming the file and the field or array.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from ..database import Database, Take, sync_ratio
from ..errors import FormatError, ValidationError
from ..motion import Motion
from ..pressure import PressureSequence
from ..skeleton import Skeleton
from . import limits as L
from .atomic import atomic_write
from .fsdb_header import FORMAT_NAME, FORMAT_VERSION, DatabaseHeader, TakeHeader, header_of, parse_header
from .npz import ArrayInfo, open_archive, read_array, write_archive
from .safejson import loads

__all__ = ["FORMAT_NAME", "FORMAT_VERSION", "save_database", "load_database", "read_header", "read_take"]

_WHAT = "a footsee database"


def save_database(db: Database, path) -> Path:
    """Write ``db`` to ``path`` (conventionally ``*.fsdb``) atomically; the folder is created if missing."""
    if not isinstance(db, Database):
        raise ValidationError(f"save_database: expected a Database, got {type(db).__name__}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        text = json.dumps(header_of(db), allow_nan=False)
    except ValueError as exc:
        raise ValidationError(f"save_database: the database's meta holds a value JSON cannot store ({exc})") from None
    arrays: dict[str, np.ndarray] = {"header": np.frombuffer(text.encode("utf-8"), dtype=np.uint8)}
    for i, t in enumerate(db.takes):
        arrays[f"t{i}_offsets"] = np.asarray(t.motion.skeleton.offsets, dtype=float)
        arrays[f"t{i}_quats"] = t.motion.quats()
        arrays[f"t{i}_root"] = np.asarray(t.motion.root_positions, dtype=float)
        arrays[f"t{i}_frames"] = np.ascontiguousarray(t.pressure.frames)
        arrays[f"t{i}_timestamps"] = np.asarray(t.pressure.timestamps, dtype=float)
    with atomic_write(path) as fh:
        write_archive(fh, arrays)
    return path


class _Budget:
    """The bytes a file's arrays may still take (:data:`footsee.io.limits.MAX_ARRAY_BYTES` in all)."""

    def __init__(self, path, total: int):
        self.path, self.left, self.total = path, total, total

    def spend(self, info: ArrayInfo) -> None:
        self.left -= info.nbytes
        if self.left < 0:
            raise FormatError(self.path, None, f"the arrays need more than the cap of {self.total:,} bytes "
                                               f"(array {info.name!r} passes it)")


def _expect(path, budget: _Budget, dtype: str, shape: tuple):
    """A check for :func:`read_array`: ``dtype`` "uint8" or "float", ``shape`` (``None`` entries: any size)."""

    def check(info: ArrayInfo) -> None:
        ok = info.dtype == np.uint8 if dtype == "uint8" else info.dtype.kind == "f"
        if not ok:
            raise FormatError(path, None, f"array {info.name!r} has dtype {info.dtype}, expected {dtype}")
        if len(info.shape) != len(shape) or any(w is not None and w != n for w, n in zip(shape, info.shape)):
            want = "(" + ", ".join("T" if w is None else str(w) for w in shape) + ")"
            raise FormatError(path, None, f"array {info.name!r} has shape {info.shape}, expected {want}")
        budget.spend(info)

    return check


def read_header(zf: zipfile.ZipFile, path) -> DatabaseHeader:
    """The checked header of an open database archive."""
    if "header.npy" not in zf.namelist():
        raise FormatError(path, None, "not a footsee database (no header)")

    def is_bytes(info: ArrayInfo) -> None:
        if info.dtype != np.uint8 or len(info.shape) != 1:
            raise FormatError(path, None, f"not a footsee database (the header is {info.dtype} {info.shape})")

    raw = read_array(zf, "header", path, max_bytes=L.MAX_HEADER_BYTES, check=is_bytes)
    return parse_header(loads(raw.tobytes(), path, "the JSON header"), path)


def _finite(path, name: str, a: np.ndarray, bound: float, unit: str) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    L.check_finite_array(path, f"array {name!r}", a, bound, unit)
    return a


def _unit_quaternions(path, name: str):
    """A ``validate`` for :func:`read_array`: every quaternion's norm within 1 +- ``QUAT_NORM_TOL``."""

    def validate(q: np.ndarray, first: int) -> None:
        with np.errstate(over="ignore", invalid="ignore"):  # 1e308 squared: an infinite norm, refused below
            norms = np.linalg.norm(np.nan_to_num(np.asarray(q, dtype=np.float64), nan=np.inf), axis=-1)
        bad = ~(np.abs(norms - 1.0) <= L.QUAT_NORM_TOL)
        if bad.any():
            t, j = (int(i) for i in np.argwhere(bad)[0])
            raise FormatError(path, None, f"array {name!r}: frame {first + t}, joint {j} has quaternion norm "
                                          f"{norms[t, j]:.6g} (unit quaternions expected, 1 +- {L.QUAT_NORM_TOL:g})")

    return validate


def _rotations(q: np.ndarray) -> Rotation:
    q = np.asarray(q, dtype=np.float64)
    if np.max(np.abs(np.einsum("...k,...k->...", q, q) - 1.0)) <= 1e-12:
        return Rotation(q, normalize=False)  # exactly as saved: a round trip gives the same bits
    return Rotation.from_quat(q)


def _motion(zf, path, i: int, th: TakeHeader, budget: _Budget) -> Motion:
    J = len(th.names)
    offsets = read_array(zf, f"t{i}_offsets", path, check=_expect(path, budget, "float", (J, 3)))
    q = read_array(zf, f"t{i}_quats", path, check=_expect(path, budget, "float", (None, J, 4)),
                   validate=_unit_quaternions(path, f"t{i}_quats"))
    T = q.shape[0]
    if not 1 <= T <= L.MAX_FRAMES:
        raise FormatError(path, None, f"array 't{i}_quats': {T} frames (1..{L.MAX_FRAMES:,} allowed)")
    root = read_array(zf, f"t{i}_root", path, check=_expect(path, budget, "float", (T, 3)))
    sk = Skeleton(th.names, th.parents, _finite(path, f"t{i}_offsets", offsets, L.MAX_OFFSET, "m"), th.sites,
                  th.roles, th.foot, th.skeleton_name)
    return Motion(sk, _rotations(q), _finite(path, f"t{i}_root", root, L.MAX_COORDINATE, "m"),
                  th.rate, name=th.motion_name, performer=th.motion_performer)


def read_take(zf: zipfile.ZipFile, path, i: int, th: TakeHeader, budget: _Budget | None = None) -> Take:
    """Take ``i`` of an open database archive, its arrays checked against its header ``th``."""
    budget = budget or _Budget(path, L.MAX_ARRAY_BYTES)
    try:
        r = sync_ratio(th.rate, th.spec.rate)
        motion = _motion(zf, path, i, th, budget)
        n_pad = motion.n_frames // r
        spec = th.spec
        frames = read_array(zf, f"t{i}_frames", path, check=_expect(path, budget, "uint8", (n_pad, spec.rows, spec.cols)))
        ts = read_array(zf, f"t{i}_timestamps", path, check=_expect(path, budget, "float", (n_pad,)))
        pressure = PressureSequence(frames, _finite(path, f"t{i}_timestamps", ts, 1e9, "s"), spec)
        return Take(th.name, motion, pressure, th.segments, th.performer, th.meta)
    except ValidationError as exc:
        raise FormatError(path, None, f"take {i} ({th.name!r}): {exc}") from None


def load_database(path, max_bytes: int = L.MAX_ARRAY_BYTES) -> Database:
    """Load a database saved by :func:`save_database`; errors name the file and the field or array.

    ``max_bytes`` caps the arrays' total uncompressed size (default 1 GiB,
    :mod:`footsee.io.limits`); raise it to load a larger database.
    """
    path = Path(path)
    zf = open_archive(path, _WHAT)
    with zf:
        header = read_header(zf, path)
        budget = _Budget(path, int(max_bytes))
        takes = tuple(read_take(zf, path, i, th, budget) for i, th in enumerate(header.takes))
    try:
        return Database(takes, header.name, header.meta)
    except ValidationError as exc:
        raise FormatError(path, None, str(exc)) from None
