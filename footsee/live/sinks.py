"""Where a live session's output goes: files written as it goes, a network stream, the live view's snapshot.

Every output is a :class:`Sink`: the loop offers it frames (at their due
times), the controller's records (decisions, gaps) and the pad frames it
filled slots with, and never waits for it. A :class:`ThreadedSink` does its
work in a thread of its own behind a bounded queue; what does not fit is
dropped and counted (``dropped``), so a slow disk costs frames in a file, not
the 60 Hz schedule.

* :class:`BvhSink` -- the avatar as BVH, written as it goes
  (:class:`footsee.io.bvh.BvhStreamWriter`); the session's frames only (no
  pre-roll), as :meth:`footsee.controller.ControllerRun.motion` gives them;
* :class:`TableSink` -- the decision log (or the gap log) as CSV, a row per
  record as it comes, the columns of the offline run's tables
  (:meth:`~footsee.controller.ControllerRun.decision_table`);
* :class:`AvatarStreamSink` -- joint rotations per frame over TCP in the
  wire format (:mod:`footsee.live.wire`), decisions as ``D`` records;
* :class:`SnapshotSink` -- the latest frame with its pad frame, label and
  activity score, for a live view to poll.
"""

from __future__ import annotations

import csv
import logging
import math
import queue
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import controller as C
from ..pressure import PadSpec
from . import wire
from .server import Broadcaster

__all__ = ["StreamInfo", "Sink", "ThreadedSink", "BvhSink", "TableSink", "AvatarStreamSink", "Snapshot",
           "SnapshotSink"]

log = logging.getLogger("footsee.live")


@dataclass(frozen=True, eq=False)
class StreamInfo:
    """What an output needs to know before the first frame: skeleton, rates, look-ahead, pad, threshold."""

    skeleton: object
    rate: float
    pad_rate: float
    look_ahead: int
    speed: float
    spec: PadSpec
    threshold: float


class Sink:
    """An output of the live loop (every hook optional; none may block)."""

    name = "sink"

    def __init__(self) -> None:
        self.dropped = 0

    def start(self, info: StreamInfo) -> None:
        self.info = info

    def pad(self, slot: int, frame, activity: float | None) -> None:
        """Pad frame ``frame`` filled ``slot`` (None: the slot was missing); ``activity`` its score."""

    def frames(self, block: C.FrameBlock) -> None:
        """Frames emitted now."""

    def records(self, output: C.Output) -> None:
        """The records of one controller call (decisions, gaps, ...)."""

    def close(self) -> None:
        """Flush and release (the loop has stopped)."""

    def stats(self) -> dict:
        return {"dropped": self.dropped}


class ThreadedSink(Sink):
    """A sink whose work runs in its own thread, fed through a bounded queue of ``maxsize`` items.

    The thread wakes every ``interval`` seconds and takes everything queued
    at once (frames of several emissions in one write: one thread wake-up per
    interval, not per frame). Subclasses implement ``_open()``,
    ``_frames(blocks)``, ``_records(outputs)`` and ``_finish()``; an exception
    in them is logged once and switches the sink off (the loop goes on).
    """

    def __init__(self, maxsize: int = 1024, interval: float = 0.1) -> None:
        super().__init__()
        self._q: queue.Queue = queue.Queue(maxsize)
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.interval = float(interval)
        self.failed: str | None = None

    def start(self, info: StreamInfo) -> None:
        super().start(info)
        self._open()
        self._thread = threading.Thread(target=self._run, name=f"footsee-{self.name}", daemon=True)
        self._thread.start()

    def _offer(self, kind: str, item) -> None:
        if self.failed is not None:
            return
        try:
            self._q.put_nowait((kind, item))
        except queue.Full:
            self.dropped += 1

    def frames(self, block) -> None:
        self._offer("frames", block)

    def records(self, output) -> None:
        if output.decisions or output.gaps:
            self._offer("records", output)

    def _batch(self) -> None:
        items = []
        while True:
            try:
                items.append(self._q.get_nowait())
            except queue.Empty:
                break
        if not items or self.failed is not None:
            return
        try:
            blocks = [it for kind, it in items if kind == "frames"]
            if blocks:
                self._frames(blocks)
            outs = [it for kind, it in items if kind == "records"]
            if outs:
                self._records(outs)
        except Exception as exc:  # noqa: BLE001 - a failing output must not stop the loop
            self.failed = f"{type(exc).__name__}: {exc}"
            log.error("%s: output stopped: %s", self.name, self.failed)

    def _run(self) -> None:
        while not self._stop.wait(self.interval):
            self._batch()
        self._batch()
        try:
            self._finish()
        except Exception as exc:  # noqa: BLE001
            self.failed = self.failed or f"{type(exc).__name__}: {exc}"
            log.error("%s: closing failed: %s", self.name, exc)

    def close(self) -> None:
        if self._thread is None:
            return
        self._stop.set()
        self._thread.join(30.0)
        self._thread = None

    def stats(self) -> dict:
        return {"dropped": self.dropped, "failed": self.failed}

    def _open(self) -> None:
        pass

    def _frames(self, blocks: list) -> None:
        pass

    def _records(self, outputs: list) -> None:
        pass

    def _finish(self) -> None:
        pass


