"""What every command shares: bounded numeric options and checked paths.

Every command checks its inputs and outputs *before* the work starts, so a
mistyped folder costs nothing, and reports every problem as a
:class:`UsageError` that :func:`footsee.cli.main` prints on one line
(``footsee CMD: what is wrong``, exit code 2).

Numeric options are parsed by the factories :func:`int_in` and
:func:`float_in`, which refuse NaN, infinity and values outside a stated
range; the ranges of the recognizer's settings are :data:`LIMITS`.
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from pathlib import Path

from ..errors import FootSeeError, FormatError

__all__ = [
    "UsageError",
    "LIMITS",
    "int_in",
    "float_in",
    "input_file",
    "input_dir",
    "output_file",
    "output_dir",
    "distinct_paths",
    "named_input_error",
]

#: Ranges of the command line's numeric options (inclusive), with their units.
#: The recognizer's window caps at 60 pad frames (5 s at the paper's 12 Hz; the
#: paper uses l = 6, k = 10): a longer look-ahead delays the avatar by more than
#: 5 s and multiplies the template search, to no use.
LIMITS: dict[str, tuple[float, float, str]] = {
    "look_back": (0, 60, "pad frames"),
    "look_ahead": (0, 60, "pad frames"),
    "threshold": (1e-6, 1e6, "(squared Mahalanobis units)"),
    "label_neighbours": (1, 100, "templates"),
    "tempo_variants": (0.25, 4.0, "(rate, 1 = as recorded)"),
    "seed": (0, 2**32 - 1, ""),
    "workers": (1, 64, "processes"),
    "virtual": (0, 64, "virtual performers"),
    "minutes": (0, 600, "minutes"),
    "seconds": (1, 3600, "s"),
    "port": (0, 65535, ""),
    "speed": (1e-3, 1e3, "(x real time)"),
    "duration": (1e-3, 1e7, "s"),
    "wait": (0.0, 1e7, "s"),
}


class UsageError(FootSeeError):
    """A command given something it cannot use; the message is the whole report."""


def _bounded(key: str, convert, what: str):
    lo, hi, _ = LIMITS[key]

    def parse(text: str):
        try:
            value = convert(str(text).strip())
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {what}, got {str(text)[:40]!r}") from None
        if not (math.isfinite(value) and lo <= value <= hi):
            raise argparse.ArgumentTypeError(f"must be {what}, got {str(text)[:40]}")
        return value

    parse.__name__ = key
    return parse


def int_in(key: str):
    """An ``argparse`` type: a whole number within ``LIMITS[key]``.

    >>> int_in("look_ahead")("10")
    10
    >>> int_in("look_ahead")("100000")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be a whole number of pad frames in 0..60, got 100000
    """
    lo, hi, unit = LIMITS[key]
    of = f" of {unit}" if unit and not unit.startswith("(") else ""
    return _bounded(key, int, f"a whole number{of} in {int(lo)}..{int(hi)}")


def float_in(key: str):
    """An ``argparse`` type: a finite number within ``LIMITS[key]`` (NaN and infinity refused).

    >>> float_in("threshold")("36.1")
    36.1
    >>> float_in("threshold")("inf")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be a finite number in 1e-06..1e+06 (squared Mahalanobis units), got inf
    """
    lo, hi, unit = LIMITS[key]
    return _bounded(key, float, f"a finite number in {lo:g}..{hi:g}{' ' + unit if unit else ''}")


def input_file(path, role: str) -> Path:
    """``path`` as an existing, non-empty, readable regular file, else a :class:`UsageError`.

    ``role`` names the file in the message ("recording", "database", ...).
    """
    path = Path(path)
    if not path.exists():
        raise UsageError(f"{role} {path}: no such file")
    if path.is_dir():
        raise UsageError(f"{role} {path}: is a folder, not a file")
    if not path.is_file():
        raise UsageError(f"{role} {path}: is not a regular file")
    try:
        with path.open("rb") as fh:
            first = fh.read(1)
    except OSError as exc:
        raise UsageError(f"{role} {path}: cannot be read ({exc.strerror or exc})") from None
    if not first:
        raise UsageError(f"{role} {path}: is empty (0 bytes)")
    return path


def input_dir(path, role: str) -> Path:
    """``path`` as an existing folder, else a :class:`UsageError`."""
    path = Path(path)
    if not path.exists():
        raise UsageError(f"{role} {path}: no such folder")
    if not path.is_dir():
        raise UsageError(f"{role} {path}: is a file, not a folder")
    return path


def _probe_writable(folder: Path, what: str) -> None:
    """Create and remove a file in ``folder``: the only test of writability that also holds for root."""
    try:
        fd, probe = tempfile.mkstemp(prefix=".footsee-probe-", dir=folder)
    except OSError as exc:
        raise UsageError(f"{what}: cannot write in folder {folder} ({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(probe)


def output_file(path, option: str) -> Path:
    """Check that a file can be written at ``path`` (its folder exists and is writable).

    The folder is not created: a mistyped folder is reported, not made.
    ``option`` (``"--out"``) names the path in the message.
    """
    path = Path(path)
    what = f"{option} {path}"
    if path.is_dir():
        raise UsageError(f"{what}: is a folder; give a file name")
    if path.exists() and not path.is_file():
        raise UsageError(f"{what}: exists and is not a regular file")
    folder = path.parent
    if not folder.exists():
        raise UsageError(f"{what}: folder {folder} does not exist")
    if not folder.is_dir():
        raise UsageError(f"{what}: {folder} is not a folder")
    _probe_writable(folder, what)
    return path


def output_dir(path, option: str) -> Path:
    """Create the output folder ``path`` if needed (parents included) and check it is writable."""
    path = Path(path)
    what = f"{option} {path}"
    if path.exists() and not path.is_dir():
        raise UsageError(f"{what}: is a file, not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"{what}: cannot create the folder ({exc.strerror or exc})") from None
    _probe_writable(path, what)
    return path


def distinct_paths(outputs: dict[str, Path | None], inputs: dict[str, Path | None]) -> None:
    """Refuse an output that is one of the inputs or another output (it would be overwritten)."""
    seen: dict[Path, str] = {}
    for name, p in list(inputs.items()) + list(outputs.items()):
        if p is None:
            continue
        key = Path(os.path.abspath(p))
        if key in seen and name in outputs:
            raise UsageError(f"{name} {p} is also {seen[key]}; it would be overwritten")
        seen.setdefault(key, name)


def named_input_error(role: str, exc: FormatError) -> UsageError:
    """A reader's :class:`FormatError` as a usage error that says which input it is."""
    return UsageError(f"{role} {exc}")
