"""Online controller cost per pad frame against the first controller, and the avatar's drift and footskate.

Run as ``python benchmarks/bench_controller.py [--test-subject N] [--seconds S] [--fresh] [--no-reference]``.

* **Cost**: the session is fed one pad frame at a time to
  :func:`footsee.controller.step` and, frame by frame in the same loop, to the
  first controller kept as the reference (``tests/reference/controller_v0.py``),
  so both meet the same machine load. The CPU time of each call
  (``time.process_time``: other processes on the machine count less than in
  wall time) is recorded (faults + features + recognizer + editing + output),
  and the time spent inside :func:`footsee.features.step` apart, so the
  controller's own part is printed with and without the feature stage.
  Printed: median, 99th percentile and maximum per pad frame, the ratio of
  the two controllers, and the share of one CPU core at the pad's 12 Hz. The
  paper reports about 10 % of a 2003 dual 1.78 GHz machine (§7). The
  recognizer alone is timed on the same frames.
* **Drift**: distance between the user's ankle from pressure
  (:attr:`FrameFeatures.ankle` + the controller's calibrated pad offset) and
  the avatar's ankle, per pad frame with the foot in full contact, with the
  pressure-driven IK on and off (``ControllerParams.ik``).
* **Footskate**: sliding of the avatar's planted feet (mm per contact interval,
  :func:`footsee.editing.contact.footskate_per_contact` on contacts detected in
  the avatar's own motion), with foot-contact keeping on and off
  (``ControllerParams.contacts``; IK off in both so the comparison isolates
  §6.2), and with everything on.

Data: the default database of :mod:`footsee.synth.sessions` (cached under
``data/default``; ``--fresh`` builds it in memory) and, as in the paper's
evaluation (§7: the same performer as the database), a session of the
database's subject with every class once in random order (``--seconds`` long,
default 120 s); ``--test-subject N`` uses test session ``N`` instead (another
body, tempo and style). The model is :func:`footsee.pipeline.model_from_database`
(the project's features and per-user normalization).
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
from footsee import features as F  # noqa: E402
from footsee import recognition as R  # noqa: E402
from footsee.editing.contact import detect_contacts, footskate_per_contact  # noqa: E402


def _data(test_subject: int | None, seconds: float, fresh: bool):
    from footsee.labels import procedural_classes
    from footsee.synth import sessions as S
    from footsee.synth.subject import DATABASE_SUBJECT

    if fresh:
        db = S.default_database()
        tests = None
    else:
        db, tests = S.load_default()
    if test_subject is not None:
        sess = tests[test_subject - 1] if tests is not None else S.default_session(test_subject)
        return db, sess
    rng = np.random.default_rng(2003)
    classes = procedural_classes()
    labels = [classes[i] for i in rng.permutation(len(classes))]
    n = max(1, int(round(len(labels) * min(1.0, seconds / 165.0))))
    return db, S.build_session("same-performer", DATABASE_SUBJECT, labels[:n], seconds, 4242)


def _pct(x, q):
    return float(np.percentile(np.asarray(x), q))


class _FeatureTimer:
    """Wraps ``footsee.features.step`` to add up the CPU time spent in it (both controllers call it)."""

    def __init__(self) -> None:
        self.spent = 0.0
        self._step = F.step

    def __enter__(self):
        def timed(state, frame):
            t0 = time.process_time()
            out = self._step(state, frame)
            self.spent += time.process_time() - t0
            return out

        F.step = timed
        return self

    def __exit__(self, *exc):
        F.step = self._step


def _reference():
    sys.path.insert(0, str(ROOT / "tests"))
    from reference import controller_v0

    return controller_v0


def stream_costs(db, model, frames, ref=None):
    """Per pad frame: CPU time of the new (and the reference) controller's step, and of its feature stage."""
    state = C.initial_state(db, model)
    rstate = ref.initial_state(db, model) if ref is not None else None
    cost = {"new": [], "new_features": [], "ref": [], "ref_features": []}
    rec = C.Recorder()
    with _FeatureTimer() as ft:
        for fr in frames:
            ft.spent = 0.0
            t0 = time.process_time()
            state, out = C.step(state, fr)
            cost["new"].append(time.process_time() - t0)
            cost["new_features"].append(ft.spent)
            rec.add(out)
            if ref is not None:
                ft.spent = 0.0
                t0 = time.process_time()
                rstate, _ = ref.step(rstate, fr)
                cost["ref"].append(time.process_time() - t0)
                cost["ref_features"].append(ft.spent)
    state, out = C.finish(state)
    rec.add(out)
    return C.run_from_state(state, rec), {k: np.array(v) for k, v in cost.items() if v}


def _recognizer_costs(db, model, frames):
    from footsee.normalization import normalize

    fs = F.initial_state(db.spec, model.features)
    feats = []
    for fr in frames:
        fs, ff = F.step(fs, fr)
        feats.append(ff.vector)
    rs = R.initial_state(model.recognition)
    tr = []
    for x in normalize(np.stack(feats), model.normalization):
        t0 = time.process_time()
        rs, _ = R.step(rs, x)
        tr.append(time.process_time() - t0)
    return np.array(tr)


