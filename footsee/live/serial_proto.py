"""The serial protocol: pad frames from a microcontroller over a serial line (USB CDC, UART).

A home-built pad's firmware scans its sensel matrix and writes one binary
packet per frame; nothing is sent in the other direction, and the host may
open the port at any moment (mid-packet), so every packet carries its own
sync bytes, size and checksum. Little-endian::

    offset  size        field
    0       2           sync: 0xA5 0x5A
    2       1           version: 1
    3       1           flags: bit 0 = the frame is not valid (a scan error); other bits 0
    4       2           rows (u16)
    6       2           cols (u16)
    8       4           t_ms (u32): the device's clock at the frame's start, milliseconds (wraps)
    12      rows*cols   levels (u8), row 0 the pad's front edge, column 0 the user's left
    12+R*C  2           CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF) of bytes 2 .. 11+R*C

The pad's geometry and calibration (pitch, rate, levels, ...) are not sent:
the host declares them (:class:`~footsee.pressure.PadSpec`), and a packet
whose rows and cols differ from the declared pad is refused. At the paper's
64 x 80 pad and 12 Hz a link must carry 61.6 kB/s (921,600 baud or a native
USB port); a 16 x 16 home-built mat at 30 Hz needs 8 kB/s (115,200 baud).
``docs/live.md`` gives the firmware's loop in pseudo-code.

:class:`SerialDecoder` reads packets out of the byte stream, resynchronizing
on the sync bytes after noise, a torn packet or a bad checksum (each logged
once as a :class:`~footsee.live.wire.WireError`; the stream goes on).
"""

from __future__ import annotations

import binascii
import struct

import numpy as np

from ..io import limits as L
from ..pressure import PadSpec
from .wire import FLAG_INVALID, PadFrameRecord, WireError

__all__ = ["SYNC", "SERIAL_VERSION", "crc16", "encode_serial_frame", "SerialDecoder"]

SYNC = b"\xa5\x5a"
SERIAL_VERSION = 1
_HEAD = struct.Struct("<2sBBHHI")
_CRC = struct.Struct("<H")


def crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor).

    >>> hex(crc16(b"123456789"))
    '0x29b1'
    """
    return binascii.crc_hqx(data, 0xFFFF)


def encode_serial_frame(levels: np.ndarray, t_ms: int, flags: int = 0) -> bytes:
    """One packet as a device sends it (for tests, emulators and the firmware's reference)."""
    lv = np.ascontiguousarray(levels, dtype=np.uint8)
    rows, cols = lv.shape
    body = _HEAD.pack(SYNC, SERIAL_VERSION, int(flags), rows, cols, int(t_ms) & 0xFFFFFFFF)[2:] + lv.tobytes()
    return SYNC + body + _CRC.pack(crc16(body))


class SerialDecoder:
    """Packets out of a serial byte stream, for a declared pad ``spec``.

    :meth:`feed` returns :class:`~footsee.live.wire.PadFrameRecord` s (``seq``
    counts the packets decoded, ``timestamp`` is the device clock unwrapped,
    in seconds) and :class:`~footsee.live.wire.WireError` s for what was
    skipped: bytes before a sync, a packet of another size, a bad checksum or
    version, levels above the pad's top. A mutable helper at the io boundary;
    the buffer holds at most one packet.

    >>> spec = PadSpec(rows=2, cols=2)
    >>> d = SerialDecoder(spec, "loop")
    >>> out = d.feed(b"noise" + encode_serial_frame(np.eye(2) * 9, 1000))
    >>> [type(r).__name__ for r in out], out[1].timestamp, out[1].levels.tolist()
    (['WireError', 'PadFrameRecord'], 1.0, [[9, 0], [0, 9]])
    """

    def __init__(self, spec: PadSpec, stream: str = "<serial>") -> None:
        if spec.rows * spec.cols > L.MAX_SENSELS or spec.rows > 0xFFFF or spec.cols > 0xFFFF:
            raise ValueError(f"SerialDecoder: a {spec.rows} x {spec.cols} pad does not fit the protocol")
        self.spec = spec
        self.stream = stream
        self.n_frames = 0
        self.errors = 0
        self.skipped_bytes = 0
        self._buf = bytearray()
        self._last_ms: int | None = None
        self._wraps = 0
        self._size = _HEAD.size + spec.rows * spec.cols + _CRC.size

    def _error(self, message: str) -> WireError:
        self.errors += 1
        return WireError(self.stream, self.n_frames + self.errors, message)

    def _skip(self, n: int, out: list, why: str | None) -> None:
        if n > 0:
            del self._buf[:n]
            self.skipped_bytes += n
            if why:
                out.append(self._error(why))

    def feed(self, data: bytes) -> list:
        """Frames (and errors) completed by ``data``, in order."""
        self._buf += data
        out: list = []
        while True:
            at = self._buf.find(SYNC)
            if at < 0:
                keep = 1 if self._buf[-1:] == SYNC[:1] else 0  # a sync split across reads
                self._skip(len(self._buf) - keep, out, f"{len(self._buf) - keep} bytes without a sync"
                           if len(self._buf) - keep >= len(SYNC) else None)
                return out
            self._skip(at, out, f"{at} bytes before a sync" if at else None)
            if len(self._buf) < _HEAD.size:
                return out
            _, version, flags, rows, cols, t_ms = _HEAD.unpack_from(self._buf)
            problem = None
            if version != SERIAL_VERSION:
                problem = f"packet version {version}, expected {SERIAL_VERSION}"
            elif (rows, cols) != self.spec.shape:
                problem = f"packet of {rows} x {cols} sensels, the declared pad is {self.spec.rows} x {self.spec.cols}"
            elif flags & ~FLAG_INVALID:
                problem = f"unknown flag bits {flags:#04x}"
            if problem:  # not a packet of ours after all: look for the next sync
                self._skip(1, out, problem)
                continue
            if len(self._buf) < self._size:
                return out
            body = bytes(self._buf[2:self._size - _CRC.size])
            (crc,) = _CRC.unpack_from(self._buf, self._size - _CRC.size)
            if crc != crc16(body):
                self._skip(1, out, f"bad checksum {crc:#06x} (computed {crc16(body):#06x})")
                continue
            levels = np.frombuffer(body, dtype=np.uint8, offset=_HEAD.size - 2).reshape(self.spec.shape)
            del self._buf[:self._size]
            if not flags & FLAG_INVALID and int(levels.max()) > self.spec.levels:
                r, c = np.argwhere(levels > self.spec.levels)[0]
                out.append(self._error(f"sensel ({r}, {c}) has level {levels[r, c]}, above the pad's top "
                                       f"level {self.spec.levels}"))
                continue
            out.append(PadFrameRecord(self.n_frames, self._seconds(t_ms), int(flags), levels))
            self.n_frames += 1

    def _seconds(self, t_ms: int) -> float:
        """The device clock unwrapped (a step back of more than half the range is a wrap)."""
        if self._last_ms is not None and t_ms < self._last_ms - 0x80000000:
            self._wraps += 1
        self._last_ms = t_ms
        return (self._wraps * 0x100000000 + t_ms) / 1000.0
