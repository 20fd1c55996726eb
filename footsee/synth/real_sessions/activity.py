"""Where a take's body moves: the RMS joint speed, and the frames above a speed (the action's ground truth)."""

from __future__ import annotations

import numpy as np

from ...motion import Motion

__all__ = ["body_speed", "active_range"]


def _moving_average(x: np.ndarray, n: int) -> np.ndarray:
    if n <= 1 or x.size < 2:
        return x.astype(float)
    k = np.ones(n) / n
    pad = n // 2
    xp = np.concatenate([np.full(pad, x[0]), x, np.full(n - 1 - pad, x[-1])])
    return np.convolve(xp, k, mode="valid")


def body_speed(motion: Motion, positions: np.ndarray | None = None, smooth: float = 0.1) -> np.ndarray:
    """RMS world speed of all joints per frame (m/s), moving average over ``smooth`` seconds."""
    pos = motion.positions() if positions is None else positions
    if pos.shape[0] < 2:
        return np.zeros(pos.shape[0])
    v = np.gradient(pos, 1.0 / motion.rate, axis=0)
    s = np.sqrt(np.mean(np.sum(v * v, axis=-1), axis=-1))
    return _moving_average(s, int(round(smooth * motion.rate)))


def active_range(motion: Motion, speed: float = 0.15, margin: float = 0.1,
                 positions: np.ndarray | None = None) -> tuple[int, int]:
    """``[a, b)``: the frames where the body moves (RMS joint speed above ``speed`` m/s), widened by ``margin`` s.

    A take that never exceeds the speed is active throughout.
    """
    s = body_speed(motion, positions)
    idx = np.flatnonzero(s > speed)
    if idx.size == 0:
        return 0, motion.n_frames
    m = int(round(margin * motion.rate))
    return max(int(idx[0]) - m, 0), min(int(idx[-1]) + 1 + m, motion.n_frames)
