"""SpeedPP2DS plate recordings from the optional package ``jiku-data``.

SpeedPP2DS (Pataky et al. 2008, J Biomech 41(9):1987-1994): 10 subjects x 60
walking trials (20 each at slow, normal and fast speed), one foot contact per
trial on a floor plate, 500 Hz, ``uint16``. Install with the project's
``data`` extra (``pip install footsee[data]``, i.e. ``jiku-data``; GPL-3.0,
so it is an optional dependency and never vendored).

jiku-data 0.1.16's own loader ``SpeedPP2DS(subj=...)`` raises ``TypeError``,
and its ``unpad3`` drops the last non-zero frame, so this module reads
``jikudata/datasets/SpeedPP2DS/data_y/subjNNN.h5`` directly with PyTables (a
dependency of jiku-data): nodes ``/img000`` ... ``/img059``, each
``(63, 33, 500)`` = rows x columns x time, zero-padded in time.

What the data do not say, and what this reader assumes:

* **Unit**: not stated; ``unit="unknown"`` (values peak near 340, which
  would be plausible heel peak pressures in kPa).
* **Pitch**: not stated. Default :data:`SPEEDPP2DS_PITCH` = 5.08 mm square
  sensels: the loaded region of a trial spans about 56 rows x 20 columns,
  i.e. 284 mm x 102 mm at 5.08 mm, a plausible foot, where the 7.62 mm x
  5.08 mm sensels of some plates would make it 427 mm long. Pass ``pitch=``
  to assume otherwise. (With both assumptions, kPa at 5.08 mm, the peak
  total force of a trial is 290-520 N across the ten subjects, roughly half a
  body weight, so at least one of them is probably off: compare shapes, not
  absolute forces.)
* **Orientation**: the arrays store the heel in the first rows; the reader
  flips rows so row 0 is the toe end (project convention) unless
  ``as_stored=True``. Columns are kept: the footprints look like a right foot
  seen from above (hallux in the low columns); which foot was recorded is not
  stated.
"""

from __future__ import annotations

import importlib.util
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import FootSeeError, FormatError, ValidationError
from ..pressure import PressureField
from . import limits as L

__all__ = [
    "SPEEDPP2DS_PITCH",
    "SPEEDPP2DS_RATE",
    "SPEED_CONDITIONS",
    "jiku_available",
    "speedpp2ds_dir",
    "speedpp2ds_trials",
    "read_speedpp2ds",
]

#: Assumed sensel pitch (metres) of SpeedPP2DS -- an assumption, see the module docstring.
SPEEDPP2DS_PITCH = 0.00508
#: Sampling rate stated by the dataset (Hz).
SPEEDPP2DS_RATE = 500.0
#: The dataset's speed condition codes.
SPEED_CONDITIONS = {1: "slow", 2: "normal", 3: "fast"}
N_SUBJECTS = 10
N_TRIALS = 60


def _dataset_dir() -> Path | None:
    spec = importlib.util.find_spec("jikudata")  # does not import the package
    if spec is None or not spec.submodule_search_locations:
        return None
    for loc in spec.submodule_search_locations:
        d = Path(loc) / "datasets" / "SpeedPP2DS"
        if (d / "data_y").is_dir():
            return d
    return None


def jiku_available() -> bool:
    """True when jiku-data (with its SpeedPP2DS files) and PyTables are installed."""
    return _dataset_dir() is not None and importlib.util.find_spec("tables") is not None


def speedpp2ds_dir() -> Path:
    """The installed ``SpeedPP2DS`` folder of jiku-data.

    Raises
    ------
    FootSeeError
        If jiku-data or PyTables is not installed.
    """
    d = _dataset_dir()
    if d is None or importlib.util.find_spec("tables") is None:
        raise FootSeeError(
            "SpeedPP2DS needs the optional packages jiku-data and tables: pip install 'footsee[data]' (or jiku-data)"
        )
    return d


@lru_cache(maxsize=4)
def _table(name: str) -> np.ndarray:
    path = speedpp2ds_dir() / "data_x" / name
    return np.loadtxt(path, delimiter=",", skiprows=1)


def speedpp2ds_trials(subject: int) -> list[dict]:
    """Per-trial facts of one subject: ``trial``, ``condition`` (1..3), ``speed_name``, ``speed`` (m/s)."""
    _check_subject(subject)
    cond = _table("conditions.csv")
    speed = _table("speeds.csv")
    out = []
    for row_c, row_s in zip(cond, speed):
        c = int(row_c[1 + subject])
        out.append({"trial": int(row_c[0]), "condition": c, "speed_name": SPEED_CONDITIONS.get(c, "unknown"), "speed": float(row_s[1 + subject])})
    return out


