"""Enrolment on the default data: the test performer performs every class once; the learned stage adapts.

The enrolment weight is chosen on virtual performers (a held-out virtual
performer's first take is its enrolment, its other takes the test); then the
default benchmark is recognized by the learned stage with the test
performer's enrolment session (``enrolment.fsdb`` of the default data),
zero-shot, by the paper's matcher, and by the paper's matcher with the
enrolment take added to its templates
(:func:`footsee.learned.experiments.enrolment`). Writes
``figures/learned_enrolment.csv``.

Run: ``python -m experiments.learned_enrolment``
"""

from __future__ import annotations

import sys

import pandas as pd

from footsee.learned.experiments import default_corpora, enrolment
from footsee.learned.lopo import kind_rate
from footsee.paths import PROJECT_ROOT


def main(argv=None) -> int:
    res = enrolment(default_corpora(8), progress=lambda s: print(s, flush=True))
    rows = [{"setting": name, "rate": ev.rate, "n": ev.n, "footwork": kind_rate(ev), "false_alarms": ev.false_alarms,
             "enrol_weight": res["chosen_weight"] if "enrolment" in name and "learned" in name else None}
            for name, ev in res["evaluations"].items()]
    rows += [{"setting": f"inner: virtual performers, weight {w:g}", "rate": r, "n": None, "footwork": None,
              "false_alarms": None, "enrol_weight": w} for w, r in res["inner"].items()]
    df = pd.DataFrame(rows)
    out = PROJECT_ROOT / "figures" / "learned_enrolment.csv"
    df.to_csv(out, index=False, float_format="%.3f")
    print(df.to_string(index=False))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