class BvhSink(ThreadedSink):
    """The avatar's session frames written to ``path`` as BVH as they come (every ``flush_every`` frames on disk)."""

    name = "bvh"

    def __init__(self, path, flush_every: int = 60, maxsize: int = 1024, interval: float = 0.1) -> None:
        super().__init__(maxsize, interval)
        self.path = Path(path)
        self.flush_every = flush_every
        self.writer = None

    def _open(self) -> None:
        from ..io.bvh import BvhStreamWriter

        self.writer = BvhStreamWriter(self.path, self.info.skeleton, self.info.rate, flush_every=self.flush_every)

    def _frames(self, blocks: list) -> None:
        block = C.FrameBlock.concat(blocks, self.info.skeleton.n_joints)
        keep = block.pad_frame >= 0
        if keep.any():
            self.writer.write(block.quats[keep], block.root[keep])

    def _finish(self) -> None:
        if self.writer is not None:
            self.writer.close()

    def stats(self) -> dict:
        return {**super().stats(), "frames": 0 if self.writer is None else self.writer.n_frames, "path": str(self.path)}


def _table(output, info: StreamInfo, what: str):
    """The offline run's table (decisions or gaps) of one output's records."""
    J = info.skeleton.n_joints
    run = C.ControllerRun(frames=C.FrameBlock.empty(J), decisions=output.decisions, gaps=output.gaps, transitions=(),
                          step_fixes=(), skeleton=info.skeleton, rate=info.rate, pad_rate=info.pad_rate,
                          look_ahead=info.look_ahead, pad_offset=None, n_pad_frames=0)
    return run.decision_table() if what == "decisions" else run.gap_table()


class TableSink(ThreadedSink):
    """The decision log (``what="decisions"``) or the gap log (``"gaps"``) as CSV, a row per record, flushed as it goes."""

    def __init__(self, path, what: str = "decisions", maxsize: int = 4096, interval: float = 0.1) -> None:
        super().__init__(maxsize, interval)
        if what not in ("decisions", "gaps"):
            raise ValueError(f"TableSink: what must be 'decisions' or 'gaps', got {what!r}")
        self.path = Path(path)
        self.what = what
        self.name = f"{what}-log"
        self.rows = 0
        self._fh = None

    def _open(self) -> None:
        self._fh = open(self.path, "w", newline="", encoding="utf-8")  # noqa: SIM115 - closed in _finish
        empty = C.Output(C.FrameBlock.empty(self.info.skeleton.n_joints))
        csv.writer(self._fh).writerow(list(_table(empty, self.info, self.what).columns))
        self._fh.flush()

    def _records(self, outputs: list) -> None:
        recs = [o for o in outputs if getattr(o, self.what)]
        if not recs:
            return
        J = self.info.skeleton.n_joints
        table = _table(C.Output.join(recs, J) if len(recs) > 1 else recs[0], self.info, self.what)
        self._fh.write(table.to_csv(index=False, header=False, float_format="%.6g"))
        self._fh.flush()
        self.rows += len(table)

    def _finish(self) -> None:
        if self._fh is not None:
            self._fh.close()

    def stats(self) -> dict:
        return {**super().stats(), "rows": self.rows, "path": str(self.path)}


