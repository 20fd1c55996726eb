"""The ablation table: from the paper's system to the workbench's defaults, one choice at a time (§7 protocol).

``python -m experiments.recognition_ablation [--out DIR] [--calibrate]``

The paper's system is ``FeatureParams.paper()``, raw features (no per-user
normalization) and ``RecognitionParams.paper()``. :data:`STEPS` adds the
workbench's choices beyond the paper one at a time, in the order they were
built; after each step the default data is recognized: the four sessions by
the database's own performer (the paper's protocol,
:func:`footsee.synth.sessions.load_same_performer`) and the four default
benchmark sessions (another performer). The last row is the workbench's
defaults. Written by ``make figures`` to ``figures/recognition_ablation.csv``;
``docs/decisions.md`` has one entry per step.

``--calibrate`` prints the leave-one-take-out sweep on the database that chose
``RecognitionParams.paper()``'s mismatch threshold (the paper gives none).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Mapping, Sequence

_ROOT = Path(__file__).resolve().parent.parent
if str(_ROOT) not in sys.path:  # run as a file
    sys.path.insert(0, str(_ROOT))

import pandas as pd  # noqa: E402

from footsee.database import Database  # noqa: E402
from footsee.features import FeatureParams  # noqa: E402
from footsee.normalization import NO_NORMALIZATION, NormalizationParams  # noqa: E402
from footsee.pipeline import evaluate_sessions, model_from_database, take_features  # noqa: E402
from footsee.recognition import RecognitionParams  # noqa: E402

__all__ = ["AblationStep", "Setting", "PAPER_NORMALIZATION", "STEPS", "paper_setting", "default_setting",
           "settings", "ablation_table", "calibrate_mismatch", "MISMATCH_GRID", "main"]

#: the paper compares raw features (the per-user quiet normalization is beyond it)
PAPER_NORMALIZATION = NO_NORMALIZATION


@dataclass(frozen=True)
class Setting:
    """The whole system's settings: features, per-user normalization, recognizer."""

    features: FeatureParams
    normalization: NormalizationParams
    recognition: RecognitionParams


@dataclass(frozen=True)
class AblationStep:
    """One choice beyond the paper: its name, a one-line description, and the settings it changes."""

    name: str
    what: str
    features: Mapping = field(default_factory=dict)
    normalization: Mapping = field(default_factory=dict)
    recognition: Mapping = field(default_factory=dict)

    def apply(self, s: Setting) -> Setting:
        return Setting(s.features.with_(**self.features),
                       replace(s.normalization, **self.normalization),
                       s.recognition.with_(**self.recognition))


#: the choices beyond the paper, in the order they were built (``docs/decisions.md``, one entry each)
STEPS: tuple[AblationStep, ...] = (
    AblationStep("relative Hu", "Hu 1-6 of the relative pressure image, signed log",
                 features={"hu_source": "relative", "hu_scaling": "signed-log"}),
    AblationStep("quiet normalization", "features relative to the user's own quiet stance",
                 normalization={"mode": "quiet"}),
    AblationStep("window normalizer", "monitor: D over S_i + S_i' in the metric of D (threshold 0.5)",
                 recognition={"normalizer": "window", "mismatch_threshold": 0.5}),
    AblationStep("segment re-search", "re-search over every position of every action segment",
                 recognition={"research_positions": "segment"}),
    AblationStep("refractory frames", "3 frames after a rejection or an end before a new search",
                 recognition={"refractory_frames": 3}),
    AblationStep("alignment tolerance", "onset windows at onset -2..+4 frames",
                 recognition={"onset_shifts": (-2, 4)}),
    AblationStep("deferred commitment", "wait up to 12 frames while runner-up / best < 1.5",
                 recognition={"commit_ratio": 1.5, "max_defer": 12}),
    AblationStep("nearest-foot split", "touching feet split by the nearer foot",
                 features={"segmentation": "nearest"}),
    AblationStep("continuity labels", "feet keep their labels through cross-over steps",
                 features={"left_right": "continuity"}),
    AblationStep("load features", "left load share and total load against standing",
                 features={"load_features": True}),
    AblationStep("quiet-variance floor", "quiet variances at least 0.01 of the database's",
                 recognition={"quiet_variance_floor": 0.01}),
    AblationStep("tempo variants", "database takes also at 0.8x and 1.25x their tempo",
                 recognition={"tempo_variants": (0.8, 1.25)}),
    AblationStep("COP offsets", "the COP against a 4 s mean of it",
                 features={"offset_features": True}),
)


