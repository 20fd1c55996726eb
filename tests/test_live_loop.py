"""The live loop (footsee.live.schedule, .loop, .sinks): against a made-up clock, then the wall clock.

Known answers: with punctual arrivals every 60 Hz frame is due ``(k + 2) / R`` (+ the output margin)
after its pad frame began; a slot with no frame becomes a missing gap at its deadline and the frame
arriving after is late. Live runs replay the database take over the wall clock and must give the
offline run's decisions, decision log and BVH (the loop's ``late_after`` is generous there, so that a
stall of this shared machine cannot turn a punctual frame into a gap); with 5 % of the frames dropped
or late the output stays contiguous at 60 Hz and each planned fault is a logged gap. Ctrl-C and a
stop flush the files. Every run is bounded and stops by itself.
"""

from __future__ import annotations

import _thread
import io
import re
import threading

import numpy as np
import pandas as pd
import pytest

from footsee import controller as C
from footsee.io.bvh import format_bvh, read_bvh
from footsee.live import schedule as S
from footsee.live import wire
from footsee.live.inject import FaultSpec, send_plan
from footsee.live.loop import run_live
from footsee.live.sinks import AvatarStreamSink, BvhSink, SnapshotSink, TableSink
from footsee.live.sources import PadFrame, ReplaySource

from live_support import decision_keys, small_database

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")
GENEROUS = S.LoopParams(late_after=0.5)  # s of wall time: host stalls never make a punctual frame missing


@pytest.fixture(scope="module")
def db():
    return small_database()


@pytest.fixture(scope="module")
def model(db):
    return C.model_from_database(db)


@pytest.fixture(scope="module")
def take(db):
    return db.takes[0]


@pytest.fixture(scope="module")
def offline(db, model, take):
    return C.run(db, model, take.pressure)


def _pf(take, i, arrival):
    return PadFrame(take.pressure.frames[i], float(take.pressure.timestamps[i]), arrival, i)


def test_schedule_on_a_made_up_clock(db, model, take):
    R, speed = 12.0, 2.0
    state = S.start(C.initial_state(db, model), speed, S.LoopParams(output_delay=0.002))
    k = state.controller.session.timing.k
    due, index = [], []
    for i in range(40):
        state, tick = S.arrive(state, _pf(take, i, 50.0 + (i + 1) / R / speed))
        due.extend(tick.due)
        index.extend(tick.frames.index)
        assert tick.late == 0 and tick.filled == ((i, 50.0 + (i + 1) / R / speed),)
        assert tick.delays == pytest.approx((0.0,), abs=1e-9)
    assert state.anchor == pytest.approx(50.0)
    assert np.array_equal(index, np.arange(index[0], index[0] + len(index)))  # contiguous, each once
    first = {int(i): d for i, d in zip(index, due) if i >= 0 and i % 5 == 0}
    for pf, d in first.items():  # pad frame pf began at 50 + pf/5/R/speed; its first frame is due (k+2)/R later
        assert d - (50.0 + pf / 5 / R / speed) == pytest.approx((k + 2) / R / speed + 0.002, abs=1e-9)
    assert np.all(np.diff(due) == pytest.approx(1 / 60 / speed))


def test_a_missing_slot_becomes_a_gap_and_its_frame_arrives_late(db, model, take):
    R = 12.0
    state = S.start(C.initial_state(db, model), 1.0)
    for i in range(10):
        state, _ = S.arrive(state, _pf(take, i, 10.0 + (i + 1) / R))
    deadline = S.next_deadline(state)
    assert deadline == pytest.approx(10.0 + 11 / R + 0.5 / R)
    state, tick = S.expire(state, deadline - 1e-6)
    assert not tick.outputs and state.slots == 10
    state, tick = S.expire(state, deadline + 1e-6)
    assert state.slots == 11 and [(g.pad_frame, g.reason) for o in tick.outputs for g in o.gaps] == [(10, "missing")]
    assert len(tick.frames) == 5  # the output goes on
    state, tick = S.arrive(state, _pf(take, 10, deadline + 0.01))
    assert tick.late == 1 and state.slots == 11 and not len(tick.frames)
    assert [g.reason for o in tick.outputs for g in o.gaps] == ["late"]
    state, tick = S.arrive(state, _pf(take, 11, 10.0 + 12 / R))
    assert tick.late == 0 and state.slots == 12


