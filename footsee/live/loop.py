"""The real-time driver: a pad source in, the controller against the wall clock, 60 Hz frames out on time.

:func:`run_live` runs one session:

* a **reader thread** iterates the source and puts each frame in a bounded
  queue (``LoopParams.input_queue``; when it is full the oldest arrival is
  dropped and counted: a flood cannot grow memory or delay the newest frame);
* the **loop** (the calling thread) sleeps until the next event -- an
  arrival, the next output frame's due time, the next slot's missing deadline
  -- and then emits due frames to the outputs, declares missing slots, and
  steps the controller on arrivals (:mod:`footsee.live.schedule`). A step is
  deferred while an output frame is due within ``step_budget``, so the
  controller's work falls between two frames;
* the **outputs** (:mod:`footsee.live.sinks`) are offered frames and records
  without waiting; each drops what it cannot take, and counts it.

The session ends when the source ends (the controller's last ``k + 1`` slots
are then emitted on schedule), after ``duration`` seconds, when ``stop`` is
set or on Ctrl-C (``KeyboardInterrupt`` in the loop's thread): then the
remaining frames are handed to the outputs at once (counted as flushed, not
timed), every output is flushed and closed, and the figures
(:class:`~footsee.live.stats.LiveStats`) are returned with the decisions and
gaps. Nothing raised by the source, an output or a malformed frame stops
the loop: they are logged (logger ``footsee.live``) and counted.
"""

from __future__ import annotations

import logging
import queue
import sys
import threading
import time
from collections import deque
from dataclasses import dataclass

from .. import controller as C
from . import schedule as S
from .sinks import Sink, StreamInfo
from .sources import PadSource
from .stats import LiveStats

__all__ = ["LiveResult", "run_live", "raise_priority"]

log = logging.getLogger("footsee.live")
_END = object()


@dataclass(frozen=True, eq=False)
class LiveResult:
    """A live session: its ``summary`` (figures, :meth:`LiveStats.summary`), how it ``ended``
    (``"source"``, ``"duration"``, ``"stop"``, ``"interrupt"``), the ``decisions`` and ``gaps``
    (controller records, in order) and the final loop state."""

    summary: dict
    ended: str
    decisions: tuple
    gaps: tuple
    state: S.LoopState


class _Reader:
    """The reader thread: the source's frames into a bounded queue (oldest dropped when full)."""

    def __init__(self, source: PadSource, maxsize: int, stats: LiveStats) -> None:
        self.source, self.stats = source, stats
        self.q: queue.Queue = queue.Queue(maxsize)
        self.error: str | None = None
        self.thread = threading.Thread(target=self._run, name="footsee-live-reader", daemon=True)

    def _put(self, item) -> None:
        while True:
            try:
                self.q.put_nowait(item)
                return
            except queue.Full:
                try:
                    self.q.get_nowait()
                    self.stats.counts["queue_dropped"] += 1
                except queue.Empty:
                    pass

    def _run(self) -> None:
        try:
            for pf in self.source:
                self._put(pf)
        except Exception as exc:  # noqa: BLE001 - a failing source ends the stream, not the loop
            self.error = f"{type(exc).__name__}: {exc}"
            log.error("%s: %s", getattr(self.source, "name", "source"), self.error)
        finally:
            self._put(_END)


