"""The command line (footsee.cli): every bad input ends in one line ``footsee CMD: ...`` and exit code 2.

The cases are those of the robustness issue and more: every input path
missing, a folder, empty or of the wrong format; every output path in a
missing folder, a folder or not writable -- checked before the work starts
(the test replaces the work with a function that fails if called); every
numeric option given NaN, infinity, a negative or an absurd value. Then
``footsee recognize`` on a labelled recording: the rate it prints is the one
``footsee evaluate`` counts, and the decision log carries the truth.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from footsee.cli import COMMANDS, build_parser, main
from footsee.database import load_database
from footsee.io.padfile import save_pad_recording
from footsee.synth.sessions import build_session
from footsee.synth.subject import DATABASE_SUBJECT

LABELS = ["step/left/forward", "kick/right/middle", "weight-transfer/-/left"]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A small database, a labelled recording of the same performer (a .fsdb) and its pad frames (.npz)."""
    d = tmp_path_factory.mktemp("cli")
    db = build_session("db", DATABASE_SUBJECT, LABELS, 22.0, seed=3)
    rec = build_session("rec", DATABASE_SUBJECT, LABELS[::-1], 22.0, seed=4)
    paths = {"db": db.save(d / "db.fsdb"), "rec": rec.save(d / "rec.fsdb"),
             "npz": save_pad_recording(rec.takes[0].pressure, d / "rec.npz"), "dir": d}
    (d / "empty.fsdb").write_bytes(b"")
    (d / "notes.fsdb").write_text("some notes, not a database\n")
    (d / "notes.npz").write_text("some notes, not a recording\n")
    (d / "sub").mkdir()
    return paths


def _run(argv, capsys) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def _usage_error(argv, capsys, *words) -> str:
    code, _, err = _run(argv, capsys)
    assert code == 2, (argv, err)
    cmd = argv[0]
    assert err.startswith(f"footsee {cmd}: ") and err.count("\n") == 1, err
    for bad in ("Traceback", "allow_pickle", "Error:"):
        assert bad not in err, err
    for w in words:
        assert w in err, (w, err)
    return err


@pytest.fixture
def no_work(monkeypatch):
    """Replace the commands' work with a function that fails the test if it is called."""
    import footsee.controller
    import footsee.learned.pipeline  # binds model_from_database at import: imported here, before the patch
    import footsee.pipeline
    import footsee.synth.sessions

    def forbidden(*a, **k):
        raise AssertionError("the work started before the paths were checked")

    monkeypatch.setattr(footsee.controller, "run", forbidden)
    monkeypatch.setattr(footsee.pipeline, "model_from_database", forbidden)
    monkeypatch.setattr(footsee.learned.pipeline, "model_from_database", forbidden)
    monkeypatch.setattr(footsee.synth.sessions, "ensure_default", forbidden)
    monkeypatch.setattr("footsee.demo.run_demo", forbidden)


def _writable(folder: Path) -> bool:
    try:
        fd, p = tempfile.mkstemp(dir=folder)
    except OSError:
        return False
    os.close(fd)
    os.unlink(p)
    return True


def _not_writable_folder(tmp_path) -> Path | None:
    """A folder this process cannot create files in (chmod for a normal user; root writes anywhere,
    but not on a read-only file system)."""
    ro = tmp_path / "read-only"
    ro.mkdir()
    ro.chmod(0o500)
    return next((f for f in (ro, Path("/sys"), Path("/proc")) if f.is_dir() and not _writable(f)), None)


def test_help_lists_the_commands_that_exist_in_plain_text(capsys):
    code, out, _ = _run(["--help"], capsys)
    assert code == 0
    for name in ("data", "build-db", "evaluate", "recognize", "demo", "bench", "sweep"):
        assert re.search(rf"^\s+{name}\s", out, re.M), name
    assert "`" not in out
    assert len(COMMANDS) == len(build_parser()._subparsers._group_actions[0].choices)  # one module, one command
    for cmd in ("data", "build-db", "evaluate", "recognize", "demo"):
        code, out, _ = _run([cmd, "--help"], capsys)
        assert code == 0 and "`" not in out and "usage: footsee " + cmd in out
    code, _, err = _run(["no-such-command"], capsys)
    assert code == 2 and err.startswith("footsee: ") and "invalid choice: 'no-such-command'" in err


