"""Writing a :class:`~footsee.pressure.PressureField` as a Tekscan ASCII export, atomically."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...errors import ValidationError
from ...pressure import PressureField
from ..atomic import atomic_write
from .header import KEY_RE, POST_COMMENT_KEYS

__all__ = ["write_tekscan"]


def _fmt(v: float) -> str:
    """Shortest text that reads back to the same float (integers without '.0')."""
    v = float(v)
    if v == int(v) and abs(v) < 1e15:
        return str(int(v))
    return repr(v)


#: Header keys :func:`write_tekscan` computes from the field (others come from ``meta``).
_COMPUTED_KEYS = ("ROWS", "COLS", "ROW_SPACING", "COL_SPACING", "SENSEL_AREA", "SECONDS_PER_FRAME",
                  "START_FRAME", "END_FRAME", "UNITS")


def write_tekscan(field: PressureField, path) -> Path:
    """Write a field as a Tekscan ASCII export that :func:`read_tekscan` reads back.

    The file is written atomically (temporary file in the same folder, then
    ``os.replace``). Geometry, rate, units and frame numbers come from the
    field; other header lines are taken from ``field.meta`` (so a file read
    with :func:`read_tekscan` keeps its header). NaN is written ``B``.
    Values are written with the shortest text that reads back to the same
    float, so a write-read round trip is exact.

    Raises
    ------
    ValidationError
        If the timestamps are not evenly spaced at ``1 / field.rate`` (the
        format has one frame period) or the unit is neither kPa nor unknown.
    """
    path = Path(path)
    if field.unit not in ("kPa", "unknown"):
        raise ValidationError(f"write_tekscan: unit must be 'kPa' or 'unknown', got {field.unit!r}")
    T = len(field)
    spf = 1.0 / field.rate
    ts = field.timestamps
    if T > 1:
        steps = np.diff(ts)
        if np.max(np.abs(steps - spf)) > 1e-6 * max(spf, 1.0):
            raise ValidationError("write_tekscan: timestamps are not evenly spaced at 1/rate; resample first")
    start = int(round(ts[0] * field.rate)) + 1 if T else 1
    meta = {k: v for k, v in field.meta if k != "format"}
    comments = meta.pop("COMMENTS", None)
    lines = []
    keep_first = ("DATA_TYPE", "VERSION", "HARDWARE", "MAP_VERSION", "HW_TYPE", "FILENAME", "SENSOR_TYPE")
    head = {"DATA_TYPE": "MOVIE"}
    for k in keep_first:
        if k in meta:
            head[k] = str(meta[k])
    for k, v in head.items():
        lines.append(f"{k} {v}")
    rows, cols = field.shape
    lines += [
        f"ROWS {rows}",
        f"COLS {cols}",
        f"ROW_SPACING {_fmt(field.row_pitch * 1000.0)} mm",
        f"COL_SPACING {_fmt(field.col_pitch * 1000.0)} mm",
        f"SENSEL_AREA {field.sensel_area * 1e6:.6g} mm2",  # informational; the reader uses the spacings
        f"SECONDS_PER_FRAME {_fmt(spf)}",
    ]
    for k, v in meta.items():
        if k not in _COMPUTED_KEYS and k not in keep_first and not isinstance(v, (tuple, list, dict)):
            if KEY_RE.match(f"{k} x") and "\n" not in str(v):
                lines.append(f"{k} {v}")
    lines.append("COMMENTS:")
    if comments:
        lines += [c for c in str(comments).split("\n") if not KEY_RE.match(c.strip()) or c.strip().split()[0] not in POST_COMMENT_KEYS]
    lines += [f"START_FRAME {start}", f"END_FRAME {start + T - 1}", f"UNITS {'KPa' if field.unit == 'kPa' else 'Raw'}",
              "ASCII_DATA @@", ""]
    vals = field.values
    for t in range(T):
        lines.append(f"Frame {start + t}")
        for r in range(rows):
            lines.append(",".join("B" if np.isnan(v) else _fmt(v) for v in vals[t, r]))
        lines.append("")
    lines.append("@@")
    text = "\r\n".join(lines) + "\r\n"
    with atomic_write(path) as fh:
        fh.write(text.encode("utf-8"))
    return path

