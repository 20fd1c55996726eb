"""The header of a Tekscan ASCII export: ``KEY value`` lines, a ``COMMENTS:`` block, ``ASCII_DATA @@``."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...errors import FormatError
from .. import limits as L
from ..source import read_text

__all__ = ["TekscanHeader", "REQUIRED_KEYS", "KEY_RE", "POST_COMMENT_KEYS", "parse_header", "read_tekscan_header",
           "read_lines"]

#: Header keys without which a file cannot be read.
REQUIRED_KEYS = ("ROWS", "COLS", "ROW_SPACING", "COL_SPACING", "SECONDS_PER_FRAME", "UNITS")

# Keys that may follow the free-text COMMENTS block; a line starting with one
# of them ends the comment.
POST_COMMENT_KEYS = {
    "START_FRAME", "END_FRAME", "UNITS", "MIRROR_ROW", "MIRROR_COL", "ASCII_DATA",
    "ROWS", "COLS", "ROW_SPACING", "COL_SPACING", "SECONDS_PER_FRAME", "SENSEL_AREA",
    "NOISE_THRESHOLD", "TIME", "MICRO_SECOND", "SATURATION_PRESSURE", "FRAMES", "EXPORT_TYPE",
}

KEY_RE = re.compile(r"^([A-Z][A-Z0-9_]*)(?:[ \t]+(.*))?$")

#: Factors from a Tekscan ``UNITS`` value (lower-cased, no spaces) to kPa.
_TO_KPA = {
    "kpa": 1.0,
    "mpa": 1000.0,
    "pa": 1e-3,
    "psi": 6.894757293168361,
    "mmhg": 0.1333223684,
    "n/cm2": 10.0,
    "n/cm^2": 10.0,
    "kg/cm2": 98.0665,
    "kg/cm^2": 98.0665,
    "kgf/cm2": 98.0665,
}

#: Length units of ``ROW_SPACING``/``COL_SPACING`` in metres.
_TO_M = {"mm": 1e-3, "cm": 1e-2, "m": 1.0, "in": 0.0254, "inch": 0.0254, "inches": 0.0254}


@dataclass(frozen=True)
class TekscanHeader:
    """The header of a Tekscan ASCII export, converted to SI.

    Attributes
    ----------
    rows, cols
        Sensels per frame.
    row_pitch, col_pitch
        Sensel spacing in metres (``ROW_SPACING``, ``COL_SPACING``).
    seconds_per_frame
        Frame period in seconds.
    units
        The ``UNITS`` value as written (``"KPa"``).
    kpa_per_unit
        Factor from stored values to kPa, or ``None`` for units that are not a
        pressure (``Raw``).
    start_frame, end_frame
        ``START_FRAME``/``END_FRAME`` if the header gives them.
    fields
        Every ``KEY value`` line of the header, as sorted (key, value) pairs of
        strings, plus ``COMMENTS`` (the comment lines joined by newlines).
    data_line
        1-based line number of ``ASCII_DATA @@``.
    """

    rows: int
    cols: int
    row_pitch: float
    col_pitch: float
    seconds_per_frame: float
    units: str
    kpa_per_unit: float | None
    start_frame: int | None
    end_frame: int | None
    fields: tuple
    data_line: int

    @property
    def rate(self) -> float:
        return 1.0 / self.seconds_per_frame

    def get(self, key: str, default=None):
        return dict(self.fields).get(key, default)


def read_lines(path: Path) -> list[str]:
    """The file's lines (UTF-8, else Latin-1: Windows exports hold names with accents)."""
    return read_text(path, encoding="utf-8").splitlines()


def _number(path, lineno, key, text, *, integer=False, lo=-np.inf, hi=np.inf):
    tok = text.split()[0] if text.split() else ""
    try:
        val = int(tok) if integer else float(tok)
    except ValueError:
        kind = "an integer" if integer else "a number"
        raise FormatError(path, lineno, f"header {key}: expected {kind}, got {text[:40]!r}") from None
    if not integer and not np.isfinite(val):
        raise FormatError(path, lineno, f"header {key}: expected a finite number, got {text[:40]!r}")
    if not lo <= val <= hi:
        raise FormatError(path, lineno, f"header {key}: {tok[:40]} is outside the plausible range {lo:g}..{hi:g}")
    return val


