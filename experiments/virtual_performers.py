"""What virtual performers buy: the default benchmark with the database alone and augmented (beyond the paper).

The default database re-simulated as ``N`` virtual performers
(:func:`footsee.synth.augment.augment`, their values kept away from the test
performer's) and three ways to use it:

* **offline, the segment known** -- a random forest on whole-segment
  summaries (:func:`footsee.ceiling.classifier_labels`) trained on the
  database's actions alone or with the virtual performers', on the raw
  features and on the size-normalized ones (:mod:`footsee.body_size`);
  tested on the other performer's four sessions (the default benchmark) and
  on the database performer's own four (the paper's protocol);
* **online** -- the paper's recognizer (hat matcher, default settings) with
  the augmented database as its templates.

Writes ``figures/virtual_performers.csv`` (one row per method, training set,
features and test protocol) and prints it, with the build time of the
augmentation.

Run: ``python -m experiments.virtual_performers [--n 0,8] [--seed 0] [--workers 2] [--no-online]``
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import pandas as pd

from footsee.body_size import size_features
from footsee.ceiling import action_samples, ceiling_rates, classifier_labels
from footsee.labels import kind_of
from footsee.paths import PROJECT_ROOT
from footsee.pipeline import evaluate_sessions, labelled_features, model_from_database, take_features
from footsee.synth.augment import augment
from footsee.synth.sessions import load_default, load_same_performer


def _samples(takes, model, size: bool):
    lf = []
    for t in takes:
        fs = take_features(t, model.features)
        lf.append(labelled_features(t, model.features, size_features(fs) if size else fs, model.normalization))
    return action_samples(lf, model.recognition.quiet)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", default="0,8", help="numbers of virtual performers (comma separated)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--forest-seeds", default="0,1,2")
    ap.add_argument("--no-online", action="store_true", help="leave out the online recognizer rows")
    ap.add_argument("--out", type=Path, default=PROJECT_ROOT / "figures")
    args = ap.parse_args(argv)
    db, other = load_default()
    same = load_same_performer()
    model = model_from_database(db)  # the quiet model and normalization the samples are seen through
    tests = {"default benchmark": [s.takes[0] for s in other], "same performer": [s.takes[0] for s in same]}
    rows = []
    for n in (int(x) for x in args.n.split(",")):
        t = time.perf_counter()
        train_db = augment(db, n=n, seed=args.seed, workers=args.workers) if n else db
        built = time.perf_counter() - t
        print(f"N = {n}: {len(train_db)} takes, {sum(len(t.actions) for t in train_db)} actions "
              f"({built:.1f} s, cached after the first build)", flush=True)
        for size in (False, True):
            train = _samples(train_db.takes, model, size)
            for protocol, takes in tests.items():
                test = _samples(takes, model, size)
                truth = [s.label for s in test]
                rates = []
                for fseed in (int(x) for x in args.forest_seeds.split(",")):
                    rates.append(ceiling_rates(truth, classifier_labels(train, test, "forest", seed=fseed),
                                               kind_of))
                mean = sum(r["overall"]["rate"] for r in rates) / len(rates)
                rows.append({"method": "forest, segment known", "n_virtual": n, "size": size, "protocol": protocol,
                             "rate": mean, "rate_min": min(r["overall"]["rate"] for r in rates),
                             "rate_max": max(r["overall"]["rate"] for r in rates), "n": len(test),
                             "false_alarms": None})
                each = ", ".join(f"{r['overall']['rate']:.2f}" for r in rates)
                print(f"  forest  size={size!s:5s} {protocol:18s} {mean:.3f} ({each})", flush=True)
        if not args.no_online:
            online = model_from_database(train_db)
            for protocol, sessions in (("default benchmark", other), ("same performer", same)):
                ev = evaluate_sessions(online, sessions)
                rows.append({"method": "online recognizer (hat)", "n_virtual": n, "size": False,
                             "protocol": protocol, "rate": ev.rate, "rate_min": ev.rate, "rate_max": ev.rate,
                             "n": ev.n, "false_alarms": ev.false_alarms})
                print(f"  online hat {protocol:18s} {ev.rate:.3f} false alarms {ev.false_alarms}", flush=True)
    tab = pd.DataFrame(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    tab.to_csv(args.out / "virtual_performers.csv", index=False, float_format="%.3f")
    print(tab.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print(f"wrote {args.out / 'virtual_performers.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
