"""Pad sources: iterators of timestamped pad frames with a declared :class:`~footsee.pressure.PadSpec`.

Three sources behind one small interface (:class:`PadSource`: ``spec``,
``speed``, ``name``, iteration, ``close``):

* :class:`ReplaySource` -- a recording replayed at its real rate times a
  speed factor, frame ``i`` handed out when it ends (``(t_i - t_0 + 1/rate) /
  speed`` after the start), optionally with injected faults
  (:mod:`footsee.live.inject`);
* :class:`TcpSource` -- a network stream in the wire format
  (:mod:`footsee.live.wire`), e.g. from ``footsee serve-pad``;
* :class:`SerialSource` -- a serial device speaking the serial protocol
  (:mod:`footsee.live.serial_proto`), through pyserial.

Each yields :class:`PadFrame` s: the frame, the pad clock's timestamp (the
frame's start, seconds), and its arrival on this machine's monotonic clock.
Malformed input is logged (logger ``footsee.live``) as an error, counted in
``counts["errors"]`` and skipped: it never ends the iteration, except a
broken framing on a network stream (nothing after it can be trusted), which
ends that stream. :func:`open_source` builds a source from its text form
(a file, ``tcp://HOST:PORT``, ``serial:DEVICE?baud=...``).
"""

from __future__ import annotations

import abc
import logging
import socket
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import parse_qsl, urlsplit

import numpy as np

from ..errors import FormatError, ValidationError
from ..pressure import PadSpec, PressureSequence
from . import wire
from .inject import FaultSpec, send_plan
from .serial_proto import SerialDecoder

__all__ = ["PadFrame", "PadSource", "ReplaySource", "TcpSource", "SerialSource", "open_source", "DEFAULT_PORT"]

log = logging.getLogger("footsee.live")

#: The pad server's default port (``footsee serve-pad``).
DEFAULT_PORT = 5577


@dataclass(frozen=True, eq=False)
class PadFrame:
    """One pad frame as it arrived: ``frame`` (rows, cols) levels (uint8; float NaN for a frame the sender
    flagged invalid), ``timestamp`` (s, the pad's clock, frame start), ``arrival`` (``time.monotonic()``),
    ``seq`` (the sender's count)."""

    frame: np.ndarray
    timestamp: float
    arrival: float
    seq: int


class PadSource(abc.ABC):
    """The interface: ``spec``, ``speed`` (1 for a live pad), ``name``, ``counts``; iterate for frames; ``close``."""

    spec: PadSpec
    speed: float = 1.0
    name: str = "source"

    def __init__(self) -> None:
        self.counts = {"frames": 0, "errors": 0}
        self._closed = threading.Event()

    @abc.abstractmethod
    def __iter__(self):
        """The timestamped frames, as :class:`PadFrame` s, until the source ends or is closed."""

    def close(self) -> None:
        """Stop the iteration (from any thread) and release what the source holds."""
        self._closed.set()

    @property
    def closed(self) -> bool:
        return self._closed.is_set()

    def _error(self, err) -> None:
        self.counts["errors"] += 1
        log.error("%s", err)

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class ReplaySource(PadSource):
    """A recording replayed against the clock, ``speed`` times its real rate.

    ``faults``: a :class:`~footsee.live.inject.FaultSpec` (or its text)
    applied as the pad server applies it (``garbage`` records cannot be made
    in-process: they are logged and skipped). ``clock`` and ``sleep``: the
    monotonic clock and a ``sleep(seconds)`` to wait with (default: an
    interruptible wait that :meth:`close` ends); tests pass a made-up pair.
    """

    def __init__(self, recording: PressureSequence, speed: float = 1.0, faults=None, name: str = "replay",
                 clock=time.monotonic, sleep=None) -> None:
        super().__init__()
        if not isinstance(recording, PressureSequence):
            raise ValidationError(f"ReplaySource: expected a PressureSequence, got {type(recording).__name__}")
        if not (np.isfinite(speed) and 1e-3 <= speed <= 1e3):
            raise ValidationError(f"ReplaySource: speed must be in 0.001..1000, got {speed!r}")
        self.recording = recording
        self.spec = recording.spec
        self.speed = float(speed)
        self.name = name
        self.faults = FaultSpec.parse(faults) if isinstance(faults, str) else faults
        self.clock = clock
        self.sleep = sleep
        self.start: float | None = None

    def __iter__(self):
        seq = self.recording
        plan = send_plan(seq.timestamps, self.spec.rate, self.speed, self.faults)
        flood = np.full(self.spec.shape, self.spec.levels, dtype=np.uint8)
        self.start = self.clock()
        for s in plan:
            wait = self.start + s.at - self.clock()
            if wait > 0:
                if self.sleep is not None:
                    self.sleep(wait)
                elif self._closed.wait(wait):
                    return
            if self.closed:
                return
            if s.kind == "garbage":
                self._error(f"{self.name}: frame {s.index}: an injected malformed record (skipped)")
                continue
            frame = {"nan": None, "flood": flood}.get(s.kind, seq.frames[s.index])
            if frame is None:
                frame = np.full(self.spec.shape, np.nan, dtype=np.float32)
            self.counts["frames"] += 1
            yield PadFrame(frame, float(seq.timestamps[s.index]), self.clock(), s.index)


