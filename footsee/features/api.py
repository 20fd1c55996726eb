"""The two paths of the per-frame features (§4.2): :func:`extract_features` / :func:`batch_step` (batch) and
:func:`step` (streaming), and the foot labels of one frame, :func:`segment_frame`.

Both paths run one compiled per-frame kernel (:mod:`footsee.features.compiled`,
numba): batch over a stack of frames, streaming over a stack of one, so they
give bitwise the same results, and both give bitwise the results of the numpy
reference (:mod:`footsee.features.reference`, today's implementation). The
backend is ``"numba"`` wherever numba imports, else ``"numpy"``; every function
takes ``backend=`` to choose, and the environment variable
``FOOTSEE_FEATURES_BACKEND`` sets the default (``numpy`` skips numba's
compilation, a few seconds on first use after an install; later processes load
it from numba's cache).
"""

from __future__ import annotations

import functools
import os
from dataclasses import replace

import numpy as np

from ..errors import ValidationError
from ..pressure import PadSpec, PressureSequence
from . import bridge, reference
from .compiled import layout as L
from .params import FeatureParams
from .types import FeatureSet, FeatureState, FrameFeatures

__all__ = ["BACKENDS", "available_backends", "default_backend", "initial_state", "step", "batch_step",
           "extract_features", "segment_frame"]

#: The implementations of the kernel: compiled (numba) and the numpy reference.
BACKENDS = ("numba", "numpy")
_ENV = "FOOTSEE_FEATURES_BACKEND"


@functools.cache
def _compiled():
    """The compiled kernel's module, or None where numba cannot be imported (imported on first use)."""
    try:
        from .compiled import kernel
    except ImportError:
        return None
    return kernel


def available_backends() -> tuple[str, ...]:
    """The backends usable here: ``("numba", "numpy")``, or ``("numpy",)`` without numba."""
    return BACKENDS if _compiled() is not None else ("numpy",)


def default_backend() -> str:
    """``$FOOTSEE_FEATURES_BACKEND`` if set, else ``"numba"`` where numba imports, else ``"numpy"``."""
    env = os.environ.get(_ENV, "").strip()
    if env:
        return _resolve(env)
    return available_backends()[0]


def _resolve(backend: str | None) -> str:
    if backend is None:
        return default_backend()
    if backend not in BACKENDS:
        raise ValidationError(f"features backend must be one of {BACKENDS}, got {backend!r}")
    if backend == "numba" and _compiled() is None:
        raise ValidationError("features backend 'numba' asked for, but numba cannot be imported")
    return backend


# ---------------------------------------------------------------------------
# Inputs
# ---------------------------------------------------------------------------

def _check_frames(frames, spec: PadSpec | None) -> tuple[np.ndarray, PadSpec]:
    if isinstance(frames, PressureSequence):
        if spec is not None and spec != frames.spec:
            raise ValidationError("extract_features: spec differs from the PressureSequence's spec")
        return frames.frames, frames.spec
    spec = spec or PadSpec()
    a = np.asarray(frames)
    if a.ndim == 2:
        a = a[None]
    if a.dtype != np.uint8:
        a = PressureSequence.from_array(a, spec).frames
    elif a.ndim != 3 or a.shape[1:] != spec.shape:
        raise ValidationError(f"extract_features: frames must have shape (T, {spec.rows}, {spec.cols}), got {a.shape}")
    return a, spec


def _check_frame(state: FeatureState, frame) -> np.ndarray:
    spec = state.spec
    levels = np.asarray(frame)
    if levels.shape != spec.shape:
        raise ValidationError(f"step: frame {state.n_frames} must have shape {spec.shape}, got {levels.shape}")
    if levels.dtype != np.uint8:
        levels = PressureSequence.from_array(levels, spec).frames[0]
    return levels


# ---------------------------------------------------------------------------
# The paths
# ---------------------------------------------------------------------------

def initial_state(spec: PadSpec | None = None, params: FeatureParams | None = None) -> FeatureState:
    """The state before the first frame: no left/right memory, no previous COP."""
    return FeatureState(spec or PadSpec(), params or FeatureParams())


