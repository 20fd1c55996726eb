"""Timing helpers of the benchmarks: best CPU time of repeated calls, per-call millisecond summaries."""

from __future__ import annotations

import time

import numpy as np

__all__ = ["best_cpu", "per_call_ms"]


def best_cpu(fn, repeat: int = 3) -> tuple[float, object]:
    """The least CPU time (s) of ``repeat`` calls of ``fn()`` and the last call's result.

    >>> t, out = best_cpu(lambda: sum(range(10)), repeat=2)
    >>> out, t >= 0.0
    (45, True)
    """
    best, out = np.inf, None
    for _ in range(max(1, int(repeat))):
        t0 = time.process_time()
        out = fn()
        best = min(best, time.process_time() - t0)
    return float(best), out


def per_call_ms(seconds) -> dict:
    """``{"median", "p99", "max", "n"}`` of per-call times given in seconds, in milliseconds.

    >>> per_call_ms([0.001, 0.002, 0.003])["median"]
    2.0
    """
    ms = np.asarray(seconds, dtype=float) * 1e3
    if ms.size == 0:
        return {"median": None, "p99": None, "max": None, "n": 0}
    return {"median": float(np.median(ms)), "p99": float(np.percentile(ms, 99)), "max": float(ms.max()),
            "n": int(ms.size)}