def _line(name, x):
    return (f"  {name:34s} median {np.median(x) * 1e3:6.3f} ms   p99 {_pct(x, 99) * 1e3:6.3f} ms   "
            f"max {x.max() * 1e3:7.2f} ms   mean {x.mean() * 1e3:6.3f} ms")


def print_costs(cost, n_frames):
    print(f"\ncost per pad frame, CPU time ({n_frames} frames; both controllers in the same loop)")
    new, new_own = cost["new"], cost["new"] - cost["new_features"]
    print(_line("controller (all stages)", new))
    print(_line("controller without features.step", new_own))
    print(_line("  features.step inside it", cost["new_features"]))
    if "ref" in cost:
        ref, ref_own = cost["ref"], cost["ref"] - cost["ref_features"]
        print(_line("first controller (reference)", ref))
        print(_line("first controller without features", ref_own))
        for what, a, b in (("all stages", ref, new), ("without features", ref_own, new_own)):
            print(f"  speed-up, {what:17s} median x{np.median(a) / np.median(b):5.2f}   "
                  f"p99 x{_pct(a, 99) / _pct(b, 99):5.2f}   mean x{a.mean() / b.mean():5.2f}")
    print(f"  CPU share of one core at 12 Hz: median {100 * np.median(new) * 12:.1f} %, "
          f"mean {100 * new.mean() * 12:.1f} %, 99th pct {100 * _pct(new, 99) * 12:.1f} %")
    print("  goal (issue 15): <= 0.5 ms median, <= 2 ms p99 per pad frame with the compiled features; "
          "paper (Yin & Pai 2003, §7): about 10 % of a 2003 dual 1.78 GHz machine")


def _drift_mm(run, fs):
    d = run.ankle_drift(fs)
    return d[np.isfinite(d)] * 1000.0


def _footskate(run):
    m = run.motion()
    c = detect_contacts(m)
    _, mm = footskate_per_contact(m, c)
    return mm


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--test-subject", type=int, default=None, metavar="N",
                    help="use test session N (1..4, another performer) instead of a same-performer session")
    ap.add_argument("--seconds", type=float, default=120.0, help="session length in seconds (default 120)")
    ap.add_argument("--fresh", action="store_true", help="build the default data in memory (no cache)")
    ap.add_argument("--no-reference", action="store_true", help="do not time the first controller beside it")
    ap.add_argument("--cost-only", action="store_true", help="skip the drift and footskate measurements")
    args = ap.parse_args(argv)

    t0 = time.perf_counter()
    from footsee.pipeline import model_from_database

    db, sess = _data(args.test_subject, args.seconds, args.fresh)
    take = sess.takes[0]
    frames = list(take.pressure.frames[: int(round(args.seconds * take.pressure.spec.rate))])
    model = model_from_database(db)
    print(f"data: database {db.name!r} ({len(db)} takes, {db.duration:.0f} s, {len(db.index())} actions), "
          f"session {sess.name!r} ({len(frames)} pad frames = {len(frames) / 12:.0f} s); "
          f"setup {time.perf_counter() - t0:.1f} s")

    run, cost = stream_costs(db, model, frames, None if args.no_reference else _reference())
    print_costs(cost, len(frames))
    tr = _recognizer_costs(db, model, frames)
    print(_line("recognizer alone (same frames)", tr))
    n_dec = sum(1 for d in run.decisions if d.event.kind in ("start", "switch"))
    print(f"  session: {n_dec} actions started, {len(run.transitions)} transitions, "
          f"{len(run.step_fixes)} step landings corrected, {len(run.gaps)} gaps")
    if args.cost_only:
        return 0

    fs = F.extract_features(np.stack(frames), db.spec)
    runs = {"IK on": run, "IK steps only": C.run(db, model, frames, C.ControllerParams(recentre=False)),
            "IK off": C.run(db, model, frames, C.ControllerParams(ik=False))}
    print("\navatar-vs-user ankle drift (mm, pad frames with the foot in full contact)")
    for name, r in runs.items():
        v = _drift_mm(r, fs)
        print(f"  {name:13s} median {np.median(v):6.1f}  mean {v.mean():6.1f}  95th pct {_pct(v, 95):6.1f}  "
              f"max {v.max():6.1f}   ({v.size} foot-frames)")

    print("\nfootskate of the avatar's planted feet (mm per contact interval)")
    cases = {"contacts on, IK off": runs["IK off"],
             "contacts off, IK off": C.run(db, model, frames, C.ControllerParams(ik=False, contacts=False)),
             "contacts on, IK steps only": runs["IK steps only"],
             "contacts on, IK on": run}
    for name, r in cases.items():
        mm = _footskate(r)
        print(f"  {name:26s} mean {mm.mean():6.1f}  median {np.median(mm):6.1f}  max {mm.max():6.1f}  "
              f"({mm.size} contacts)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
