"""Peak memory of ``footsee recognize`` on a long pad recording, measured in a child process.

The recording is the default test sessions' pad frames one after another,
repeated to the asked length (:func:`long_recording`), saved as a pad file;
``footsee recognize`` runs on it in a fresh Python process
(:mod:`footsee.bench.peak`), which reports its own peak resident memory.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from ..pressure import PressureSequence

__all__ = ["long_recording", "recognize_peak"]


def long_recording(sessions, minutes: float) -> PressureSequence:
    """``minutes`` of pad frames: the sessions' first takes' frames in turn, repeated, at their pad rate.

    >>> from footsee.pressure import PadSpec
    >>> spec = PadSpec(rows=2, cols=2, rate=12.0)
    >>> seq = PressureSequence.from_array(np.zeros((12, 2, 2), np.uint8), spec)
    >>> len(long_recording([seq], 3 / 60))
    36
    """
    parts = [s if isinstance(s, PressureSequence) else s.takes[0].pressure for s in sessions]
    spec = parts[0].spec
    n = int(round(minutes * 60 * spec.rate))
    frames = np.empty((n,) + spec.shape, dtype=np.uint8)
    at, i = 0, 0
    while at < n:
        f = parts[i % len(parts)].frames
        m = min(len(f), n - at)
        frames[at:at + m] = f[:m]
        at += m
        i += 1
    return PressureSequence.from_array(frames, spec)


def recognize_peak(db_path, recording: PressureSequence, extra_args=(), timeout: float = 3600.0) -> dict:
    """``{"minutes", "peak", "exit_code", "seconds"}``: peak MB of ``footsee recognize`` in a child process."""
    import time

    from ..io.padfile import save_pad_recording

    with tempfile.TemporaryDirectory(prefix="footsee-bench-") as tmp:
        tmp = Path(tmp)
        rec = save_pad_recording(recording, tmp / "long.fspad.npz")
        report = tmp / "peak.json"
        cmd = [sys.executable, "-m", "footsee.bench.peak", str(report), "recognize", "--db", str(db_path),
               str(rec), "--out", str(tmp / "avatar.bvh"), "--log", str(tmp / "decisions.csv"), *extra_args]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        seconds = time.perf_counter() - t0
        if not report.exists():
            raise RuntimeError(f"footsee recognize failed: {proc.stderr.strip()[-400:]}")
        got = json.loads(report.read_text())
    return {"minutes": len(recording) / recording.spec.rate / 60.0, "peak": got["peak_mb"],
            "exit_code": got["exit_code"], "seconds": seconds}
