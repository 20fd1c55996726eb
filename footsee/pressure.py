"""Pressure pads and pressure data.

Three data types:

* :class:`PadSpec` -- a pad's grid, pitch, rate, 8-bit levels, calibration and
  its placement in the world (paper §4.1: the central 80 x 64 sensels of an
  XSensor pad, 0.5 in pitch, 12 Hz, one byte per sensel).
* :class:`PressureSequence` -- what a pad gives: ``uint8`` frames of shape
  ``(T, rows, cols)`` with timestamps and the spec. 0 means no contact.
* :class:`PressureField` -- real-valued pressure in kPa on any grid, pitch and
  rate: what real recordings (Tekscan, plates) hold.

Orientation (DESIGN.md): row 0 is the front edge (the side the user faces),
column 0 the user's left edge. Sensel ``(r, c)`` has its centre at
``x = x0 + ((cols-1)/2 - c) * pitch`` and ``z = z0 + ((rows-1)/2 - r) * pitch``
in the world (Y up, the user faces +Z, +X is the user's left).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .errors import ValidationError

__all__ = [
    "PadSpec",
    "PressureSequence",
    "PressureField",
    "PAPER_PAD",
    "FULL_XSENSOR_PAD",
    "pad_frame_times",
]


@dataclass(frozen=True)
class PadSpec:
    """A pressure pad's geometry, timing, levels and calibration.

    Parameters
    ----------
    rows, cols
        Sensels front-back and left-right. Paper: 64 x 80 (§4.1).
    pitch
        Sensel spacing in metres. Paper: 0.5 in = 0.0127 m.
    rate
        Frames per second. Paper: 12 Hz (the central 80 x 64 region of the pad).
    levels
        Highest level; 0 is no contact and 1..levels are pressure levels.
    saturation_kpa
        Pressure mapped to the top level (linear calibration, 0 kPa -> 0).
        Default 400 kPa (1.57 kPa per level): the paper's pad is set up for
        its repertoire as a real pad is for an activity
        (:data:`footsee.pad_range.PAPER_RANGE_TARGET`: the footwork's peaks
        at 70-90 % of full scale, < 1 % of the loaded sensels saturated);
        400 kPa puts the median of the default data's step and kick peaks at
        80 % (``figures/pad_range.csv``, ``docs/decisions.md``).
    threshold_kpa
        Pressure below which a sensel reads 0 (the sensor's contact threshold).
    x0, z0
        World position of the pad centre (metres). ``y`` is the floor height 0.
    name
        A label for plots and files.
    """

    rows: int = 64
    cols: int = 80
    pitch: float = 0.0127
    rate: float = 12.0
    levels: int = 255
    saturation_kpa: float = 400.0
    threshold_kpa: float = 1.0
    x0: float = 0.0
    z0: float = 0.0
    name: str = "xsensor-central-80x64"

    def __post_init__(self) -> None:
        for name in ("rows", "cols", "levels"):
            v = getattr(self, name)
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
                raise ValidationError(f"PadSpec: {name} must be an integer, got {v!r}")
        for name in ("pitch", "rate", "saturation_kpa", "threshold_kpa", "x0", "z0"):
            v = getattr(self, name)
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)) \
                    or not np.isfinite(v):
                raise ValidationError(f"PadSpec: {name} must be a finite number, got {v!r}")
        if int(self.rows) <= 0 or int(self.cols) <= 0:
            raise ValidationError(f"PadSpec: rows and cols must be positive, got {self.rows}x{self.cols}")
        if not self.pitch > 0:
            raise ValidationError(f"PadSpec: pitch must be a positive number of metres, got {self.pitch!r}")
        if not self.rate > 0:
            raise ValidationError(f"PadSpec: rate must be positive (Hz), got {self.rate!r}")
        if not (1 <= int(self.levels) <= 255):
            raise ValidationError(f"PadSpec: levels must be in 1..255 (one byte), got {self.levels!r}")
        if not (self.saturation_kpa > 0 and 0 <= self.threshold_kpa < self.saturation_kpa):
            raise ValidationError("PadSpec: saturation_kpa must be > 0 and 0 <= threshold_kpa < saturation_kpa, "
                                  f"got {self.saturation_kpa!r} and {self.threshold_kpa!r}")
        if not isinstance(self.name, str):
            raise ValidationError(f"PadSpec: name must be a string, got {type(self.name).__name__}")

    # -- geometry -----------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.rows), int(self.cols))

    @property
    def width(self) -> float:
        """Left-right extent in metres."""
        return self.cols * self.pitch

    @property
    def depth(self) -> float:
        """Front-back extent in metres."""
        return self.rows * self.pitch

    @property
    def sensel_area(self) -> float:
        """Area of one sensel in m^2."""
        return self.pitch * self.pitch

    def sensel_x(self) -> np.ndarray:
        """World x of each column's centre, shape (cols,)."""
        c = np.arange(self.cols)
        return self.x0 + ((self.cols - 1) / 2.0 - c) * self.pitch

    def sensel_z(self) -> np.ndarray:
        """World z of each row's centre, shape (rows,)."""
        r = np.arange(self.rows)
        return self.z0 + ((self.rows - 1) / 2.0 - r) * self.pitch

    def world_to_cell(self, x, z):
        """Continuous (row, col) coordinates of world points (x, z)."""
        x = np.asarray(x, dtype=float)
        z = np.asarray(z, dtype=float)
        col = (self.cols - 1) / 2.0 - (x - self.x0) / self.pitch
        row = (self.rows - 1) / 2.0 - (z - self.z0) / self.pitch
        return row, col

    def cell_to_world(self, row, col):
        """World (x, z) of continuous cell coordinates (row, col)."""
        row = np.asarray(row, dtype=float)
        col = np.asarray(col, dtype=float)
        x = self.x0 + ((self.cols - 1) / 2.0 - col) * self.pitch
        z = self.z0 + ((self.rows - 1) / 2.0 - row) * self.pitch
        return x, z

    # -- calibration --------------------------------------------------------
    @property
    def kpa_per_level(self) -> float:
        return self.saturation_kpa / self.levels

    def to_levels(self, kpa: np.ndarray) -> np.ndarray:
        """Calibrate pressure (kPa) to levels: 0 below threshold, else 1..levels (saturating)."""
        kpa = np.asarray(kpa, dtype=float)
        lv = np.ceil(kpa / self.kpa_per_level)
        lv = np.clip(lv, 1, self.levels)
        lv = np.where(kpa >= max(self.threshold_kpa, 1e-12), lv, 0)
        return lv.astype(np.uint8)

    def to_kpa(self, levels: np.ndarray) -> np.ndarray:
        """Invert the calibration: a level's mid pressure in kPa (0 stays 0)."""
        lv = np.asarray(levels, dtype=float)
        return np.where(lv > 0, (lv - 0.5) * self.kpa_per_level, 0.0)

    def with_(self, **changes) -> "PadSpec":
        """A copy with some fields changed (``spec.with_(pitch=0.00635, rate=24)``)."""
        return replace(self, **changes)


#: The paper's pad: the central 80 x 64 sensels of an XSensor pad at 12 Hz (§4.1).
PAPER_PAD = PadSpec()
#: The whole XSensor pad, 160 x 64 sensels, read at 6 Hz (§4.1).
FULL_XSENSOR_PAD = PadSpec(rows=64, cols=160, rate=6.0, name="xsensor-full-160x64")


def pad_frame_times(n: int, rate: float, t0: float = 0.0) -> np.ndarray:
    """Start times of ``n`` pad frames: frame i covers [t0 + i/rate, t0 + (i+1)/rate)."""
    return t0 + np.arange(n, dtype=float) / float(rate)


def _check_timestamps(ts: np.ndarray, n: int, what: str) -> np.ndarray:
    ts = np.asarray(ts, dtype=float)
    if ts.shape != (n,):
        raise ValidationError(f"{what}: timestamps must have shape ({n},), got {ts.shape}")
    if n and not np.all(np.isfinite(ts)):
        bad = int(np.flatnonzero(~np.isfinite(ts))[0])
        raise ValidationError(f"{what}: timestamp {bad} is not finite ({ts[bad]!r})")
    if n > 1:
        d = np.diff(ts)
        if np.any(d <= 0):
            bad = int(np.flatnonzero(d <= 0)[0]) + 1
            raise ValidationError(
                f"{what}: timestamps must increase; frame {bad} at {ts[bad]:.6f} s "
                f"does not come after frame {bad - 1} at {ts[bad - 1]:.6f} s"
            )
    return ts


@dataclass(frozen=True, eq=False)
class PressureSequence:
    """A pad's frames: ``uint8`` array ``(T, rows, cols)`` with timestamps (s) and spec.

    Build from any integer array with :meth:`from_array`, which checks the
    range 0..255 and names the first bad frame and sensel.
    """

    frames: np.ndarray
    timestamps: np.ndarray
    spec: PadSpec = field(default_factory=PadSpec)

    def __post_init__(self) -> None:
        f = self.frames
        if not isinstance(f, np.ndarray):
            raise ValidationError(f"PressureSequence: frames must be a numpy array, got {type(f).__name__}")
        if f.dtype != np.uint8:
            raise ValidationError(
                f"PressureSequence: frames must be uint8 (levels 0..255), got dtype {f.dtype}; "
                "use PressureSequence.from_array to convert and check"
            )
        if f.ndim != 3 or f.shape[1:] != self.spec.shape:
            raise ValidationError(
                f"PressureSequence: frames must have shape (T, {self.spec.rows}, {self.spec.cols}) "
                f"for pad '{self.spec.name}', got {f.shape}"
            )
        ts = _check_timestamps(self.timestamps, f.shape[0], "PressureSequence")
        if int(f.max(initial=0)) > self.spec.levels:
            t, r, c = np.argwhere(f > self.spec.levels)[0]
            raise ValidationError(
                f"PressureSequence: frame {t}, sensel ({r}, {c}) has level {f[t, r, c]} "
                f"above the pad's top level {self.spec.levels}"
            )
        f.setflags(write=False)
        ts.setflags(write=False)
        object.__setattr__(self, "timestamps", ts)

    @classmethod
    def from_array(cls, frames, spec: PadSpec | None = None, timestamps=None, t0: float = 0.0) -> "PressureSequence":
        """Check and convert any numeric array of levels to a sequence.

        Raises :class:`ValidationError` naming the first frame and sensel that
        is NaN, negative, above 255 or not a whole number.
        """
        spec = spec or PadSpec()
        a = np.asarray(frames)
        if a.ndim == 2:
            a = a[None]
        if a.ndim != 3 or a.shape[1:] != spec.shape:
            raise ValidationError(
                f"PressureSequence: frames must have shape (T, {spec.rows}, {spec.cols}), got {a.shape}"
            )
        if a.dtype == np.uint8:
            out = a.copy()
        else:
            if not np.issubdtype(a.dtype, np.number) or np.issubdtype(a.dtype, np.complexfloating):
                raise ValidationError(f"PressureSequence: frames must be numeric, got dtype {a.dtype}")
            af = a.astype(float)
            for test, what in (
                (~np.isfinite(af), "is not finite"),
                (af < 0, "is negative"),
                (af > spec.levels, f"is above the top level {spec.levels}"),
                (af != np.round(af), "is not a whole level"),
            ):
                if test.any():
                    t, r, c = np.argwhere(test)[0]
                    raise ValidationError(f"PressureSequence: frame {t}, sensel ({r}, {c}) = {a[t, r, c]!r} {what}")
            out = af.astype(np.uint8)
        if timestamps is None:
            timestamps = pad_frame_times(out.shape[0], spec.rate, t0)
        return cls(out, np.asarray(timestamps, dtype=float).copy(), spec)

    def __len__(self) -> int:
        return int(self.frames.shape[0])

    @property
    def duration(self) -> float:
        return len(self) / self.spec.rate

    def __getitem__(self, item) -> "PressureSequence":
        if isinstance(item, (int, np.integer)):
            item = slice(int(item), int(item) + 1 if int(item) != -1 else None)
        if not isinstance(item, slice):
            raise TypeError("PressureSequence slicing takes an int or a slice")
        return PressureSequence(self.frames[item].copy(), self.timestamps[item].copy(), self.spec)

    def kpa(self) -> np.ndarray:
        """Frames converted back to kPa with the pad's calibration."""
        return self.spec.to_kpa(self.frames)


@dataclass(frozen=True, eq=False)
class PressureField:
    """Real-valued pressure (kPa) on any grid.

    Parameters
    ----------
    values
        ``(T, rows, cols)`` float array in kPa; NaN marks sensels outside the
        sensor (Tekscan's ``B``), 0 no load.
    row_pitch, col_pitch
        Sensel spacing in metres (front-back, left-right).
    rate
        Frames per second.
    timestamps
        ``(T,)`` seconds; defaults to ``i / rate``.
    unit
        ``"kPa"`` or ``"unknown"`` (sources that do not state their unit).
    source
        Where the data came from (file name).
    meta
        Extra facts about the recording as sorted ``(name, value)`` pairs (a
        dict is accepted): e.g. a Tekscan file's header lines, the subject and
        trial of a plate recording, an assumed pitch. Read with :meth:`get`.
    """

    values: np.ndarray
    row_pitch: float
    col_pitch: float
    rate: float
    timestamps: np.ndarray | None = None
    unit: str = "kPa"
    source: str = ""
    meta: tuple = ()

    def __post_init__(self) -> None:
        v = np.asarray(self.values, dtype=float)
        if v.ndim == 2:
            v = v[None]
        if v.ndim != 3:
            raise ValidationError(f"PressureField: values must be (T, rows, cols), got shape {v.shape}")
        if np.any(np.isinf(v)):
            raise ValidationError("PressureField: values hold infinities")
        finite = v[np.isfinite(v)]
        if finite.size and finite.min() < 0:
            t, r, c = np.argwhere(np.nan_to_num(v, nan=0.0) < 0)[0]
            raise ValidationError(f"PressureField: frame {t}, sensel ({r}, {c}) is negative ({v[t, r, c]})")
        for name in ("row_pitch", "col_pitch", "rate"):
            x = getattr(self, name)
            if not (np.isfinite(x) and x > 0):
                raise ValidationError(f"PressureField: {name} must be positive, got {x!r}")
        ts = self.timestamps
        if ts is None:
            ts = np.arange(v.shape[0], dtype=float) / self.rate
        ts = _check_timestamps(ts, v.shape[0], "PressureField")
        v.setflags(write=False)
        object.__setattr__(self, "values", v)
        object.__setattr__(self, "timestamps", ts)
        object.__setattr__(self, "meta", tuple(sorted(dict(self.meta).items())))

    def __len__(self) -> int:
        return int(self.values.shape[0])

    @property
    def shape(self) -> tuple[int, int]:
        return tuple(self.values.shape[1:])  # type: ignore[return-value]

    @property
    def sensel_area(self) -> float:
        return self.row_pitch * self.col_pitch

    def loaded(self) -> np.ndarray:
        """Values with NaN (outside the sensor) replaced by 0."""
        return np.nan_to_num(self.values, nan=0.0)

    def total_force(self) -> np.ndarray:
        """Vertical force per frame in newtons (kPa x m^2 x 1000); meaningful only for unit kPa."""
        return self.loaded().sum(axis=(1, 2)) * self.sensel_area * 1000.0

    def get(self, name: str, default=None):
        """A ``meta`` value by name."""
        return dict(self.meta).get(name, default)

    def __getitem__(self, item) -> "PressureField":
        if isinstance(item, (int, np.integer)):
            item = slice(int(item), int(item) + 1 if int(item) != -1 else None)
        return replace(self, values=self.values[item].copy(), timestamps=self.timestamps[item].copy())