def _spacing(path, lineno, key, text) -> float:
    parts = text.split()
    val = _number(path, lineno, key, text)
    unit = parts[1].lower() if len(parts) > 1 else "mm"  # Tekscan writes mm
    if unit not in _TO_M:
        raise FormatError(path, lineno, f"header {key}: unknown length unit {parts[1][:20]!r} (known: mm, cm, m, in)")
    if val <= 0:
        raise FormatError(path, lineno, f"header {key}: spacing must be positive, got {text[:40]!r}")
    return L.check_range(path, f"header {key}", val * _TO_M[unit], *L.PITCH, "m", line=lineno)


def _scan(path: Path, lines: list[str]):
    """``(fields, line of each field, comment lines, line of ASCII_DATA)`` of the header lines."""
    fields: dict[str, str] = {}
    where: dict[str, int] = {}
    comments: list[str] = []
    in_comments = False
    for i, line in enumerate(lines):
        lineno = i + 1
        s = line.strip()
        m = KEY_RE.match(s)
        if in_comments:
            if m and m.group(1) in POST_COMMENT_KEYS:
                in_comments = False
            else:
                comments.append(line.rstrip())
                continue
        if not s:
            continue
        if s.upper().startswith("COMMENTS"):
            in_comments = True
            rest = s[len("COMMENTS"):].lstrip(":").strip()
            if rest:
                comments.append(rest)
            continue
        if s.startswith("ASCII_DATA"):
            return fields, where, comments, lineno
        if s.startswith("Frame") or s == "@@":
            raise FormatError(path, lineno, f"frame data before the 'ASCII_DATA @@' line ({s[:60]!r})")
        if not m:
            raise FormatError(path, lineno, f"expected a header line 'KEY value', got {s[:60]!r}")
        fields[m.group(1)] = (m.group(2) or "").strip()
        where[m.group(1)] = lineno
    raise FormatError(path, len(lines) or None, "no 'ASCII_DATA @@' line: not a Tekscan ASCII export, or truncated header")


def parse_header(path: Path, lines: list[str]) -> TekscanHeader:
    """The checked header of the export whose lines are ``lines``."""
    fields, where, comments, data_line = _scan(path, lines)
    missing = [k for k in REQUIRED_KEYS if k not in fields]
    if missing:
        raise FormatError(path, data_line, f"header is missing the key(s) {', '.join(missing)}")

    def num(key, **kw):
        return _number(path, where[key], key, fields[key], **kw) if key in fields else None

    rows = num("ROWS", integer=True, lo=1, hi=L.MAX_GRID_SIDE)
    cols = num("COLS", integer=True, lo=1, hi=L.MAX_GRID_SIDE)
    if rows * cols > L.MAX_SENSELS:
        raise FormatError(path, where["COLS"], f"header: {rows} x {cols} sensels is more than the cap of "
                                               f"{L.MAX_SENSELS:,}")
    spf = num("SECONDS_PER_FRAME", lo=1.0 / L.PAD_RATE[1], hi=1.0 / L.PAD_RATE[0])
    start = num("START_FRAME", integer=True, lo=-L.MAX_FRAMES, hi=L.MAX_FRAMES)
    end = num("END_FRAME", integer=True, lo=-L.MAX_FRAMES, hi=L.MAX_FRAMES)
    if comments:
        fields["COMMENTS"] = "\n".join(comments).strip("\n")
    units = fields["UNITS"].strip()
    return TekscanHeader(
        rows=rows, cols=cols,
        row_pitch=_spacing(path, where["ROW_SPACING"], "ROW_SPACING", fields["ROW_SPACING"]),
        col_pitch=_spacing(path, where["COL_SPACING"], "COL_SPACING", fields["COL_SPACING"]),
        seconds_per_frame=spf, units=units, kpa_per_unit=_TO_KPA.get(units.lower().replace(" ", "")),
        start_frame=start, end_frame=end, fields=tuple(sorted(fields.items())), data_line=data_line)


def read_tekscan_header(path) -> TekscanHeader:
    """Read only the header of a Tekscan ASCII export.

    Raises
    ------
    FormatError
        With file and line for a missing ``ASCII_DATA`` line, a missing
        required key (:data:`REQUIRED_KEYS`) or an unreadable value.
    """
    path = Path(path)
    return parse_header(path, read_lines(path))