def step(state: FeatureState, frame, *, backend: str | None = None) -> tuple[FeatureState, FrameFeatures]:
    """Streaming path: features of one frame and the next state (§4.2).

    Pure: ``state`` is not changed. Gives bitwise the same results as
    :func:`extract_features` over the same frames, and as the numpy reference
    (``backend="numpy"``).
    """
    levels = _check_frame(state, frame)
    if _resolve(backend) == "numpy":
        return reference.step(state, levels)
    new, labels, f, b = bridge.run(_compiled(), state, levels[None])
    for a in (labels, f, b):
        a.setflags(write=False)
    return new, bridge.frame_features(labels[0], f[0], b[0], f.shape[1] - L.O_TAIL)


def batch_step(state: FeatureState, frames, *, backend: str | None = None) -> tuple[FeatureState, FeatureSet]:
    """Batch path from a state: like T calls of :func:`step` (bitwise), in one call of the kernel."""
    levels, spec = _check_frames(frames, state.spec)
    if _resolve(backend) == "numpy":
        return reference.batch_step(state, levels)
    new, labels, f, b = bridge.run(_compiled(), state, levels)
    return new, FeatureSet(**bridge.fields(labels, f, b, f.shape[1] - L.O_TAIL), spec=spec, params=state.params)


def extract_features(frames, spec: PadSpec | None = None, params: FeatureParams | None = None, *,
                     backend: str | None = None) -> FeatureSet:
    """Batch path: the features of T pad frames (§4.2).

    Parameters
    ----------
    frames
        A :class:`~footsee.pressure.PressureSequence` or a ``(T, rows, cols)``
        array of levels (uint8, or whole numbers 0..255).
    spec
        The pad (default: the sequence's, else the paper's pad).
    params
        :class:`FeatureParams` (default parameters if None).
    backend
        ``"numba"`` (the compiled kernel) or ``"numpy"`` (the reference); None:
        :func:`default_backend`. Both give bitwise the same features.

    Returns
    -------
    FeatureSet
    """
    levels, spec = _check_frames(frames, spec)
    return batch_step(initial_state(spec, params), levels, backend=backend)[1]


def _label_image(prev_labels, shape) -> np.ndarray:
    """A label image as int8 keeping what the rules read of it: 1 left, 2 right, 3 another foot, 0 none."""
    p = np.asarray(prev_labels)
    if p.shape != shape:
        raise ValidationError(f"segment_frame: prev_labels must have shape {shape}, got {p.shape}")
    if p.dtype == np.int8:
        return p
    return np.where(p == 1, 1, np.where(p == 2, 2, np.where(p > 0, 3, 0))).astype(np.int8)


def segment_frame(frame, spec: PadSpec | None = None, params: FeatureParams | None = None, last_pair=None,
                  prev_labels=None, *, backend: str | None = None):
    """Find and label the feet of one pad frame (§4.2; the rule in ``docs/features.md``).

    Parameters
    ----------
    frame
        ``(rows, cols)`` integer levels.
    spec, params
        Pad and feature parameters (defaults: the paper's pad, default params).
    last_pair
        ``((row, col) left, (row, col) right)`` geometric centroids of the feet
        in the last frame where two feet were seen, or None.
    prev_labels
        The previous frame's labels ``(rows, cols)`` (0 none, 1 left, 2
        right), or None: the continuity of ``params.left_right="continuity"``.
    backend
        As for :func:`extract_features`.

    Returns
    -------
    labels : ndarray of int8, ``(rows, cols)``
        0 none / noise, 1 left foot, 2 right foot.
    last_pair
        The updated memory (changed only by a frame with two feet).
    """
    spec = spec or PadSpec()
    params = params or FeatureParams()
    levels = np.asarray(frame)
    if levels.shape != spec.shape:
        raise ValidationError(f"segment_frame: frame must have shape {spec.shape}, got {levels.shape}")
    prev = None if prev_labels is None else _label_image(prev_labels, spec.shape)
    if levels.dtype != np.uint8 or _resolve(backend) == "numpy":
        labels, last_pair, _ = reference.segment(levels, spec, params, last_pair, prev)
        return labels, last_pair
    pair = None if last_pair is None else tuple((float(r), float(c)) for r, c in last_pair)
    state = FeatureState(spec, replace(params, load_features=False, offset_features=False), last_pair=pair,
                         prev_labels=None if prev is None else np.ascontiguousarray(prev).tobytes())
    new, labels, _, _ = bridge.run(_compiled(), state, levels[None])
    return labels[0], new.last_pair
