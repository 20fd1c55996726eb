"""Build time of the default database plus N virtual performers (footsee.synth.augment), fresh and cached.

Prints the seconds to build the default database, to re-simulate it as N
virtual performers (fresh cache, ``--workers`` processes), to load the
augmented database from the cache, and the per-performer figure; with
``--features`` also the time to compute every take's features (what a model
build adds). Timings on a shared machine are noisy: compare ratios taken in
the same run.

Run: python benchmarks/bench_augment.py [--n 8] [--workers 2] [--features]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from footsee.pipeline import take_features
from footsee.synth.augment import DEFAULT_N, augment
from footsee.synth.sessions import default_database


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=DEFAULT_N)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--features", action="store_true", help="also time the features of every take")
    args = ap.parse_args(argv)
    t = time.perf_counter()
    db = default_database()
    t_db = time.perf_counter() - t
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        aug = augment(db, n=args.n, seed=args.seed, cache_dir=Path(tmp), workers=args.workers)
        t_fresh = time.perf_counter() - t
        t = time.perf_counter()
        augment(db, n=args.n, seed=args.seed, cache_dir=Path(tmp))
        t_cached = time.perf_counter() - t
    minutes = aug.duration / 60.0
    print(f"default database {db.duration / 60:.1f} min: {t_db:.1f} s")
    print(f"+ {args.n} virtual performers ({minutes - db.duration / 60:.1f} min of motion, {len(aug)} takes, "
          f"{sum(len(t.actions) for t in aug)} actions), {args.workers} workers: {t_fresh:.1f} s "
          f"({t_fresh / max(args.n, 1):.1f} s per performer); database + augmentation {t_db + t_fresh:.1f} s")
    print(f"augmented database from the cache: {t_cached:.2f} s")
    if args.features:
        t = time.perf_counter()
        for take in aug.takes:
            take_features(take)
        print(f"features of all {len(aug)} takes: {time.perf_counter() - t:.1f} s (one process)")


if __name__ == "__main__":
    main()
