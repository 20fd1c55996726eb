"""Time to build the default data from nothing (the database, the four test sessions of the other performer,
the four of the paper's same-performer protocol); sizes and counts.

Run: python benchmarks/bench_default_data.py  (builds into a temporary folder)
"""

from __future__ import annotations

import tempfile
import time
from collections import Counter
from pathlib import Path

from footsee.database import load_database
from footsee.synth.sessions import ensure_default


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        paths = ensure_default(Path(tmp), rebuild=True, progress=False)
        dt = time.perf_counter() - t
        print(f"built the default database and {len(paths) - 1} sessions in {dt:.1f} s")
        totals: dict[str, Counter] = {}
        for name, p in paths.items():
            db = load_database(p)
            n = sum(len(t.actions) for t in db)
            print(f"  {name:16s} {p.stat().st_size / 1e6:7.1f} MB  {db.duration / 60:5.2f} min  {n:3d} actions  "
                  f"{len(db)} take(s)")
            if name == "db":
                print("  database counts: " + ", ".join(f"{k} {v}" for k, v in db.counts().items()))
            else:
                totals.setdefault(name.rsplit("_", 1)[0], Counter()).update(db.counts())
        for group, total in totals.items():
            print(f"  {group} counts: " + ", ".join(f"{k} {v}" for k, v in sorted(total.items())))


if __name__ == "__main__":
    main()
