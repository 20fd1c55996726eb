"""Tekscan ASCII exports (F-Scan in-shoe insoles, MatScan/walkway mats).

The export (``.asf`` here -- not the ASF skeleton format) is a text file:

* header lines ``KEY value`` (``ROWS 60``, ``ROW_SPACING 5.08 mm``,
  ``SECONDS_PER_FRAME 0.032``, ``UNITS KPa`` ...), one ``COMMENTS:`` line
  followed by free text lines, and the line ``ASCII_DATA @@``;
* then per frame a line ``Frame N`` and ``ROWS`` lines of ``COLS``
  comma-separated values, frames separated by blank lines; ``B`` marks a
  sensel outside the insole outline (read as NaN);
* a closing ``@@`` line.

Orientation: F-Scan exports put the toes in row 0 and, seen from above, the
foot's left side in column 0 (checked on the shared recording: heel strike
loads rows 50-57, toe-off rows 15-20; the left foot's lateral border is in the
low columns), which is the project's pad orientation (row 0 front, column 0
the user's left), so rows and columns are kept as stored.

Units convert at this boundary: spacings to metres, pressures to kPa (KPa,
MPa, PSI, mmHg, N/cm^2, kg/cm^2); any other ``UNITS`` (``Raw``) gives a field
with ``unit="unknown"`` and the values as stored.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import FormatError, ValidationError
from ..pressure import PressureField
from .atomic import atomic_write

__all__ = [
    "TekscanHeader",
    "read_tekscan",
    "read_tekscan_header",
    "write_tekscan",
    "line_artefact_mask",
    "zero_line_artefacts",
    "REQUIRED_KEYS",
]

#: Header keys without which a file cannot be read.
REQUIRED_KEYS = ("ROWS", "COLS", "ROW_SPACING", "COL_SPACING", "SECONDS_PER_FRAME", "UNITS")

# Keys that may follow the free-text COMMENTS block; a line starting with one
# of them ends the comment.
_POST_COMMENT_KEYS = {
    "START_FRAME", "END_FRAME", "UNITS", "MIRROR_ROW", "MIRROR_COL", "ASCII_DATA",
    "ROWS", "COLS", "ROW_SPACING", "COL_SPACING", "SECONDS_PER_FRAME", "SENSEL_AREA",
    "NOISE_THRESHOLD", "TIME", "MICRO_SECOND", "SATURATION_PRESSURE", "FRAMES", "EXPORT_TYPE",
}

_KEY_RE = re.compile(r"^([A-Z][A-Z0-9_]*)(?:[ \t]+(.*))?$")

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


def _read_lines(path: Path) -> list[str]:
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")  # Windows exports: file names with accents
    return text.splitlines()


def _number(path, lineno, key, text, *, integer=False):
    tok = text.split()[0] if text.split() else ""
    try:
        val = int(tok) if integer else float(tok)
    except ValueError:
        kind = "an integer" if integer else "a number"
        raise FormatError(path, lineno, f"header {key}: expected {kind}, got {text!r}") from None
    if not integer and not np.isfinite(val):
        raise FormatError(path, lineno, f"header {key}: expected a finite number, got {text!r}")
    return val


def _spacing(path, lineno, key, text) -> float:
    parts = text.split()
    val = _number(path, lineno, key, text)
    unit = parts[1].lower() if len(parts) > 1 else "mm"  # Tekscan writes mm
    if unit not in _TO_M:
        raise FormatError(path, lineno, f"header {key}: unknown length unit {parts[1]!r} (known: mm, cm, m, in)")
    if val <= 0:
        raise FormatError(path, lineno, f"header {key}: spacing must be positive, got {text!r}")
    return val * _TO_M[unit]


def _parse_header(path: Path, lines: list[str]) -> TekscanHeader:
    fields: dict[str, str] = {}
    where: dict[str, int] = {}
    comments: list[str] = []
    in_comments = False
    data_line = None
    for i, line in enumerate(lines):
        lineno = i + 1
        s = line.strip()
        m = _KEY_RE.match(s)
        if in_comments:
            if m and m.group(1) in _POST_COMMENT_KEYS:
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
            data_line = lineno
            break
        if s.startswith("Frame") or s == "@@":
            raise FormatError(path, lineno, f"frame data before the 'ASCII_DATA @@' line ({s!r})")
        if not m:
            raise FormatError(path, lineno, f"expected a header line 'KEY value', got {s[:60]!r}")
        fields[m.group(1)] = (m.group(2) or "").strip()
        where[m.group(1)] = lineno
    if data_line is None:
        raise FormatError(path, len(lines) or None, "no 'ASCII_DATA @@' line: not a Tekscan ASCII export, or truncated header")
    missing = [k for k in REQUIRED_KEYS if k not in fields]
    if missing:
        raise FormatError(path, data_line, f"header is missing the key(s) {', '.join(missing)}")
    rows = _number(path, where["ROWS"], "ROWS", fields["ROWS"], integer=True)
    cols = _number(path, where["COLS"], "COLS", fields["COLS"], integer=True)
    for key, n in (("ROWS", rows), ("COLS", cols)):
        if n <= 0:
            raise FormatError(path, where[key], f"header {key}: must be positive, got {n}")
    spf = _number(path, where["SECONDS_PER_FRAME"], "SECONDS_PER_FRAME", fields["SECONDS_PER_FRAME"])
    if spf <= 0:
        raise FormatError(path, where["SECONDS_PER_FRAME"], f"header SECONDS_PER_FRAME must be positive, got {spf}")
    units = fields["UNITS"].strip()
    start = _number(path, where["START_FRAME"], "START_FRAME", fields["START_FRAME"], integer=True) if "START_FRAME" in fields else None
    end = _number(path, where["END_FRAME"], "END_FRAME", fields["END_FRAME"], integer=True) if "END_FRAME" in fields else None
    if comments:
        fields["COMMENTS"] = "\n".join(comments).strip("\n")
    return TekscanHeader(
        rows=rows,
        cols=cols,
        row_pitch=_spacing(path, where["ROW_SPACING"], "ROW_SPACING", fields["ROW_SPACING"]),
        col_pitch=_spacing(path, where["COL_SPACING"], "COL_SPACING", fields["COL_SPACING"]),
        seconds_per_frame=spf,
        units=units,
        kpa_per_unit=_TO_KPA.get(units.lower().replace(" ", "")),
        start_frame=start,
        end_frame=end,
        fields=tuple(sorted(fields.items())),
        data_line=data_line,
    )


def read_tekscan_header(path) -> TekscanHeader:
    """Read only the header of a Tekscan ASCII export.

    Raises
    ------
    FormatError
        With file and line for a missing ``ASCII_DATA`` line, a missing
        required key (:data:`REQUIRED_KEYS`) or an unreadable value.
    """
    path = Path(path)
    return _parse_header(path, _read_lines(path))


def _parse_row(path, lineno, line, cols, frame_no, row):
    toks = line.split(",")
    if toks and toks[-1].strip() == "" and len(toks) == cols + 1:
        toks = toks[:-1]  # tolerate a trailing comma
    if len(toks) != cols:
        raise FormatError(path, lineno, f"frame {frame_no}, row {row + 1}: expected {cols} comma-separated values, got {len(toks)}")
    out = np.empty(cols)
    for j, t in enumerate(toks):
        t = t.strip()
        if t == "B":
            out[j] = np.nan
            continue
        try:
            v = float(t)
        except ValueError:
            raise FormatError(path, lineno, f"frame {frame_no}, row {row + 1}, column {j + 1}: {t!r} is not a number (or 'B')") from None
        if not np.isfinite(v) or v < 0:
            raise FormatError(path, lineno, f"frame {frame_no}, row {row + 1}, column {j + 1}: pressure {t!r} must be finite and >= 0")
        out[j] = v
    return out


def read_tekscan(path) -> PressureField:
    """Read a Tekscan ASCII export into a :class:`~footsee.pressure.PressureField`.

    Parameters
    ----------
    path
        The ``.asf``/``.csv`` export.

    Returns
    -------
    PressureField
        ``values`` ``(T, ROWS, COLS)`` in kPa (NaN where the file says ``B``),
        pitches in metres, ``rate = 1 / SECONDS_PER_FRAME``, timestamps
        ``(N - 1) * SECONDS_PER_FRAME`` for ``Frame N``, ``source``
        the file name and ``meta`` every header field (strings, as written)
        plus ``format = "tekscan-ascii"``.

    Raises
    ------
    FormatError
        Naming file and line: missing header keys, a frame with the wrong
        number of rows or columns, a value that is neither a number nor ``B``,
        a negative value, frame numbers out of order (each ``Frame N`` must be
        the previous plus one, the first ``START_FRAME`` when given), a file
        that ends inside a frame, before its closing ``@@`` or before
        ``END_FRAME``.
    """
    path = Path(path)
    lines = _read_lines(path)
    hd = _parse_header(path, lines)
    rows, cols = hd.rows, hd.cols
    frames: list[np.ndarray] = []
    numbers: list[int] = []
    i = hd.data_line  # 0-based index of the line after ASCII_DATA
    n = len(lines)
    closed = False
    while i < n:
        s = lines[i].strip()
        lineno = i + 1
        if not s:
            i += 1
            continue
        if s == "@@":
            closed = True
            i += 1
            break
        if not s.startswith("Frame"):
            what = f"frame {numbers[-1]} has more than {rows} rows" if numbers else "expected 'Frame N'"
            raise FormatError(path, lineno, f"{what}: got {s[:60]!r}")
        parts = s.split()
        try:
            num = int(parts[1])
        except (IndexError, ValueError):
            raise FormatError(path, lineno, f"expected 'Frame N' with an integer N, got {s[:60]!r}") from None
        expected = numbers[-1] + 1 if numbers else (hd.start_frame if hd.start_frame is not None else num)
        if num != expected:
            raise FormatError(path, lineno, f"frame numbers out of order: Frame {num} where Frame {expected} was expected")
        block = np.empty((rows, cols))
        for r in range(rows):
            k = i + 1 + r
            if k >= n:
                raise FormatError(path, n, f"file is truncated: frame {num} ends after {r} of {rows} rows")
            row_text = lines[k].strip()
            if not row_text or row_text.startswith("Frame") or row_text == "@@":
                raise FormatError(path, k + 1, f"frame {num} has {r} rows, expected {rows}")
            block[r] = _parse_row(path, k + 1, row_text, cols, num, r)
        frames.append(block)
        numbers.append(num)
        i += 1 + rows
    if not closed:
        raise FormatError(path, n, "file is truncated: it ends without the closing '@@' line")
    for k in range(i, n):
        if lines[k].strip():
            raise FormatError(path, k + 1, f"unexpected text after the closing '@@': {lines[k].strip()[:60]!r}")
    if hd.start_frame is not None and hd.end_frame is not None and numbers:
        want = hd.end_frame - hd.start_frame + 1
        if len(numbers) != want:
            raise FormatError(
                path, n, f"header says frames {hd.start_frame}..{hd.end_frame} ({want} frames), the file holds {len(numbers)} (truncated?)"
            )
    values = np.stack(frames) if frames else np.zeros((0, rows, cols))
    unit = "kPa"
    if hd.kpa_per_unit is None:
        unit = "unknown"
    elif hd.kpa_per_unit != 1.0:
        values = values * hd.kpa_per_unit
    ts = (np.asarray(numbers, dtype=float) - 1.0) * hd.seconds_per_frame
    meta = dict(hd.fields)
    meta["format"] = "tekscan-ascii"
    return PressureField(values, hd.row_pitch, hd.col_pitch, hd.rate, ts, unit=unit, source=path.name, meta=meta)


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
            if _KEY_RE.match(f"{k} x") and "\n" not in str(v):
                lines.append(f"{k} {v}")
    lines.append("COMMENTS:")
    if comments:
        lines += [c for c in str(comments).split("\n") if not _KEY_RE.match(c.strip()) or c.strip().split()[0] not in _POST_COMMENT_KEYS]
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


# -- right-foot line artefacts ---------------------------------------------------


def _long_runs(b: np.ndarray, min_run: int, axis: int) -> np.ndarray:
    """True where ``b`` is inside a run of at least ``min_run`` Trues along ``axis``."""
    b = np.moveaxis(b, axis, -1)
    n = b.shape[-1]
    if min_run <= 1:
        return np.moveaxis(b.copy(), -1, axis)
    if n < min_run:
        return np.moveaxis(np.zeros_like(b), -1, axis)
    cs = np.concatenate([np.zeros(b.shape[:-1] + (1,), dtype=int), np.cumsum(b, axis=-1)], axis=-1)
    win = (cs[..., min_run:] - cs[..., :-min_run]) == min_run  # window starting at s is all True
    # position r is covered by a full window starting at s in [r - min_run + 1, r]
    wc = np.concatenate([np.zeros(win.shape[:-1] + (1,), dtype=int), np.cumsum(win, axis=-1)], axis=-1)
    r = np.arange(n)
    hi = np.minimum(r, win.shape[-1] - 1) + 1
    lo = np.maximum(r - min_run + 1, 0)
    covered = (wc[..., hi] - wc[..., lo]) > 0
    return np.moveaxis(covered & b, -1, axis)


def line_artefact_mask(field, min_run: int = 4, max_neighbour_fraction: float = 0.0) -> np.ndarray:
    """Sensels that belong to single-column line artefacts.

    Detection rule (per frame): a sensel is *line-like* when it is loaded
    (> 0) and both its left and right neighbours in the same row are at most
    ``max_neighbour_fraction`` times its value (NaN and the grid edge count as
    0; with the default 0.0 both neighbours must be unloaded). A line
    artefact is a vertical run of at least ``min_run`` consecutive line-like
    sensels in one column. A real foot does not load a one-sensel-wide strip
    over four or more rows (5.08 mm F-Scan sensels: >= 20 mm), so on the clean
    left recording of the shared data this rule flags nothing, while on the
    right recording it flags the stripes in every step.

    Parameters
    ----------
    field
        A :class:`~footsee.pressure.PressureField` or a ``(T, rows, cols)`` /
        ``(rows, cols)`` array.
    min_run
        Shortest vertical run (rows) that counts as a line.
    max_neighbour_fraction
        Largest neighbour/value ratio of a line-like sensel, in ``[0, 1)``.
        Raising it (e.g. 0.5) also catches stripes superimposed on real load,
        at the risk of flagging sharp real ridges.

    Returns
    -------
    numpy.ndarray
        Boolean mask of the values' shape.
    """
    v = field.values if isinstance(field, PressureField) else np.asarray(field, dtype=float)
    squeeze = v.ndim == 2
    if squeeze:
        v = v[None]
    if v.ndim != 3:
        raise ValidationError(f"line_artefact_mask: expected (T, rows, cols) values, got shape {v.shape}")
    if not (0.0 <= max_neighbour_fraction < 1.0):
        raise ValidationError(f"line_artefact_mask: max_neighbour_fraction must be in [0, 1), got {max_neighbour_fraction}")
    if int(min_run) < 1:
        raise ValidationError(f"line_artefact_mask: min_run must be >= 1, got {min_run}")
    w = np.nan_to_num(v, nan=0.0)
    p = np.pad(w, ((0, 0), (0, 0), (1, 1)))
    nb = np.maximum(p[:, :, :-2], p[:, :, 2:])
    like = (w > 0) & (nb <= max_neighbour_fraction * w)
    mask = _long_runs(like, int(min_run), axis=1)
    return mask[0] if squeeze else mask


def zero_line_artefacts(field: PressureField, min_run: int = 4, max_neighbour_fraction: float = 0.0) -> PressureField:
    """A copy of ``field`` with its single-column line artefacts set to 0.

    Meant for the shared right-foot F-Scan recording (``FrasP01R.asf``), whose
    every step carries one-sensel-wide vertical stripes; see
    :func:`line_artefact_mask` for the detection rule and parameters. NaN
    (outside the insole) stays NaN. ``meta`` records how many sensels were
    zeroed (``line_artefacts_zeroed``).
    """
    from dataclasses import replace

    mask = line_artefact_mask(field, min_run, max_neighbour_fraction)
    v = np.array(field.values, dtype=float)
    v[mask] = 0.0
    meta = dict(field.meta)
    meta["line_artefacts_zeroed"] = int(mask.sum())
    return replace(field, values=v, timestamps=field.timestamps.copy(), meta=meta)
