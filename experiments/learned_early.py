"""How early the learned label stage commits when it is confident, and what that costs (default data).

The default labeller (:func:`footsee.learned.pipeline.learned_model`: the
default database, 8 virtual performers) recognizes the default benchmark and
the paper's protocol sessions under the runtime settings of early
commitment: the recognizer's own margin rule, or waiting up to ``max_defer``
(``defer_until_confident``), each with commitment at a class probability of
0.5 / 0.7 / 0.9 or never early. Writes ``figures/learned_early.csv``: rate,
false alarms, and the mean time from the labelled start to the first decision.

Run: ``python -m experiments.learned_early``
"""

from __future__ import annotations

import sys
from dataclasses import replace

import numpy as np
import pandas as pd

from footsee.learned.pipeline import evaluate_learned, learned_model
from footsee.paths import PROJECT_ROOT
from footsee.synth.sessions import load_default, load_same_performer


def main(argv=None) -> int:
    db, bench = load_default()
    same = load_same_performer()
    model, lab = learned_model(db, workers=2)
    rows = []
    for wait in (False, True):
        for p in (2.0, 0.9, 0.7, 0.5):
            lp = replace(lab.params, commit_probability=p, defer_until_confident=wait)
            for name, sessions in (("default benchmark", bench), ("default same performer", same)):
                ev = evaluate_learned(model, replace(lab, params=lp), sessions)
                delay = [o.decision_frame - o.pad_start for o in ev.outcomes if o.decision_frame is not None]
                rows.append({"protocol": name, "defer_until_confident": wait,
                             "commit_probability": p if p <= 1 else None, "rate": ev.rate, "n": ev.n,
                             "false_alarms": ev.false_alarms,
                             "decision_after_start_s": float(np.mean(delay)) / 12.0 if delay else None})
                print(rows[-1], flush=True)
    df = pd.DataFrame(rows)
    out = PROJECT_ROOT / "figures" / "learned_early.csv"
    df.to_csv(out, index=False, float_format="%.3f")
    print(df.to_string(index=False))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
