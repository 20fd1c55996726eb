"""Pad sources and the pad server (footsee.live.sources, .inject, .server) over 127.0.0.1.

The replay's timing with a speed factor on a made-up clock (exact), the fault plan, and a recording
served by ``serve_recording`` read back by :class:`TcpSource`: the same frames, faults where the plan
puts them, malformed records logged and skipped. Every network test is bounded and stops by itself.
"""

from __future__ import annotations

import logging
import socket
import threading

import numpy as np
import pytest

from footsee.errors import FormatError, ValidationError
from footsee.live import wire
from footsee.live.inject import FaultSpec, fault_kinds, send_plan
from footsee.live.server import Broadcaster, serve_recording
from footsee.live.sources import ReplaySource, TcpSource
from footsee.pressure import PadSpec, PressureSequence

SPEC = PadSpec(rows=6, cols=5, levels=120)


def _recording(n=40, seed=0):
    frames = np.random.default_rng(seed).integers(0, 121, size=(n, *SPEC.shape), dtype=np.uint8)
    return PressureSequence(frames, 3.0 + np.arange(n) / SPEC.rate, SPEC)


class FakeClock:
    """A clock that moves only when the source sleeps."""

    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t

    def sleep(self, dt):
        self.t += dt


@pytest.mark.parametrize("speed", [1.0, 2.5, 0.5])
def test_replay_hands_out_each_frame_when_its_interval_ends(speed):
    rec = _recording(12)
    clk = FakeClock()
    got = list(ReplaySource(rec, speed=speed, clock=clk, sleep=clk.sleep))
    assert [p.seq for p in got] == list(range(12))
    arrival = np.array([p.arrival for p in got]) - 100.0
    np.testing.assert_allclose(arrival, (np.arange(12) + 1) / SPEC.rate / speed, atol=1e-9)
    np.testing.assert_array_equal([p.timestamp for p in got], rec.timestamps)
    np.testing.assert_array_equal(np.stack([p.frame for p in got]), rec.frames)


def test_replay_with_faults_follows_the_plan():
    rec = _recording(200)
    faults = FaultSpec.parse("drop=0.05,late=0.05:0.25,nan=0.02,flood=0.02,garbage=0.01,seed=3")
    plan = send_plan(rec.timestamps, SPEC.rate, 2.0, faults)
    clk = FakeClock()
    src = ReplaySource(rec, speed=2.0, faults=faults, clock=clk, sleep=clk.sleep)
    got = list(src)
    kept = [s for s in plan if s.kind != "garbage"]
    assert [p.seq for p in got] == [s.index for s in kept]
    assert src.counts == {"frames": len(kept), "errors": sum(s.kind == "garbage" for s in plan)}
    for p, s in zip(got, kept):
        assert p.arrival - 100.0 == pytest.approx(s.at)
        if s.kind == "nan":
            assert np.isnan(p.frame).all()
        elif s.kind == "flood":
            assert (p.frame == SPEC.levels).all()
        else:
            np.testing.assert_array_equal(p.frame, rec.frames[s.index])


def test_fault_plan_by_hand():
    ts = np.arange(6) / 2.0
    spec = FaultSpec(late=1.0, late_delay=0.75)
    assert [(s.at, s.index) for s in send_plan(ts, 2.0, 1.0, spec)] == [(1.25, 0), (1.75, 1), (2.25, 2), (2.75, 3),
                                                                      (3.25, 4), (3.75, 5)]
    plan = send_plan(ts, 2.0, 2.0, FaultSpec(burst=1.0, burst_size=3))
    assert [(s.at, s.index, s.copy) for s in plan[:4]] == [(0.25, 0, 0), (0.25, 0, 1), (0.25, 0, 2), (0.5, 1, 0)]
    assert send_plan(ts, 2.0, 1.0, FaultSpec(drop=1.0)) == []
    kinds = FaultSpec.parse("drop=0.3,nan=0.2,seed=9")
    counts = np.bincount(fault_kinds(20_000, kinds), minlength=7)
    assert counts[1] / 20_000 == pytest.approx(0.3, abs=0.015) and counts[3] / 20_000 == pytest.approx(0.2, abs=0.015)
    assert FaultSpec.parse(kinds.text()) == kinds


