"""The MUN104 plantar-pressure template (Pataky et al. 2011, Gait & Posture 33(3):418-422).

``MUN104L.csv`` / ``MUN104R.csv``: the mean peak plantar pressure of 104
subjects from the University of Muenster, as one 63 x 27 grid of
comma-separated numbers per foot (no header).

What the files do not say, and what this reader assumes:

* **Unit**: not stated; the field has ``unit="unknown"``. (Values peak near
  400 under the heel, which would be plausible peak pressures in kPa.)
* **Pitch**: not stated. Default :data:`MUN104_PITCH` = 5 mm square sensels,
  assuming the Muenster lab's Novel emed platform at 4 sensors/cm^2; with it
  the loaded region (54 rows x 19 columns) spans 270 mm x 95 mm, a plausible
  adult foot. Pass ``pitch=`` to assume otherwise.
* **Orientation**: the files store the heel in the first rows and the toes in
  the last (the upstream viewer draws them with ``origin='lower'``); seen
  from above, the left template's hallux is in the high columns, i.e. column
  0 is the foot's left side. The reader flips the rows so that row 0 is the
  toe end, the project's convention (row 0 front, column 0 the user's left);
  ``as_stored=True`` skips the flip.

The template is a single image: a one-frame field whose ``rate`` (1 Hz) is
only a placeholder.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import FormatError, ValidationError
from ..paths import shared_path
from ..pressure import PressureField
from . import limits as L
from .source import read_text

__all__ = ["MUN104_SHAPE", "MUN104_PITCH", "read_mun104", "mun104_path"]

#: Rows x columns of the MUN104 CSV grids.
MUN104_SHAPE = (63, 27)
#: Assumed sensel pitch (metres) of MUN104 -- an assumption, see the module docstring.
MUN104_PITCH = 0.005


def mun104_path(side: str = "L") -> Path:
    """The shared-data path of the left (``"L"``) or right (``"R"``) template."""
    side = side.upper()[:1]
    if side not in ("L", "R"):
        raise ValueError(f"side must be 'L' or 'R', got {side!r}")
    return shared_path("pressure", "mun104_template", f"MUN104{side}.csv")


def read_mun104(path, pitch: float = MUN104_PITCH, *, as_stored: bool = False,
                expected_shape: tuple[int, int] | None = MUN104_SHAPE) -> PressureField:
    """Read a MUN104 template CSV as a one-frame field.

    Parameters
    ----------
    path
        ``MUN104L.csv`` or ``MUN104R.csv``.
    pitch
        Assumed sensel pitch in metres (square sensels); default 5 mm.
    as_stored
        Keep the file's row order (heel first) instead of the project's (toes first).
    expected_shape
        Grid the file must hold; ``None`` accepts any rectangular grid.

    Returns
    -------
    PressureField
        ``(1, 63, 27)``, ``unit="unknown"``, ``meta`` with ``format``,
        ``foot`` (``left``/``right`` from the file name, else ``unknown``),
        ``assumed_pitch_m`` and ``row_order``.

    Raises
    ------
    FormatError
        With file and line for a missing file, a non-numeric, negative or
        implausible value (above 100,000), rows of different lengths, or a
        grid other than ``expected_shape`` (at most 4,096 x 4,096).
    """
    path = Path(path)
    if not (np.isfinite(pitch) and L.PITCH[0] <= pitch <= L.PITCH[1]):
        raise ValidationError(f"read_mun104: pitch must be {L.PITCH[0]:g}..{L.PITCH[1]:g} m, got {pitch!r}")
    rows = _rows(path, read_text(path).splitlines())
    grid = np.asarray(rows, dtype=float)
    if expected_shape is not None and grid.shape != tuple(expected_shape):
        raise FormatError(path, None, f"expected a {expected_shape[0]} x {expected_shape[1]} grid, got {grid.shape[0]} x {grid.shape[1]}")
    if not as_stored:
        grid = grid[::-1].copy()
    stem = path.stem.upper()
    foot = "left" if stem.endswith("L") else "right" if stem.endswith("R") else "unknown"
    meta = {
        "format": "mun104-csv",
        "foot": foot,
        "assumed_pitch_m": float(pitch),
        "row_order": "heel first (as stored)" if as_stored else "toes first (flipped)",
        "quantity": "mean peak pressure (unit not stated)",
    }
    return PressureField(grid[None], float(pitch), float(pitch), 1.0, unit="unknown", source=path.name, meta=meta)


def _values(path, lineno: int, s: str) -> list[float]:
    toks = [t.strip() for t in s.split(",")]
    if len(toks) > L.MAX_GRID_SIDE:
        raise FormatError(path, lineno, f"row has {len(toks)} values, more than {L.MAX_GRID_SIDE}")
    try:
        vals = [float(t) for t in toks]
    except ValueError:
        bad = next(t for t in toks if not _is_float(t))
        raise FormatError(path, lineno, f"{bad[:40]!r} is not a number") from None
    for j, v in enumerate(vals):
        if not (np.isfinite(v) and 0 <= v <= L.MAX_KPA):
            raise FormatError(path, lineno, f"column {j + 1}: {toks[j][:40]!r} is not a finite pressure in "
                                            f"0..{L.MAX_KPA:g}")
    return vals


def _rows(path, lines: list[str]) -> list[list[float]]:
    """The grid's rows, all of one width; errors name the line."""
    rows: list[list[float]] = []
    width = first_line = None
    for i, line in enumerate(lines):
        s = line.strip()
        if not s:
            continue
        vals = _values(path, i + 1, s)
        if width is None:
            width, first_line = len(vals), i + 1
        elif len(vals) != width:
            raise FormatError(path, i + 1, f"row has {len(vals)} values, line {first_line} had {width}")
        if len(rows) >= L.MAX_GRID_SIDE:
            raise FormatError(path, i + 1, f"more than {L.MAX_GRID_SIDE} rows")
        rows.append(vals)
    if not rows:
        raise FormatError(path, None, "no data")
    return rows


def _is_float(t: str) -> bool:
    try:
        float(t)
    except ValueError:
        return False
    return True