class TcpSource(PadSource):
    """A pad stream in the wire format from ``host:port`` (a client: it connects to a pad server).

    Connecting reads the stream's header (``spec``, ``speed``) within
    ``timeout`` seconds; a refused connection or a stream that is not a
    FootSee pad stream is a :class:`~footsee.errors.FormatError` naming it.
    """

    def __init__(self, host: str = "127.0.0.1", port: int = DEFAULT_PORT, timeout: float = 10.0) -> None:
        super().__init__()
        self.name = f"tcp://{host}:{port}"
        self.decoder = wire.Decoder(self.name, wire.PAD)
        self._pending: list = []
        try:
            self._sock = socket.create_connection((host, int(port)), timeout=timeout)
        except OSError as exc:
            raise FormatError(self.name, None, f"cannot connect ({exc.strerror or exc})") from None
        self._sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        try:
            self._read_header()
        except BaseException:
            self._sock.close()
            raise
        self._sock.settimeout(None)
        head = self.decoder.header
        self.spec, self.speed, self.source = head.spec, head.speed, head.source

    def _read_header(self) -> None:
        while self.decoder.header is None:
            try:
                data = self._sock.recv(65536)
            except OSError as exc:
                raise FormatError(self.name, None, f"no stream header ({exc.strerror or exc})") from None
            if not data:
                raise FormatError(self.name, None, "the server closed the connection before the header")
            items = self.decoder.feed(data)
            if self.decoder.fatal is not None:
                raise self.decoder.fatal
            self._pending = [(time.monotonic(), r) for r in items if not isinstance(r, wire.PadHeader)]

    def __iter__(self):
        while True:
            for arrival, r in self._pending:
                if isinstance(r, wire.PadFrameRecord):
                    self.counts["frames"] += 1
                    yield PadFrame(r.frame, r.timestamp, arrival, r.seq)
                elif isinstance(r, wire.WireError):
                    self._error(r)
            self._pending = []
            if self.decoder.done or self.closed:
                break
            try:
                data = self._sock.recv(1 << 20)
            except OSError as exc:
                if not self.closed:
                    self._error(f"{self.name}: connection lost ({exc.strerror or exc})")
                break
            if not data:
                break
            now = time.monotonic()
            self._pending = [(now, r) for r in self.decoder.feed(data)]
        self._shutdown()

    def _shutdown(self) -> None:
        try:
            self._sock.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        self._sock.close()

    def close(self) -> None:
        super().close()
        self._shutdown()