def test_every_input_path_missing_a_folder_empty_or_of_the_wrong_format(files, capsys, no_work):
    d = files["dir"]
    out = d / "avatar.bvh"
    bad_inputs = [(d / "absent.fsdb", "no such file"), (d / "sub", "is a folder"),
                  (d / "empty.fsdb", "is empty (0 bytes)"), (d / "notes.fsdb", "not a zip archive")]
    for path, words in bad_inputs:
        err = _usage_error(["recognize", "--db", path, files["npz"], "--out", out], capsys, "database", words)
        err = _usage_error(["recognize", "--db", files["db"], path, "--out", out], capsys, "recording", words)
        assert "database" not in err.split(": ", 2)[1]  # a recording is called a recording
        _usage_error(["evaluate", "--db", path, "--sessions", files["rec"]], capsys, "database", words)
        _usage_error(["evaluate", "--db", files["db"], "--sessions", files["rec"], path], capsys, "session", words)
    _usage_error(["recognize", "--db", files["db"], d / "notes.npz", "--out", out], capsys, "recording",
                 "not a footsee pad recording")
    _usage_error(["evaluate", "--mocap", d / "absent"], capsys, "--mocap folder", "no such folder")
    _usage_error(["evaluate", "--mocap", files["db"]], capsys, "is a file, not a folder")
    _usage_error(["evaluate", "--train-mocap", d / "sub", "--test-mocap", d / "absent"], capsys, "--test-mocap")
    for path, words in bad_inputs[:3] + [(d / "notes.fsdb", "not valid JSON")]:
        _usage_error(["evaluate", "--mocap", d / "sub", "--labels", path], capsys, "label rules", words)


def test_every_output_path_checked_before_the_work(files, capsys, no_work, tmp_path):
    base = ["recognize", "--db", files["db"], files["npz"]]
    cases = [(tmp_path / "missing" / "a.bvh", "folder", "does not exist"), (tmp_path, "is a folder")]
    ro = _not_writable_folder(tmp_path)
    if ro is not None:
        cases.append((ro / "a.bvh", "cannot write in folder"))
    for path, *words in cases:
        _usage_error(base + ["--out", path], capsys, "--out", *words)
        _usage_error(base + ["--out", tmp_path / "a.bvh", "--log", path], capsys, "--log", *words)
        _usage_error(["evaluate", "--db", files["db"], "--sessions", files["rec"], "--json", path], capsys,
                     "--json", *words)
        _usage_error(["evaluate", "--mocap", files["dir"] / "sub", "--json", path], capsys, "--json", *words)
    _usage_error(base + ["--out", files["db"]], capsys, "is also --db")  # never overwrite an input
    _usage_error(base + ["--out", tmp_path / "a.bvh", "--log", tmp_path / "a.bvh"], capsys, "is also --out")
    for cmd in (["build-db", "--default"], ["demo"]):
        _usage_error(cmd + ["--out", files["db"]], capsys, "--out", "is a file, not a folder")
        if ro is not None:
            _usage_error(cmd + ["--out", ro / "new"], capsys, "--out")
    assert not list(tmp_path.glob("*.bvh"))


@pytest.mark.parametrize("option, values", [
    ("--threshold", ["nan", "inf", "-inf", "-1", "0", "1e300", "abc"]),
    ("--look-ahead", ["100000", "-1", "nan", "1.5", "9" * 5000]),
    ("--look-back", ["61", "-3", "inf"]),
    ("--label-neighbours", ["0", "1000000000", "nan"]),
    ("--tempo-variants", ["nan", "-1", "0", "1000", "inf"]),
    ("--seed", ["-1", "1e3", str(2**40)]),
    ("--workers", ["0", "1000", "-2"]),
])
def test_every_numeric_option_refuses_nan_inf_negative_and_absurd(files, capsys, no_work, option, values):
    for v in values:
        _usage_error(["evaluate", "--db", files["db"], "--sessions", files["rec"], f"{option}={v}"], capsys,
                     f"argument {option}: must be")
    if option == "--look-ahead":
        for v in values:
            _usage_error(["recognize", "--db", files["db"], files["npz"], "--out", files["dir"] / "x.bvh", f"{option}={v}"],
                         capsys, "argument --look-ahead: must be a whole number of pad frames in 0..60")