class _Driver:
    """The loop's mutable parts around the pure :class:`~footsee.live.schedule.LoopState`."""

    def __init__(self, state: S.LoopState, sinks, stats: LiveStats, clock, keep_records: bool) -> None:
        self.state, self.sinks, self.stats, self.clock = state, list(sinks), stats, clock
        self.due: deque = deque()  # (due time, block, row)
        self.arrivals: dict[int, float] = {}
        self.decisions: list = []
        self.gaps: list = []
        self.keep = keep_records
        self.ratio = state.controller.session.timing.ratio

    # -- outputs ---------------------------------------------------------------------------
    def _offer(self, method: str, *args) -> None:
        for s in self.sinks:
            try:
                getattr(s, method)(*args)
            except Exception as exc:  # noqa: BLE001 - an output's failure is its own
                s.dropped += 1
                log.error("%s: %s failed: %s", s.name, method, exc)

    def take(self, tick: S.Tick) -> None:
        """Queue a tick's frames for emission; hand its records and filled slots on."""
        for n in range(len(tick.frames)):
            self.due.append((float(tick.due[n]), tick.frames, n))
        for out in tick.outputs:
            self.stats.record_gaps(out.gaps)
            for g in out.gaps:
                log.info("gap: pad frame %d %s (%s; %s)", g.pad_frame, g.reason, g.detail, g.substitute)
            self.stats.counts["decisions"] += len(out.decisions)
            if self.keep:
                self.decisions.extend(out.decisions)
                self.gaps.extend(out.gaps)
            if out.decisions or out.gaps:
                self._offer("records", out)
        for d in tick.delays:
            self.stats.add("arrival_delay", d)
        for t in tick.steps:
            self.stats.add("step", t)
        self.stats.counts["pad_late"] += tick.late
        ctl = self.state.controller
        act = ctl.recognizer.act
        for slot, arrival in tick.filled:
            self.arrivals[slot] = arrival
            self._offer("pad", slot, ctl.inputs.last_good, None if act is None else float(act[-1]))
        self.stats.counts["slots"] = ctl.clock.n

    def next_due(self) -> float | None:
        return self.due[0][0] if self.due else None

    def emit_due(self, now: float, flush: bool = False) -> None:
        """Hand every frame due by ``now`` (all of them with ``flush``) to the outputs."""
        last = len(self.due) if flush else max((n + 1 for n, r in enumerate(self.due) if r[0] <= now), default=0)
        rows = [self.due.popleft() for _ in range(last)]  # in order, up to the last frame due
        if not rows:
            return
        at = self.clock()
        for due, block, n in rows:
            if flush:
                self.stats.counts["frames_flushed"] += 1
            else:
                self.stats.emitted(due, at)
            pf = int(block.pad_frame[n])
            if int(block.index[n]) == self.ratio * pf and pf in self.arrivals:
                arrival = self.arrivals.pop(pf)
                if not flush:
                    self.stats.add("latency", at - (arrival - 1.0 / (self.state.rate * self.state.speed)))
        for old in [s for s in self.arrivals if s < int(rows[-1][1].pad_frame[rows[-1][2]])]:
            del self.arrivals[old]
        blocks = _group(rows)
        for b in blocks:
            self._offer("frames", b)


def _group(rows) -> list:
    """Consecutive rows of one block as one slice (usually a single frame)."""
    out, start = [], 0
    for i in range(1, len(rows) + 1):
        if i == len(rows) or rows[i][1] is not rows[start][1] or rows[i][2] != rows[i - 1][2] + 1:
            block = rows[start][1]
            out.append(block[rows[start][2]:rows[i - 1][2] + 1])
            start = i
    return out


def _wait_time(drv: _Driver, state: S.LoopState, end_at: float | None, now: float) -> float:
    times = [t for t in (drv.next_due(), S.next_deadline(state), end_at) if t is not None]
    return max(0.0, min(times) - now) if times else 0.1


def _loop(drv: _Driver, reader: _Reader, stop: threading.Event, end_at: float | None) -> str:
    """The real-time loop until the source ends, the duration passes or ``stop`` is set.

    Frames that have arrived are stepped before any slot is declared missing
    (a loop that fell behind must not call queued frames lost), each step
    after the output frame due within ``step_budget`` has gone out.
    """
    clock, budget = drv.clock, drv.state.params.step_budget
    waiting: deque = deque()
    source_done = False
    while True:
        now = clock()
        drv.emit_due(now)
        if stop.is_set():
            return "stop"
        if end_at is not None and now >= end_at:
            return "duration"
        source_done = _pull(reader, waiting) or source_done
        nd = drv.next_due()
        if waiting and (nd is None or nd - clock() > budget):
            drv.stats.counts["pad_received"] += 1
            drv.state, tick = S.arrive(drv.state, waiting.popleft(), time.perf_counter)
            drv.take(tick)
            continue
        if not waiting:
            if source_done:
                drv.state, tick = S.end(drv.state)
                drv.take(tick)
                return "source"
            drv.state, tick = S.expire(drv.state, now, time.perf_counter)
            drv.take(tick)
        timeout = _wait_time(drv, drv.state, end_at, clock())
        if waiting:  # a step waits for the frame due first: sleep until then
            time.sleep(min(timeout, budget))
            continue
        try:
            item = reader.q.get(timeout=min(timeout, 0.25))
        except queue.Empty:
            continue
        if item is _END:
            source_done = True
        else:
            waiting.append(item)


def _pull(reader: _Reader, waiting: deque) -> bool:
    """Move what has arrived into ``waiting`` without blocking; True once the source's end came."""
    while True:
        try:
            item = reader.q.get_nowait()
        except queue.Empty:
            return False
        if item is _END:
            return True
        waiting.append(item)


