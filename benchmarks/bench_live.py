"""FootSee live against the wall clock: deadline misses, end-to-end latency, jitter and CPU of the live loop.

Run as ``python benchmarks/bench_live.py [--seconds 60] [--speed 1] [--faults SPEC] [--tcp] [--realtime]``
(``--seconds 600`` for the 10 minutes of the goals).

The default database of :mod:`footsee.synth.sessions` and its four test
sessions (another performer), played back to back as one recording at its
real 12 Hz rate (``--speed``) by :class:`footsee.live.sources.ReplaySource`
(in-process) or, with ``--tcp``, by ``footsee serve-pad`` in a child process
over 127.0.0.1 in the wire format (``--faults`` injects drops, late frames,
...). The loop (:func:`footsee.live.run_live`) drives the controller
(:func:`footsee.pipeline.model_from_database`, the CLI's default model) and
emits the 60 Hz frames to a BVH file and the decision log, as
``footsee live --out --log`` does. Printed, in the order of the live goals (README):

* deadline misses (an output frame more than half a 60 Hz period late);
* end-to-end latency, from a pad frame's start to its first avatar frame
  out: median and p99 against the paper's ``(k + 2) / 12`` s;
* jitter: how late each 60 Hz frame goes out against its due time (p99),
  and the error of the interval between frames;
* the process's CPU time over the wall time (share of one core);
* live against offline decisions on the same frames (the offline run is
  :func:`footsee.controller.run` on the recording; compared when the live
  run had no gaps).

**The reference for this machine.** A child process runs a plain
``time.sleep(0.004)`` loop for the whole session and records every wake-up
more than 8.3 ms late (a stall of the host: this shared virtual machine is
descheduled now and then, whatever the priority). A deadline miss that
overlaps such a stall is counted apart: it says nothing of the loop. Timings
on a loaded machine are noisy: read the misses with the stalls beside them.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from footsee import controller as C  # noqa: E402
from footsee.pressure import PressureSequence  # noqa: E402

STALL = 1.0 / 120.0  # s: a wake-up this late is a stall (the loop's deadline-miss threshold)


def _recording(seconds: float):
    """The default database and its test sessions back to back, cut to ``seconds`` (at most 4 x 170 s)."""
    from footsee.synth import sessions as S

    db, tests = S.load_default()
    frames = np.concatenate([t.takes[0].pressure.frames for t in tests])
    spec = tests[0].takes[0].pressure.spec
    n = min(len(frames), int(round(seconds * spec.rate)))
    if n < int(round(seconds * spec.rate)):
        print(f"note: the sessions hold {len(frames) / spec.rate:.0f} s; replaying all of it")
    return db, PressureSequence(frames[:n], np.arange(n) / spec.rate, spec)


def _probe(stop, out, realtime: bool) -> None:
    """A plain sleep loop in its own process: every wake-up later than STALL, as (start, end) on the monotonic clock."""
    if realtime:
        from footsee.live.loop import raise_priority

        raise_priority()
    stalls, n = [], 0
    while not stop.is_set():
        t = time.monotonic()
        time.sleep(0.004)
        late = time.monotonic() - t - 0.004
        n += 1
        if late > STALL:
            stalls.append((t, t + 0.004 + late))
    out.put((n, stalls))


def _serve(recording: PressureSequence, speed: float, faults: str | None, tmp: Path):
    from footsee.io.padfile import save_pad_recording

    path = save_pad_recording(recording, tmp / "session.npz")
    cmd = [sys.executable, "-m", "footsee.cli", "serve-pad", str(path), "--port", "0", "--speed", str(speed),
           "--wait", "300"] + (["--faults", faults] if faults else [])
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    m = re.search(r" on (127\.0\.0\.1):(\d+);", proc.stdout.readline())
    if not m:
        proc.kill()
        raise SystemExit("bench_live: the pad server did not start")
    return proc, f"tcp://127.0.0.1:{m.group(2)}"


def _fmt(d: dict) -> str:
    if d["median"] is None:
        return "n/a"
    return f"median {d['median']:.2f}, p99 {d['p99']:.2f}, max {d['max']:.2f}"


def _misses_in_stalls(summary: dict, stalls) -> int:
    """Deadline misses whose late interval overlaps a stall of the probe."""
    t0 = summary["t_start"]
    n = 0
    for at, late_ms in summary["output"]["misses"]:
        a, b = t0 + at - late_ms / 1e3, t0 + at
        if any(s < b and e > a for s, e in stalls):
            n += 1
    return n


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=60.0, help="session length (default 60; 600 for 10 min)")
    ap.add_argument("--speed", type=float, default=1.0, help="replay speed, x real time (default 1)")
    ap.add_argument("--faults", default=None, help="faults injected by the pad server (implies --tcp)")
    ap.add_argument("--tcp", action="store_true", help="stream from footsee serve-pad over 127.0.0.1")
    ap.add_argument("--realtime", action="store_true", help="run the loop (and the probe) at real-time priority")
    ap.add_argument("--no-offline", action="store_true", help="skip the offline comparison")
    args = ap.parse_args(argv)
    from footsee.live.loop import raise_priority, run_live
    from footsee.live.sinks import BvhSink, TableSink
    from footsee.live.sources import ReplaySource, open_source
    from footsee.pipeline import model_from_database

    db, rec = _recording(args.seconds)
    model = model_from_database(db)
    tmp = Path(tempfile.mkdtemp(prefix="bench-live-"))
    tcp = args.tcp or bool(args.faults)
    server = None
    if tcp:
        server, url = _serve(rec, args.speed, args.faults, tmp)
        opener = lambda: open_source(url)  # noqa: E731 - opened once the controller is ready
    else:
        opener = lambda: ReplaySource(rec, speed=args.speed, name="replay:default-sessions")  # noqa: E731
    prio = raise_priority() if args.realtime else "unchanged"
    stop, q = mp.Event(), mp.Queue()
    probe = mp.Process(target=_probe, args=(stop, q, args.realtime), daemon=True)
    probe.start()
    sinks = (BvhSink(tmp / "avatar.bvh"), TableSink(tmp / "decisions.csv"))
    received: list = []
    try:
        res = run_live(db, model, _Wrapped.make(opener, received), sinks=sinks)
    finally:
        stop.set()
        n_wake, stalls = q.get(timeout=30)
        probe.join(5)
        if server is not None:
            server.wait(30)
    s = res.summary
    o, lat, pad = s["output"], s["latency"], s["pad"]
    print(f"FootSee live: {len(rec)} pad frames "
          f"({len(rec) / rec.spec.rate:.0f} s at {rec.spec.rate:g} Hz x {args.speed:g}), "
          f"{'tcp (footsee serve-pad)' if tcp else 'in-process replay'}{', faults ' + args.faults if args.faults else ''}; "
          f"priority {prio}; {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}")
    print(f"  wall {s['wall_s']:.1f} s, ended by the {s['ended']}; output {o['frames']} frames at {o['rate_hz']} Hz")
    in_stalls = _misses_in_stalls(s, stalls)
    print(f"  deadline misses (> {o['miss_after_ms']:.1f} ms late): {o['deadline_misses']} "
          f"({in_stalls} during a host stall, {o['deadline_misses'] - in_stalls} outside)")
    print(f"  host stalls (the probe's 4 ms sleeps woken > {STALL * 1e3:.1f} ms late): {len(stalls)} of {n_wake}, "
          f"max {max((e - b - 0.004 for b, e in stalls), default=0) * 1e3:.1f} ms")
    print(f"  end-to-end latency ms: {_fmt(lat['end_to_end_ms'])}; ideal (k + 2)/12 = {lat['ideal_s'] * 1e3:.1f}, "
          f"goal p99 <= {lat['goal_s'] * 1e3:.1f}; over the ideal: {_fmt(lat['over_ideal_ms'])}")
    print(f"  jitter ms: lateness {_fmt(o['lateness_ms'])}; interval error {_fmt(o['interval_error_ms'])}")
    print(f"  controller step ms: {_fmt(s['controller_step_ms'])}; arrival delay ms: {_fmt(pad['arrival_delay_ms'])}")
    print(f"  CPU: {s['cpu']['process_s']:.1f} s = {100 * s['cpu']['share_of_one_core']:.1f} % of one core "
          f"(the process: loop, reader, outputs{', decoding' if tcp else ', replay'})")
    print(f"  pad: {pad['received']} received, {pad['missing']} missing, {pad['late']} late, gaps {pad['gaps']}, "
          f"{pad['queue_dropped']} dropped by the queue, source errors {pad['source'].get('errors')}")
    print(f"  outputs: {s['outputs']}")
    if args.no_offline:
        return
    if pad["gaps"] or len(received) != len(rec):
        print("  live against offline: not compared (the live run had gaps; the offline run would have none)")
        return
    off = C.run(db, model, rec)
    key = lambda ds: [(d.event.frame, d.event.decided_at, d.event.kind, d.event.label,  # noqa: E731
                       d.event.take_id, d.event.take_frame, d.action) for d in ds]
    equal = key(res.decisions) == key(off.decisions)
    print(f"  live against offline on the same frames: {len(res.decisions)} and {len(off.decisions)} decisions, "
          f"{'identical' if equal else 'DIFFERENT'}")


class _Wrapped:
    """A source opener whose source also keeps each frame it yields (for the offline comparison)."""

    @staticmethod
    def make(opener, received: list):
        def open_():
            src = opener()
            cls = type(src)

            class Keeping(cls):  # the same source, its frames kept as they pass
                def __iter__(self):
                    for pf in super().__iter__():
                        received.append(pf)
                        yield pf

            src.__class__ = Keeping
            return src

        return open_


if __name__ == "__main__":
    main()