def test_live_equals_offline_decisions_log_and_bvh(db, model, take, offline, tmp_path):
    sinks = (BvhSink(tmp_path / "a.bvh"), TableSink(tmp_path / "d.csv"), TableSink(tmp_path / "g.csv", "gaps"))
    res = run_live(db, model, ReplaySource(take.pressure, speed=4.0), loop_params=GENEROUS, sinks=sinks)
    s = res.summary
    assert res.ended == "source" and s["pad"]["received"] == len(take.pressure) and not res.gaps
    assert len(offline.decisions) >= 4
    assert decision_keys(res.decisions) == decision_keys(offline.decisions)
    k = offline.look_ahead
    assert s["output"]["frames"] == 5 * (len(take.pressure) + k + 1)  # pre-roll included, every frame once
    got = pd.read_csv(tmp_path / "d.csv")
    want = pd.read_csv(io.StringIO(offline.decision_table().to_csv(index=False, float_format="%.6g")))
    pd.testing.assert_frame_equal(got, want)
    text = (tmp_path / "a.bvh").read_text()
    ref = format_bvh(offline.motion())
    n = offline.motion().n_frames
    assert text.replace(f"Frames: {n:<10d}\n", f"Frames: {n}\n") == ref  # line for line
    assert read_bvh(tmp_path / "a.bvh").n_frames == offline.motion().n_frames
    assert pd.read_csv(tmp_path / "g.csv").empty
    assert 0 < s["cpu"]["share_of_one_core"] < 2 and s["latency"]["ideal_s"] == pytest.approx((k + 2) / 12 / 4)


def test_faults_keep_60hz_and_each_is_a_logged_gap(db, model, take, tmp_path):
    faults = FaultSpec.parse("drop=0.03,late=0.02:0.3,seed=5")
    rec = take.pressure
    plan = send_plan(rec.timestamps, 12.0, 2.0, faults)
    dropped = sorted(set(range(len(rec))) - {p.index for p in plan})
    late = sorted(p.index for p in plan if p.kind == "late")
    assert dropped and late
    src = ReplaySource(rec, speed=2.0, faults=faults)
    res = run_live(db, model, src, loop_params=S.LoopParams(late_after=0.1), sinks=(TableSink(tmp_path / "g.csv",
                                                                                               "gaps"),))
    gaps = {(g.pad_frame, g.reason) for g in res.gaps}
    assert {(i, "missing") for i in dropped + late} <= gaps
    late_slots = {int(re.search(r"filled slot (\d+)", g.detail).group(1)) for g in res.gaps if g.reason == "late"}
    assert set(late) <= late_slots  # a late frame is logged when it comes, naming the slot it belonged to
    logged = pd.read_csv(tmp_path / "g.csv")
    assert len(logged) == len(res.gaps) and set(zip(logged.pad_frame, logged.reason)) == gaps
    k = res.state.controller.session.timing.k
    assert res.summary["output"]["frames"] == 5 * (len(rec) + k + 1)  # nothing skipped: 60 Hz kept
    assert res.summary["pad"]["slots"] == len(rec) + k  # every slot filled (the last k by the end)


