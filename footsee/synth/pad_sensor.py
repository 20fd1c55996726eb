"""The pad's sensor: area integration onto sensels, fixed-pattern gain, noise, dead sensels, levels.

Stage 5 of :func:`footsee.synth.pad_model.simulate_pad`: sample forces are
added into the sensels they fall in (:func:`render_forces`), divided by the
sensel area, and read out (:func:`sensor_readout`): gain, multiplicative and
additive noise, dead sensels, then the pad's calibration ``spec.to_levels``
(0 below the threshold, saturating at the top level).
"""

from __future__ import annotations

import numpy as np

from ..errors import ValidationError
from ..pressure import PadSpec
from .pad_params import PadModelParams

__all__ = ["render_forces", "sensor_pattern", "readout", "readout_sparse", "noise_is_sparse", "sensor_readout",
           "as_rng"]


def as_rng(rng) -> np.random.Generator:
    if isinstance(rng, np.random.Generator):
        return rng
    return np.random.default_rng(0 if rng is None else rng)



def render_forces(xz: np.ndarray, forces: np.ndarray, frame_index: np.ndarray, n_frames: int,
                  spec: PadSpec, n_layers: int = 1, layer: np.ndarray | None = None) -> np.ndarray:
    """Area integration: add sample forces (N) into the sensels they fall in.

    Parameters
    ----------
    xz
        ``(M, 2)`` pad-world sample positions.
    forces
        ``(M,)`` force carried by each sample.
    frame_index
        ``(M,)`` output frame of each sample.
    n_layers, layer
        Optional separate layers (e.g. one per foot): ``layer`` ``(M,)`` in
        ``[0, n_layers)``.

    Returns
    -------
    ``(n_frames, n_layers, rows, cols)`` force per sensel; samples off the pad
    are dropped (a real pad does not see them).
    """
    rows, cols = spec.shape
    r, c = spec.world_to_cell(xz[:, 0], xz[:, 1])
    ri = np.floor(r + 0.5).astype(np.int64)
    ci = np.floor(c + 0.5).astype(np.int64)
    on = (ri >= 0) & (ri < rows) & (ci >= 0) & (ci < cols) & (forces != 0)
    lay = np.zeros_like(ri) if layer is None else np.asarray(layer, dtype=np.int64)
    flat = ((np.asarray(frame_index, dtype=np.int64)[on] * n_layers + lay[on]) * rows + ri[on]) * cols + ci[on]
    out = np.bincount(flat, weights=forces[on], minlength=n_frames * n_layers * rows * cols)
    return out.reshape(n_frames, n_layers, rows, cols)


def sensor_pattern(spec: PadSpec, params: PadModelParams, rng: np.random.Generator):
    """The pad's fixed per-sensel gain and dead-sensel mask (drawn once per recording)."""
    shape = spec.shape
    gain = np.ones(shape)
    if params.gain_sd > 0:
        gain = np.clip(rng.normal(1.0, params.gain_sd, size=shape), 0.0, None)
    dead = np.zeros(shape, dtype=bool)
    if params.dead_fraction > 0:
        dead = rng.random(shape) < params.dead_fraction
    return gain, dead


#: Pressure (kPa) at or below which a sensel counts as unloaded for the sparse noise: a millionth of
#: a kPa, far below any level, far above round-off (a load share of 1e-16 gives ~1e-13 kPa). Such a
#: sensel reads 0 whatever its noise; not drawing noise for it keeps the noise stream independent of
#: round-off in the load (the compiled and the numpy stages then draw the same numbers).
LOAD_FLOOR_KPA = 1e-6


def noise_is_sparse(spec: PadSpec, params: PadModelParams) -> bool:
    """True when the additive noise cannot lift an unloaded sensel over the threshold (> 7 sd)."""
    return params.noise_add_kpa * 7.0 < spec.threshold_kpa


def _noisy(v, params, rng):
    """Multiplicative, then additive noise on the loaded sensels' values ``v`` (in this order)."""
    if params.noise_mult_sd > 0:
        v = v * (1.0 + params.noise_mult_sd * rng.standard_normal(v.shape))
    if params.noise_add_kpa > 0:
        v = v + params.noise_add_kpa * rng.standard_normal(v.shape)
    return v


def readout_sparse(n_frames, frame, cell, kpa, spec, params, gain, dead, rng):
    """:func:`readout` of frames given by their loaded sensels only: ``(n_frames, rows, cols)`` levels.

    ``frame``, ``cell`` (flat ``row * cols + col``) and ``kpa`` list the sensels
    that carry load, in row-major order within each frame and frames in order:
    the order of ``np.nonzero`` over the dense frames, so the noise is drawn
    as :func:`readout` draws it and the levels are the same. Where the noise
    is not sparse (:func:`noise_is_sparse`), the dense frames are built and read.
    """
    rows, cols = spec.shape
    if not noise_is_sparse(spec, params):
        dense = np.zeros((n_frames, rows * cols))
        dense[frame, cell] = kpa
        return readout(dense.reshape(n_frames, rows, cols), spec, params, gain, dead, rng)
    y = kpa * gain.ravel()[cell]
    on = y > LOAD_FLOOR_KPA
    v = _noisy(y[on], params, rng)
    v = np.where(dead.ravel()[cell[on]], 0.0, np.maximum(v, 0.0))
    out = np.zeros((n_frames, rows * cols), dtype=np.uint8)
    out[frame[on], cell[on]] = spec.to_levels(v)
    return out.reshape(n_frames, rows, cols)


def readout(kpa, spec, params, gain, dead, rng):
    """Gain, noise, dead sensels and calibration (see :func:`sensor_readout`).

    When the additive noise cannot reach the contact threshold (threshold >
    7 sd: probability < 1e-12 per sensel), unloaded sensels stay 0 and the
    noise is drawn for the loaded sensels only (above :data:`LOAD_FLOOR_KPA`),
    which is much faster.
    """
    y = kpa * gain
    if noise_is_sparse(spec, params):
        on = np.nonzero(y > LOAD_FLOOR_KPA)
        v = _noisy(y[on], params, rng)
        y = np.zeros_like(y)
        y[on] = v
    else:
        if params.noise_mult_sd > 0:
            y = y * (1.0 + params.noise_mult_sd * rng.standard_normal(kpa.shape))
        if params.noise_add_kpa > 0:
            y = y + params.noise_add_kpa * rng.standard_normal(kpa.shape)
    y = np.where(dead, 0.0, np.maximum(y, 0.0))
    return spec.to_levels(y)


def sensor_readout(kpa: np.ndarray, spec: PadSpec, params: PadModelParams | None = None,
                   rng: np.random.Generator | None = None) -> np.ndarray:
    """Pressure (kPa) ``(T, rows, cols)`` -> the pad's ``uint8`` levels.

    ``measured = kpa * gain * (1 + N(0, noise_mult_sd)) + N(0, noise_add_kpa)``
    with a fixed per-sensel ``gain ~ N(1, gain_sd)`` (clipped at 0), dead
    sensels (``dead_fraction``) read 0, then ``spec.to_levels`` (0 below the
    threshold, ``ceil`` to a level, saturating at the top level).
    """
    params = params or PadModelParams()
    rng = as_rng(rng)
    x = np.asarray(kpa, dtype=float)
    if x.shape[1:] != spec.shape:
        raise ValidationError(f"sensor_readout: frames must be (T, {spec.rows}, {spec.cols}), got {x.shape}")
    gain, dead = sensor_pattern(spec, params, rng)
    return readout(x, spec, params, gain, dead, rng)

