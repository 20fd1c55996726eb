"""What a live session measured: :class:`LiveStats` collects, :meth:`LiveStats.summary` reports.

Figures (wall-clock; see :mod:`footsee.live.schedule` for the schedule):

* **lateness** of each 60 Hz frame: emission minus due time (the output's
  jitter); a frame later than ``miss_after`` is a **deadline miss**;
* **interval**: the time between consecutive emissions, against ``1/60`` s;
* **end-to-end latency** of pad frame ``i``: from its start (its arrival
  minus one pad period of wall time) to the emission of its first avatar
  frame ``5 i``; the paper's is ``(k + 2) / R`` (1 s at ``k = 10``, 12 Hz);
* **arrival delay**: a pad frame's arrival minus the end of its interval on
  the anchored clock (transport and sender jitter);
* **controller step**: the duration of each controller call;
* the counts: pad frames received, late (after their slot was filled),
  missing slots, gaps by reason, arrivals dropped by the bounded queue,
  source errors, frames dropped per output;
* **CPU**: the process's CPU time over the wall time, as a share of one core.

A mutable collector owned by the driver; samples are kept up to
``max_samples`` each (beyond that, counted only).
"""

from __future__ import annotations

from array import array
from collections import Counter

import numpy as np

__all__ = ["LiveStats", "percentiles"]


def percentiles(values, scale: float = 1e3) -> dict:
    """``{"n", "median", "p99", "max"}`` of ``values`` times ``scale`` (ms by default), None when empty.

    >>> percentiles([0.001, 0.002, 0.003])
    {'n': 3, 'median': 2.0, 'p99': 2.98, 'max': 3.0}
    """
    a = np.asarray(values, dtype=float)
    if a.size == 0:
        return {"n": 0, "median": None, "p99": None, "max": None}
    a = a * scale
    return {"n": int(a.size), "median": round(float(np.median(a)), 4), "p99": round(float(np.percentile(a, 99)), 4),
            "max": round(float(a.max()), 4)}


class LiveStats:
    """Counters and samples of one live session (see the module docstring)."""

    SAMPLES = ("lateness", "interval", "latency", "arrival_delay", "step")

    def __init__(self, miss_after: float, out_rate: float = 60.0, max_samples: int = 1_000_000) -> None:
        self.miss_after = float(miss_after)
        self.out_rate = float(out_rate)
        self.max_samples = int(max_samples)
        self.samples = {k: array("d") for k in self.SAMPLES}
        self.counts = Counter()
        self.gaps = Counter()
        self.deadline_misses = 0
        self.misses: list[tuple[float, float]] = []  # (emitted at, late by), the first ``max_listed``
        self.max_listed = 10_000
        self.t_start: float | None = None
        self._last_emit: float | None = None

    def add(self, name: str, value: float) -> None:
        s = self.samples[name]
        if len(s) < self.max_samples:
            s.append(float(value))
        else:
            self.counts[f"{name}_not_kept"] += 1

    def emitted(self, due: float, at: float) -> None:
        """One output frame emitted at ``at``, due at ``due``."""
        late = at - due
        self.add("lateness", late)
        if late > self.miss_after:
            self.deadline_misses += 1
            if len(self.misses) < self.max_listed:
                self.misses.append((at, late))
        if self._last_emit is not None:
            self.add("interval", at - self._last_emit)
        self._last_emit = at
        self.counts["frames_out"] += 1

    def record_gaps(self, gaps) -> None:
        for g in gaps:
            self.gaps[g.reason] += 1

    def summary(self, wall: float, cpu: float, look_ahead: int, pad_rate: float, speed: float,
                sinks: dict | None = None, source: dict | None = None) -> dict:
        """The session's figures as JSON-ready data (times in ms unless named ``_s``)."""
        ideal = (look_ahead + 2) / (pad_rate * speed)
        interval = np.asarray(self.samples["interval"]) - 1.0 / self.out_rate
        c = self.counts
        return {
            "wall_s": round(wall, 3), "speed": speed,
            "pad": {"received": c["pad_received"], "slots": c["slots"], "late": c["pad_late"],
                    "missing": self.gaps.get("missing", 0), "queue_dropped": c["queue_dropped"],
                    "gaps": dict(sorted(self.gaps.items())), "source": source or {},
                    "arrival_delay_ms": percentiles(self.samples["arrival_delay"])},
            "output": {"frames": c["frames_out"], "flushed_after_stop": c["frames_flushed"],
                       "rate_hz": round(c["frames_out"] / wall, 3) if wall > 0 else None,
                       "deadline_misses": self.deadline_misses, "miss_after_ms": round(self.miss_after * 1e3, 3),
                       "misses": [[round(a - (self.t_start or 0.0), 3), round(b * 1e3, 2)] for a, b in self.misses],
                       "lateness_ms": percentiles(self.samples["lateness"]),
                       "interval_error_ms": percentiles(np.abs(interval))},
            "latency": {"ideal_s": round(ideal, 6), "goal_s": round(ideal + 0.010, 6),
                        "end_to_end_ms": percentiles(self.samples["latency"]),
                        "over_ideal_ms": percentiles(np.asarray(self.samples["latency"]) - ideal)},
            "controller_step_ms": percentiles(self.samples["step"]),
            "decisions": c["decisions"],
            "cpu": {"process_s": round(cpu, 3), "share_of_one_core": round(cpu / wall, 4) if wall > 0 else None},
            "outputs": sinks or {},
        }
