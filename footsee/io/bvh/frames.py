"""The ``MOTION`` section of a BVH file: ``Frames:``, ``Frame Time:`` and the frame values.

The frame time must lie in 1e-4 .. 10 s (a rate of 0.1 .. 10,000 Hz,
:mod:`footsee.io.limits`) and the declared frame count in 1 .. 10,000,000;
every error names its line.
"""

from __future__ import annotations

import warnings

import numpy as np

from ...errors import FormatError
from .. import limits as L

__all__ = ["n_lines", "parse_motion_header", "parse_frames", "frame_line"]


def n_lines(lines: list[str]) -> int:
    """Lines as an editor counts them (a final newline opens no new line)."""
    return len(lines) - 1 if lines and lines[-1] == "" else len(lines)


def _snap_rate(frame_time: float) -> float:
    rate = 1.0 / frame_time
    n = round(rate)
    if n >= 1 and abs(n - rate) / rate < 1e-4:
        return float(n)
    return rate


def _next_nonblank(lines: list[str], i: int, n: int) -> int:
    while i < n and not lines[i].strip():
        i += 1
    return i


def _frame_count(lines: list[str], i: int, path) -> int:
    parts = lines[i].split()
    if len(parts) != 2 or parts[0] != "Frames:":
        raise FormatError(path, i + 1, f"expected 'Frames: <count>', found {lines[i].strip()[:60]!r}")
    try:
        n_frames = int(parts[1])
    except ValueError:
        raise FormatError(path, i + 1, f"frame count {parts[1][:40]!r} is not an integer") from None
    if not 1 <= n_frames <= L.MAX_FRAMES:
        raise FormatError(path, i + 1, f"Frames: {n_frames}: a take holds 1..{L.MAX_FRAMES:,} frames")
    return n_frames


def _frame_time(lines: list[str], i: int, path) -> float:
    parts = lines[i].split()
    if len(parts) != 3 or parts[:2] != ["Frame", "Time:"]:
        raise FormatError(path, i + 1, f"expected 'Frame Time: <seconds>', found {lines[i].strip()[:60]!r}")
    try:
        ft = float(parts[2])
    except ValueError:
        raise FormatError(path, i + 1, f"frame time {parts[2][:40]!r} is not a number") from None
    lo, hi = 1.0 / L.MOTION_RATE[1], 1.0 / L.MOTION_RATE[0]
    return L.check_range(path, "frame time", ft, lo, hi, "s", line=i + 1)


def parse_motion_header(lines: list[str], start: int, path):
    """``(n_frames, rate, index of the first frame line, line of 'Frames:')`` after the MOTION line."""
    n = n_lines(lines)
    i = _next_nonblank(lines, start, n)
    if i >= n:
        raise FormatError(path, n, "file ends after MOTION: expected 'Frames: <count>'")
    n_frames = _frame_count(lines, i, path)
    frames_line = i + 1
    i = _next_nonblank(lines, i + 1, n)
    if i >= n:
        raise FormatError(path, n, "file ends after 'Frames:': expected 'Frame Time: <seconds>'")
    return n_frames, _snap_rate(_frame_time(lines, i, path)), i + 1, frames_line


def frame_line(lines: list[str], first: int, row: int) -> int:
    """The 1-based line of frame ``row`` (0-based) when the frames start at line index ``first``."""
    seen = -1
    for k in range(first, len(lines)):
        if lines[k].split():
            seen += 1
            if seen == row:
                return k + 1
    return max(n_lines(lines), 1)


def parse_frames(lines: list[str], first: int, n_frames: int, n_channels: int, frames_line: int, path) -> np.ndarray:
    """The ``(T, C)`` frame values, all finite; every error names its line.

    A well-formed block is read by numpy's C parser in one call; anything it
    rejects, or a shape it gets wrong, goes through the line-by-line reader
    below, which is authoritative and says which line is bad.
    """
    if n_channels > 0:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                data = np.loadtxt(lines[first:], dtype=float, comments=None, ndmin=2)
        except Exception:  # noqa: BLE001 -- any refusal: the line reader below names the problem
            data = None
        if data is not None and data.shape == (n_frames, n_channels) and np.all(np.isfinite(data)):
            return data
    return _parse_frames_by_line(lines, first, n_frames, n_channels, frames_line, path)


def _frame_rows(lines, first, n_frames, n_channels, frames_line, path):
    rows: list[list[str]] = []
    line_nos: list[int] = []
    for k in range(first, len(lines)):
        parts = lines[k].split()
        if not parts:
            continue
        if len(rows) == n_frames:
            raise FormatError(path, k + 1, f"more frame lines than the {n_frames} declared by 'Frames:' "
                                           f"on line {frames_line}")
        if len(parts) != n_channels:
            raise FormatError(path, k + 1, f"frame {len(rows) + 1} of {n_frames} has {len(parts)} values, "
                                           f"the hierarchy declares {n_channels} channels")
        rows.append(parts)
        line_nos.append(k + 1)
    if len(rows) < n_frames:
        raise FormatError(path, max(n_lines(lines), 1),
                          f"truncated: the file ends after {len(rows)} of the {n_frames} "
                          f"frames declared by 'Frames:' on line {frames_line}")
    return rows, line_nos


def _parse_frames_by_line(lines, first, n_frames, n_channels, frames_line, path) -> np.ndarray:
    rows, line_nos = _frame_rows(lines, first, n_frames, n_channels, frames_line, path)
    if n_channels == 0:
        return np.zeros((n_frames, 0))
    flat = [t for r in rows for t in r]
    try:
        data = np.array(flat, dtype=float).reshape(n_frames, n_channels)
    except ValueError:
        for r, ln in zip(rows, line_nos):
            for t in r:
                try:
                    float(t)
                except ValueError:
                    raise FormatError(path, ln, f"value {t[:40]!r} is not a number") from None
        raise FormatError(path, line_nos[0], "frame values could not be read as numbers") from None
    bad = ~np.isfinite(data)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise FormatError(path, line_nos[r], f"value {rows[r][c][:40]!r} (channel {c + 1}) is not finite")
    return data
