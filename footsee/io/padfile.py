"""The project's open file format for pad recordings (``*.fspad.npz``).

A user's pad recording (:class:`~footsee.pressure.PressureSequence`) is stored
as a NumPy ``.npz`` archive (a zip of ``.npy`` arrays, readable by any NumPy
without this library and without pickle). Schema, version 1:

==========================  =========================  ==========================================
name                        dtype / shape              meaning
==========================  =========================  ==========================================
``format``                  str, ()                    ``"footsee-pad"``
``version``                 int64, ()                  ``1`` (this reader reads versions <= 1)
``frames``                  uint8, (T, rows, cols)     levels: 0 no contact, 1..levels pressure;
                                                       row 0 the pad's front edge, column 0 the
                                                       user's left edge
``timestamps``              float64, (T,)              frame start times in seconds, increasing
``spec_rows``               int64, ()                  :class:`~footsee.pressure.PadSpec` fields
``spec_cols``               int64, ()                  ...
``spec_pitch``              float64, ()                metres
``spec_rate``               float64, ()                Hz
``spec_levels``             int64, ()                  top level (<= 255)
``spec_saturation_kpa``     float64, ()                kPa at the top level
``spec_threshold_kpa``      float64, ()                kPa below which a sensel reads 0
``spec_x0``, ``spec_z0``    float64, ()                world position of the pad centre (metres)
``spec_name``               str, ()                    the pad's label
==========================  =========================  ==========================================

Saving is atomic (:func:`footsee.io.atomic.atomic_write`): a crash, a kill
or an error mid-write leaves the old file or nothing, never half a file. Loading checks everything above and
raises :class:`~footsee.errors.FormatError` naming the file and the problem.
"""

from __future__ import annotations

from dataclasses import fields as dc_fields
from pathlib import Path

import numpy as np

from ..errors import FormatError, ValidationError
from ..pressure import PadSpec, PressureSequence
from . import limits as L
from .atomic import atomic_write
from .fields import MAX_STRING
from .npz import ArrayInfo, open_archive, read_array, write_archive

__all__ = ["FORMAT_NAME", "FORMAT_VERSION", "save_pad_recording", "load_pad_recording"]

FORMAT_NAME = "footsee-pad"
FORMAT_VERSION = 1

# PadSpec field -> (npz key, kind)
_SPEC_KEYS = {
    "rows": "int",
    "cols": "int",
    "pitch": "float",
    "rate": "float",
    "levels": "int",
    "saturation_kpa": "float",
    "threshold_kpa": "float",
    "x0": "float",
    "z0": "float",
    "name": "str",
}
assert set(_SPEC_KEYS) == {f.name for f in dc_fields(PadSpec)}, "padfile schema out of date with PadSpec"


def save_pad_recording(seq: PressureSequence, path) -> Path:
    """Save a pad recording in the format described in this module (version 1).

    The file is written at ``path`` exactly (no extension is added; the
    convention is ``*.fspad.npz``), atomically
    (:func:`footsee.io.atomic.atomic_write`); the same recording gives the
    same bytes.
    """
    if not isinstance(seq, PressureSequence):
        raise ValidationError(f"save_pad_recording: expected a PressureSequence, got {type(seq).__name__}")
    path = Path(path)
    arrays = {"format": np.array(FORMAT_NAME), "version": np.array(FORMAT_VERSION, dtype=np.int64)}
    for name, kind in _SPEC_KEYS.items():
        v = getattr(seq.spec, name)
        arrays["spec_" + name] = np.array(
            str(v) if kind == "str" else v, dtype={"int": np.int64, "float": np.float64, "str": None}[kind]
        )
    arrays["frames"] = np.ascontiguousarray(seq.frames, dtype=np.uint8)
    arrays["timestamps"] = np.asarray(seq.timestamps, dtype=np.float64)
    with atomic_write(path) as fh:
        write_archive(fh, arrays)
    return path


def _scalar(zf, path, key: str, kind: str):
    if key + ".npy" not in zf.namelist():
        raise FormatError(path, None, f"missing array {key!r} (not a footsee pad recording, or damaged)")
    a = read_array(zf, key, path, max_bytes=4 * MAX_STRING)
    if a.shape != ():
        raise FormatError(path, None, f"{key!r} must be a scalar, got shape {a.shape}")
    if kind == "str":
        if a.dtype.kind != "U":
            raise FormatError(path, None, f"{key!r} must be a string, got dtype {a.dtype}")
        return str(a)
    if kind == "int":
        if a.dtype.kind not in "iu":
            raise FormatError(path, None, f"{key!r} must be an integer, got dtype {a.dtype}")
        return int(a)
    if a.dtype.kind not in "fiu":
        raise FormatError(path, None, f"{key!r} must be a number, got dtype {a.dtype}")
    return float(a)


