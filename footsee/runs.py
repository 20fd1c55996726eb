"""Runs: contiguous stretches of frames where a condition holds, as ``[start, end)`` pairs.

One helper for every place that looks for stretches: the labelling tool's
suggestions (activity above the threshold, §5), the footwork frames of Fig. 3
(single support), the player's timeline.
"""

from __future__ import annotations

import numpy as np

from .errors import ValidationError

__all__ = ["true_runs", "active_runs"]


def true_runs(mask) -> list[tuple[int, int]]:
    """``[start, end)`` of every run of ``True`` in a 1-D mask.

    >>> true_runs([0, 1, 1, 0, 1])
    [(1, 3), (4, 5)]
    >>> true_runs([])
    []
    """
    m = np.asarray(mask, dtype=bool).ravel()
    edges = np.flatnonzero(np.diff(np.concatenate([[False], m, [False]]).astype(np.int8)))
    return [(int(a), int(b)) for a, b in zip(edges[0::2], edges[1::2])]


def active_runs(activity, threshold: float, padding: int = 0, min_length: int = 1) -> list[tuple[int, int]]:
    """Contiguous runs of frames whose activity exceeds ``threshold``, as ``[start, end)``.

    Runs with fewer than ``min_length`` frames above the threshold are dropped;
    the rest are widened by ``padding`` frames on each side (clipped to the
    take) and merged where they then overlap or touch. This is the labelling
    tool's proposal of action stretches: an action starts where the activity
    score ``s_i`` leaves quiet standing (§5).

    >>> active_runs([0, 5, 6, 0, 0, 0, 9, 0], 1.0)
    [(1, 3), (6, 7)]
    >>> active_runs([0, 5, 6, 0, 0, 0, 9, 0], 1.0, padding=1, min_length=2)
    [(0, 4)]
    """
    s = np.asarray(activity, dtype=float).ravel()
    if padding < 0 or min_length < 1:
        raise ValidationError(f"active_runs: need padding >= 0 and min_length >= 1, got {padding}, {min_length}")
    runs = [(a, b) for a, b in true_runs(s > threshold) if b - a >= min_length]
    out: list[tuple[int, int]] = []
    for a, b in runs:
        a, b = max(a - padding, 0), min(b + padding, s.size)
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out
