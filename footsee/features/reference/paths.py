"""The reference paths (today's numpy implementation of §4.2): :func:`step` and :func:`batch_step`.

Segmentation loops over frames (:mod:`.segmentation`); the measures are
vectorized over frames (:mod:`.measures`). The compiled kernel gives bitwise the
same features and states; this path is the reference of its tests and benchmark,
and the fallback where numba is missing (``backend="numpy"``). Both take frames
already checked by :mod:`footsee.features.api` (uint8 of the pad's shape).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..types import FeatureSet, FeatureState, FrameFeatures, frozen, label_memory
from .measures import load_columns, measure, offset_columns, velocity
from .segmentation import segment

__all__ = ["step", "batch_step"]


def _assemble(meas: dict, vel: np.ndarray, load: np.ndarray | None, offset: np.ndarray | None) -> np.ndarray:
    parts = [vel, meas["areas"], meas["hu"]] + ([] if load is None else [load]) + ([] if offset is None else [offset])
    return np.concatenate(parts, axis=1)


def _offsets(state: FeatureState, meas: dict):
    """The COP-offset columns (or None) and the state's new reference and held COP."""
    p = state.params
    if not p.offset_features:
        return None, state.offset_ref, state.offset_held
    alpha = 1.0 / (float(p.offset_time) * float(state.spec.rate))
    return offset_columns(meas["cop"], meas["cop_valid"], state.offset_ref, state.offset_held, min(alpha, 1.0))


def _loads(state: FeatureState, meas: dict):
    """The load columns (or None) and the state's new reference sums."""
    p = state.params
    if not p.load_features:
        return None, state.load_ref_total, state.load_ref_n
    return load_columns(meas["foot_force"], state.load_ref_total, state.load_ref_n, int(p.load_calibration_frames))


def step(state: FeatureState, frame) -> tuple[FeatureState, FrameFeatures]:
    """Streaming path: features of one checked uint8 frame and the next state (§4.2).

    Pure: ``state`` is not changed. Gives bitwise the same results as
    :func:`batch_step` over the same frames.
    """
    spec, params = state.spec, state.params
    levels = frame
    labels, last_pair, specks = segment(levels, spec, params, state.last_pair, state.previous_labels)
    meas = measure(levels[None], labels[None], specks[None], spec, params)
    vel = velocity(meas["cop"], meas["cop_valid"], state.prev_cop, spec.rate)
    load, ref_total, ref_n = _loads(state, meas)
    offset, oref, oheld = _offsets(state, meas)
    vec = _assemble(meas, vel, load, offset)
    valid = bool(meas["cop_valid"][0])
    out = FrameFeatures(
        vector=frozen(vec[0]), cop=frozen(meas["cop"][0]), cop_valid=valid, labels=frozen(labels),
        foot_present=frozen(meas["present"][0]), foot_cop=frozen(meas["foot_cop"][0]),
        areas=frozen(meas["areas"][0]), foot_force=frozen(meas["foot_force"][0]), ankle=frozen(meas["ankle"][0]),
        ankle_cell=frozen(meas["ankle_cell"][0]), ankle_valid=frozen(meas["ankle_valid"][0]),
        hu_raw=frozen(meas["hu_raw"][0]))
    prev = (float(meas["cop"][0, 0]), float(meas["cop"][0, 1])) if valid else None
    return replace(state, last_pair=last_pair, prev_cop=prev, n_frames=state.n_frames + 1,
                   prev_labels=label_memory(labels, params), load_ref_total=ref_total, load_ref_n=ref_n,
                   offset_ref=oref, offset_held=oheld), out


def batch_step(state: FeatureState, frames) -> tuple[FeatureState, FeatureSet]:
    """Batch path from a state over checked uint8 frames ``(T, rows, cols)``: like T calls of
    :func:`step`, vectorized over frames.

    Segmentation loops over frames (it carries the left/right memory and the
    previous frame's labels); COP,
    areas, ankles and Hu moments are computed for all frames at once.
    """
    spec, params = state.spec, state.params
    levels = frames
    T = levels.shape[0]
    labels = np.zeros((T,) + spec.shape, dtype=np.int8)
    specks = np.zeros((T,) + spec.shape, dtype=bool)
    last_pair, prev_labels = state.last_pair, state.previous_labels
    for t in range(T):
        labels[t], last_pair, specks[t] = segment(levels[t], spec, params, last_pair, prev_labels)
        prev_labels = labels[t] if labels[t].any() else None
    meas = measure(levels, labels, specks, spec, params)
    vel = velocity(meas["cop"], meas["cop_valid"], state.prev_cop, spec.rate)
    load, ref_total, ref_n = _loads(state, meas)
    offset, oref, oheld = _offsets(state, meas)
    fs = FeatureSet(vector=_assemble(meas, vel, load, offset), cop=meas["cop"], cop_valid=meas["cop_valid"], labels=labels,
                    foot_present=meas["present"], foot_cop=meas["foot_cop"], areas=meas["areas"],
                    foot_force=meas["foot_force"],
                    ankle=meas["ankle"], ankle_cell=meas["ankle_cell"], ankle_valid=meas["ankle_valid"],
                    hu_raw=meas["hu_raw"], spec=spec, params=params)
    prev, memory = state.prev_cop, state.prev_labels
    if T:
        prev = (float(meas["cop"][-1, 0]), float(meas["cop"][-1, 1])) if meas["cop_valid"][-1] else None
        memory = label_memory(labels[-1], params)
    return replace(state, last_pair=last_pair, prev_cop=prev, n_frames=state.n_frames + T,
                   prev_labels=memory, load_ref_total=ref_total, load_ref_n=ref_n,
                   offset_ref=oref, offset_held=oheld), fs