def paper_setting() -> Setting:
    """The paper's system: its features, raw, its recognizer."""
    return Setting(FeatureParams.paper(), PAPER_NORMALIZATION, RecognitionParams.paper())


def default_setting() -> Setting:
    """The workbench's defaults."""
    return Setting(FeatureParams(), NormalizationParams(), RecognitionParams())


def settings(steps: Sequence[AblationStep] = STEPS) -> list[tuple[str, str, Setting]]:
    """``(name, what, setting)`` per row: the paper's system, then after each step (cumulative)."""
    s = paper_setting()
    rows = [("paper", "the paper's system: FeatureParams.paper(), raw features, RecognitionParams.paper()", s)]
    for st in steps:
        s = st.apply(s)
        rows.append((st.name, st.what, s))
    return rows


def _evaluate(db: Database, groups: Mapping[str, Sequence[Database]], s: Setting, cache: dict) -> dict:
    """Rate and false alarms of setting ``s`` on each group of sessions; features cached per FeatureParams."""
    if s.features not in cache:
        cache[s.features] = ([take_features(t, s.features) for t in db.takes],
                             {g: [[take_features(t, s.features) for t in x.takes] for x in ss]
                              for g, ss in groups.items()})
    dbf, sf = cache[s.features]
    model = model_from_database(db, s.recognition, s.features, features=dbf, normalization=s.normalization)
    out = {}
    for g, ss in groups.items():
        ev = evaluate_sessions(model, ss, features=sf[g])
        out[f"{g}_rate"] = ev.rate
        out[f"{g}_false_alarms"] = ev.false_alarms
        out[f"{g}_n"] = ev.n
    return out


def ablation_table(db: Database, groups: Mapping[str, Sequence[Database]], steps: Sequence[AblationStep] = STEPS,
                   progress: Callable[[str], None] | None = None) -> pd.DataFrame:
    """One row per :func:`settings` row: the step, what it adds, rate / false alarms / n per group of sessions."""
    cache: dict = {}
    recs = []
    for name, what, s in settings(steps):
        rec = {"step": name, "adds": what, **_evaluate(db, groups, s, cache)}
        recs.append(rec)
        if progress:
            progress(f"{name:22s} " + "  ".join(f"{g} {rec[f'{g}_rate']:.2f} / {rec[f'{g}_false_alarms']}"
                                                for g in groups))
    return pd.DataFrame(recs).set_index("step")


#: mismatch thresholds tried for the frame normalizer (``--calibrate``)
MISMATCH_GRID = (0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5)


def calibrate_mismatch(db: Database, grid: Sequence[float] = MISMATCH_GRID) -> pd.DataFrame:
    """Leave one database take out: rate and false alarms of the paper's system per mismatch threshold.

    The database alone decides (each take recognized by a model of the others),
    never the test sessions.
    """
    fp = FeatureParams.paper()
    feats = [take_features(t, fp) for t in db.takes]
    recs = []
    for thr in grid:
        rp = RecognitionParams.paper().with_(mismatch_threshold=float(thr))
        n = correct = fa = 0
        for k in range(len(db.takes)):
            rest = Database(tuple(t for j, t in enumerate(db.takes) if j != k), name=f"{db.name}-without-{k}")
            model = model_from_database(rest, rp, fp, features=[f for j, f in enumerate(feats) if j != k],
                                        normalization=PAPER_NORMALIZATION)
            held = Database((db.takes[k],), name=db.takes[k].name)
            ev = evaluate_sessions(model, [held], features=[[feats[k]]])
            n, correct, fa = n + ev.n, correct + ev.n_correct, fa + ev.false_alarms
        recs.append({"mismatch_threshold": thr, "rate": correct / n, "n": n, "false_alarms": fa})
    return pd.DataFrame(recs).set_index("mismatch_threshold")


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m experiments.recognition_ablation", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=None, help="output folder (default figures/)")
    ap.add_argument("--calibrate", action="store_true", help="only the mismatch-threshold sweep of paper()")
    args = ap.parse_args(argv)
    from footsee.synth.sessions import load_default, load_same_performer

    db, bench = load_default()
    if args.calibrate:
        print(calibrate_mismatch(db).to_string())
        return 0
    from experiments.fig_common import describe, figures_dir, save_table

    df = ablation_table(db, {"same_performer": load_same_performer(), "default_benchmark": bench},
                        progress=lambda m: print("  " + m, flush=True))
    print(f"wrote {describe(save_table(df, figures_dir(args.out) / 'recognition_ablation.csv'))}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