def run_live(db, model, source, *, params: C.ControllerParams | None = None,
             loop_params: S.LoopParams | None = None, sinks: tuple[Sink, ...] = (), duration: float | None = None,
             stop: threading.Event | None = None, keep_records: bool = True, clock=time.monotonic,
             switch_interval: float | None = 0.001) -> LiveResult:
    """Run the controller live on ``source`` until it ends (or ``duration`` s, ``stop``, Ctrl-C).

    ``db``, ``model``, ``params``: as :func:`footsee.controller.initial_state`.
    ``source``: a :class:`~footsee.live.sources.PadSource`, or a function
    that opens one, called once the controller is ready (opening a session
    takes seconds; a stream connected before would queue up meanwhile).
    The frames go to ``sinks`` at their due times (wall clock ``clock``);
    ``keep_records`` keeps every decision and gap in the result (the report
    counts them either way). ``switch_interval``: the interpreter's thread
    switch interval during the session (:func:`sys.setswitchinterval`; None
    leaves it): with 1 ms the loop waits at most about that long for the
    GIL behind an output's or a view's thread (the default is 5 ms). Returns
    a :class:`LiveResult`.
    """
    lp = loop_params or S.LoopParams()
    ctl = C.initial_state(db, model, params)
    timing = ctl.session.timing
    source = source if isinstance(source, PadSource) else source()
    if source.spec.shape != ctl.session.spec.shape or abs(source.spec.rate - timing.pad_rate) > 1e-9:
        log.warning("%s: the source's pad is %dx%d at %g Hz, the database's %dx%d at %g Hz",
                    source.name, *source.spec.shape, source.spec.rate, *ctl.session.spec.shape, timing.pad_rate)
    state = S.start(ctl, source.speed, lp)
    stats = LiveStats(lp.miss_after, timing.rate * source.speed)
    info = StreamInfo(ctl.session.kin.skeleton, timing.rate, timing.pad_rate, timing.k, source.speed,
                      ctl.session.spec, float(ctl.session.model.quiet.threshold))
    drv = _Driver(state, sinks, stats, clock, keep_records)
    stop = stop or threading.Event()
    started: list[Sink] = []
    reader = _Reader(source, lp.input_queue, stats)
    switch = sys.getswitchinterval()
    if switch_interval is not None:
        sys.setswitchinterval(float(switch_interval))
    t_wall, t_cpu = clock(), time.process_time()
    stats.t_start = t_wall
    ended = "interrupt"
    try:
        for s in sinks:
            s.start(info)
            started.append(s)
        reader.thread.start()
        end_at = None if duration is None else clock() + float(duration)
        ended = _loop(drv, reader, stop, end_at)
        if ended == "source":  # the last k + 1 slots go out on schedule
            while drv.due and not stop.is_set():
                time.sleep(max(0.0, min(drv.next_due() - clock(), 0.1)))
                drv.emit_due(clock())
    except KeyboardInterrupt:
        ended = "interrupt"
    finally:
        source.close()
        if not drv.state.controller.finished:
            drv.state, tick = S.end(drv.state)
            drv.take(tick)
        drv.emit_due(clock(), flush=True)
        for s in started:
            try:
                s.close()
            except Exception as exc:  # noqa: BLE001
                log.error("%s: close failed: %s", s.name, exc)
        reader.thread.join(2.0)
        sys.setswitchinterval(switch)
    wall, cpu = clock() - t_wall, time.process_time() - t_cpu
    src = {"name": source.name, **dict(source.counts), "error": reader.error}
    summary = stats.summary(wall, cpu, timing.k, timing.pad_rate, source.speed,
                            {s.name: s.stats() for s in started}, src)
    summary["ended"] = ended
    summary["t_start"] = t_wall  # the clock's reading at the start (the misses' times are from it)
    summary["clock_jumps"] = drv.state.jumps
    return LiveResult(summary, ended, tuple(drv.decisions), tuple(drv.gaps), drv.state)


def raise_priority(fifo_priority: int = 10, nice: int = -10) -> str:
    """Ask the OS to run this thread (and the threads it starts later) ahead of ordinary work.

    Tries the real-time policy ``SCHED_FIFO`` at ``fifo_priority``, then a
    lower nice value; returns what it got (``"SCHED_FIFO 10"``, ``"nice -10"``
    or ``"unchanged: ..."``). The loop takes a few percent of a core, so a
    raised priority costs other work little, and the kernel's real-time
    throttling keeps 5 % of each core for ordinary threads whatever happens.
    Call it before :func:`run_live` starts its threads.
    """
    import os

    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(int(fifo_priority)))
        return f"SCHED_FIFO {int(fifo_priority)}"
    except (AttributeError, OSError, PermissionError):
        pass
    try:
        os.setpriority(os.PRIO_PROCESS, 0, int(nice))
        return f"nice {int(nice)}"
    except (AttributeError, OSError, PermissionError) as exc:
        return f"unchanged: {exc}"