def _read_node(tables, path: Path, node: str) -> np.ndarray:
    """Node ``node`` of the HDF5 file as a checked ``(rows, cols, time)`` array of finite levels >= 0."""
    if not path.is_file():
        raise FormatError(path, None, "no such file (is jiku-data installed completely?)")
    try:
        with tables.open_file(str(path), mode="r") as h5:
            try:
                leaf = h5.get_node(node)
            except tables.NoSuchNodeError:
                raise FormatError(path, None, f"no node {node}") from None
            shape, dtype = tuple(getattr(leaf, "shape", ())), getattr(leaf, "dtype", None)
            if len(shape) != 3 or dtype is None or dtype.kind not in "iuf" or \
                    int(np.prod(shape, dtype=object)) * dtype.itemsize > L.MAX_ARRAY_BYTES:
                raise FormatError(path, None, f"{node}: expected a numeric (rows, cols, time) array of at most "
                                              f"{L.MAX_ARRAY_BYTES:,} bytes, got {dtype} {shape}")
            arr = np.asarray(leaf.read())
    except FormatError:
        raise
    except (OSError, tables.HDF5ExtError, tables.exceptions.NodeError) as exc:
        raise FormatError(path, None, f"unreadable HDF5 file ({exc})") from None
    finite = np.isfinite(arr) if arr.dtype.kind == "f" else np.ones(arr.shape, dtype=bool)
    if not finite.all() or (arr < 0).any():
        raise FormatError(path, None, f"{node}: values must be finite and >= 0")
    return arr


def _check_subject(subject) -> None:
    if not (isinstance(subject, (int, np.integer)) and 0 <= int(subject) < N_SUBJECTS):
        raise ValidationError(f"SpeedPP2DS subject must be an integer 0..{N_SUBJECTS - 1}, got {subject!r}")


def read_speedpp2ds(subject: int, trial: int, pitch: float = SPEEDPP2DS_PITCH, *, unpad: bool = True,
                    as_stored: bool = False) -> PressureField:
    """One SpeedPP2DS trial as a :class:`~footsee.pressure.PressureField`.

    Parameters
    ----------
    subject
        0..9.
    trial
        0..59.
    pitch
        Assumed sensel pitch in metres (square); default 5.08 mm.
    unpad
        Drop the zero padding after the last loaded frame (keeping that frame,
        unlike jiku-data's ``unpad3``).
    as_stored
        Keep the file's row order (heel first) instead of toes first.

    Returns
    -------
    PressureField
        ``(T, 63, 33)`` at 500 Hz, ``unit="unknown"``, ``meta`` with
        ``subject``, ``trial``, ``condition``, ``speed_name``, ``speed`` (m/s),
        ``assumed_pitch_m``.

    Raises
    ------
    FootSeeError
        jiku-data not installed.
    ValidationError
        Subject or trial out of range.
    FormatError
        The HDF5 file lacks the trial's node or holds an unexpected array.
    """
    _check_subject(subject)
    if not (isinstance(trial, (int, np.integer)) and 0 <= int(trial) < N_TRIALS):
        raise ValidationError(f"SpeedPP2DS trial must be an integer 0..{N_TRIALS - 1}, got {trial!r}")
    import tables  # optional dependency, present with jiku-data

    path = speedpp2ds_dir() / "data_y" / f"subj{int(subject):03d}.h5"
    node = f"/img{int(trial):03d}"
    arr = _read_node(tables, path, node)
    y = np.moveaxis(arr, -1, 0).astype(float)  # (T, rows, cols)
    if unpad:
        loaded = np.flatnonzero(y.reshape(y.shape[0], -1).any(axis=1))
        y = y[: loaded[-1] + 1] if loaded.size else y[:1]
    if not as_stored:
        y = y[:, ::-1, :]
    y = np.ascontiguousarray(y)
    info = speedpp2ds_trials(int(subject))[int(trial)]
    meta = {
        "format": "jiku-SpeedPP2DS",
        "subject": int(subject),
        "trial": int(trial),
        "condition": info["condition"],
        "speed_name": info["speed_name"],
        "speed": info["speed"],
        "assumed_pitch_m": float(pitch),
        "row_order": "heel first (as stored)" if as_stored else "toes first (flipped)",
    }
    return PressureField(y, float(pitch), float(pitch), SPEEDPP2DS_RATE, unit="unknown",
                         source=f"{path.name}{node}", meta=meta)
