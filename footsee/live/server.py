"""Streams out: a TCP :class:`Broadcaster` (pad server, avatar output) and :func:`serve_recording`.

A :class:`Broadcaster` listens on ``host:port`` (127.0.0.1 unless told
otherwise), sends every client that connects the stream's opening bytes
(preamble and header, :mod:`footsee.live.wire`) and then whatever is
published. It never blocks the publisher: each client has a bounded queue of
whole records (``max_pending`` bytes); a record that does not fit is dropped
for that client and counted, so a slow or stalled client loses frames while
the others and the publisher go on. One thread serves all clients
(``selectors``); it stops with :meth:`Broadcaster.close`.

:func:`serve_recording` is ``footsee serve-pad``: a recording replayed as a
pad stream at its real rate times a speed factor, with injected faults
(:mod:`footsee.live.inject`).
"""

from __future__ import annotations

import logging
import selectors
import socket
import threading
import time
from collections import deque

import numpy as np

from ..pressure import PressureSequence
from . import wire
from .inject import FaultSpec, send_plan

__all__ = ["Broadcaster", "serve_recording"]

log = logging.getLogger("footsee.live")


class _Client:
    def __init__(self, sock: socket.socket, addr, opening: bytes) -> None:
        self.sock, self.addr = sock, addr
        self.queue: deque[bytes] = deque([opening])
        self.head = memoryview(b"")  # the part of the record being sent
        self.pending = len(opening)
        self.dropped = 0


class Broadcaster:
    """A TCP server that sends ``opening`` then every published record to every connected client.

    ``port=0`` picks a free port (:attr:`address` tells which). ``name``
    names it in logs. Counters: ``clients_seen``, ``dropped`` (records not
    queued for a client whose queue was full), ``sent_bytes``.
    """

    def __init__(self, opening: bytes, host: str = "127.0.0.1", port: int = 0, max_pending: int = 1 << 20,
                 name: str = "stream") -> None:
        self.opening = bytes(opening)
        self.max_pending = int(max_pending)
        self.name = name
        self._srv = socket.create_server((host, int(port)))
        self._srv.setblocking(False)
        self.address = self._srv.getsockname()[:2]
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_r.setblocking(False)
        self._wake_w.setblocking(False)
        self._sel = selectors.DefaultSelector()
        self._sel.register(self._srv, selectors.EVENT_READ, "accept")
        self._sel.register(self._wake_r, selectors.EVENT_READ, "wake")
        self._clients: dict[socket.socket, _Client] = {}
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._changed = threading.Condition(self._lock)
        self.clients_seen = 0
        self.dropped = 0
        self.sent_bytes = 0
        self._thread = threading.Thread(target=self._serve, name=f"footsee-{name}", daemon=True)
        self._thread.start()

    # -- the publisher's side ------------------------------------------------------------
    @property
    def n_clients(self) -> int:
        with self._lock:
            return len(self._clients)

    def publish(self, record: bytes) -> int:
        """Queue ``record`` for every client (never blocks); returns how many clients got it."""
        n = 0
        with self._lock:
            for c in self._clients.values():
                if c.pending + len(record) > self.max_pending:
                    c.dropped += 1
                    self.dropped += 1
                    continue
                c.queue.append(record)
                c.pending += len(record)
                n += 1
        self._wake()
        return n

    def wait_clients(self, n: int = 1, timeout: float | None = None, stop: threading.Event | None = None) -> bool:
        """Wait until ``n`` clients have connected (or ``stop`` is set); True if they did."""
        end = None if timeout is None else time.monotonic() + timeout
        with self._lock:
            while self.clients_seen < n:
                if stop is not None and stop.is_set():
                    return False
                left = 0.1 if end is None else min(0.1, end - time.monotonic())
                if left <= 0:
                    return False
                self._changed.wait(left)
            return True

    def drain(self, timeout: float = 2.0) -> bool:
        """Wait until every client's queue is sent (at most ``timeout`` s); True if all were."""
        end = time.monotonic() + timeout
        with self._lock:
            while any(c.pending for c in self._clients.values()):
                left = end - time.monotonic()
                if left <= 0:
                    return False
                self._changed.wait(min(left, 0.05))
            return True

    def close(self) -> None:
        """Stop serving and close every connection (what is still queued is lost: :meth:`drain` first)."""
        self._stop.set()
        self._wake()
        self._thread.join(5.0)

    def _wake(self) -> None:
        try:
            self._wake_w.send(b"\0")
        except (BlockingIOError, OSError):
            pass  # a wake-up is already pending, or the server is closed

    # -- the serving thread ---------------------------------------------------------------
    def _serve(self) -> None:
        try:
            while not self._stop.is_set():
                for key, events in self._sel.select(timeout=0.5):
                    if key.data == "accept":
                        self._accept()
                    elif key.data == "wake":
                        self._drain_wake()
                    else:
                        self._service(key.fileobj, events)
                self._update_interest()
        finally:
            self._shutdown()

    def _accept(self) -> None:
        try:
            sock, addr = self._srv.accept()
        except (BlockingIOError, OSError):
            return
        sock.setblocking(False)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        with self._lock:
            self._clients[sock] = _Client(sock, addr, self.opening)
            self.clients_seen += 1
            self._changed.notify_all()
        self._sel.register(sock, selectors.EVENT_READ | selectors.EVENT_WRITE, "client")
        log.info("%s: client %s:%s connected", self.name, *addr[:2])

    def _drain_wake(self) -> None:
        try:
            while self._wake_r.recv(4096):
                pass
        except (BlockingIOError, OSError):
            pass

    def _service(self, sock: socket.socket, events: int) -> None:
        c = self._clients.get(sock)
        if c is None:
            return
        if events & selectors.EVENT_READ:
            try:
                data = sock.recv(4096)  # clients send nothing; anything is read and dropped
            except (BlockingIOError, InterruptedError):
                data = b"."
            except OSError:
                data = b""
            if not data:
                self._drop_client(c, "disconnected")
                return
        if events & selectors.EVENT_WRITE:
            self._send(c)

    def _send(self, c: _Client) -> None:
        while True:
            with self._lock:
                if not c.head and c.queue:
                    c.head = memoryview(c.queue.popleft())
                if not c.head:
                    self._changed.notify_all()
                    return
            try:
                n = c.sock.send(c.head)
            except (BlockingIOError, InterruptedError):
                return
            except OSError as exc:
                self._drop_client(c, f"send failed ({exc.strerror or exc})")
                return
            with self._lock:
                c.head = c.head[n:]
                c.pending -= n
                self.sent_bytes += n

    def _update_interest(self) -> None:
        with self._lock:
            clients = list(self._clients.values())
        for c in clients:
            want = selectors.EVENT_READ | (selectors.EVENT_WRITE if c.pending else 0)
            try:
                if self._sel.get_key(c.sock).events != want:
                    self._sel.modify(c.sock, want, "client")
            except (KeyError, ValueError):
                pass

    def _drop_client(self, c: _Client, why: str) -> None:
        with self._lock:
            self._clients.pop(c.sock, None)
            self._changed.notify_all()
        try:
            self._sel.unregister(c.sock)
        except (KeyError, ValueError):
            pass
        c.sock.close()
        log.info("%s: client %s:%s %s (%d records dropped for it)", self.name, *c.addr[:2], why, c.dropped)

    def _shutdown(self) -> None:
        with self._lock:
            clients = list(self._clients.values())
        for c in clients:
            self._drop_client(c, "closed by the server")
        for s in (self._srv, self._wake_r, self._wake_w):
            try:
                self._sel.unregister(s)
            except (KeyError, ValueError):
                pass
            s.close()
        self._sel.close()


