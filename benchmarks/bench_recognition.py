"""Per-frame recognition time for a database of 50 actions, per matcher (§5, §7: CPU use).

Usage::

    python benchmarks/bench_recognition.py            # timing table
    python benchmarks/bench_recognition.py --quality  # + recognition rates and monitor separability

The data are synthetic pad-feature streams
(:func:`footsee.synth.streams.synthetic_feature_stream`; 10-D, the layout of
``footsee.features``): every procedural class (25) as a smooth curve shared in
part by its type family, two database occurrences each (50 recorded actions,
150 onset templates with the default tempo variants),
quiet standing as Gaussian noise around a mean; test sessions hold new noisy
occurrences at jittered speed (0.85..1.18x), amplitude and shape. Figures are
printed, never asserted.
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

from footsee.evaluation import evaluate  # noqa: E402
from footsee.labels import procedural_classes  # noqa: E402
from footsee.recognition import (  # noqa: E402
    RecognitionParams,
    activity_score,
    build_model,
    feature_window,
    initial_state,
    mahalanobis_sq,
    onset_frame,
    recognize,
    step,
    window_distance,
)
from footsee.synth.streams import synthetic_feature_stream  # noqa: E402


# ---------------------------------------------------------------------------------------
# synthetic feature streams
# ---------------------------------------------------------------------------------------
def _curve(rng, n, d, bumps=2):
    t = np.arange(n) / (n - 1)
    out = np.zeros((n, d))
    for k in range(d):
        for b in range(bumps):
            c = rng.uniform(0.15, 0.3) if b == 0 else rng.uniform(0.35, 0.8)
            out[:, k] += rng.normal() * np.exp(-0.5 * ((t - c) / rng.uniform(0.08, 0.2)) ** 2)
    return out


def make_world(seed=0, d=10, similarity=0.75, noise=(0.05, 0.15)):
    """Class curves (a type family shares ``similarity`` of its curve), quiet mean and noise."""
    rng = np.random.default_rng(seed)
    families, pats = {}, {}
    for lab in procedural_classes():
        ty = lab.split("/")[0]
        if ty not in families:
            n = int(rng.integers(16, 25))
            families[ty] = (n, _curve(rng, n, d))
        n, base = families[ty]
        pats[lab] = similarity * base + (1 - similarity) * _curve(rng, n, d)
    mu = rng.normal(size=d)
    sigma = rng.uniform(*noise, size=d)
    return rng, mu, sigma, pats


def compose(rng, mu, sigma, pats, order, take_id, gap=(15, 40)):
    """A test session or database take: each action at jittered speed, amplitude and shape."""
    return synthetic_feature_stream(rng, mu, sigma, pats, order, take_id, speed=(0.85, 1.18), amplitude=(0.85, 1.15),
                                    gap=gap, perturb=lambda r, p: p + 0.1 * _curve(r, p.shape[0], mu.size, bumps=1))


def scenario(seed=0, n_db=2, n_test=4, **world):
    rng, mu, sigma, pats = make_world(seed, **world)
    labs = list(pats)
    db = [compose(rng, mu, sigma, pats, list(rng.permutation(labs)), f"db{r}") for r in range(n_db)]
    tests = [compose(rng, mu, sigma, pats, list(rng.permutation(labs)), f"s{r}") for r in range(n_test)]
    return db, tests


# ---------------------------------------------------------------------------------------
# timing
# ---------------------------------------------------------------------------------------
def time_matcher(db, stream, matcher: str):
    params = RecognitionParams().with_(matcher=matcher)
    t0 = time.perf_counter()
    model = build_model(db, params)
    build = time.perf_counter() - t0
    state = initial_state(model)
    per = np.empty(len(stream))
    playing = np.zeros(len(stream), bool)
    for n, x in enumerate(stream):
        t = time.perf_counter()
        state, _ = step(state, x)
        per[n] = time.perf_counter() - t
        playing[n] = state.play is not None
    return model, build, per, playing


def timing(seed=0):
    db, tests = scenario(seed, n_test=1)
    stream = tests[0].features
    print(f"database: {len(db)} takes, {sum(t.n_frames for t in db)} pad frames; "
          f"test stream: {len(stream)} pad frames ({len(stream) / 12:.0f} s at 12 Hz)")
    print(f"{'matcher':8s} {'templates':>9s} {'build ms':>9s} {'median us':>10s} {'p99 us':>9s} "
          f"{'max us':>9s} {'idle med':>9s} {'play med':>9s} {'CPU @12Hz':>10s}")
    for name in ("hat", "dtw", "frame"):
        model, build, per, playing = time_matcher(db, stream, name)
        us = per * 1e6
        print(f"{name:8s} {len(model.templates):9d} {build * 1e3:9.1f} {np.median(us):10.0f} "
              f"{np.percentile(us, 99):9.0f} {us.max():9.0f} {np.median(us[~playing]):9.0f} "
              f"{np.median(us[playing]) if playing.any() else float('nan'):9.0f} "
              f"{100 * per.mean() * 12:9.2f}%")


# ---------------------------------------------------------------------------------------
# quality: recognition rates of variants, separability of the monitor's normalizers
# ---------------------------------------------------------------------------------------
def rates(seeds=(0, 1, 2)):
    base = RecognitionParams()
    variants = [
        ("default (hat, l=6, k=10)", base),
        ("matcher dtw", base.with_(matcher="dtw")),
        ("matcher frame", base.with_(matcher="frame")),
        ("cop prefilter", base.with_(cop_prefilter=True)),
        ("l=3", base.with_(look_back=3)),
        ("k=6", base.with_(look_ahead=6)),
        ("k=14", base.with_(look_ahead=14)),
    ]
    scen = [scenario(s) for s in seeds]
    print(f"\nrecognition rate (first decision, type+side+extent) over {len(seeds)} seeds x 4 sessions x 25 actions")
    for name, p in variants:
        sessions, n_re = {}, 0
        for s, (db, tests) in enumerate(scen):
            model = build_model(db, p)
            for t in tests:
                ev = recognize(model, t.features, p)
                n_re += sum(e.kind in ("research", "switch") for e in ev)
                sessions[f"{s}/{t.take_id}"] = (ev, t.segments)
        r = evaluate(sessions, params=p)
        print(f"  {name:26s} rate {r.rate:.3f}  n {r.n}  false alarms {r.false_alarms}  re-searches {n_re}  "
              f"errors {r.errors()}")


def separability(seeds=(0, 1, 2), worlds=({"similarity": 0.6, "noise": (0.03, 0.08)},
                                          {"similarity": 0.85, "noise": (0.1, 0.3)})):
    """Normalized distance of right vs wrong alignments (rate 1) during actions, both normalizers."""
    print("\nmonitor: D/(s_i+s_i') for right vs wrong database actions, frames where either is active")
    for w in worlds:
        vals = {"window": ([], []), "frame": ([], [])}
        for seed in seeds:
            db, tests = scenario(seed, **w)
            m = build_model(db)
            wts, thr = m.weights, m.threshold
            for t in tests:
                act = activity_score(t.features, m.quiet)
                base = mahalanobis_sq(t.features, m.quiet.mean, m.variance)
                for s in t.segments:
                    if s.is_quiet:
                        continue
                    on = onset_frame(act, s.pad_start, s.pad_end, thr)
                    for tm in m.templates:
                        x2, a2 = m.takes[tm.take_index].features, m.activity[tm.take_index]
                        b2 = mahalanobis_sq(x2, m.quiet.mean, m.variance)
                        for k in range(min(s.pad_end - on, tm.segment_end - tm.onset)):
                            i, i2 = on + k, tm.onset + k
                            if not (act[i] > thr or a2[i2] > thr):
                                continue
                            dd = window_distance(feature_window(t.features, i), feature_window(x2, i2), m.variance, wts)
                            sw = feature_window(base[:, None], i)[:, 0] @ wts + feature_window(b2[:, None], i2)[:, 0] @ wts
                            which = 0 if tm.label == s.label else 1
                            vals["window"][which].append(dd / sw)
                            vals["frame"][which].append(dd / (act[i] + a2[i2]))
        for name, (pos, neg) in vals.items():
            pos, neg = np.asarray(pos), np.asarray(neg)
            ranks = np.concatenate([pos, neg]).argsort().argsort() + 1
            auc = (ranks[pos.size:].sum() - neg.size * (neg.size + 1) / 2) / (pos.size * neg.size)
            ths = np.quantile(np.concatenate([pos, neg]), np.linspace(0.01, 0.99, 197))
            err = [(np.mean(pos > th) + np.mean(neg <= th)) / 2 for th in ths]
            b = int(np.argmin(err))
            print(f"  {str(w):48s} {name:6s} AUC {auc:.3f}  best threshold {ths[b]:.3g} "
                  f"(balanced error {err[b]:.3f})  right median {np.median(pos):.3g}  wrong median {np.median(neg):.3g}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quality", action="store_true", help="also print recognition rates and normalizer separability")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    timing(args.seed)
    if args.quality:
        rates()
        separability()


if __name__ == "__main__":
    main()
