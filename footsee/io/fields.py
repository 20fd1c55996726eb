"""Checked access to the fields of a parsed JSON header.

Each function takes the value, the field's dotted name (``takes[3].spec.pitch``)
and the file, and returns the value when it has the right type and range, or
raises a :class:`~footsee.errors.FormatError` naming the file and the field.
JSON's ``true`` is not a number here, and a number is not a string.

>>> number(0.0127, "takes[0].spec.pitch", "db.fsdb", 1e-4, 0.1, "m")
0.0127
>>> number(True, "takes[0].motion.skeleton.foot.width", "db.fsdb", 0.02, 0.3, "m")
Traceback (most recent call last):
...
footsee.errors.FormatError: db.fsdb: field takes[0].motion.skeleton.foot.width: expected a number, got true
"""

from __future__ import annotations

import json
import math

from ..errors import FormatError

__all__ = ["fail", "show", "mapping", "seq", "string", "integer", "number", "meta_pairs", "MAX_STRING", "MAX_ITEMS"]

#: Longest string and longest list a header may hold.
MAX_STRING = 10_000
MAX_ITEMS = 1_000_000


def show(value) -> str:
    try:
        text = json.dumps(value)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= 40 else text[:40] + "..."


def fail(path, where: str, message: str) -> FormatError:
    """The error for field ``where`` of ``path``."""
    return FormatError(path, None, f"field {where}: {message}")


def mapping(value, where: str, path, keys: tuple[str, ...], optional: tuple[str, ...] = ()) -> dict:
    """A JSON object holding exactly ``keys`` (plus any of ``optional``)."""
    if not isinstance(value, dict):
        raise fail(path, where, f"expected an object, got {show(value)}")
    missing = [k for k in keys if k not in value]
    if missing:
        raise fail(path, where, f"missing {', '.join(repr(k) for k in missing)}")
    extra = sorted(k for k in value if k not in keys and k not in optional)
    if extra:
        raise fail(path, where, f"unknown {', '.join(repr(k) for k in extra[:5])}")
    return value


def seq(value, where: str, path, min_len: int = 0, max_len: int = MAX_ITEMS, length: int | None = None) -> list:
    """A JSON array (of ``length`` items, or ``min_len`` .. ``max_len``)."""
    if not isinstance(value, list):
        raise fail(path, where, f"expected a list, got {show(value)}")
    if length is not None and len(value) != length:
        raise fail(path, where, f"expected {length} items, got {len(value)}")
    if not min_len <= len(value) <= max_len:
        raise fail(path, where, f"expected {min_len}..{max_len} items, got {len(value)}")
    return value


def string(value, where: str, path, allow_empty: bool = True) -> str:
    """A JSON string of at most :data:`MAX_STRING` characters."""
    if not isinstance(value, str):
        raise fail(path, where, f"expected a string, got {show(value)}")
    if len(value) > MAX_STRING or (not allow_empty and not value):
        raise fail(path, where, f"expected a string of 1..{MAX_STRING} characters, got {len(value)}")
    return value


def integer(value, where: str, path, lo: int, hi: int) -> int:
    """A JSON integer (not ``true``, not ``2.0``) in ``[lo, hi]``."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise fail(path, where, f"expected an integer, got {show(value)}")
    if not lo <= value <= hi:
        raise fail(path, where, f"{value} is outside {lo}..{hi}")
    return value


def number(value, where: str, path, lo: float, hi: float, unit: str = "") -> float:
    """A finite JSON number (not ``true``) in ``[lo, hi]``, as a float."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise fail(path, where, f"expected a number, got {show(value)}")
    v = float(value)
    u = f" {unit}" if unit else ""
    if not math.isfinite(v) or not lo <= v <= hi:
        raise fail(path, where, f"{show(value)}{u} is outside the plausible range {lo:g}..{hi:g}{u}")
    return v


def _meta_value(value, where: str, path, depth: int = 0):
    if value is None or isinstance(value, (bool, str)):
        return string(value, where, path) if isinstance(value, str) else value
    if isinstance(value, (int, float)):
        if isinstance(value, float) and not math.isfinite(value):
            raise fail(path, where, "is not a finite number")
        return value
    if isinstance(value, list) and depth < 2:
        return [_meta_value(v, f"{where}[{n}]", path, depth + 1) for n, v in enumerate(seq(value, where, path))]
    raise fail(path, where, f"expected a string, number, boolean, null or a list of them, got {show(value)}")


def meta_pairs(value, where: str, path) -> tuple:
    """``[[name, value], ...]`` with distinct string names and JSON-scalar (or list) values, as pairs."""
    out, seen = [], set()
    for n, item in enumerate(seq(value, where, path)):
        k, v = seq(item, f"{where}[{n}]", path, length=2)
        k = string(k, f"{where}[{n}][0]", path, allow_empty=False)
        if k in seen:
            raise fail(path, f"{where}[{n}][0]", f"name {k!r} given twice")
        seen.add(k)
        out.append((k, _meta_value(v, f"{where}[{n}][1]", path)))
    return tuple(out)