def _json_value(v):
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return None if not math.isfinite(float(v)) else float(v)
    return v


def decision_json(d, look_ahead: int, pad_rate: float) -> dict:
    """One decision as the avatar stream's ``D`` record carries it (NaN as null)."""
    e = d.event
    out = {"frame": e.frame, "decided_at": e.decided_at, "kind": e.kind, "label": e.label, "take": e.take_id,
           "take_frame": e.take_frame, "warp_rate": e.warp_rate, "distance": e.distance,
           "normalized": e.normalized, "activity": e.activity, "action": d.action,
           "output_index": d.output_index, "emit_time": (e.frame + look_ahead + 2) / pad_rate}
    return {k: _json_value(v) for k, v in out.items()}


class AvatarStreamSink(Sink):
    """The avatar over TCP in the wire format: ``A`` records per frame, ``D`` per decision (127.0.0.1 unless ``host``).

    Clients may connect at any time; each gets the header first. A slow
    client loses records (counted), never the loop's time. ``on_listen``:
    called with ``(host, port)`` once listening (``port=0`` picks one).
    """

    name = "avatar-stream"

    def __init__(self, host: str = "127.0.0.1", port: int = 0, max_pending: int = 1 << 20, on_listen=None) -> None:
        super().__init__()
        self.host, self.port, self.max_pending = host, int(port), max_pending
        self.on_listen = on_listen
        self.server: Broadcaster | None = None

    def start(self, info: StreamInfo) -> None:
        super().start(info)
        opening = wire.encode_avatar_header(info.skeleton, info.rate, info.pad_rate, info.look_ahead)
        self.server = Broadcaster(opening, self.host, self.port, self.max_pending, name="avatar-stream")
        self.address = self.server.address
        if self.on_listen is not None:
            self.on_listen(self.address)

    def frames(self, block) -> None:
        self.server.publish(wire.encode_avatar_frames(block))

    def records(self, output) -> None:
        for d in output.decisions:
            self.server.publish(wire.encode_event(decision_json(d, self.info.look_ahead, self.info.pad_rate)))

    def close(self) -> None:
        if self.server is not None:
            self.server.publish(wire.encode_end())
            self.server.drain(1.0)
            self.server.close()

    def stats(self) -> dict:
        s = self.server
        return {"dropped": 0 if s is None else s.dropped, "clients": 0 if s is None else s.clients_seen,
                "address": None if s is None else f"{s.address[0]}:{s.address[1]}"}


@dataclass(frozen=True, eq=False)
class Snapshot:
    """What a live view shows: the latest output ``frame``, the ``pressure`` of the pad frame it shows
    (None if that slot was missing), that frame's ``activity`` and the ``threshold``, the frames
    emitted so far (``n``), when (``time.monotonic()``), and ``history``: ``(pad frame, activity)``
    of the recent pad frames up to the one shown."""

    frame: C.OutputFrame
    pressure: np.ndarray | None
    activity: float | None
    threshold: float
    n: int
    at: float
    history: tuple = ()


class SnapshotSink(Sink):
    """Keeps the latest :class:`Snapshot` for a view to :meth:`take` (the view shows what it finds, never queues)."""

    name = "view"

    def __init__(self, history: int = 128) -> None:
        super().__init__()
        self._lock = threading.Lock()
        self._pads: dict[int, tuple] = {}
        self._history = int(history)
        self._latest: Snapshot | None = None
        self.n = 0

    def pad(self, slot: int, frame, activity) -> None:
        with self._lock:
            self._pads[slot] = (frame, activity)
            for old in [s for s in self._pads if s < slot - self._history]:
                del self._pads[old]

    def frames(self, block) -> None:
        f = block.frame(len(block) - 1)
        with self._lock:
            self.n += len(block)
            frame, act = self._pads.get(f.pad_frame, (None, None))
            hist = tuple((s, a) for s, (_, a) in sorted(self._pads.items()) if s <= f.pad_frame and a is not None)
            self._latest = Snapshot(f, frame, act, self.info.threshold, self.n, time.monotonic(), hist)

    def take(self) -> Snapshot | None:
        with self._lock:
            return self._latest
