"""NumPy ``.npz`` archives read with every size checked before it is paid for, and written reproducibly.

The project's two binary formats (the pad recording ``*.fspad.npz`` and the
database ``*.fsdb``) are zip archives of ``.npy`` arrays, readable by any
NumPy. Loading one with ``numpy.load`` trusts the file: a zip member may
declare gigabytes (a zip bomb), a text file gets numpy's advice to unpickle
it, and a damaged member surfaces as ``zlib.error`` or ``EOFError``. Here
instead:

* :func:`open_archive` checks the file exists, is a file, is not empty and
  starts like a zip archive before ``zipfile`` sees it;
* :func:`array_info` reads only a member's ``.npy`` header (a few hundred
  bytes) and checks the dtype (plain numbers, booleans or text; never
  objects) and that the member's declared size is exactly header + data,
  within :data:`footsee.io.limits.MAX_ARRAY_BYTES`;
* :func:`read_array` then reads exactly the declared bytes into a buffer of
  that size, so memory never exceeds what the checks allowed.

Every failure is a :class:`~footsee.errors.FormatError` naming the file and
the member. :func:`write_archive` writes members in the given order with a
fixed time stamp, so saving the same data twice gives the same bytes.
"""

from __future__ import annotations

import tokenize
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import FormatError
from .limits import MAX_ARRAY_BYTES

__all__ = ["ArrayInfo", "open_archive", "array_info", "read_array", "write_archive", "READ_ERRORS", "HEADER_ERRORS"]

#: What zipfile and zlib raise on damaged or unsupported members.
READ_ERRORS = (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError, NotImplementedError, RuntimeError,
               OverflowError)
#: What numpy's ``.npy`` header parser (tokenize, ast.literal_eval, dtype construction) raises on junk.
HEADER_ERRORS = READ_ERRORS + (tokenize.TokenError, SyntaxError, RecursionError, MemoryError, TypeError, KeyError,
                               IndexError)
_ZIP_MAGIC = (b"PK\x03\x04", b"PK\x05\x06")
_DTYPE_KINDS = "biufU"
_FIXED_TIME = (1980, 1, 1, 0, 0, 0)
_MAX_NPY_HEADER = 10_000


@dataclass(frozen=True)
class ArrayInfo:
    """What a member's ``.npy`` header declares: ``shape``, ``dtype``, ``fortran`` order, header size."""

    name: str
    shape: tuple[int, ...]
    dtype: np.dtype
    fortran: bool
    header_bytes: int

    @property
    def nbytes(self) -> int:
        return int(np.prod(self.shape, dtype=object)) * self.dtype.itemsize


def open_archive(path, what: str) -> zipfile.ZipFile:
    """Open ``path`` as a zip archive; ``what`` names the expected format in messages."""
    path = Path(path)
    try:
        with path.open("rb") as fh:
            head = fh.read(4)
    except FileNotFoundError:
        raise FormatError(path, None, f"no such file (expected {what})") from None
    except IsADirectoryError:
        raise FormatError(path, None, f"is a folder, not {what}") from None
    except OSError as exc:
        raise FormatError(path, None, f"cannot be read ({exc.strerror or exc})") from None
    if not head:
        raise FormatError(path, None, f"is empty (0 bytes), not {what}")
    if head not in _ZIP_MAGIC:
        raise FormatError(path, None, f"is not {what}: not a zip archive (it starts with {head!r})")
    try:
        zf = zipfile.ZipFile(path)
    except READ_ERRORS as exc:
        raise FormatError(path, None, f"is not {what}: damaged zip archive ({exc})") from None
    names = zf.namelist()
    if len(set(names)) != len(names):
        zf.close()
        raise FormatError(path, None, f"is not {what}: the archive lists a member twice")
    return zf


def _member(zf: zipfile.ZipFile, name: str, path) -> zipfile.ZipInfo:
    try:
        return zf.getinfo(name + ".npy")
    except KeyError:
        raise FormatError(path, None, f"missing array {name!r}") from None


def _read_header(fh, name: str, path):
    fmt = np.lib.format
    try:
        version = fmt.read_magic(fh)
        if version == (1, 0):
            return fmt.read_array_header_1_0(fh, max_header_size=_MAX_NPY_HEADER)
        if version == (2, 0):
            return fmt.read_array_header_2_0(fh, max_header_size=_MAX_NPY_HEADER)
    except HEADER_ERRORS as exc:
        raise FormatError(path, None, f"array {name!r}: damaged .npy header ({type(exc).__name__}: "
                                      f"{str(exc)[:80]})") from None
    raise FormatError(path, None, f"array {name!r}: unsupported .npy version {version}")


