"""Sensor faults injected into the default test sessions: what the online controller makes of them.

Run as ``python benchmarks/bench_faults.py [--sessions 4] [--fraction 0.05] [--case TEXT] [--first-controller]``.

The four default test sessions (another performer, 100 actions) are run
through :func:`footsee.controller.run` clean and with faults
(:mod:`footsee.synth.sensor_faults`): ``--fraction`` of the frames spoiled by
each kind in turn (all zero, saturated, missing, NaN, wrong shape, wrong
type), stuck sensels over the same fraction, three floods of 2 s and of
5 s (zero or saturated; 5 s = 60 pad frames) per session, and a 10 s hole in
the timestamps (120 frames that never arrive; the others timestamped).
Printed per case:

* **rate** -- recognition as §7 counts it (:func:`footsee.evaluation.evaluate`)
  on the recognizer's decisions, and on the decisions the avatar followed
  (``followed``: without the starts and switches the controller did not
  follow because they came from a fault, ``ControllerParams.fault_guard``);
* **starts** -- actions the avatar started (followed starts and switches);
  ``in faults``: those decided about a frame that was a fault (or in the hole);
* **false alarms**, **fastest root** (m/s, frame to frame at 60 Hz), **gaps** logged.

Goals (issue 16): actions started with 5 % zero / saturated frames <= clean + 3;
2-5 s floods start none; recognition with 5 % of each fault kind within 0.03
of clean; the fastest root under any fault <= 3 m/s. ``--first-controller``
adds the first controller's rows (``tests/reference/controller_v0.py``: bad
frames repeated, no dead-pad or flood rules, no speed limit) for comparison.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from footsee import controller as C  # noqa: E402
from footsee.evaluation import evaluate  # noqa: E402
from footsee.synth import sensor_faults as SF  # noqa: E402


def _floods(frames, kind: str, seconds: float, k: int):
    """Three floods of ``seconds`` at a quarter, half and three quarters of the session (shifted per session)."""
    out = list(frames)
    hit = []
    n = len(frames)
    for a in (n // 4, n // 2, 3 * n // 4):
        g, idx = SF.flood(frames, a + 7 * k, seconds, kind)
        for i in idx:
            out[i] = g[i]
        hit.extend(idx.tolist())
    return out, np.array(hit, dtype=int)


def _hole(frames, seconds: float, k: int, rate: float = 12.0):
    """A hole of ``seconds`` in the middle of the session: its frames never arrive, the others carry timestamps."""
    n = len(frames)
    a = n // 2 + 7 * k
    gone = np.arange(a, min(a + int(round(seconds * rate)), n))
    keep = np.setdiff1d(np.arange(n), gone)
    return [frames[i] for i in keep], gone, keep / rate


def _no_times(make):
    return lambda f, k: (*make(f, k), None)


def cases(fraction: float):
    """(name, make(frames, k) -> (frames, spoiled indices, timestamps or None)) for every case."""
    out = [("clean", _no_times(lambda f, k: (list(f), np.zeros(0, dtype=int))))]
    for kind in SF.KINDS:
        out.append((f"{100 * fraction:g} % {kind}",
                    _no_times(lambda f, k, kind=kind: SF.spoil(f, kind, fraction, seed=k))))
    out.append((f"{100 * fraction:g} % stuck", _no_times(lambda f, k: SF.stick(f, fraction, seed=k))))
    for sec in (2.0, 5.0):
        for kind in ("zero", "saturated"):
            out.append((f"3 floods {kind} {sec:g} s",
                        _no_times(lambda f, k, kind=kind, sec=sec: _floods(f, kind, sec, k))))
    out.append(("10 s timestamp hole", lambda f, k: _hole(f, 10.0, k)))
    return out


def _fastest(run) -> float:
    m = run.motion(include_preroll=True)
    return float(np.max(np.linalg.norm(np.diff(m.root_positions, axis=0), axis=1)) * m.rate)


def measure(db, model, sessions, make, controller=C, params=None) -> dict:
    evs, followed, starts, in_faults, fastest, gaps = [], [], 0, 0, 0.0, 0
    for k, take in enumerate(sessions):
        frames, spoiled, times = make(take.pressure.frames, k)
        if times is None:
            run = controller.run(db, model, frames, params)
        elif controller is C:
            run = controller.run(db, model, frames, params, timestamps=times)
        else:  # the first controller has no timestamps: the hole's frames as missing ones
            slots = [None] * len(take.pressure.frames)
            for fr, t in zip(frames, times):
                slots[int(round(t * take.pressure.spec.rate))] = fr
            run = controller.run(db, model, slots, params)
        bad = set(spoiled.tolist())
        evs.append((take.name, [d.event for d in run.decisions], take.segments))
        followed.append((take.name, [d.event for d in run.decisions if d.action != "suppressed"], take.segments))
        st = [d for d in run.decisions if d.action in ("transition", "rule")]
        starts += len(st)
        in_faults += sum(1 for d in st if d.event.frame in bad)
        fastest = max(fastest, _fastest(run))
        gaps += len(run.gaps)
    ev = evaluate(evs, params=model.params)
    ev_f = evaluate(followed, params=model.params)
    return {"rate": ev.rate, "followed": ev_f.rate, "starts": starts, "in_faults": in_faults,
            "false_alarms": ev.false_alarms, "fastest": fastest, "gaps": gaps}


def _row(name, r, base=None):
    d = "" if base is None else f" ({r['rate'] - base['rate']:+.2f})"
    ds = "" if base is None else f" ({r['starts'] - base['starts']:+d})"
    return (f"  {name:26s} rate {r['rate']:.2f}{d:8s} followed {r['followed']:.2f}   starts {r['starts']:4d}{ds:7s} "
            f"in faults {r['in_faults']:3d}   false alarms {r['false_alarms']:2d}   fastest root {r['fastest']:5.2f} m/s   "
            f"gaps {r['gaps']:5d}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sessions", type=int, default=4, help="default test sessions to use (1..4)")
    ap.add_argument("--fraction", type=float, default=0.05, help="fraction of spoiled frames (default 0.05)")
    ap.add_argument("--case", action="append", default=None, metavar="TEXT",
                    help="only the cases whose name contains TEXT (repeatable; the clean baseline always runs)")
    ap.add_argument("--first-controller", action="store_true", help="also run the first controller (slower)")
    args = ap.parse_args(argv)

    from footsee.pipeline import model_from_database
    from footsee.synth import sessions as S

    db, tests = S.load_default()
    model = model_from_database(db)
    sessions = [t.takes[0] for t in tests[:args.sessions]]
    n_actions = sum(len(t.actions) for t in sessions)
    print(f"faults in {len(sessions)} default test sessions ({n_actions} actions, "
          f"{sum(len(t.pressure) for t in sessions) / 12 / 60:.1f} min)")
    controllers = [("controller", C)]
    if args.first_controller:
        sys.path.insert(0, str(ROOT / "tests"))
        from reference import controller_v0

        controllers.append(("first controller", controller_v0))
    for label, ctl in controllers:
        print(f"\n{label}")
        base = None
        for name, make in cases(args.fraction):
            if args.case and name != "clean" and not any(c in name for c in args.case):
                continue
            t0 = time.perf_counter()
            r = measure(db, model, sessions, make, ctl)
            print(_row(name, r, base) + f"   [{time.perf_counter() - t0:.0f} s]", flush=True)
            base = base or r
    print("\ngoals (issue 16): starts with 5 % zero / saturated <= clean + 3; floods start none (in faults 0); "
          "rate with 5 % of each kind within 0.03 of clean; fastest root <= 3 m/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
