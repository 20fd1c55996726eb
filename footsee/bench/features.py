"""Feature throughput (§4.2): the compiled kernel against the numpy reference, batch and streaming.

Both backends run on the same frames, interleaved, and their outputs are
checked bitwise equal first (the kernel's contract); the figure is frames per
CPU second and the kernel / reference ratio.
"""

from __future__ import annotations

import numpy as np

from ..errors import ValidationError
from ..features import FeatureParams, available_backends, extract_features, initial_state, step
from .timing import best_cpu

__all__ = ["check_backends_equal", "feature_throughput"]

_FIELDS = ("vector", "cop", "labels", "areas", "foot_force", "ankle", "ankle_valid")


def check_backends_equal(frames: np.ndarray, spec, params: FeatureParams | None = None) -> None:
    """Raise :class:`ValidationError` unless the kernel's features are bitwise the reference's on ``frames``."""
    if "numba" not in available_backends():
        return
    a = extract_features(frames, spec, params, backend="numba")
    b = extract_features(frames, spec, params, backend="numpy")
    for f in _FIELDS:
        if np.asarray(getattr(a, f)).tobytes() != np.asarray(getattr(b, f)).tobytes():
            raise ValidationError(f"bench: the feature kernel's {f} differs from the numpy reference's")


def _stream(frames, spec, params, backend) -> None:
    st = initial_state(spec, params)
    for f in frames:
        st, _ = step(st, f, backend=backend)


def feature_throughput(frames: np.ndarray, spec, params: FeatureParams | None = None, repeat: int = 3,
                       stream_frames: int = 300) -> dict:
    """Frames per CPU second of each backend, batch and streaming, and the kernel / reference ratios.

    Returns ``{"kernel": {"batch", "stream"}, "reference": {...}, "ratio": {...}, "frames": n}``
    (the kernel's figures are ``None`` where numba is missing). Streaming runs
    over the first ``stream_frames`` frames (the reference streams slowly).
    """
    frames = np.asarray(frames)
    sf = frames[:stream_frames]
    check_backends_equal(frames[: min(len(frames), 400)], spec, params)
    backends = [b for b in ("numba", "numpy") if b in available_backends()]
    best = {b: {"batch": np.inf, "stream": np.inf} for b in backends}
    for b in backends:  # warm-up: the kernel's load, caches
        extract_features(frames[:4], spec, params, backend=b)
    for _ in range(max(1, repeat)):
        for b in backends:
            tb, _ = best_cpu(lambda: extract_features(frames, spec, params, backend=b), 1)
            ts, _ = best_cpu(lambda: _stream(sf, spec, params, b), 1)
            best[b]["batch"] = min(best[b]["batch"], tb)
            best[b]["stream"] = min(best[b]["stream"], ts)
    fps = {b: {"batch": len(frames) / max(v["batch"], 1e-9), "stream": len(sf) / max(v["stream"], 1e-9)}
           for b, v in best.items()}
    ref = fps["numpy"]
    ker = fps.get("numba")
    ratio = None if ker is None else {k: ker[k] / ref[k] for k in ("batch", "stream")}
    return {"kernel": ker, "reference": ref, "ratio": ratio, "frames": int(len(frames)),
            "stream_frames": int(len(sf))}