def _checked(fh, zinfo: zipfile.ZipInfo, name: str, path, max_bytes: int) -> ArrayInfo:
    """Read and check the ``.npy`` header at the start of the open member ``fh``."""
    shape, fortran, dtype = _read_header(fh, name, path)
    if dtype.kind not in _DTYPE_KINDS or dtype.hasobject or dtype.fields is not None or dtype.subdtype:
        raise FormatError(path, None, f"array {name!r}: dtype {dtype} is not a plain number, boolean or text")
    if any(int(n) < 0 for n in shape):
        raise FormatError(path, None, f"array {name!r}: negative dimension in shape {shape}")
    out = ArrayInfo(name, tuple(int(n) for n in shape), dtype, bool(fortran), int(fh.tell()))
    if out.nbytes > max_bytes:
        raise FormatError(path, None, f"array {name!r}: shape {out.shape} of {dtype} needs {out.nbytes:,} bytes, "
                                      f"more than the cap of {max_bytes:,}")
    if zinfo.file_size != out.header_bytes + out.nbytes:
        raise FormatError(path, None, f"array {name!r}: the archive declares {zinfo.file_size:,} bytes, "
                                      f"its header {out.header_bytes + out.nbytes:,}")
    return out


def array_info(zf: zipfile.ZipFile, name: str, path, max_bytes: int = MAX_ARRAY_BYTES) -> ArrayInfo:
    """The declared shape and dtype of member ``name`` (without ``.npy``), checked; no data is read."""
    zinfo = _member(zf, name, path)
    try:
        with zf.open(zinfo) as fh:
            return _checked(fh, zinfo, name, path, max_bytes)
    except FormatError:
        raise
    except READ_ERRORS as exc:
        raise FormatError(path, None, f"array {name!r}: damaged header ({exc})") from None


_CHUNK = 4 * 2**20


def _read_into(fh, flat: np.ndarray, info: ArrayInfo, validate) -> int:
    """Fill ``flat`` (bytes) from ``fh`` chunk by chunk; ``validate(rows, first)`` sees each chunk's whole rows."""
    view, got, done_rows = memoryview(flat), 0, 0
    row = info.nbytes // info.shape[0] if info.shape and info.shape[0] else 0
    step = max(_CHUNK - _CHUNK % row, row) if row else _CHUNK
    while got < flat.size:
        n = fh.readinto(view[got:got + step])
        if not n:
            break
        got += n
        if validate is not None and row and not info.fortran:
            rows = got // row
            if rows > done_rows:
                part = flat[done_rows * row:rows * row].view(info.dtype).reshape((rows - done_rows,) + info.shape[1:])
                validate(part, done_rows)
                done_rows = rows
    return got


def read_array(zf: zipfile.ZipFile, name: str, path, max_bytes: int = MAX_ARRAY_BYTES, check=None,
               validate=None) -> np.ndarray:
    """Member ``name`` as an array, reading exactly the bytes its checked header declares.

    ``check(info)``, if given, sees the :class:`ArrayInfo` before any data is
    read (to refuse a shape or dtype the caller does not expect);
    ``validate(rows, first_row)`` sees the rows (along the first axis) as
    they are read, in chunks of about 4 MB, so that a bad value stops the
    read early. Memory is allocated but not touched before the data arrive.
    """
    zinfo = _member(zf, name, path)
    try:
        with zf.open(zinfo) as fh:
            info = _checked(fh, zinfo, name, path, max_bytes)
            if check is not None:
                check(info)
            flat = np.empty(info.nbytes, dtype=np.uint8)
            got = _read_into(fh, flat, info, validate)
    except FormatError:
        raise
    except READ_ERRORS as exc:
        raise FormatError(path, None, f"array {name!r}: damaged data ({exc})") from None
    if got != info.nbytes:
        raise FormatError(path, None, f"array {name!r}: {got:,} of {info.nbytes:,} bytes present (truncated)")
    out = flat.view(info.dtype) if info.nbytes else np.empty(0, dtype=info.dtype)
    out = out.reshape(info.shape, order="F" if info.fortran else "C")
    if validate is not None and (info.fortran or not info.shape or not info.shape[0]):
        validate(out, 0)
    return out


def write_archive(fh, arrays: dict[str, np.ndarray], compress: bool = True) -> None:
    """Write ``arrays`` as an ``.npz`` to the open binary file ``fh``, members in order, time stamps fixed."""
    method = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    with zipfile.ZipFile(fh, "w", compression=method, allowZip64=True) as zf:
        for name, a in arrays.items():
            a = np.asanyarray(a)
            zi = zipfile.ZipInfo(name + ".npy", date_time=_FIXED_TIME)
            zi.compress_type = method
            with zf.open(zi, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, a, allow_pickle=False)
