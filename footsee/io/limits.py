"""The plausible ranges and size caps every reader checks, in one table.

A reader refuses a value outside these ranges with a
:class:`~footsee.errors.FormatError` that names the file, the field (or
line) and the range, instead of handing on a number that no capture could
have produced (a frame time of 1e-300 s, a pad pitch of 3 km) or allocating
memory a header merely asks for (``ROWS 999999999``). The ranges are wide on
purpose: they catch corrupt and hostile files, not unusual set-ups.

==========================  ========================  =================================================
quantity                    range                     why
==========================  ========================  =================================================
motion rate                 0.1 .. 10,000 Hz          mocap runs at 24-480 Hz; BVH frame time 1e-4..10 s
pad rate                    0.1 .. 10,000 Hz          the paper's pad 12 Hz, F-Scan 31-750 Hz, plates 500 Hz
pad pitch, sensel spacing   0.1 mm .. 0.1 m           F-Scan 5.08 mm, emed 5 mm, XSensor 12.7 mm
pad grid                    1 .. 4,096 per side,      the paper's 64 x 80; large walkways ~ 300 x 700
                            <= 2**22 sensels
pad levels                  1 .. 255                  one byte per sensel (the paper)
saturation pressure         > 0 .. 100,000 kPa        F-Scan full scale <= 1,724 kPa
threshold pressure          0 .. saturation
pressure values             0 .. 100,000 kPa          (Tekscan, MUN104 after conversion)
coordinates                 |x| <= 1,000 m            root positions, pad centre: a capture volume
joint and site offsets      |x| <= 10 m               a bone, a foot site
foot length / width /       0.05..0.6 / 0.02..0.3 /   adult feet 0.22-0.30 m long; a child's 0.1 m
ankle height                0.005..0.3 m
rotation angles             |a| <= 100,000 degrees    Euler channels (a few unwrapped turns at most)
quaternion norm             1 +- 1e-3                 stored rotations are unit; zero norm is no rotation
joints                      1 .. 1,024                skeleton parents: -1 for joint 0, else 0 <= p < j
frames per take             <= 10,000,000
database / pad arrays       <= 1 GiB uncompressed     about 1.5 h of motion and pad at the paper's rates
JSON header                 <= 16 MiB, depth <= 32
==========================  ========================  =================================================
"""

from __future__ import annotations

import math

from ..errors import FormatError

__all__ = [
    "MOTION_RATE", "PAD_RATE", "PITCH", "MAX_GRID_SIDE", "MAX_SENSELS", "SATURATION_KPA", "MAX_KPA",
    "MAX_COORDINATE", "MAX_OFFSET", "FOOT_LENGTH", "FOOT_WIDTH", "ANKLE_HEIGHT", "MAX_ANGLE_DEG",
    "QUAT_NORM_TOL", "MAX_JOINTS", "MAX_FRAMES", "MAX_ARRAY_BYTES", "MAX_HEADER_BYTES", "MAX_JSON_DEPTH",
    "check_range", "check_finite_array",
]

MOTION_RATE = (0.1, 10_000.0)
PAD_RATE = (0.1, 10_000.0)
PITCH = (1e-4, 0.1)
MAX_GRID_SIDE = 4096
MAX_SENSELS = 2**22
SATURATION_KPA = (1e-6, 1e5)
MAX_KPA = 1e5
MAX_COORDINATE = 1000.0
MAX_OFFSET = 10.0
FOOT_LENGTH = (0.05, 0.6)
FOOT_WIDTH = (0.02, 0.3)
ANKLE_HEIGHT = (0.005, 0.3)
MAX_ANGLE_DEG = 1e5
QUAT_NORM_TOL = 1e-3
MAX_JOINTS = 1024
MAX_FRAMES = 10_000_000
MAX_ARRAY_BYTES = 2**30
MAX_HEADER_BYTES = 16 * 2**20
MAX_JSON_DEPTH = 32


def check_range(path, where: str, value, lo: float, hi: float, unit: str = "", line: int | None = None) -> float:
    """``value`` as a float when finite and in ``[lo, hi]``; else a :class:`FormatError` stating the range.

    >>> check_range("a.bvh", "frame time", 0.0083, 1e-4, 10.0, "s")
    0.0083
    >>> check_range("a.bvh", "frame time", 1e-300, 1e-4, 10.0, "s", line=7)
    Traceback (most recent call last):
    ...
    footsee.errors.FormatError: a.bvh, line 7: frame time 1e-300 s is outside the plausible range 0.0001..10 s
    """
    v = float(value)
    u = f" {unit}" if unit else ""
    if not math.isfinite(v):
        raise FormatError(path, line, f"{where} is {value!r}, not a finite number")
    if not lo <= v <= hi:
        raise FormatError(path, line, f"{where} {value!r}{u} is outside the plausible range {lo:g}..{hi:g}{u}")
    return v


def check_finite_array(path, where: str, values, bound: float, unit: str = "") -> None:
    """Refuse NaN, infinity or ``|x| > bound`` anywhere in ``values``, naming the first offender's index."""
    import numpy as np

    a = np.asarray(values, dtype=float)
    bad = ~np.isfinite(a) | (np.abs(np.nan_to_num(a, nan=0.0, posinf=np.inf)) > bound)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        u = f" {unit}" if unit else ""
        raise FormatError(path, None, f"{where}{list(idx)} = {float(a[idx])!r} is not finite or outside "
                                      f"+-{bound:g}{u}")
