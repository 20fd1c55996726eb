"""Pad frames over localhost: plain TCP with the FootSee wire format against ZeroMQ (PUSH/PULL).

The choice of transport for :mod:`footsee.live` was made on these figures. A
sender process sends ``--frames`` frames of the paper's pad (64 x 80, 5,133
bytes with the wire's record header) at ``--rate`` Hz, each stamped with
``time.monotonic()`` (one clock for both processes on Linux); the receiver
decodes them (:class:`footsee.live.wire.Decoder` for TCP; ZeroMQ delivers
whole messages, decoded the same way) and prints, per transport, the one-way
latency (median, p99, max) and each side's CPU time per frame. Timings on a
shared machine are noisy: compare the two transports within one run.

Run: ``python benchmarks/bench_transport.py [--frames 2000] [--rate 200]``.
ZeroMQ (pyzmq) is optional; without it only TCP is measured.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import socket
import time

import numpy as np

from footsee.live import wire
from footsee.pressure import PadSpec

SPEC = PadSpec()


def _frames(n: int) -> np.ndarray:
    rng = np.random.default_rng(0)
    return rng.integers(0, 120, size=(8, *SPEC.shape), dtype=np.uint8)


def _pace(i: int, t0: float, rate: float) -> None:
    due = t0 + i / rate
    while (d := due - time.monotonic()) > 0:
        time.sleep(d)


def _tcp_sender(port: int, n: int, rate: float, out) -> None:
    frames = _frames(n)
    with socket.create_connection(("127.0.0.1", port)) as s:
        s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        c0 = time.process_time()
        s.sendall(wire.encode_pad_header(SPEC))
        t0 = time.monotonic()
        for i in range(n):
            _pace(i, t0, rate)
            s.sendall(wire.encode_pad_frame(i, time.monotonic(), frames[i % len(frames)]))
        s.sendall(wire.encode_end())
        out.put(time.process_time() - c0)


def _zmq_sender(port: int, n: int, rate: float, out) -> None:
    import zmq

    frames = _frames(n)
    ctx = zmq.Context()
    s = ctx.socket(zmq.PUSH)
    s.connect(f"tcp://127.0.0.1:{port}")
    c0 = time.process_time()
    s.send(wire.encode_pad_header(SPEC))
    t0 = time.monotonic()
    for i in range(n):
        _pace(i, t0, rate)
        s.send(wire.encode_pad_frame(i, time.monotonic(), frames[i % len(frames)]))
    s.send(wire.encode_end())
    out.put(time.process_time() - c0)
    s.close(linger=1000)
    ctx.term()


def _receive_tcp(n: int, rate: float) -> tuple[np.ndarray, float, float]:
    srv = socket.create_server(("127.0.0.1", 0))
    port = srv.getsockname()[1]
    q = mp.Queue()
    p = mp.Process(target=_tcp_sender, args=(port, n, rate, q))
    p.start()
    conn, _ = srv.accept()
    dec = wire.Decoder("tcp", wire.PAD)
    lat = []
    c0 = time.process_time()
    while not dec.done:
        data = conn.recv(65536)
        if not data:
            break
        now = time.monotonic()
        for r in dec.feed(data):
            if isinstance(r, wire.PadFrameRecord):
                lat.append(now - r.timestamp)
    cpu = time.process_time() - c0
    send_cpu = q.get()
    p.join()
    conn.close()
    srv.close()
    return np.array(lat), cpu, send_cpu


def _receive_zmq(n: int, rate: float) -> tuple[np.ndarray, float, float]:
    import zmq

    ctx = zmq.Context()
    s = ctx.socket(zmq.PULL)
    port = s.bind_to_random_port("tcp://127.0.0.1")
    q = mp.Queue()
    p = mp.Process(target=_zmq_sender, args=(port, n, rate, q))
    p.start()
    dec = wire.Decoder("zmq", wire.PAD)
    lat = []
    c0 = time.process_time()
    while not dec.done:
        data = s.recv()
        now = time.monotonic()
        for r in dec.feed(data):
            if isinstance(r, wire.PadFrameRecord):
                lat.append(now - r.timestamp)
    cpu = time.process_time() - c0
    send_cpu = q.get()
    p.join()
    s.close()
    ctx.term()
    return np.array(lat), cpu, send_cpu


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=2000)
    ap.add_argument("--rate", type=float, default=200.0)
    args = ap.parse_args(argv)
    runs = [("tcp + wire", _receive_tcp)]
    try:
        import zmq  # noqa: F401

        runs.append(("zeromq push/pull", _receive_zmq))
    except ImportError:
        print("pyzmq not installed: ZeroMQ not measured")
    print(f"{args.frames} frames of {SPEC.rows} x {SPEC.cols} at {args.rate:g} Hz over 127.0.0.1")
    print(f"{'transport':18s} {'median ms':>9s} {'p99 ms':>8s} {'max ms':>8s} {'recv us/frame':>14s} "
          f"{'send us/frame':>14s}")
    for name, fn in runs:
        lat, cpu, send_cpu = fn(args.frames, args.rate)
        ms = lat * 1e3
        print(f"{name:18s} {np.median(ms):9.3f} {np.percentile(ms, 99):8.3f} {ms.max():8.3f} "
              f"{cpu / len(lat) * 1e6:14.1f} {send_cpu / len(lat) * 1e6:14.1f}")


if __name__ == "__main__":
    main()
