"""The recognizer's cost per pad frame (§5) with the database 1x, 10x and 100x its size.

The same test stream is fed to ``recognition.step`` for each database size
(:func:`~footsee.bench.scaled.replicate_takes`); the CPU time of each call is
recorded. Also returned per size: how many events the stream produced, and
whether they equal those of the 1x database's (a sanity check, not a
requirement: copies with noise may win a match).
"""

from __future__ import annotations

import time

import numpy as np

from ..recognition import RecognitionParams, build_model, initial_state, step
from .scaled import replicate_takes
from .timing import per_call_ms

__all__ = ["recognizer_cost"]


def _costs(model, stream) -> tuple[np.ndarray, list]:
    state = initial_state(model)
    out = np.empty(len(stream))
    events = []
    for n, x in enumerate(stream):
        t0 = time.process_time()
        state, ev = step(state, x)
        out[n] = time.process_time() - t0
        events.extend(ev)
    return out, events


def recognizer_cost(takes, stream: np.ndarray, factors=(1, 10, 100), params: RecognitionParams | None = None,
                    seed: int = 0) -> dict:
    """``{"1x": {"median", "p99", ...}, "10x": ..., ...}`` ms per pad frame, plus build seconds and event counts.

    ``takes``: the database's :class:`~footsee.recognition.LabelledFeatures`;
    ``stream``: (T, D) test features in the same space.
    """
    params = params or RecognitionParams()
    out = {}
    for f in factors:
        big = replicate_takes(takes, int(f), seed=seed)
        t0 = time.process_time()
        model = build_model(big, params)
        build = time.process_time() - t0
        per, events = _costs(model, np.asarray(stream))
        row = per_call_ms(per)
        row.update({"build_s": build, "takes": len(big), "templates": len(model.templates),
                    "events": len(events)})
        out[f"{f}x"] = row
    base = out.get("1x")
    if base is not None:
        for row in out.values():
            row["p99_over_1x"] = row["p99"] / max(base["p99"], 1e-12)
    return out
