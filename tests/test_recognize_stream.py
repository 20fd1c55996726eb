"""``footsee recognize`` streams: its BVH and decision log equal the batch run's, for any chunk size.

The streamed command (the recording read in chunks, ``controller.step`` per
frame, the BVH spooled in batches, the log written as decisions come) is
checked against today's batch path: :func:`footsee.controller.run` on the
whole recording, :func:`write_bvh` of its motion, its decision table.
"""

from __future__ import annotations

import pytest

from footsee import controller as C
from footsee.cli import main
from footsee.cli import recognize as R
from footsee.database import load_database
from footsee.io.bvh import write_bvh
from footsee.io.padfile import save_pad_recording
from footsee.pipeline import model_from_database
from footsee.synth.sessions import build_session
from footsee.synth.subject import DATABASE_SUBJECT

LABELS = ["step/left/forward", "kick/right/middle", "weight-transfer/-/left"]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("stream")
    db = build_session("db", DATABASE_SUBJECT, LABELS, 22.0, seed=3)
    rec = build_session("rec", DATABASE_SUBJECT, LABELS[::-1], 22.0, seed=4)
    return {"db": db.save(d / "db.fsdb"), "rec": rec.save(d / "rec.fsdb"),
            "npz": save_pad_recording(rec.takes[0].pressure, d / "rec.npz")}


@pytest.fixture(scope="module")
def batch(files, tmp_path_factory):
    """Today's batch path on the same files: the run, its BVH bytes."""
    d = tmp_path_factory.mktemp("batch")
    db = load_database(files["db"])
    seq = load_database(files["rec"]).takes[0].pressure
    run = C.run(db, model_from_database(db), seq, C.ControllerParams())
    return run, write_bvh(run.motion(name="avatar"), d / "avatar.bvh").read_bytes()


@pytest.mark.parametrize("chunk", [7, 1024])
def test_the_streamed_pad_file_run_is_the_batch_run(files, batch, tmp_path, monkeypatch, capsys, chunk):
    monkeypatch.setattr(R, "CHUNK_FRAMES", chunk)
    out, log = tmp_path / "avatar.bvh", tmp_path / "d.csv"
    assert main([str(a) for a in ("recognize", "--db", files["db"], files["npz"], "--out", out, "--log", log)]) == 0
    run, bvh = batch
    assert out.read_bytes() == bvh
    assert log.read_text() == run.decision_table().to_csv(index=False, float_format="%.6g")
    assert f"{run.motion().n_frames} avatar frames" in capsys.readouterr().out


def test_the_labelled_run_logs_the_batch_truth(files, batch, tmp_path, monkeypatch):
    monkeypatch.setattr(R, "CHUNK_FRAMES", 50)
    out, log = tmp_path / "avatar.bvh", tmp_path / "d.csv"
    assert main([str(a) for a in ("recognize", "--db", files["db"], files["rec"], "--out", out, "--log", log)]) == 0
    run, bvh = batch
    segments = load_database(files["rec"]).takes[0].segments
    assert out.read_bytes() == bvh
    assert log.read_text() == R.decision_log(run, segments, 6).to_csv(index=False, float_format="%.6g")
