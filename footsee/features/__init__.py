"""Per-pad-frame features (Yin & Pai 2003, §4.2): feet, centre of pressure, contact areas, Hu moments, ankles.

Scope: turn ``uint8`` pad frames ``(T, rows, cols)`` into the paper's 10-vector
per frame -- ``[cop_vx, cop_vz, area_left, area_right, hu1..hu6]``
(:data:`VECTOR_NAMES`) -- followed by default by two load features
(:data:`LOAD_NAMES`) and two COP-offset features (:data:`OFFSET_NAMES`), both
beyond the paper, and the by-products later stages use (foot labels, per-foot
COP and force, ankle estimates), through two paths that give bitwise the same
results: :func:`extract_features` / :func:`batch_step` (batch) and :func:`step`
(streaming). ``FeatureParams(load_features=False, offset_features=False)`` gives
the paper's 10-vector exactly.

Modules: :mod:`.params` (settings, names), :mod:`.types` (state and results),
:mod:`.moments` (Hu moments and their scaling), :mod:`.ankle` (the avatar's
ankles on the pad), :mod:`.api` (the two paths and the backend switch),
:mod:`.compiled` (the per-frame kernel, numba: components, segmentation,
tracking, measures, moments, extras) and :mod:`.reference` (today's numpy
implementation, which the kernel reproduces bit for bit). ``docs/features.md``
describes the segmentation, the left/right rules, the Hu sources and the
vector's columns; ``docs/decisions.md`` the measured choices beyond the paper.
"""

from .ankle import avatar_ankle_on_pad
from .api import (BACKENDS, available_backends, batch_step, default_backend, extract_features, initial_state,
                  segment_frame, step)
from .moments import hu_moments, scale_hu
from .params import (DEFAULT_LOG_EPS, HU_SCALINGS, HU_SOURCES, LEFT_RIGHT_RULES, LOAD_NAMES, MAX_SEEDS,
                     MAX_SPLIT_ITERATIONS, OFFSET_NAMES, SEGMENTATIONS, VECTOR_NAMES, FeatureParams)
from .types import FeatureSet, FeatureState, FrameFeatures

__all__ = [
    "VECTOR_NAMES",
    "LOAD_NAMES",
    "OFFSET_NAMES",
    "MAX_SEEDS",
    "HU_SOURCES",
    "HU_SCALINGS",
    "SEGMENTATIONS",
    "LEFT_RIGHT_RULES",
    "MAX_SPLIT_ITERATIONS",
    "DEFAULT_LOG_EPS",
    "BACKENDS",
    "FeatureParams",
    "FeatureState",
    "FrameFeatures",
    "FeatureSet",
    "segment_frame",
    "hu_moments",
    "scale_hu",
    "initial_state",
    "step",
    "batch_step",
    "extract_features",
    "avatar_ankle_on_pad",
    "available_backends",
    "default_backend",
]
