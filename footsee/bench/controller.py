"""The online controller's cost per pad frame (§5, §6; the paper: about 10 % of a 2003 machine, §7).

The session is fed to ``controller.step`` one pad frame at a time and the CPU
time of each call is recorded (features + recognizer + editing + output). The
first controller, frozen as ``tests/reference/controller_v0.py`` in a source
checkout, is timed in the same loop where that file exists; elsewhere the
reference is reported missing.
"""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path

import numpy as np

from .timing import per_call_ms

__all__ = ["controller_cost", "reference_controller"]

_REFERENCE = Path(__file__).resolve().parents[2] / "tests" / "reference" / "controller_v0.py"


def reference_controller():
    """The frozen first controller module of a source checkout, or ``None`` where it is not importable."""
    if not _REFERENCE.is_file():
        return None
    try:
        spec = importlib.util.spec_from_file_location("footsee_bench_controller_v0", _REFERENCE)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    except Exception:  # noqa: BLE001 - a reference that does not import is reported missing
        return None
    return mod


def _costs(ctrl, db, model, frames) -> np.ndarray:
    state = ctrl.initial_state(db, model, ctrl.ControllerParams())
    out = np.empty(len(frames))
    for n, fr in enumerate(frames):
        t0 = time.process_time()
        state, _ = ctrl.step(state, fr)
        out[n] = time.process_time() - t0
    return out


def controller_cost(db, model, frames) -> dict:
    """``{"median", "p99", ...}`` ms per pad frame of the controller, and the reference's beside it.

    ``model``: what ``controller.initial_state`` takes (a recognition model or
    the normalized model of :func:`footsee.pipeline.model_from_database`).
    Returns ``{"controller": ms, "reference": ms or None, "ratio": {"median",
    "p99"} or None, "reference_note": str}``.
    """
    from .. import controller as ctrl

    frames = list(frames)
    ref = reference_controller()
    mine = _costs(ctrl, db, model, frames)
    out = {"controller": per_call_ms(mine), "reference": None, "ratio": None,
           "reference_note": "tests/reference/controller_v0.py not importable here"}
    if ref is not None:
        theirs = _costs(ref, db, model, frames)
        out["reference"] = per_call_ms(theirs)
        out["ratio"] = {k: out["reference"][k] / max(out["controller"][k], 1e-12) for k in ("median", "p99")}
        out["reference_note"] = "the frozen first controller, same frames, same loop"
    return out
