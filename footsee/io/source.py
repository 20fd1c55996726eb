"""Reading an input file's bytes and text, with one clear error for every way it can fail.

Every text reader (BVH, ASF, AMC, Tekscan, MUN104) starts here, so that a
missing file, a folder given as a file, an unreadable or oversized file is a
:class:`~footsee.errors.FormatError` naming the path, never a raw
``FileNotFoundError`` or ``IsADirectoryError``.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import FormatError

__all__ = ["MAX_TEXT_BYTES", "read_bytes", "read_text"]

#: Largest text file a reader accepts (1 GiB; the largest shared take is about 10 MB).
MAX_TEXT_BYTES = 2**30


def read_bytes(path, max_bytes: int = MAX_TEXT_BYTES) -> bytes:
    """The bytes of ``path``; a :class:`FormatError` if it is missing, a folder, unreadable or too large."""
    path = Path(path)
    try:
        if path.stat().st_size > max_bytes:
            raise FormatError(path, None, f"file of {path.stat().st_size:,} bytes is larger than the cap of "
                                          f"{max_bytes:,}")
        return path.read_bytes()
    except FileNotFoundError:
        raise FormatError(path, None, "no such file") from None
    except IsADirectoryError:
        raise FormatError(path, None, "is a folder, not a file") from None
    except OSError as exc:
        raise FormatError(path, None, f"cannot be read ({exc.strerror or exc})") from None


def read_text(path, max_bytes: int = MAX_TEXT_BYTES, encoding: str = "utf-8-sig") -> str:
    """The text of ``path``: ``encoding`` when it decodes, else Latin-1 (which any byte string is)."""
    raw = read_bytes(path, max_bytes)
    try:
        return raw.decode(encoding)
    except UnicodeDecodeError:
        return raw.decode("latin-1")  # Windows exports: names with accents