class SerialSource(PadSource):
    """A serial device speaking the serial protocol, for a declared pad ``spec``.

    ``port``: a device name or pyserial URL (``/dev/ttyACM0``, ``loop://``),
    or an open pyserial port. Reads poll every ``poll`` seconds so that
    :meth:`close` stops the iteration promptly.
    """

    def __init__(self, port, spec: PadSpec | None = None, baudrate: int = 921_600, poll: float = 0.05) -> None:
        super().__init__()
        self.spec = spec or PadSpec()
        if isinstance(port, (str, Path)):
            import serial

            self.name = f"serial:{port}"
            try:
                self.port = serial.serial_for_url(str(port), baudrate=int(baudrate), timeout=poll)
            except (serial.SerialException, ValueError) as exc:
                raise FormatError(self.name, None, f"cannot open the serial port ({exc})") from None
        else:
            self.port = port
            self.name = f"serial:{getattr(port, 'name', None) or getattr(port, 'portstr', 'port')}"
        self.decoder = SerialDecoder(self.spec, self.name)

    def __iter__(self):
        import serial

        while not self.closed:
            try:
                data = self.port.read(max(1, self.port.in_waiting))
            except (serial.SerialException, OSError, TypeError, AttributeError) as exc:
                if not self.closed:
                    self._error(f"{self.name}: read failed ({exc})")
                break
            if not data:
                continue
            now = time.monotonic()
            for r in self.decoder.feed(data):
                if isinstance(r, wire.WireError):
                    self._error(r)
                else:
                    self.counts["frames"] += 1
                    yield PadFrame(r.frame, r.timestamp, now, r.seq)

    def close(self) -> None:
        super().close()
        try:
            self.port.close()
        except Exception:  # noqa: BLE001 - closing a port that is gone
            pass


def _spec_from_query(query: dict, base: PadSpec) -> PadSpec:
    from dataclasses import fields, replace

    types = {f.name: f.type for f in fields(PadSpec)}
    kw = {}
    for key, value in query.items():
        if key not in types:
            raise ValidationError(f"serial source: unknown option {key!r} (baud, or a PadSpec field)")
        try:
            kw[key] = value if key == "name" else (int(value) if key in ("rows", "cols", "levels") else float(value))
        except ValueError:
            raise ValidationError(f"serial source: option {key}={value!r} is not a number") from None
    return replace(base, **kw)


def _load_recording(path: Path) -> PressureSequence:
    from ..database import load_database
    from ..io.padfile import load_pad_recording

    if path.suffix.lower() == ".fsdb":
        db = load_database(path)
        if len(db) == 0:
            raise FormatError(path, None, "the database file holds no takes")
        return db.takes[0].pressure
    return load_pad_recording(path)


def open_source(text: str, speed: float = 1.0, faults=None, timeout: float = 10.0,
                spec: PadSpec | None = None) -> PadSource:
    """A source from its text form.

    * ``tcp://HOST:PORT`` -- a pad server (:class:`TcpSource`);
    * ``serial:DEVICE[?baud=B&rows=R&cols=C&rate=HZ&...]`` -- a serial device
      (:class:`SerialSource`); the query sets the baud rate and the pad's
      :class:`PadSpec` fields (default: ``spec``, else the paper's pad);
    * anything else -- a recording file (a pad file ``*.npz`` or a database
      ``*.fsdb``, its first take), replayed at ``speed`` (:class:`ReplaySource`).
    """
    text = str(text)
    if text.startswith("tcp://"):
        u = urlsplit(text)
        if not u.hostname or u.port is None:
            raise ValidationError(f"pad source {text!r}: expected tcp://HOST:PORT")
        return TcpSource(u.hostname, u.port, timeout=timeout)
    if text.startswith("serial:"):
        device, _, query = text[len("serial:"):].partition("?")
        q = dict(parse_qsl(query, keep_blank_values=True))
        baud = q.pop("baud", "921600")
        if not baud.isdigit():
            raise ValidationError(f"pad source {text!r}: baud must be a whole number, got {baud!r}")
        return SerialSource(device, _spec_from_query(q, spec or PadSpec()), int(baud))
    path = Path(text)
    if not path.is_file():
        raise ValidationError(f"pad source {text!r}: no such recording file (or use tcp://HOST:PORT, serial:DEVICE)")
    return ReplaySource(_load_recording(path), speed=speed, faults=faults, name=f"replay:{path.name}")
