"""Leave-one-performer-out of the learned label stage against the paper's matcher (footsee.learned.lopo).

Protocols (each held-out performer's setting is chosen by an inner
leave-one-performer-out over the training performers only):

* ``hdm05-cross``: the three shared HDM05 actors, each held out in turn
  (train on two, choose on those two by holding each out, test on the third);
* ``hdm05-same``: each actor's recordings in grouped folds (a take and its
  mirror together), with the setting chosen for that actor above;
* ``default``: the default database plus virtual performers
  (:func:`footsee.synth.augment.augment`, 8 by default) as the training side, settings
  chosen by holding out virtual performers; tested on the default benchmark
  (another performer, never seen in the choice) and on the paper's protocol
  (the database performer's own sessions).

Writes (the rows of protocols not run this time kept) ``figures/learned_lopo.csv`` (one row per protocol, held-out
performer and setting: rate, n, footwork, false alarms, the chosen setting)
and ``figures/learned_lopo.json`` (the inner tables too).

Run: ``python -m experiments.learned_lopo [--protocols hdm05-cross,default] [--quick]``
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import pandas as pd

from footsee.learned.experiments import CANDIDATES, run_protocols
from footsee.paths import PROJECT_ROOT


def _keep_others(out, protocols, df: pd.DataFrame, doc: dict):
    """The rows and entries of the protocols not re-measured this run, kept from the files already there."""
    csv, js = out / "learned_lopo.csv", out / "learned_lopo.json"
    if csv.is_file():
        old = pd.read_csv(csv)
        old = old[~old["protocol"].astype(str).map(lambda v: any(v.startswith(p) for p in protocols))]
        df = pd.concat([old, df], ignore_index=True)
    if js.is_file():
        doc = {**{k: v for k, v in json.loads(js.read_text()).items()
                  if not any(str(k).startswith(p) for p in protocols)}, **doc}
    return df, doc


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--protocols", default="hdm05-cross,hdm05-same,default")
    ap.add_argument("--candidates", default=",".join(CANDIDATES))
    ap.add_argument("--out", default=str(PROJECT_ROOT / "figures"))
    ap.add_argument("--virtual", type=int, default=8, help="virtual performers of the default data (default 8)")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    rows, doc = run_protocols(args.protocols.split(","), args.candidates.split(","), n_virtual=args.virtual,
                              progress=lambda s: print(s, flush=True))
    from pathlib import Path

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    df, doc = _keep_others(out, args.protocols.split(","), pd.DataFrame(rows), doc)
    df.to_csv(out / "learned_lopo.csv", index=False, float_format="%.3f")
    (out / "learned_lopo.json").write_text(json.dumps(doc, indent=1, default=str))
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(df.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print(f"wrote {out / 'learned_lopo.csv'} ({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
