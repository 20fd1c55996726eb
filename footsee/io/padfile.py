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

import zipfile
from dataclasses import fields as dc_fields
from pathlib import Path

import numpy as np

from ..errors import FormatError, ValidationError
from ..pressure import PadSpec, PressureSequence
from .atomic import atomic_write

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
    convention is ``*.fspad.npz``). Atomic: see :func:`atomic_write`.
    """
    if not isinstance(seq, PressureSequence):
        raise ValidationError(f"save_pad_recording: expected a PressureSequence, got {type(seq).__name__}")
    path = Path(path)
    arrays = {
        "format": np.array(FORMAT_NAME),
        "version": np.array(FORMAT_VERSION, dtype=np.int64),
        "frames": np.ascontiguousarray(seq.frames, dtype=np.uint8),
        "timestamps": np.asarray(seq.timestamps, dtype=np.float64),
    }
    for name, kind in _SPEC_KEYS.items():
        v = getattr(seq.spec, name)
        arrays["spec_" + name] = np.array(
            str(v) if kind == "str" else v, dtype={"int": np.int64, "float": np.float64, "str": None}[kind]
        )
    with atomic_write(path) as fh:
        np.savez_compressed(fh, **arrays)
    return path


def _scalar(path, data, key, kind):
    if key not in data:
        raise FormatError(path, None, f"missing array {key!r} (not a footsee pad recording, or damaged)")
    a = data[key]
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


def load_pad_recording(path) -> PressureSequence:
    """Load a pad recording saved by :func:`save_pad_recording`.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    FormatError
        Naming the file and the problem: not an NPZ archive, another format
        name, a version newer than :data:`FORMAT_VERSION`, a missing array,
        frames that are not ``uint8`` (the message names the first NaN,
        negative, non-integer or > 255 value if there is one) or not
        ``(T, rows, cols)`` of the stored spec, levels above the spec's top
        level, timestamps of the wrong length, not finite or going back, an
        invalid spec.
    """
    path = Path(path)
    try:
        npz = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise
    except (zipfile.BadZipFile, ValueError, OSError, EOFError) as exc:
        raise FormatError(path, None, f"not a readable NPZ archive ({exc})") from None
    if not isinstance(npz, np.lib.npyio.NpzFile):
        raise FormatError(path, None, "not an NPZ archive (a single .npy array)")
    with npz:
        try:
            data = {k: npz[k] for k in npz.files}
        except (ValueError, zipfile.BadZipFile, OSError, EOFError) as exc:
            raise FormatError(path, None, f"damaged archive member ({exc})") from None
    name = _scalar(path, data, "format", "str")
    if name != FORMAT_NAME:
        raise FormatError(path, None, f"format is {name!r}, expected {FORMAT_NAME!r}")
    version = _scalar(path, data, "version", "int")
    if version < 1 or version > FORMAT_VERSION:
        raise FormatError(path, None, f"format version {version} is not supported (this reader reads 1..{FORMAT_VERSION})")
    kw = {name: _scalar(path, data, "spec_" + name, kind) for name, kind in _SPEC_KEYS.items()}
    try:
        spec = PadSpec(**kw)
    except ValidationError as exc:
        raise FormatError(path, None, f"invalid pad spec: {exc}") from None
    for key in ("frames", "timestamps"):
        if key not in data:
            raise FormatError(path, None, f"missing array {key!r}")
    frames = data["frames"]
    ts = data["timestamps"]
    if frames.ndim != 3 or frames.shape[1:] != spec.shape:
        raise FormatError(path, None, f"frames must have shape (T, {spec.rows}, {spec.cols}) for the stored pad spec, got {frames.shape}")
    if frames.dtype != np.uint8:
        try:
            PressureSequence.from_array(frames, spec)
        except ValidationError as exc:
            raise FormatError(path, None, f"frames must be uint8 levels; {exc}") from None
        raise FormatError(path, None, f"frames must be uint8, got dtype {frames.dtype}")
    if ts.dtype.kind != "f":
        raise FormatError(path, None, f"timestamps must be floating point seconds, got dtype {ts.dtype}")
    try:
        return PressureSequence(frames.copy(), ts.astype(np.float64), spec)
    except ValidationError as exc:
        raise FormatError(path, None, str(exc)) from None
