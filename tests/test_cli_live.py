"""``footsee serve-pad`` and ``footsee live`` through the command line's one error path, end to end over 127.0.0.1.

A pad server in a child process (its listener on 127.0.0.1 unless --bind), ``footsee live`` reading it
with faults injected: exit 0, the report's counts, the decision and gap logs, the BVH. Bad inputs end
in one line ``footsee CMD: ...`` and exit 2. Bounded: the server waits at most a few seconds for its
client and the replay runs at 8x.
"""

from __future__ import annotations

import json
import re
import socket
import subprocess
import sys

import pandas as pd
import pytest

from footsee.cli import main
from footsee.io.bvh import read_bvh
from footsee.io.padfile import save_pad_recording

from live_support import small_database


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli-live")
    db = small_database()
    return {"db": db.save(d / "db.fsdb"), "npz": save_pad_recording(db.takes[0].pressure, d / "pad.npz"), "dir": d}


def _usage_error(argv, capsys, *words):
    code = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert code == 2, (argv, err)
    assert err.startswith(f"footsee {argv[0]}: ") and err.count("\n") == 1, err
    for w in words:
        assert w in err, (w, err)
    return err


def _free_port() -> int:
    with socket.create_server(("127.0.0.1", 0)) as s:
        return s.getsockname()[1]


def test_help_lists_live_and_serve_pad(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"^\s+live\s", out, re.M) and re.search(r"^\s+serve-pad\s", out, re.M)
    for cmd in ("live", "serve-pad"):
        assert main([cmd, "--help"]) == 0
        assert "127.0.0.1" in capsys.readouterr().out


def test_bad_inputs_are_one_line(files, capsys):
    d = files["dir"]
    _usage_error(["live", "--db", d / "absent.fsdb", "--pad", files["npz"]], capsys, "database", "no such file")
    _usage_error(["live", "--db", files["db"], "--pad", d / "absent.npz"], capsys, "--pad recording", "no such file")
    _usage_error(["live", "--db", files["db"], "--pad", files["npz"], "--out", d / "missing" / "a.bvh"], capsys,
                 "--out")
    _usage_error(["live", "--db", files["db"], "--pad", files["npz"], "--duration", "nan"], capsys, "--duration")
    _usage_error(["live", "--db", files["db"], "--pad", files["npz"], "--log", files["db"]], capsys, "is also --db")
    port = _free_port()
    _usage_error(["live", "--db", files["db"], "--pad", f"tcp://127.0.0.1:{port}"], capsys,
                 f"tcp://127.0.0.1:{port}: cannot connect")
    _usage_error(["live", "--db", files["db"], "--pad", "serial:/nonexistent/tty?baud=x"], capsys, "whole number")
    _usage_error(["serve-pad", files["npz"], "--faults", "drop=2"], capsys, "faults: drop must be a fraction")
    _usage_error(["serve-pad", files["npz"], "--port", "70000"], capsys, "--port")
    _usage_error(["serve-pad", files["npz"], "--port", "0", "--wait", "0.2"], capsys, "no client connected within 0.2 s")
    _usage_error(["serve-pad", files["npz"], "--bind", "203.0.113.7", "--port", "0"], capsys, "cannot listen on")
    _usage_error(["serve-pad", d / "absent.npz"], capsys, "recording", "no such file")


def test_serve_pad_and_live_end_to_end(files, capsys, caplog):
    d = files["dir"]
    cmd = [sys.executable, "-m", "footsee.cli", "serve-pad", str(files["npz"]), "--port", "0", "--speed", "8",
           "--wait", "120", "--faults", "drop=0.03,late=0.02,garbage=0.01,seed=0"]
    server = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = server.stdout.readline()
        m = re.search(r" on (127\.0\.0\.1):(\d+);", line)
        assert m, line  # localhost unless --bind
        out = [d / "a.bvh", d / "d.csv", d / "g.csv", d / "r.json"]
        code = main(["live", "--db", str(files["db"]), "--pad", f"tcp://127.0.0.1:{m.group(2)}", "--out", str(out[0]),
                     "--log", str(out[1]), "--gaps", str(out[2]), "--report", str(out[3])])
        printed = capsys.readouterr()
        assert code == 0, printed.err
        rest, err = server.communicate(timeout=60)
    finally:
        server.kill()
    assert server.returncode == 0 and "sent " in rest, err
    report = json.loads(out[3].read_text())
    assert report["ended"] == "source" and report["pad"]["source"]["errors"] == 3  # the garbage records of seed 0
    logged = [r.getMessage() for r in caplog.records if r.name == "footsee.live"]
    assert sum("pad frame of 5126 bytes, expected 5133" in m for m in logged) == 3  # each logged, on one line
    gaps = pd.read_csv(out[2])
    assert len(gaps) == sum(report["pad"]["gaps"].values()) and (gaps.reason == "missing").any()
    assert len(pd.read_csv(out[1])) == report["decisions"]
    assert read_bvh(out[0]).n_frames == report["outputs"]["bvh"]["frames"] > 0
    assert "deadline misses" in printed.out and "end-to-end latency" in printed.out
