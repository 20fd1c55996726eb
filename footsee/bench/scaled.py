"""Databases 10x and 100x larger for the recognizer's scaling figures: replicated takes with noise.

A copy of a take keeps its labelled segments and adds independent Gaussian
noise to every feature, ``noise`` times that feature's spread over the
database (seeded), so no two copies match exactly and the search cannot
shortcut on ties.
"""

from __future__ import annotations

import numpy as np

from ..recognition import LabelledFeatures

__all__ = ["replicate_takes"]


def replicate_takes(takes, factor: int, noise: float = 0.05, seed: int = 0) -> list:
    """``factor`` copies of every :class:`~footsee.recognition.LabelledFeatures` take (the first unchanged).

    >>> t = LabelledFeatures("a", np.arange(6.0).reshape(3, 2))
    >>> big = replicate_takes([t], 3)
    >>> [b.take_id for b in big], bool(np.array_equal(big[0].features, t.features))
    (['a', 'a~1', 'a~2'], True)
    """
    takes = list(takes)
    if factor < 1:
        raise ValueError(f"replicate_takes: factor must be >= 1, got {factor}")
    spread = np.concatenate([t.features for t in takes]).std(axis=0)
    rng = np.random.default_rng(seed)
    out = list(takes)
    for r in range(1, factor):
        for t in takes:
            x = t.features + rng.normal(size=t.features.shape) * (noise * spread)
            out.append(LabelledFeatures(f"{t.take_id}~{r}", x, t.segments))
    return out