def test_usage_errors_are_one_line(capsys):
    err = _usage_error(["recognize", "x.npz"], capsys, "the following arguments are required: --db, --out")
    assert "see footsee recognize --help" in err
    _usage_error(["evaluate"], capsys, "give --db DB --sessions")
    _usage_error(["build-db"], capsys, "only --default is available")
    _usage_error(["evaluate", "--db", "x", "--sessions", "y", "--tempo-variants", "0.8", "1"], capsys, "tempo")


def test_recognize_reports_the_rate_as_evaluate_counts_it(files, capsys, tmp_path):
    out, log = tmp_path / "avatar.bvh", tmp_path / "decisions.csv"
    code, stdout, err = _run(["recognize", "--db", files["db"], files["rec"], "--out", out, "--log", log], capsys)
    assert code == 0, err
    m = re.search(r"recognition rate (\d\.\d{3}) \((\d+)/(\d+) labelled actions", stdout)
    assert m, stdout
    code, _, err = _run(["evaluate", "--db", files["db"], "--sessions", files["rec"], "--json", tmp_path / "e.json"],
                        capsys)
    assert code == 0, err
    ev = json.loads((tmp_path / "e.json").read_text())["overall"]
    assert int(m.group(3)) == ev["n"] == len(LABELS)
    assert float(m.group(1)) == pytest.approx(ev["rate"], abs=5e-4)
    table = pd.read_csv(log)
    assert {"truth", "truth_start", "truth_end", "counted", "correct"} <= set(table.columns)
    decisions = table[table.kind.isin(["start", "switch"])]
    assert decisions.counted.sum() <= len(LABELS)
    assert int((decisions.counted & decisions.correct.astype(bool)).sum()) == int(m.group(2))
    segs = {(s.pad_start, s.pad_end): s.label for s in load_database(files["rec"]).takes[0].segments}
    for row in decisions.itertuples():
        if row.counted:
            assert segs[(row.truth_start, row.truth_end)] == row.truth
            assert row.truth_start - 6 <= row.frame < row.truth_end
    for v in map(str, table.distance.dropna()):  # rounded figures: at most 6 significant digits
        assert len(re.sub(r"\D", "", v.split("e")[0]).lstrip("0")) <= 6, v


def test_recognize_on_a_pad_file_has_no_truth(files, capsys, tmp_path):
    code, stdout, err = _run(["recognize", "--db", files["db"], files["npz"], "--out", tmp_path / "a.bvh",
                              "--log", tmp_path / "d.csv"], capsys)
    assert code == 0, err
    assert "recognition rate" not in stdout and "decisions" in stdout
    assert "truth" not in pd.read_csv(tmp_path / "d.csv").columns


def test_the_entry_points_print_no_traceback(files, tmp_path):
    """``python -m footsee.cli`` and the installed ``footsee`` script share the one error path."""
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    script = Path(sys.executable).with_name("footsee")
    commands = [[sys.executable, "-m", "footsee.cli"]] + ([[str(script)]] if script.exists() else [])
    for cmd in commands:
        r = subprocess.run(cmd + ["recognize", "--db", str(files["dir"] / "empty.fsdb"), str(files["npz"]),
                                  "--out", str(tmp_path / "a.bvh")], capture_output=True, text=True, env=env,
                           timeout=120)
        assert r.returncode == 2 and r.stderr.startswith("footsee recognize: database ") and \
            r.stderr.count("\n") == 1, r.stderr


def test_an_unexpected_error_is_one_line_too(monkeypatch, capsys):
    import footsee.cli.data as data

    def boom(args):
        raise np.linalg.LinAlgError("singular matrix")

    monkeypatch.setattr(data, "run", boom)
    code, _, err = _run(["data"], capsys)
    assert code == 1 and err.startswith("footsee data: internal error: LinAlgError: singular matrix")
    assert err.count("\n") == 1