def _spec(zf, path) -> PadSpec:
    """The stored :class:`PadSpec`, every field in its plausible range (:mod:`footsee.io.limits`)."""
    kw = {name: _scalar(zf, path, "spec_" + name, kind) for name, kind in _SPEC_KEYS.items()}
    for key in ("rows", "cols"):
        if not 1 <= kw[key] <= L.MAX_GRID_SIDE:
            raise FormatError(path, None, f"invalid pad spec: 'spec_{key}' = {kw[key]} is outside 1..{L.MAX_GRID_SIDE}")
    if kw["rows"] * kw["cols"] > L.MAX_SENSELS:
        raise FormatError(path, None, f"invalid pad spec: {kw['rows']} x {kw['cols']} sensels, more than {L.MAX_SENSELS:,}")
    for key, (lo, hi), unit in (("pitch", L.PITCH, "m"), ("rate", L.PAD_RATE, "Hz"),
                                ("saturation_kpa", L.SATURATION_KPA, "kPa"),
                                ("threshold_kpa", (0.0, kw["saturation_kpa"]), "kPa"),
                                ("x0", (-L.MAX_COORDINATE, L.MAX_COORDINATE), "m"),
                                ("z0", (-L.MAX_COORDINATE, L.MAX_COORDINATE), "m")):
        L.check_range(path, f"invalid pad spec: 'spec_{key}'", kw[key], lo, hi, unit)
    if len(kw["name"]) > MAX_STRING:
        raise FormatError(path, None, f"invalid pad spec: 'spec_name' is longer than {MAX_STRING} characters")
    try:
        return PadSpec(**kw)
    except ValidationError as exc:
        raise FormatError(path, None, f"invalid pad spec: {exc}") from None


def _frames(zf, path, spec: PadSpec) -> np.ndarray:
    def check(info: ArrayInfo) -> None:
        if len(info.shape) != 3 or info.shape[1:] != spec.shape:
            raise FormatError(path, None, f"frames must have shape (T, {spec.rows}, {spec.cols}) for the stored "
                                          f"pad spec, got {info.shape}")
        if info.dtype.kind not in "iuf":
            raise FormatError(path, None, f"frames must be uint8, got dtype {info.dtype}")

    frames = read_array(zf, "frames", path, check=check)
    if frames.dtype != np.uint8:
        try:  # name the first value that is no level
            PressureSequence.from_array(frames, spec)
        except ValidationError as exc:
            raise FormatError(path, None, f"frames must be uint8 levels; {exc}") from None
        raise FormatError(path, None, f"frames must be uint8, got dtype {frames.dtype}")
    return frames


def _timestamps(zf, path, n: int) -> np.ndarray:
    def check(info: ArrayInfo) -> None:
        if info.dtype.kind != "f":
            raise FormatError(path, None, f"timestamps must be floating point seconds, got dtype {info.dtype}")
        if info.shape != (n,):
            raise FormatError(path, None, f"timestamps must have shape ({n},) for {n} frames, got {info.shape}")

    ts = read_array(zf, "timestamps", path, check=check).astype(np.float64)
    L.check_finite_array(path, "timestamps", ts, 1e9, "s")
    return ts


def load_pad_recording(path) -> PressureSequence:
    """Load a pad recording saved by :func:`save_pad_recording`.

    Raises
    ------
    FormatError
        Naming the file and the problem: missing, a folder, empty, not an NPZ
        archive, another format name, a version newer than
        :data:`FORMAT_VERSION`, a missing or damaged array, a pad spec field
        outside its plausible range (:mod:`footsee.io.limits`), frames that
        are not ``uint8`` (the message names the first NaN, negative,
        non-integer or > 255 value if there is one) or not ``(T, rows, cols)``
        of the stored spec, levels above the spec's top level, timestamps of
        the wrong length, not finite or going back. Array sizes are checked
        before anything is decompressed.
    """
    path = Path(path)
    with open_archive(path, "a footsee pad recording (NPZ)") as zf:
        name = _scalar(zf, path, "format", "str")
        if name != FORMAT_NAME:
            raise FormatError(path, None, f"format is {name[:40]!r}, expected {FORMAT_NAME!r}")
        version = _scalar(zf, path, "version", "int")
        if version < 1 or version > FORMAT_VERSION:
            raise FormatError(path, None, f"format version {version} is not supported "
                                          f"(this reader reads 1..{FORMAT_VERSION})")
        spec = _spec(zf, path)
        frames = _frames(zf, path, spec)
        ts = _timestamps(zf, path, frames.shape[0])
    try:
        return PressureSequence(frames, ts, spec)
    except ValidationError as exc:
        raise FormatError(path, None, str(exc)) from None
