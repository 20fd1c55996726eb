"""JSON from untrusted files: bounded size, bounded depth, no NaN or infinity.

Python's ``json`` parser recurses once per nesting level, so a header of a
million ``[`` ends in ``RecursionError``; it also accepts ``NaN``,
``Infinity`` and ``1e400`` (read as infinity). :func:`loads` measures the
nesting depth first, in one linear pass outside strings, and refuses any of
these with a :class:`~footsee.errors.FormatError`.

>>> loads(b'{"a": [1, 2.5, "]"]}', "h.json")
{'a': [1, 2.5, ']']}
>>> loads(b'[' * 40 + b']' * 40, "h.json")
Traceback (most recent call last):
...
footsee.errors.FormatError: h.json: JSON header nested 40 levels deep (at most 32 allowed)
"""

from __future__ import annotations

import json
import math

import numpy as np

from ..errors import FormatError
from .limits import MAX_HEADER_BYTES, MAX_JSON_DEPTH

__all__ = ["loads", "nesting_depth"]


def nesting_depth(data: bytes) -> int:
    """The deepest ``[``/``{`` nesting of JSON text ``data``, brackets inside strings not counted.

    >>> nesting_depth(b'{"k": [[1], "[[["]}')
    3
    """
    b = np.frombuffer(data, dtype=np.uint8)
    if b.size == 0:
        return 0
    pos = np.arange(b.size)
    backslash = b == ord("\\")
    last_other = np.maximum.accumulate(np.where(~backslash, pos, -1))
    before = np.concatenate(([-1], last_other[:-1]))  # last non-backslash strictly before each position
    n_backslashes = pos - 1 - before
    quote = (b == ord('"')) & (n_backslashes % 2 == 0)
    inside = (np.cumsum(quote) - quote) % 2 == 1  # after an odd number of quotes: inside a string
    step = np.where(inside, 0, (b == ord("[")).astype(np.int64) + (b == ord("{"))
                    - (b == ord("]")) - (b == ord("}")))
    return int(max(np.cumsum(step).max(), 0))


def _refuse_constant(name: str):
    raise ValueError(f"{name} is not allowed")


def _finite_float(text: str) -> float:
    v = float(text)
    if not math.isfinite(v):
        raise ValueError(f"number {text[:40]} is out of range")
    return v


def loads(data: bytes, path, what: str = "JSON header", max_bytes: int = MAX_HEADER_BYTES,
          max_depth: int = MAX_JSON_DEPTH):
    """Parse ``data`` (UTF-8 JSON) with the checks above; errors name ``path`` and ``what``."""
    if len(data) > max_bytes:
        raise FormatError(path, None, f"{what} of {len(data):,} bytes is larger than the cap of {max_bytes:,}")
    depth = nesting_depth(data)
    if depth > max_depth:
        raise FormatError(path, None, f"{what} nested {depth} levels deep (at most {max_depth} allowed)")
    try:
        text = data.decode("utf-8")
        return json.loads(text, parse_constant=_refuse_constant, parse_float=_finite_float)
    except UnicodeDecodeError as exc:
        raise FormatError(path, None, f"{what} is not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except json.JSONDecodeError as exc:
        raise FormatError(path, exc.lineno, f"{what} is not valid JSON ({exc.msg}, column {exc.colno})") from None
    except (ValueError, RecursionError) as exc:
        raise FormatError(path, None, f"{what} is not valid JSON ({exc})") from None