def _garbage(seq: int, ts: float, frame: np.ndarray) -> bytes:
    """A pad-frame record 7 bytes short: a malformed frame the receiver must log and skip."""
    rec = wire.encode_pad_frame(seq, ts, frame)
    body = rec[5:-7]
    return b"F" + len(body).to_bytes(4, "little") + body


def serve_recording(recording: PressureSequence, host: str = "127.0.0.1", port: int = 0, speed: float = 1.0,
                    faults: FaultSpec | None = None, wait: float | None = 60.0, clients: int = 1,
                    on_ready=None, stop: threading.Event | None = None, source: str = "") -> dict:
    """Replay ``recording`` as a pad stream (``footsee serve-pad``); returns what was sent.

    Listens on ``host:port``, calls ``on_ready((host, port))``, waits (at most
    ``wait`` s, None: forever) for ``clients`` clients, then sends frame ``i``
    at ``(t_i - t_0 + 1/rate) / speed`` s after the start, faults applied,
    then the end record; waits for the clients to take it, and closes.
    ``stop`` ends the replay early. Counts per send kind, ``dropped`` (records
    the clients' full queues refused) and ``clients``.
    """
    spec = recording.spec
    opening = wire.encode_pad_header(spec, speed, source)
    srv = Broadcaster(opening, host, port, name="serve-pad")
    counts = {k: 0 for k in ("ok", "drop", "late", "nan", "flood", "burst", "garbage")}
    try:
        if on_ready is not None:
            on_ready(srv.address)
        if not srv.wait_clients(clients, wait, stop):
            return {"sent": 0, "clients": srv.clients_seen, "timed_out": True, **counts}
        plan = send_plan(recording.timestamps, spec.rate, speed, faults)
        counts["drop"] = len(recording) - len({s.index for s in plan})
        flood = np.full(spec.shape, spec.levels, dtype=np.uint8)
        stop = stop or threading.Event()
        t0 = time.monotonic()
        sent = 0
        for s in plan:
            left = t0 + s.at - time.monotonic()
            if (left > 0 and stop.wait(left)) or stop.is_set():
                break
            ts = float(recording.timestamps[s.index])
            frame = flood if s.kind == "flood" else recording.frames[s.index]
            if s.kind == "garbage":
                rec = _garbage(s.index, ts, frame)
            else:
                rec = wire.encode_pad_frame(s.index, ts, frame, wire.FLAG_INVALID if s.kind == "nan" else 0)
            srv.publish(rec)
            counts[s.kind] += 1 if s.copy == 0 else 0
            sent += 1
        srv.publish(wire.encode_end({"sent": sent}))
        srv.drain(5.0)
        return {"sent": sent, "clients": srv.clients_seen, "dropped": srv.dropped, "timed_out": False, **counts}
    finally:
        srv.close()
