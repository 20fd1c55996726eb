"""A long run of the streaming controller with sensor faults: does its memory stay put?

Run as ``python benchmarks/bench_soak.py [--minutes 60] [--faults 0.05] [--max-records 1000] [--tracemalloc]``.

The default test sessions (another performer) are played one after the other,
round and round, for ``--minutes`` of pad time (12 Hz), with ``--faults`` of
the frames spoiled (:func:`footsee.synth.sensor_faults.spoil`, each kind in
turn: all zero, saturated, missing, NaN, wrong shape, wrong type). Every frame
goes through :func:`footsee.controller.step`; the outputs go to a
:class:`footsee.controller.Recorder` that keeps no frames and at most
``--max-records`` records of each log, as a live display would. Printed every
10 minutes of pad time: the process's resident memory (``/proc/self/statm``),
Python's traced memory (``tracemalloc``, with ``--tracemalloc``: slower), the
controller's CPU time per frame, and the logs' sizes. The goal (issue 16):
less than 10 MB of growth over an hour with 5 % faults, logs bounded.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from footsee import controller as C  # noqa: E402
from footsee.synth import sensor_faults as SF  # noqa: E402


def rss_mb() -> float:
    """Resident set size of this process, MB (Linux ``/proc/self/statm``; NaN elsewhere)."""
    try:
        with open("/proc/self/statm") as fh:
            pages = int(fh.read().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        return float("nan")


def soak(db, model, sessions, minutes: float, fraction: float, max_records: int, trace: bool, report_every: float = 10.0):
    """Stream; returns rows of (pad minutes, RSS MB, traced MB, ms per frame, records kept, records dropped)."""
    rate = db.spec.rate
    state = C.initial_state(db, model)
    rec = C.Recorder(keep_frames=False, max_records=max_records)
    rows = []
    every = int(round(report_every * 60 * rate))
    if trace:
        tracemalloc.start()
    cpu = 0.0
    stream = SF.faulty_stream([t.pressure.frames for t in sessions], int(round(minutes * 60 * rate)), fraction)
    total = int(round(minutes * 60 * rate))
    for n, fr in enumerate(stream, start=1):
        t0 = time.process_time()
        state, out = C.step(state, fr)
        cpu += time.process_time() - t0
        rec.add(out)
        if n % every == 0 or n == 1 or n == total:
            traced = tracemalloc.get_traced_memory()[0] / 2**20 if trace else float("nan")
            kept = sum(len(v) for v in rec.logs.values())
            rows.append((n / rate / 60, rss_mb(), traced, 1e3 * cpu / n, kept, sum(rec.dropped.values())))
            print(f"  {rows[-1][0]:6.1f} min   RSS {rows[-1][1]:8.1f} MB   traced {rows[-1][2]:7.2f} MB   "
                  f"{rows[-1][3]:6.2f} ms/frame   records kept {kept:5d}, dropped {rows[-1][5]:6d}", flush=True)
    if trace:
        tracemalloc.stop()
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=60.0, help="pad time to stream (default 60 min)")
    ap.add_argument("--faults", type=float, default=0.05, help="fraction of spoiled frames (default 0.05)")
    ap.add_argument("--max-records", type=int, default=1000, help="records kept per log (default 1000)")
    ap.add_argument("--tracemalloc", action="store_true", help="also trace Python's allocations (slower)")
    ap.add_argument("--every", type=float, default=10.0, help="minutes of pad time between reports (default 10)")
    args = ap.parse_args(argv)

    from footsee.pipeline import model_from_database
    from footsee.synth import sessions as S

    db, tests = S.load_default()
    model = model_from_database(db)
    sessions = [t.takes[0] for t in tests]
    print(f"soak: {args.minutes:g} min of pad frames (the {len(sessions)} default test sessions round and round), "
          f"{100 * args.faults:g} % faults, logs bounded at {args.max_records} records each")
    rows = soak(db, model, sessions, args.minutes, args.faults, args.max_records, args.tracemalloc, args.every)
    base = next((r for r in rows if r[0] >= min(10.0, args.minutes / 2) - 1e-9), rows[0])
    last = rows[-1]
    print(f"\nmemory growth from {base[0]:.0f} to {last[0]:.0f} min of pad time: RSS {last[1] - base[1]:+.1f} MB"
          + (f", traced {last[2] - base[2]:+.2f} MB" if args.tracemalloc else "")
          + "   (goal, issue 16: < 10 MB over an hour with 5 % faults)")
    growth = np.array([r[1] for r in rows])
    print(f"RSS over the run: min {np.nanmin(growth):.1f} MB, max {np.nanmax(growth):.1f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
