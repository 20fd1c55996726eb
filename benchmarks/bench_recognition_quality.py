"""Recognition quality of the onset-search extensions: alignment tolerance and deferred commitment (§5, §7).

The paper's recognizer commits to an action from the window at the trigger
frame (``l = 6`` back, ``k = 10`` ahead: 0.83 s of look-ahead). The footwork
that tells classes apart often comes later (a kick's leg lift 1-1.5 s after
the first weight shift). Two extensions of :class:`footsee.recognition.RecognitionParams`
are measured here against the paper's recognizer (``RecognitionParams.paper()``) on the
workbench's features:

* ``onset_shifts``: the user's window is compared with each action's windows
  at ``onset + delta`` (alignment tolerance);
* ``commit_ratio`` / ``max_defer``: a weak match (runner-up of another label
  within ``commit_ratio`` of the best) waits up to ``max_defer`` frames.

Data (built from nothing, deterministic): the default database
(:func:`footsee.synth.sessions.default_database`, the database subject), the
four test sessions of the test subject (cross subject) and the first two of the
database subject's sessions (same subject, the paper's protocol:
:func:`footsee.synth.sessions.same_performer_session`); features once, then for each feature
normalization (``none``, ``quiet``) and setting a model and
:func:`footsee.pipeline.evaluate_sessions`. Printed per row: the recognition
rate (the paper's count), false alarms, the error kinds (``ub`` upper-body
variation, ``ks`` small kick vs small step, ``wt`` missed slow weight
transfer, ``ot`` other) and the mean decision delay (first decision frame
minus the labelled onset, seconds; the output latency is fixed regardless).

With ``--real``, also the HDM05 protocols (:func:`footsee.protocols.same_subject`,
:func:`footsee.protocols.cross_subject`; shared data needed) for the paper's
setting and the chosen defaults, rates per kind.

The first row is the paper's whole system (``FeatureParams.paper()``, raw
features, ``RecognitionParams.paper()``: :func:`experiments.recognition_ablation.paper_setting`),
the figure ``make figures`` and the ablation table report.

Run: ``python benchmarks/bench_recognition_quality.py [--real] [--matchers hat,dtw,frame]``
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402

from footsee.normalization import NormalizationParams  # noqa: E402
from footsee.pipeline import evaluate_sessions, model_from_database, take_features  # noqa: E402
from footsee.recognition import RecognitionParams  # noqa: E402

#: the paper's recognizer (the preset): one onset window, immediate commitment
PAPER = RecognitionParams.paper()
SHIFTS = (-2, 4)


def settings() -> dict[str, RecognitionParams]:
    """The rows of the table: paper, shifts only, deferral grid (with shifts), the defaults."""
    out = {"paper": PAPER, f"shifts {SHIFTS}": PAPER.with_(onset_shifts=SHIFTS)}
    for ratio in (1.2, 1.5):
        for defer in (4, 8, 12):
            out[f"defer r={ratio} m={defer}"] = PAPER.with_(onset_shifts=SHIFTS, commit_ratio=ratio,
                                                         max_defer=defer)
    for ratio in (1.2, 1.5):
        out[f"defer r={ratio} m=16"] = PAPER.with_(onset_shifts=SHIFTS, commit_ratio=ratio, max_defer=16)
    for ratio in (1.2, 1.5):
        out[f"defer r={ratio} m=12 no shifts"] = PAPER.with_(commit_ratio=ratio, max_defer=12)
    out["always wait 12"] = PAPER.with_(onset_shifts=SHIFTS, commit_ratio=float("inf"), max_defer=12)
    out["defaults"] = RecognitionParams()
    return out


def build_data(n_same: int = 2):
    from footsee.synth.sessions import default_database, default_session, same_performer_session

    db = default_database()
    cross = [default_session(n) for n in range(1, 5)]
    same = [same_performer_session(n) for n in range(1, n_same + 1)]
    feats = {"db": [take_features(t) for t in db.takes],
             "cross": [[take_features(t) for t in s.takes] for s in cross],
             "same": [[take_features(t) for t in s.takes] for s in same]}
    return db, {"cross": cross, "same": same}, feats


def _delay(ev, rate: float = 12.0) -> float:
    d = [(o.decision_frame - o.pad_start) / rate for o in ev.outcomes if o.decision_frame is not None]
    return float(np.mean(d)) if d else float("nan")


def _errs(ev) -> str:
    e = ev.errors()
    return "/".join(str(e[k]) for k in ("upper-body variation", "small kick vs small step",
                                        "missed slow weight transfer", "other"))


def evaluate_paper_system(db, sessions) -> dict:
    """The paper's whole system (its features, raw, its recognizer) on the bench's sessions."""
    from experiments.recognition_ablation import paper_setting

    s = paper_setting()
    feats = {"db": [take_features(t, s.features) for t in db.takes]}
    feats.update({g: [[take_features(t, s.features) for t in x.takes] for x in ss] for g, ss in sessions.items()})
    return evaluate_setting(db, sessions, feats, s.recognition, s.normalization.mode)


def evaluate_setting(db, sessions, feats, rp: RecognitionParams, mode: str) -> dict:
    model = model_from_database(db, rp, features=feats["db"], normalization=NormalizationParams(mode=mode))
    out = {}
    for group in ("cross", "same"):
        ev = evaluate_sessions(model, sessions[group], features=feats[group])
        out[group] = {"rate": ev.rate, "n": ev.n, "fa": ev.false_alarms, "errors": _errs(ev), "delay": _delay(ev)}
    return out


def print_row(name: str, mode: str, matcher: str, r: dict, seconds: float) -> None:
    c, s = r["cross"], r["same"]
    print(f"{name:28s} {mode:5s} {matcher:5s} | {c['rate']:.2f} {c['fa']:4d} {c['errors']:>12s} {c['delay']:5.2f} "
          f"| {s['rate']:.2f} {s['fa']:4d} {s['errors']:>12s} {s['delay']:5.2f} | {seconds:5.1f}", flush=True)


def header(n_cross: int = 100, n_same: int = 50) -> None:
    print(f"{'setting':28s} {'norm':5s} {'match':5s} | {f'cross subject (n={n_cross})':31s} | "
          f"{f'same subject (n={n_same})':31s} | sec")
    print(f"{'':28s} {'':5s} {'':5s} | rate   fa  ub/ks/wt/ot delay | rate   fa  ub/ks/wt/ot delay |")


def synthetic(matchers: list[str], modes: list[str], n_same: int = 2) -> dict:
    t0 = time.perf_counter()
    db, sessions, feats = build_data(n_same)
    print(f"default data built in {time.perf_counter() - t0:.1f} s "
          f"(rates: first decision in [onset - l, end) right; fa: false alarms; delay: decision - onset, s)")
    header(sum(len(t.actions) for s in sessions["cross"] for t in s.takes),
           sum(len(t.actions) for s in sessions["same"] for t in s.takes))
    results = {}
    t = time.perf_counter()
    results[("paper system", "none", "hat")] = r = evaluate_paper_system(db, sessions)
    print_row("paper system (own features)", "none", "hat", r, time.perf_counter() - t)
    for mode in modes:
        for name, rp in settings().items():
            t = time.perf_counter()
            r = evaluate_setting(db, sessions, feats, rp, mode)
            results[(name, mode, "hat")] = r
            print_row(name, mode, "hat", r, time.perf_counter() - t)
        for matcher in matchers:
            if matcher == "hat":
                continue
            for name in ("paper", "defaults"):
                rp = settings()[name].with_(matcher=matcher)
                t = time.perf_counter()
                r = evaluate_setting(db, sessions, feats, rp, mode)
                results[(name, mode, matcher)] = r
                print_row(name, mode, matcher, r, time.perf_counter() - t)
    return results


def real(matchers: list[str], workers: int = 2) -> None:
    from footsee.labels import KINDS
    from footsee.paths import shared_path
    from footsee.protocols import cross_subject, prepare, same_subject
    from footsee.synth.mocap_labels import load_label_rules
    from footsee.synth.real_sessions import load_real_takes

    folder = shared_path("mocap", "hdm05")
    if not folder.is_dir():
        print(f"no HDM05 folder at {folder}: skipping the real-motion protocols")
        return
    t0 = time.perf_counter()
    takes = load_real_takes(folder, load_label_rules(), mirror=True)
    sessions = prepare(takes, seed=0, workers=workers)
    print(f"\nHDM05: {len(sessions)} sessions prepared in {time.perf_counter() - t0:.1f} s")
    print(f"{'protocol':14s} {'setting':10s} {'match':5s} {'norm':5s} rate    n   fa  "
          + " ".join(f"{k:>12s}" for k in KINDS) + "   delay    sec")
    for protocol, fn in (("same-subject", same_subject), ("cross-subject", cross_subject)):
        for matcher in matchers:
            for transform in ("none", "quiet"):
                for name, rp in (("paper", PAPER), ("defaults", RecognitionParams())):
                    t = time.perf_counter()
                    res = fn(sessions, matcher, transform, rparams=rp)
                    ev = res.evaluation
                    bk = ev.by_kind()
                    kinds = " ".join(f"{bk.loc[k, 'rate']:12.2f}" if k in bk.index else f"{'-':>12s}" for k in KINDS)
                    print(f"{protocol:14s} {name:10s} {matcher:5s} {transform:5s} {ev.rate:.3f} {ev.n:4d} "
                          f"{ev.false_alarms:4d}  {kinds}   {_delay(ev):5.2f} {time.perf_counter() - t:6.1f}",
                          flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--matchers", default="hat,dtw,frame", help="matchers for the paper/defaults rows")
    ap.add_argument("--modes", default="none,quiet", help="feature normalizations")
    ap.add_argument("--real", action="store_true", help="also run the HDM05 protocols (shared data, minutes)")
    ap.add_argument("--real-only", action="store_true", help="only the HDM05 protocols")
    ap.add_argument("--real-matchers", default="hat", help="matchers for the HDM05 protocols")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--same-sessions", type=int, default=2, choices=(1, 2, 3, 4),
                    help="same-subject sessions (default 2; more for smaller sampling error)")
    args = ap.parse_args(argv)
    print("defaults:", {k: v for k, v in RecognitionParams().to_dict().items()
                        if k in ("onset_shifts", "commit_ratio", "max_defer")})
    if not args.real_only:
        synthetic(args.matchers.split(","), args.modes.split(","), args.same_sessions)
    if args.real or args.real_only:
        real(args.real_matchers.split(","), args.workers)
    return 0


if __name__ == "__main__":
    sys.exit(main())
