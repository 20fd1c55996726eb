"""``footsee sweep``: the grid, the cell keys, the cache (an interrupted sweep resumes), serial == Dask.

The data are a small database and two labelled sessions of its performer
(22 s each, built here); the Dask run uses a LocalCluster of two worker
processes on 127.0.0.1 and is closed by the test.
"""

from __future__ import annotations

import pandas as pd
import pytest

from footsee.cli import main
from footsee.errors import ValidationError
from footsee.sweep import Protocol, Setting, cell_key, make_grid, run_sweep
from footsee.sweep import runner
from footsee.synth.sessions import build_session
from footsee.synth.subject import DATABASE_SUBJECT

LABELS = ["step/left/forward", "kick/right/middle", "weight-transfer/-/left"]


@pytest.fixture(scope="module")
def protocol(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    db = build_session("db", DATABASE_SUBJECT, LABELS, 22.0, seed=3).save(d / "db.fsdb")
    folds = [build_session(f"s{n}", DATABASE_SUBJECT, LABELS[::-1], 22.0, seed=4 + n).save(d / f"s{n}.fsdb")
             for n in range(2)]
    return Protocol("small", str(db), tuple(map(str, folds)))


GRID = make_grid(look_ahead=[6, 10], matcher=["hat"])


def test_the_grid_and_the_keys():
    assert len(make_grid(look_back=[3, 6], look_ahead=[6, 10, 14], threshold=[None, 50.0])) == 12
    with pytest.raises(ValidationError, match="unknown axes"):
        make_grid(lookahead=[6])
    with pytest.raises(ValidationError, match="matcher"):
        Setting(matcher="nearest")
    a = cell_key(Setting(), "s0", "f" * 64)
    assert a == cell_key(Setting(), "s0", "f" * 64)
    assert len({a, cell_key(Setting(look_ahead=6), "s0", "f" * 64), cell_key(Setting(), "s1", "f" * 64),
                cell_key(Setting(), "s0", "e" * 64)}) == 4


@pytest.fixture(scope="module")
def serial(protocol):
    return run_sweep(protocol, GRID, scheduler="serial")


def test_one_row_per_setting_and_fold(serial, protocol):
    assert len(serial) == len(GRID) * len(protocol.folds)
    assert list(serial.fold) == ["s0", "s1"] * len(GRID)
    assert list(serial.look_ahead) == [6, 6, 10, 10]
    assert serial.n.tolist() == [len(LABELS)] * 4
    assert ((serial.correct >= 0) & (serial.correct <= serial.n)).all()
    assert serial.latency_s.tolist() == pytest.approx([8 / 12, 8 / 12, 1.0, 1.0])


def test_an_interrupted_sweep_resumes_from_its_cache(serial, protocol, tmp_path, monkeypatch):
    first = run_sweep(protocol, GRID[:1], cache=tmp_path, scheduler="serial")  # "interrupted" after one setting
    calls = []
    real = runner.run_cell
    monkeypatch.setattr(runner, "run_cell", lambda *a: calls.append(a[1:]) or real(*a))
    again = run_sweep(protocol, GRID, cache=tmp_path, scheduler="serial")
    assert [(f, s.look_ahead) for f, s in calls] == [(protocol.folds[0], 10), (protocol.folds[1], 10)]
    cols = [c for c in serial.columns if c != "seconds"]
    pd.testing.assert_frame_equal(again[cols], serial[cols])
    pd.testing.assert_frame_equal(again[cols].iloc[:2], first[cols])
    calls.clear()
    run_sweep(protocol, GRID, cache=tmp_path, scheduler="serial")
    assert calls == []


@pytest.mark.slow
def test_dask_gives_the_serial_numbers(serial, protocol):
    pytest.importorskip("dask.distributed")
    dask = run_sweep(protocol, GRID, scheduler="local", workers=2)
    cols = [c for c in serial.columns if c != "seconds"]
    pd.testing.assert_frame_equal(dask[cols], serial[cols])


def test_the_command_writes_the_table(protocol, tmp_path, capsys):
    out = tmp_path / "t.csv"
    code = main(["sweep", "--db", protocol.database, "--folds", *protocol.folds, "--look-ahead", "6,10",
                 "--out", str(out), "--cache", str(tmp_path / "cache"), "--serial", "--no-progress"])
    assert code == 0, capsys.readouterr().err
    table = pd.read_csv(out)
    assert len(table) == 4 and set(table.fold) == {"s0", "s1"}
    assert code == 0 and "4 rows" in capsys.readouterr().out
    assert main(["sweep", "--protocol", "default", "--db", protocol.database, "--out", str(out)]) == 2
