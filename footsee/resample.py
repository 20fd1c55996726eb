"""Resampling pressure in space and time, and placing real recordings on a pad.

* :func:`resample_grid` -- exact area-weighted regridding: each destination
  sensel receives the force (pressure x overlap area) of every source sensel
  it overlaps, divided by its own area. Total force ``sum(p * area)`` is
  conserved exactly for the part of the source that lies inside the
  destination grid. The weights are separable (overlap area = row overlap x
  column overlap), so a frame is two small matrix products.
* :func:`resample_rate` -- linear interpolation in time when upsampling,
  box averaging (time-overlap-weighted means over each destination frame's
  interval, which conserves the impulse ``integral p dt``) when downsampling.
* :func:`field_to_sequence` -- a real recording (kPa on its own grid and rate)
  placed on a :class:`~footsee.pressure.PadSpec` grid, resampled to the pad's
  rate and calibrated to levels with ``spec.to_levels`` (paper §4.1: the pad
  gives one byte per sensel).
* :func:`sequence_resample` -- from one pad spec to another (e.g. the paper's
  0.5 in / 12 Hz pad to 0.25 in / 24 Hz) for the resolution question of §8.

Grid frame: distances are measured from a grid's front-left corner (the outer
corner of sensel (0, 0)), along increasing rows (towards the back of the pad)
and increasing columns (towards the user's right). An ``offset`` is the
position of the *source* grid's front-left corner in the destination's frame,
``(row_offset, col_offset)`` in metres.

Outside-the-sensor sensels (NaN, Tekscan's ``B``) carry no load: they count as
0 in :func:`resample_grid`, whose output has no NaN.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .errors import ValidationError
from .pressure import PadSpec, PressureField, PressureSequence

__all__ = [
    "overlap_matrix",
    "resample_grid",
    "resample_rate",
    "placement_offset",
    "field_to_sequence",
    "sequence_resample",
]


def _pair(p, what: str) -> tuple[float, float]:
    a = np.broadcast_to(np.asarray(p, dtype=float), (2,))
    if not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise ValidationError(f"{what} must be positive (metres), got {p!r}")
    return float(a[0]), float(a[1])


def overlap_matrix(src_edges, dst_edges) -> np.ndarray:
    """Overlap lengths of 1-D cells: ``W[i, j]`` = length of dst cell ``i`` ∩ src cell ``j``.

    ``src_edges`` ``(n+1,)`` and ``dst_edges`` ``(m+1,)`` are increasing cell
    boundaries; the result is ``(m, n)``.

    Examples
    --------
    >>> overlap_matrix([0.0, 1.0, 2.0], [0.5, 1.5])
    array([[0.5, 0.5]])
    """
    s = np.asarray(src_edges, dtype=float)
    d = np.asarray(dst_edges, dtype=float)
    lo = np.maximum(d[:-1, None], s[None, :-1])
    hi = np.minimum(d[1:, None], s[None, 1:])
    return np.maximum(hi - lo, 0.0)


def _axis_weights(n_src, sp, n_dst, dp, off) -> np.ndarray:
    """Fraction of each destination cell covered by each source cell, ``(n_dst, n_src)``."""
    # in units of the destination pitch: destination edges are the integers, so
    # equal grids give exact identity weights
    src = off / dp + np.arange(n_src + 1) * (sp / dp)
    dst = np.arange(n_dst + 1, dtype=float)
    return overlap_matrix(src, dst)


def resample_grid(field_or_array, src_pitch=None, dst_pitch=None, offset=(0.0, 0.0), dst_shape=None):
    """Area-weighted resampling of pressure onto another grid.

    Destination sensel ``(i, j)`` gets ``sum_rc p[r, c] * A(r, c; i, j) / A_dst``
    with ``A`` the exact overlap area of source sensel ``(r, c)`` and
    destination sensel ``(i, j)``, so ``sum(p_dst) * A_dst == sum(p_src) *
    A_src`` (total force) whenever the destination covers the source.

    Parameters
    ----------
    field_or_array
        A :class:`~footsee.pressure.PressureField`, or an array ``(rows,
        cols)`` or ``(T, rows, cols)`` of pressures. NaN counts as no load.
    src_pitch
        ``(row, col)`` sensel spacing of the source in metres (a scalar for
        square sensels). Defaults to the field's pitches; required for arrays.
    dst_pitch
        ``(row, col)`` (or scalar) spacing of the destination grid.
    offset
        ``(row, col)`` position in metres of the source grid's front-left
        corner relative to the destination's (see the module docstring).
        Source parts that fall outside the destination are cropped.
    dst_shape
        ``(rows, cols)`` of the destination; default just covers the source.

    Returns
    -------
    PressureField or numpy.ndarray
        The same kind as the input: a field keeps rate, timestamps, unit and
        meta with the new pitches; an array keeps its number of dimensions.

    Examples
    --------
    >>> resample_grid(np.array([[1.0, 2.0], [3.0, 4.0]]), 1.0, 2.0)
    array([[2.5]])
    """
    is_field = isinstance(field_or_array, PressureField)
    if is_field:
        fld = field_or_array
        own = (fld.row_pitch, fld.col_pitch)
        if src_pitch is not None and not np.allclose(_pair(src_pitch, "src_pitch"), own, rtol=1e-12, atol=0):
            raise ValidationError(f"resample_grid: src_pitch {src_pitch!r} contradicts the field's pitches {own}")
        src = own
        vals = fld.loaded()
    else:
        if src_pitch is None:
            raise ValidationError("resample_grid: src_pitch is required for a plain array")
        src = _pair(src_pitch, "src_pitch")
        vals = np.nan_to_num(np.asarray(field_or_array, dtype=float), nan=0.0)
    if dst_pitch is None:
        raise ValidationError("resample_grid: dst_pitch is required")
    dst = _pair(dst_pitch, "dst_pitch")
    squeeze = vals.ndim == 2
    if squeeze:
        vals = vals[None]
    if vals.ndim != 3:
        raise ValidationError(f"resample_grid: expected (rows, cols) or (T, rows, cols), got shape {vals.shape}")
    off = np.broadcast_to(np.asarray(offset, dtype=float), (2,))
    if not np.all(np.isfinite(off)):
        raise ValidationError(f"resample_grid: offset must be finite, got {offset!r}")
    n_r, n_c = vals.shape[1:]
    if dst_shape is None:
        dst_shape = tuple(
            max(1, int(np.ceil((o + n * s) / d - 1e-9))) for o, n, s, d in zip(off, (n_r, n_c), src, dst)
        )
    m_r, m_c = (int(x) for x in dst_shape)
    if m_r <= 0 or m_c <= 0:
        raise ValidationError(f"resample_grid: dst_shape must be positive, got {dst_shape!r}")
    wr = _axis_weights(n_r, src[0], m_r, dst[0], off[0])  # (m_r, n_r)
    wc = _axis_weights(n_c, src[1], m_c, dst[1], off[1])  # (m_c, n_c)
    # weights are fractions of a destination sensel: (overlap_r / dp_r) * (overlap_c / dp_c)
    out = wr @ vals @ wc.T  # (T, m_r, m_c)
    if squeeze:
        out = out[0]
    if not is_field:
        return out
    meta = dict(fld.meta)
    return replace(fld, values=out, row_pitch=dst[0], col_pitch=dst[1], timestamps=fld.timestamps.copy(), meta=meta)


def _time_edges(ts: np.ndarray, rate: float) -> np.ndarray:
    """Frame i covers [t_i, t_{i+1}); the last frame lasts 1/rate."""
    return np.append(ts, ts[-1] + 1.0 / rate)


def resample_rate(field: PressureField, rate: float, method: str = "auto") -> PressureField:
    """Resample a field in time to ``rate`` Hz.

    Parameters
    ----------
    field
        The recording; frame ``i`` covers ``[t_i, t_{i+1})`` (the last one
        ``1 / field.rate``), the pad-frame convention
        (``docs/recognition.md``, clocks and latency).
    rate
        Target frame rate (Hz).
    method
        ``"linear"``: values at ``t_0 + k / rate`` linearly interpolated
        between the source frames' times, for every such time up to the last
        source frame's. ``"box"``: destination frame ``k`` is the
        time-overlap-weighted mean of the source frames over ``[t_0 + k/rate,
        t_0 + (k+1)/rate)``, for every destination frame the source covers
        completely; this conserves the impulse (``sum(p) * dt``) and low-pass
        filters before decimating. ``"auto"`` (default): box when
        downsampling (``rate < field.rate``), linear otherwise.

    Returns
    -------
    PressureField
        Timestamps ``t_0 + k / rate``; NaN sensels stay NaN (a destination
        value is NaN if any source frame it draws on is NaN there).
    """
    if not (np.isfinite(rate) and rate > 0):
        raise ValidationError(f"resample_rate: rate must be positive, got {rate!r}")
    if method == "auto":
        method = "box" if rate < field.rate else "linear"
    if method not in ("linear", "box"):
        raise ValidationError(f"resample_rate: method must be 'auto', 'linear' or 'box', got {method!r}")
    ts = field.timestamps
    T = len(field)
    if T == 0:
        return replace(field, rate=float(rate), timestamps=ts.copy())
    t0 = ts[0]
    if method == "linear":
        n = int(np.floor((ts[-1] - t0) * rate + 1e-9)) + 1
        tq = t0 + np.arange(n) / rate
        j = np.clip(np.searchsorted(ts, tq, side="right") - 1, 0, T - 1)
        j1 = np.minimum(j + 1, T - 1)
        span = ts[j1] - ts[j]
        a = np.where(span > 0, (tq - ts[j]) / np.where(span > 0, span, 1.0), 0.0)
        a = np.clip(a, 0.0, 1.0)
        w = np.zeros((n, T))
        w[np.arange(n), j] += 1.0 - a
        w[np.arange(n), j1] += a
        w[np.abs(w) < 1e-15] = 0.0
    else:
        edges = _time_edges(ts, field.rate)
        n = int(np.floor((edges[-1] - t0) * rate + 1e-9))
        if n < 1:
            raise ValidationError(
                f"resample_rate: the recording ({edges[-1] - t0:.4f} s) is shorter than one frame at {rate} Hz"
            )
        tq = t0 + np.arange(n) / rate
        dst_edges = t0 + np.arange(n + 1) / rate
        w = overlap_matrix(edges, dst_edges) * rate  # rows sum to 1 for fully covered frames
    v = field.values.reshape(T, -1)
    nan = np.isnan(v)
    out = w @ np.where(nan, 0.0, v)
    if nan.any():
        out[((w > 0).astype(float) @ nan.astype(float)) > 0] = np.nan
    out = out.reshape((n,) + field.shape)
    return replace(field, values=out, rate=float(rate), timestamps=tq)


def placement_offset(src_shape, src_pitch, spec: PadSpec, centre=None) -> tuple[float, float]:
    """The ``offset`` that puts a grid's centre at world ``centre = (x, z)`` on ``spec``'s pad.

    Default ``centre``: the pad centre ``(spec.x0, spec.z0)``. Uses the world
    convention of :meth:`PadSpec.cell_to_world` (+x the user's left, +z front).
    """
    rp, cp = _pair(src_pitch, "src_pitch")
    x, z = (spec.x0, spec.z0) if centre is None else (float(centre[0]), float(centre[1]))
    depth, width = src_shape[0] * rp, src_shape[1] * cp
    # distance of the point from the pad's front edge / left edge
    v = spec.z0 + spec.depth / 2.0 - z
    u = spec.x0 + spec.width / 2.0 - x
    return (v - depth / 2.0, u - width / 2.0)


def field_to_sequence(field: PressureField, spec: PadSpec = PadSpec(), offset=None, *, centre=None,
                      kpa_per_unit: float | None = None, method: str = "auto") -> PressureSequence:
    """Put a real recording on a pad: regrid, resample in time, calibrate to levels.

    Parameters
    ----------
    field
        The recording (kPa, or any unit with ``kpa_per_unit``).
    spec
        The pad: grid, pitch, rate and calibration (``spec.to_levels``).
    offset
        ``(row, col)`` metres of the field's front-left corner from the pad's
        front-left corner; default from ``centre``.
    centre
        World ``(x, z)`` of the field's centre; default the pad centre.
    kpa_per_unit
        Factor to kPa; required when ``field.unit`` is not ``"kPa"`` (MUN104,
        SpeedPP2DS), where it states an assumption.
    method
        Time resampling, see :func:`resample_rate`.

    Returns
    -------
    PressureSequence
        ``uint8`` frames ``(T', spec.rows, spec.cols)`` at ``spec.rate`` from
        the field's first timestamp.
    """
    if kpa_per_unit is None:
        if field.unit != "kPa":
            raise ValidationError(
                f"field_to_sequence: the field's unit is {field.unit!r}; pass kpa_per_unit= to state how to read it as kPa"
            )
        kpa_per_unit = 1.0
    if not (np.isfinite(kpa_per_unit) and kpa_per_unit > 0):
        raise ValidationError(f"field_to_sequence: kpa_per_unit must be positive, got {kpa_per_unit!r}")
    if offset is None:
        offset = placement_offset(field.shape, (field.row_pitch, field.col_pitch), spec, centre)
    g = resample_grid(field, dst_pitch=spec.pitch, offset=offset, dst_shape=spec.shape)
    if kpa_per_unit != 1.0:
        g = replace(g, values=g.values * kpa_per_unit, timestamps=g.timestamps.copy())
    uniform = len(g) < 2 or np.allclose(np.diff(g.timestamps), 1.0 / spec.rate, rtol=1e-9, atol=1e-12)
    if not (uniform and np.isclose(g.rate, spec.rate, rtol=1e-12)):
        g = resample_rate(g, spec.rate, method)
    frames = spec.to_levels(g.values)
    return PressureSequence(frames, g.timestamps.copy(), spec)


def sequence_resample(seq: PressureSequence, spec: PadSpec, offset=None, method: str = "auto") -> PressureSequence:
    """Convert a pad recording to another pad spec (pitch, size, rate, levels).

    Levels become kPa with the source calibration (``seq.spec.to_kpa``, a
    level's mid pressure), are regridded by area (:func:`resample_grid`),
    resampled in time (:func:`resample_rate`) and calibrated with
    ``spec.to_levels``. By default the two pads are placed by their world
    centres ``(x0, z0)``; ``offset`` overrides (see :func:`resample_grid`).
    The §8 question -- what a finer or faster pad would see -- is e.g.
    ``sequence_resample(seq, seq.spec.with_(pitch=0.00635, rate=24.0,
    rows=128, cols=160))``.
    """
    src = seq.spec
    fld = PressureField(seq.kpa(), src.pitch, src.pitch, src.rate, seq.timestamps.copy(), unit="kPa",
                        source=f"pad:{src.name}")
    if offset is None:
        offset = placement_offset(src.shape, src.pitch, spec, centre=(src.x0, src.z0))
    return field_to_sequence(fld, spec, offset, method=method)
