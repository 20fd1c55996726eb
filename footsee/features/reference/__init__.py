"""Today's numpy implementation of the per-frame features (§4.2), kept as the reference.

The compiled kernel (:mod:`footsee.features.compiled`) reproduces it bit for bit;
the tests compare the two and ``benchmarks/bench_features.py`` measures both in the
same run. It is also the fallback where numba is missing
(:func:`footsee.features.available_backends`).
"""

from .paths import batch_step, step
from .segmentation import segment

__all__ = ["step", "batch_step", "segment"]
