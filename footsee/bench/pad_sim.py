"""Pad simulator throughput: the compiled engine against the numpy reference engine, same motion, same seed."""

from __future__ import annotations

import numpy as np

from ..motion import Motion
from ..pressure import PAPER_PAD
from ..synth.pad_model import PadModelParams, simulate_pad
from .timing import best_cpu

__all__ = ["pad_sim_throughput"]


def pad_sim_throughput(motion: Motion, repeat: int = 2) -> dict:
    """Pad frames per CPU second of both engines on ``motion`` and their ratio; checks identical frames.

    Returns ``{"compiled_fps", "reference_fps", "ratio", "pad_frames", "identical_frames"}``.
    """
    params = PadModelParams()
    simulate_pad(motion[: min(motion.n_frames, 120)])  # warm-up: the compiled kernel's load
    t_ref, ref = best_cpu(lambda: simulate_pad(motion, PAPER_PAD, params, rng=0, engine="reference"), repeat)
    t_fast, fast = best_cpu(lambda: simulate_pad(motion, PAPER_PAD, params, rng=0), repeat)
    n = len(fast)
    return {"compiled_fps": n / max(t_fast, 1e-9), "reference_fps": n / max(t_ref, 1e-9),
            "ratio": t_ref / max(t_fast, 1e-9), "pad_frames": int(n),
            "identical_frames": bool(np.array_equal(ref.pressure.frames, fast.pressure.frames))}