@pytest.mark.parametrize("text, words", [("drop=2", "fraction in 0..1"), ("drop=0.6,late=0.6", "add up to 1.2"),
                                         ("late=0.1:-1", "late delay"), ("burst=0.1:0", "1..1000 copies"),
                                         ("drop", "kind=value"), ("drop=0.1,drop=0.2", "given once"),
                                         ("nan=x", "cannot read"), ("seed=-1", "seed must be")])
def test_fault_spec_refuses_bad_text(text, words):
    with pytest.raises(ValidationError, match=words):
        FaultSpec.parse(text)


def _serve(rec, **kw):
    """``serve_recording`` in a thread; returns (address, thread, result dict)."""
    ready, result = threading.Event(), {}
    addr = {}

    def run():
        result.update(serve_recording(rec, port=0, wait=10.0, on_ready=lambda a: (addr.update(a=a), ready.set()),
                                      **kw))

    t = threading.Thread(target=run, daemon=True)
    t.start()
    assert ready.wait(10.0)
    return addr["a"], t, result


def test_tcp_stream_delivers_the_recording():
    rec = _recording(30)
    (host, port), t, result = _serve(rec, speed=20.0, source="rec.npz")
    assert host == "127.0.0.1"  # localhost unless told otherwise
    src = TcpSource(host, port, timeout=10.0)
    assert src.spec == SPEC and src.speed == 20.0 and src.source == "rec.npz"
    got = list(src)
    t.join(10.0)
    assert [p.seq for p in got] == list(range(30)) and src.counts["errors"] == 0
    np.testing.assert_array_equal(np.stack([p.frame for p in got]), rec.frames)
    np.testing.assert_array_equal([p.timestamp for p in got], rec.timestamps)
    assert result["sent"] == 30 and result["clients"] == 1 and not result["timed_out"]


def test_tcp_stream_with_faults_logs_malformed_records_and_goes_on(caplog):
    rec = _recording(150)
    faults = FaultSpec.parse("drop=0.04,late=0.03,nan=0.03,burst=0.02:3,garbage=0.03,seed=11")
    plan = send_plan(rec.timestamps, SPEC.rate, 30.0, faults)
    (host, port), t, result = _serve(rec, speed=30.0, faults=faults)
    with caplog.at_level(logging.ERROR, logger="footsee.live"):
        src = TcpSource(host, port)
        got = list(src)
    t.join(10.0)
    expect = [s for s in plan if s.kind != "garbage"]
    assert [p.seq for p in got] == [s.index for s in expect]
    n_garbage = sum(s.kind == "garbage" for s in plan)
    assert n_garbage > 0 and src.counts["errors"] == n_garbage
    bad = [r for r in caplog.records if "expected 43 (13 + 6 x 5)" in r.getMessage()]
    assert len(bad) == n_garbage
    for p, s in zip(got, expect):
        assert np.isnan(p.frame).all() if s.kind == "nan" else np.array_equal(p.frame, rec.frames[s.index])
    assert result["drop"] == sum(1 for i in range(150) if i not in {s.index for s in plan})


def test_tcp_source_errors_name_the_stream():
    with socket.create_server(("127.0.0.1", 0)) as srv:
        port = srv.getsockname()[1]
    with pytest.raises(FormatError, match=rf"tcp://127.0.0.1:{port}: cannot connect"):
        TcpSource("127.0.0.1", port, timeout=2.0)
    garbage = Broadcaster(b"HTTP/1.1 200 OK\r\n\r\n", name="not-footsee")
    try:
        with pytest.raises(FormatError, match="not a FootSee stream"):
            TcpSource(*garbage.address, timeout=5.0)
    finally:
        garbage.close()


def test_serve_recording_times_out_without_a_client():
    res = serve_recording(_recording(3), port=0, wait=0.2)
    assert res["timed_out"] and res["sent"] == 0


def test_a_slow_client_loses_records_never_the_publisher():
    """A client that never reads: its queue fills to max_pending, the rest is dropped and counted."""
    srv = Broadcaster(wire.preamble(wire.PAD), max_pending=100_000, name="slow")
    try:
        cli = socket.create_connection(srv.address, timeout=5.0)
        cli.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        assert srv.wait_clients(1, timeout=5.0)
        record = b"F" + (10_000).to_bytes(4, "little") + bytes(10_000)
        for _ in range(2_000):  # 20 MB offered to a client that reads nothing
            srv.publish(record)
        assert srv.dropped > 1_000
        ok = srv.publish(record)
        assert ok in (0, 1)
        cli.close()
    finally:
        srv.close()
