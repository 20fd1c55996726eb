"""The sweep's speed-up from one to two local Dask workers, for ``footsee bench``.

The same small grid (four settings: look-ahead 6 and 10, matcher hat and
frame) over two folds of the default benchmark runs without a cache on a
LocalCluster of one worker, then of two; wall time includes starting the
cluster, as a user's sweep does.
"""

from __future__ import annotations

import time

__all__ = ["sweep_speedup"]


def sweep_speedup(protocol=None, settings=None) -> dict:
    """``{"one_worker_s", "two_workers_s", "speedup", "cells"}``: wall seconds of the same sweep, 1 and 2 workers."""
    from .grid import Protocol, make_grid
    from .runner import run_sweep

    if protocol is None:
        from ..synth.sessions import ensure_default

        paths = ensure_default(progress=False)
        protocol = Protocol("default", str(paths["db"]), (str(paths["session_1"]), str(paths["session_2"])))
    settings = settings or make_grid(look_ahead=[6, 10], matcher=["hat", "frame"])
    out = {"cells": len(settings) * len(protocol.folds)}
    tables = []
    for n, name in ((1, "one_worker_s"), (2, "two_workers_s")):
        t0 = time.perf_counter()
        tables.append(run_sweep(protocol, settings, cache=None, scheduler="local", workers=n))
        out[name] = time.perf_counter() - t0
    cols = [c for c in tables[0].columns if c != "seconds"]
    out["same_numbers"] = bool(tables[0][cols].equals(tables[1][cols]))
    out["speedup"] = out["one_worker_s"] / out["two_workers_s"]
    return out
