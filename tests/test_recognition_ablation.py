"""The ablation table: its steps go from the paper's preset to the defaults; one paper figure everywhere."""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import re
import sys

import pandas as pd
import pytest

from footsee.features import FeatureParams
from footsee.normalization import NO_NORMALIZATION, NormalizationParams
from footsee.paths import PROJECT_ROOT
from footsee.recognition import RecognitionParams

if str(PROJECT_ROOT) not in sys.path:
    sys.path.insert(0, str(PROJECT_ROOT))

from experiments import make_figures, recognition_ablation as A  # noqa: E402
from footsee.reporting import recognition as fig_recognition  # noqa: E402

FIGURES = PROJECT_ROOT / "figures"


def _bench():
    spec = importlib.util.spec_from_file_location("bench_recognition_quality",
                                                  PROJECT_ROOT / "benchmarks" / "bench_recognition_quality.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _flat(s: A.Setting) -> dict:
    return {**{f"features.{f.name}": getattr(s.features, f.name) for f in dataclasses.fields(s.features)},
            **{f"normalization.{f.name}": getattr(s.normalization, f.name) for f in dataclasses.fields(s.normalization)},
            **{f"recognition.{k}": v for k, v in s.recognition.to_dict().items()}}


def test_the_steps_go_from_the_paper_to_the_defaults_one_choice_at_a_time():
    rows = A.settings()
    assert rows[0][0] == "paper" and rows[0][2] == A.paper_setting()
    assert A.paper_setting() == A.Setting(FeatureParams.paper(), NO_NORMALIZATION, RecognitionParams.paper())
    assert rows[-1][2] == A.default_setting()
    assert A.default_setting() == A.Setting(FeatureParams(), NormalizationParams(), RecognitionParams())
    names = [r[0] for r in rows]
    assert len(set(names)) == len(names) == len(A.STEPS) + 1
    declared_all = set()
    for (_, _, before), (name, _, after), step in zip(rows, rows[1:], A.STEPS):
        changed = set(_changes_flat(before, after))
        declared = {f"features.{k}" for k in step.features} | {f"normalization.{k}" for k in step.normalization} \
            | {f"recognition.{k}" for k in step.recognition}
        assert changed == declared, f"step {name!r} changes {changed}, declares {declared}"
        assert not changed & declared_all, f"step {name!r} changes a setting an earlier step changed"
        declared_all |= declared
    # together the steps are every difference between the two end points
    assert declared_all == set(_changes_flat(A.paper_setting(), A.default_setting()))


def _changes_flat(a: A.Setting, b: A.Setting) -> dict:
    fa, fb = _flat(a), _flat(b)
    return {k: (fa[k], fb[k]) for k in fa if fa[k] != fb[k]}


def test_the_paper_system_is_one_definition():
    assert make_figures._paper_system() == A.paper_setting()
    assert _bench().PAPER == RecognitionParams.paper()


def test_the_paper_system_gives_the_same_figure_everywhere():
    """make figures' summary, the benchmark's paper row and the ablation's first row, on a small example."""
    db, session = fig_recognition.tiny_example(("step/left/forward", "weight-transfer/-/left", "kick/right/low"),
                                               seed=2)
    paper = make_figures._paper_system()
    rr = fig_recognition.run_recognition(db, [session], paper.recognition, fparams=paper.features,
                                         normalization=paper.normalization)
    figures = fig_recognition.summary(rr.evaluation)
    bench = _bench().evaluate_paper_system(db, {"cross": [session], "same": [session]})["same"]
    table = A.ablation_table(db, {"s": [session]}, steps=A.STEPS[:1]).loc["paper"]
    assert (figures["rate"], figures["false_alarms"]) == (bench["rate"], bench["fa"]) \
        == (table["s_rate"], table["s_false_alarms"])
    assert figures["n"] == table["s_n"] > 0


@pytest.fixture(scope="module")
def table():
    path = FIGURES / "recognition_ablation.csv"
    return pd.read_csv(path, index_col="step")


def test_the_committed_table_has_the_documented_rows(table):
    assert list(table.index) == [r[0] for r in A.settings()]
    assert list(table["adds"]) == [r[1] for r in A.settings()]


def test_the_tables_last_row_is_the_defaults_figure(table):
    summary = json.loads((FIGURES / "recognition_summary.json").read_text())
    last = table.iloc[-1]
    same, bench = summary["same_performer"]["summary"], summary["summary"]
    assert (last["same_performer_rate"], last["same_performer_false_alarms"]) == \
        (pytest.approx(same["rate"]), same["false_alarms"])
    assert (last["default_benchmark_rate"], last["default_benchmark_false_alarms"]) == \
        (pytest.approx(bench["rate"]), bench["false_alarms"])


def test_the_readme_quotes_the_table(table):
    """Every row of the README's ablation table matches the committed file (rates to 2 decimals)."""
    text = (PROJECT_ROOT / "README.md").read_text()
    rows = re.findall(r"^\| (?:\+ )?([^|]+?) \| ([0-9.]+) / (\d+) \| ([0-9.]+) / (\d+) \|$", text, flags=re.M)
    assert [r[0] for r in rows] == list(table.index)
    for step, sr, sf, br, bf in rows:
        t = table.loc[step]
        assert (float(sr), int(sf), float(br), int(bf)) == (
            round(t["same_performer_rate"], 2), t["same_performer_false_alarms"],
            round(t["default_benchmark_rate"], 2), t["default_benchmark_false_alarms"])