def test_stop_flushes_the_bvh_and_the_log(db, model, take, tmp_path):
    stop = threading.Event()
    timer = threading.Timer(2.0, stop.set)
    bvh, log = BvhSink(tmp_path / "a.bvh", flush_every=10_000), TableSink(tmp_path / "d.csv")
    timer.start()
    res = run_live(db, model, ReplaySource(take.pressure, speed=2.0), loop_params=GENEROUS, sinks=(bvh, log),
                   stop=stop)
    timer.cancel()
    assert res.ended == "stop" and res.summary["output"]["flushed_after_stop"] > 0
    assert read_bvh(tmp_path / "a.bvh").n_frames == bvh.writer.n_frames > 0
    assert len(pd.read_csv(tmp_path / "d.csv")) == len(res.decisions) == log.rows


def test_ctrl_c_stops_cleanly_and_flushes(db, model, take, tmp_path):
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("Ctrl-C reaches the main thread only")
    timer = threading.Timer(2.0, _thread.interrupt_main)
    bvh = BvhSink(tmp_path / "a.bvh", flush_every=10_000)
    timer.start()
    try:
        res = run_live(db, model, ReplaySource(take.pressure, speed=2.0), loop_params=GENEROUS, sinks=(bvh,))
    finally:
        timer.cancel()
    assert res.ended == "interrupt"
    assert read_bvh(tmp_path / "a.bvh").n_frames == bvh.writer.n_frames > 0


def test_the_avatar_stream_carries_every_frame_and_decision(db, model, take, offline):
    import socket

    got, done = bytearray(), threading.Event()

    def connect(addr):
        sock = socket.create_connection(addr, timeout=10.0)

        def read():
            while (data := sock.recv(1 << 16)):
                got.extend(data)
            sock.close()
            done.set()

        threading.Thread(target=read, daemon=True).start()
        sink.server.wait_clients(1, timeout=10.0)

    sink = AvatarStreamSink(on_listen=connect)
    snap = SnapshotSink()
    res = run_live(db, model, ReplaySource(take.pressure, speed=4.0), loop_params=GENEROUS, sinks=(sink, snap))
    assert done.wait(10.0)
    assert sink.address[0] == "127.0.0.1"  # localhost unless a host is given (footsee live --bind)
    out = wire.Decoder("avatar", wire.AVATAR).feed(bytes(got))
    frames = [r for r in out if isinstance(r, wire.AvatarFrameRecord)]
    events = [r.data for r in out if isinstance(r, wire.EventRecord)]
    assert isinstance(out[0], wire.AvatarHeader) and isinstance(out[-1], wire.EndRecord)
    assert [f.index for f in frames] == list(range(frames[0].index, frames[0].index + len(frames)))
    assert len(frames) == res.summary["output"]["frames"] and res.summary["outputs"]["avatar-stream"]["dropped"] == 0
    sess = offline.session_frames()
    live = {f.index: f for f in frames}
    for n in range(0, len(sess), 37):
        np.testing.assert_allclose(live[int(sess.index[n])].quats, sess.quats[n], atol=1e-12)
    assert [(e["frame"], e["label"]) for e in events] == [(d.event.frame, d.event.label) for d in offline.decisions]
    last = snap.take()
    assert last is not None and last.n == len(frames) and last.frame.index == frames[-1].index


def test_the_live_view_draws_headless(db, model, take):
    import matplotlib

    matplotlib.use("Agg")
    from footsee.live.view import LiveView, show_window

    snap = SnapshotSink()
    stop, done = threading.Event(), threading.Event()
    drawn = {}

    def view():
        drawn["n"] = show_window(snap, stop, done, fps=50.0, max_frames=1)

    t = threading.Thread(target=view)
    t.start()
    run_live(db, model, ReplaySource(take.pressure, speed=8.0), loop_params=GENEROUS, sinks=(snap,))
    t.join(30.0)  # the last snapshot stays: the view draws it, then stops (max_frames)
    done.set()
    t.join(5.0)
    assert drawn["n"] >= 1
    v = LiveView(snap.info)
    assert v.update(snap.take()) and not v.update(snap.take())
    assert v.png()[:8] == b"\x89PNG\r\n\x1a\n"
    v.close()
