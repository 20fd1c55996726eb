"""Candidates for the learned label stage side by side, offline (footsee.learned.experiments.candidate_table).

Each test action is classified from its growing window at its activity
onset, after m = 0, 6 and 12 frames of deferral (k = 10 look-ahead: the
window reaches 10, 16 and 22 frames past the onset). Protocols: HDM05 across
performers (train on two actors, test on the third, all three ways; per-user
quiet normalization) and the default benchmark (train on the default
database alone). Writes ``figures/learned_candidates.csv`` (protocol,
classifier, summary, fit seconds summed over folds, one-window prediction
ms, accuracy and footwork accuracy at each m).

Run: ``python -m experiments.learned_candidates [--protocols hdm05-cross,default] [--held-out bk]``
"""

from __future__ import annotations

import argparse
import sys

import pandas as pd

from footsee.learned.experiments import (COMPARED, CROSS_NORMALIZATION, candidate_table, default_corpora,
                                         hdm05_corpus)
from footsee.normalization import NormalizationParams
from footsee.paths import PROJECT_ROOT
from footsee.recognition import RecognitionParams, database_variance, quiet_model


def _fold(name, train, test):
    var = database_variance(train.takes)
    return name, train.takes, test.takes, quiet_model(train.takes, var, RecognitionParams())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--protocols", default="hdm05-cross,default")
    ap.add_argument("--compared", default=";".join(f"{c}/{s}" for c, s in COMPARED))
    ap.add_argument("--held-out", default=None, help="HDM05: hold out this actor only (default each in turn)")
    args = ap.parse_args(argv)
    compared = [tuple(x.split("/")) for x in args.compared.split(";")]
    out = PROJECT_ROOT / "figures" / "learned_candidates.csv"
    rows = []
    for protocol in args.protocols.split(","):
        if protocol == "hdm05-cross":
            c = hdm05_corpus().normalized(CROSS_NORMALIZATION)
            held = [args.held_out] if args.held_out else c.performer_names
            folds = [_fold(p, c.without([p]), c.of([p])) for p in held]
        elif protocol == "default":
            d = default_corpora(8)
            norm = NormalizationParams()
            folds = [_fold("benchmark", d["database"].normalized(norm), d["benchmark"].normalized(norm))]
        else:
            raise SystemExit(f"unknown protocol {protocol}")
        name = protocol if protocol != "hdm05-cross" or not args.held_out else f"{protocol} (held out {args.held_out})"

        def on_row(r, name=name):
            rows.append({"protocol": name, **r})
            pd.DataFrame(rows).to_csv(out, index=False, float_format="%.3f")

        candidate_table(folds, compared, progress=lambda s: print(protocol, s, flush=True), on_row=on_row)
    print(pd.DataFrame(rows).to_string(index=False))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
