"""Reading a Tekscan ASCII export's frames into a :class:`~footsee.pressure.PressureField` (kPa)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...errors import FormatError, ValidationError
from ...pressure import PressureField
from .. import limits as L
from .header import TekscanHeader, parse_header, read_lines

__all__ = ["read_tekscan"]


def _parse_row(path, lineno, line, cols, frame_no, row, bound: float):
    toks = line.split(",")
    if toks and toks[-1].strip() == "" and len(toks) == cols + 1:
        toks = toks[:-1]  # tolerate a trailing comma
    if len(toks) != cols:
        raise FormatError(path, lineno, f"frame {frame_no}, row {row + 1}: expected {cols} comma-separated values, "
                                        f"got {len(toks)}")
    out = np.empty(cols)
    for j, t in enumerate(toks):
        t = t.strip()
        if t == "B":
            out[j] = np.nan
            continue
        try:
            v = float(t)
        except ValueError:
            raise FormatError(path, lineno, f"frame {frame_no}, row {row + 1}, column {j + 1}: {t[:40]!r} is not a "
                                            "number (or 'B')") from None
        if not (np.isfinite(v) and 0 <= v <= bound):
            raise FormatError(path, lineno, f"frame {frame_no}, row {row + 1}, column {j + 1}: pressure {t[:40]!r} "
                                            f"must be finite, >= 0 and at most {bound:g} (the plausible "
                                            f"{L.MAX_KPA:g} kPa)")
        out[j] = v
    return out


def _frame_number(path, lineno: int, s: str, numbers: list[int], hd: TekscanHeader) -> int:
    if not s.startswith("Frame"):
        what = f"frame {numbers[-1]} has more than {hd.rows} rows" if numbers else "expected 'Frame N'"
        raise FormatError(path, lineno, f"{what}: got {s[:60]!r}")
    parts = s.split()
    try:
        num = int(parts[1])
    except (IndexError, ValueError):
        raise FormatError(path, lineno, f"expected 'Frame N' with an integer N, got {s[:60]!r}") from None
    expected = numbers[-1] + 1 if numbers else (hd.start_frame if hd.start_frame is not None else num)
    if num != expected:
        raise FormatError(path, lineno, f"frame numbers out of order: Frame {num} where Frame {expected} was expected")
    if abs(num) > L.MAX_FRAMES or len(numbers) >= L.MAX_FRAMES:
        raise FormatError(path, lineno, f"frame {num}: more than the {L.MAX_FRAMES:,} frames a recording may hold")
    return num


def _frame_block(path, lines: list[str], i: int, num: int, hd: TekscanHeader, bound: float) -> np.ndarray:
    """The ``(rows, cols)`` values of frame ``num`` whose ``Frame`` line is ``lines[i]``."""
    n = len(lines)
    block = np.empty((hd.rows, hd.cols))
    for r in range(hd.rows):
        k = i + 1 + r
        if k >= n:
            raise FormatError(path, n, f"file is truncated: frame {num} ends after {r} of {hd.rows} rows")
        row_text = lines[k].strip()
        if not row_text or row_text.startswith("Frame") or row_text == "@@":
            raise FormatError(path, k + 1, f"frame {num} has {r} rows, expected {hd.rows}")
        block[r] = _parse_row(path, k + 1, row_text, hd.cols, num, r, bound)
    return block


def _frames(path, lines: list[str], hd: TekscanHeader, bound: float):
    """Every frame after ``ASCII_DATA`` up to the closing ``@@``: ``(blocks, frame numbers)``."""
    frames: list[np.ndarray] = []
    numbers: list[int] = []
    i, n = hd.data_line, len(lines)  # the 0-based index of the line after ASCII_DATA
    max_frames = L.MAX_ARRAY_BYTES // (8 * hd.rows * hd.cols)
    while i < n:
        s = lines[i].strip()
        if not s:
            i += 1
            continue
        if s == "@@":
            break
        num = _frame_number(path, i + 1, s, numbers, hd)
        if len(frames) >= max_frames:
            raise FormatError(path, i + 1, f"more than {max_frames:,} frames of {hd.rows} x {hd.cols}: "
                                           f"the values would pass the cap of {L.MAX_ARRAY_BYTES:,} bytes")
        frames.append(_frame_block(path, lines, i, num, hd, bound))
        numbers.append(num)
        i += 1 + hd.rows
    else:
        raise FormatError(path, n, "file is truncated: it ends without the closing '@@' line")
    for k in range(i + 1, n):
        if lines[k].strip():
            raise FormatError(path, k + 1, f"unexpected text after the closing '@@': {lines[k].strip()[:60]!r}")
    return frames, numbers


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
    lines = read_lines(path)
    hd = parse_header(path, lines)
    bound = L.MAX_KPA / (hd.kpa_per_unit or 1.0)
    frames, numbers = _frames(path, lines, hd, bound)
    n = len(lines)
    if hd.start_frame is not None and hd.end_frame is not None and numbers:
        want = hd.end_frame - hd.start_frame + 1
        if len(numbers) != want:
            raise FormatError(
                path, n, f"header says frames {hd.start_frame}..{hd.end_frame} ({want} frames), the file holds {len(numbers)} (truncated?)"
            )
    values = np.stack(frames) if frames else np.zeros((0, hd.rows, hd.cols))
    unit = "kPa"
    if hd.kpa_per_unit is None:
        unit = "unknown"
    elif hd.kpa_per_unit != 1.0:
        values = values * hd.kpa_per_unit
    ts = (np.asarray(numbers, dtype=float) - 1.0) * hd.seconds_per_frame
    meta = dict(hd.fields)
    meta["format"] = "tekscan-ascii"
    try:
        return PressureField(values, hd.row_pitch, hd.col_pitch, hd.rate, ts, unit=unit, source=path.name, meta=meta)
    except ValidationError as exc:
        raise FormatError(path, None, str(exc)) from None

