"""Synthetic sensor faults injected into pad recordings, for testing the fault handling (beyond the paper).

Each injector takes a recording's frames (a ``(T, rows, cols)`` ``uint8``
stack) and a seed, and returns a list of frames (``None`` where a frame is
missing; other types where it is garbage) plus the indices it spoiled:

* :func:`spoil` -- a fraction of frames, drawn at random, replaced by one kind
  of bad frame (:data:`KINDS`): all zero (a dead pad), all at the top level
  (a short), missing, NaN, the wrong shape, the wrong type;
* :func:`stick` -- stretches of frames in which a few sensels hold one
  reading (stuck sensels), covering a fraction of the frames;
* :func:`flood` -- one stretch of zero or saturated frames (a pad that dies
  or floods for seconds);
* :func:`holes` -- frames dropped from a timestamped recording (the
  timestamps tell where);
* :func:`faulty_stream` -- recordings played round and round with a fraction
  of each lap spoiled, the next fault kind each lap (for long runs).

Used by ``tests/test_controller_faults.py`` and ``benchmarks/bench_faults.py``.
"""

from __future__ import annotations

import numpy as np

from ..errors import ValidationError

__all__ = ["KINDS", "bad_frame", "spoil", "stick", "flood", "holes", "faulty_stream"]

#: Kinds of whole-frame faults :func:`spoil` injects.
KINDS = ("zero", "saturated", "missing", "non-finite", "shape", "dtype")


def bad_frame(kind: str, shape: tuple[int, int], levels: int = 255, rng: np.random.Generator | None = None):
    """One bad frame of ``kind`` for a pad of ``shape``."""
    if kind == "zero":
        return np.zeros(shape, dtype=np.uint8)
    if kind == "saturated":
        return np.full(shape, levels, dtype=np.uint8)
    if kind == "missing":
        return None
    if kind == "non-finite":
        f = np.zeros(shape)
        f[:: 7, :: 5] = np.nan
        return f
    if kind == "shape":
        return np.zeros((shape[0] // 2, shape[1]), dtype=np.uint8)
    if kind == "dtype":
        return np.zeros(shape, dtype=complex)
    raise ValidationError(f"bad_frame: unknown kind {kind!r}; choose one of {KINDS}")


def _stack(frames) -> np.ndarray:
    f = np.asarray(frames)
    if f.ndim != 3:
        raise ValidationError(f"expected a (T, rows, cols) stack of frames, got shape {f.shape}")
    return f


def spoil(frames, kind: str, fraction: float, seed: int = 0, levels: int = 255) -> tuple[list, np.ndarray]:
    """``fraction`` of the frames, drawn at random, replaced by bad frames of ``kind``: ``(frames, spoiled indices)``."""
    f = _stack(frames)
    if not 0 <= fraction <= 1:
        raise ValidationError(f"spoil: fraction must be in [0, 1], got {fraction}")
    rng = np.random.default_rng(seed)
    idx = np.sort(rng.choice(len(f), size=int(round(fraction * len(f))), replace=False))
    out = list(f)
    for i in idx:
        out[i] = bad_frame(kind, f.shape[1:], levels, rng)
    return out, idx


def stick(frames, fraction: float, seed: int = 0, sensels: int = 10, seconds: float = 10.0,
          rate: float = 12.0, levels: int = 255) -> tuple[list, np.ndarray]:
    """Stretches of ``seconds`` in which ``sensels`` random sensels hold a random level, covering ``fraction``.

    Returns ``(frames, indices of the frames with stuck sensels)``. Each
    stretch draws its own sensels and levels (10 .. top level).
    """
    f = _stack(frames).copy()
    rng = np.random.default_rng(seed)
    n = max(1, int(round(seconds * rate)))
    k = int(round(fraction * len(f) / n))
    starts = np.sort(rng.choice(max(1, len(f) - n), size=min(k, max(1, len(f) - n)), replace=False)) if k else []
    hit = []
    for a in starts:
        r = rng.integers(0, f.shape[1], size=sensels)
        c = rng.integers(0, f.shape[2], size=sensels)
        f[a:a + n, r, c] = rng.integers(10, levels + 1, size=sensels).astype(np.uint8)
        hit.extend(range(a, min(a + n, len(f))))
    return list(f), np.unique(np.array(hit, dtype=int))


def flood(frames, start: int, seconds: float, kind: str = "zero", rate: float = 12.0,
          levels: int = 255) -> tuple[list, np.ndarray]:
    """``seconds`` of ``kind`` frames (``"zero"`` or ``"saturated"``) from frame ``start``: ``(frames, indices)``."""
    if kind not in ("zero", "saturated"):
        raise ValidationError(f"flood: kind must be 'zero' or 'saturated', got {kind!r}")
    f = _stack(frames)
    idx = np.arange(start, min(len(f), start + int(round(seconds * rate))))
    out = list(f)
    for i in idx:
        out[i] = bad_frame(kind, f.shape[1:], levels)
    return out, idx


def holes(frames, fraction: float, seed: int = 0, rate: float = 12.0, longest: int = 12) -> tuple[list, list, np.ndarray]:
    """Frames dropped from a recording stamped at ``rate``: ``(frames kept, their timestamps, dropped indices)``.

    Runs of 1 .. ``longest`` consecutive frames are dropped until ``fraction``
    of the frames are gone.
    """
    f = _stack(frames)
    rng = np.random.default_rng(seed)
    keep = np.ones(len(f), dtype=bool)
    want = int(round(fraction * len(f)))
    while (~keep).sum() < want:
        a = int(rng.integers(1, len(f) - 1))
        keep[a:a + int(rng.integers(1, longest + 1))] = False
    kept = np.flatnonzero(keep)
    return [f[i] for i in kept], [float(i / rate) for i in kept], np.flatnonzero(~keep)


def faulty_stream(recordings, n_frames: int, fraction: float, seed: int = 0):
    """``n_frames`` frames of the recordings played one after the other, round and round.

    Each lap over a recording is :func:`spoil` ed with the next kind of
    :data:`KINDS` (``fraction`` of its frames, a seed per lap). A generator:
    an hour of frames never sits in memory.
    """
    recs = [_stack(r) for r in recordings]
    if not recs:
        raise ValidationError("faulty_stream: no recordings")
    lap = sent = 0
    while sent < n_frames:
        for r in recs:
            frames, _ = spoil(r, KINDS[lap % len(KINDS)], fraction, seed=seed + lap)
            lap += 1
            for fr in frames[:n_frames - sent]:
                yield fr
            sent += min(len(frames), n_frames - sent)
            if sent >= n_frames:
                return
