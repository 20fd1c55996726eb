"""Decision cost per pad frame of the learned label stage, against the paper's recognizer, and its build time.

Builds the default database's recognition model and a labeller (the default
setting, ``--virtual`` virtual performers; the first run builds them, later
runs find them cached), then feeds one default-benchmark session frame by
frame through the paper's recognizer and through the learned stage and prints
the per-frame cost (median, p99, max) of each, the cost of one committed
window's decision (a classification and the search for the nearest window of
its label), and the learned stage's extra cost on the frames where it
classifies a window. Timings on a shared machine
are noisy: compare the ratio of the two, taken in the same run.

Run: python benchmarks/bench_learned.py [--virtual 8] [--session 1]
"""

from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np

from footsee import recognition as rec
from footsee.learned import stage
from footsee.learned.pipeline import DEFAULT_LEARNED, learned_model
from footsee.pipeline import take_features
from footsee.synth.sessions import load_default


def _per_frame(step, state, X):
    out = np.empty(len(X))
    for n, x in enumerate(X):
        t = time.perf_counter()
        state, _ = step(state, x)
        out[n] = time.perf_counter() - t
    return out * 1e3


def _per_window(lab, model, X, n: int = 300):
    """The cost of one decision: classify a padded growing window and search the segment windows of its label."""
    spec, rows = lab.spec, next(iter(lab.rows_of.values()))
    rng = np.random.default_rng(0)
    out = np.empty(n)
    for j in range(n):
        m = int(rng.integers(0, spec.max_defer + 1))
        a = int(rng.integers(0, len(X) - spec.max_length))
        w = np.concatenate([X[a:a + spec.length(m)], np.repeat(X[a + spec.length(m) - 1][None],
                                                               spec.max_length - spec.length(m), axis=0)])
        win = X[a:a + spec.look_back + spec.look_ahead + 1]
        t = time.perf_counter()
        lab.proba(w, m)
        model.recognition.position_matcher.distances(win)[rows].argmin()
        out[j] = time.perf_counter() - t
    return out * 1e3


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--virtual", type=int, default=8)
    ap.add_argument("--session", type=int, default=1)
    ap.add_argument("--fresh", action="store_true", help="build the labeller without the on-disk cache")
    args = ap.parse_args(argv)
    db, sessions = load_default()
    t = time.perf_counter()
    model, lab = learned_model(db, n_virtual=args.virtual, cache=not args.fresh, workers=2)
    t_build = time.perf_counter() - t
    take = sessions[args.session - 1].takes[0]
    X = model.vectors(take_features(take, model.features))
    hat = _per_frame(rec.step, rec.initial_state(model.recognition), X)
    learned = _per_frame(stage.step, stage.initial_state(lab), X)
    print(f"labeller: {DEFAULT_LEARNED.classifier}/{DEFAULT_LEARNED.summary}, {lab.n_samples} training windows, "
          f"{args.virtual} virtual performers; model + labeller {t_build:.1f} s"
          f"{' (fresh)' if args.fresh else ' (cached where built before)'}")
    for name, v in (("paper's recognizer", hat), ("learned stage", learned)):
        print(f"{name:20s} per pad frame: median {np.median(v):.3f} ms, p99 {np.percentile(v, 99):.3f} ms, "
              f"max {v.max():.3f} ms ({len(v)} frames)")
    per_window = _per_window(lab, model, X)
    print(f"per committed window (one classification + the nearest window of its label): median "
          f"{np.median(per_window):.3f} ms, p99 {np.percentile(per_window, 99):.3f} ms ({len(per_window)} windows)")
    extra = learned - hat
    print(f"learned / paper median ratio {np.median(learned) / np.median(hat):.2f}, p99 ratio "
          f"{np.percentile(learned, 99) / np.percentile(hat, 99):.2f}; frames where the stage costs > 0.1 ms more: "
          f"{np.mean(extra > 0.1) * 100:.1f} %")


if __name__ == "__main__":
    main()
