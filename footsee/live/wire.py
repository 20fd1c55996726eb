"""The FootSee wire format: pad frames in, avatar frames out, over a byte stream (TCP, a pipe, a file).

One framing for both directions (``docs/live.md`` has the full table and a
reading example). A stream is an 8-byte preamble, then records::

    preamble  b"FSEE"  version (u8, 1)  kind (u8: b"P" pad stream, b"A" avatar stream)  2 zero bytes
    record    type (1 ASCII byte)  length (u32)  payload (length bytes)

All numbers are little-endian. Record types:

``H`` header (first record, once): a UTF-8 JSON object of at most
    :data:`MAX_HEADER` bytes. Pad streams: ``{"format": "footsee-pad-stream",
    "version": 1, "spec": {PadSpec fields}, "speed": 1.0, "source": str}``
    (``speed``: how much faster than real time the stream runs, 1 for a live
    pad). Avatar streams: ``{"format": "footsee-avatar-stream", "version": 1,
    "rate": Hz, "pad_rate": Hz, "look_ahead": k, "latency": s, "skeleton":
    {"names": [...], "parents": [...], "offsets": [[x, y, z], ...]}}``
    (metres; rotations local, quaternions x, y, z, w; world Y up, the avatar
    faces +Z, +X is its left).
``F`` pad frame: ``seq`` u32, ``flags`` u8, ``timestamp`` f64 (s, the pad's
    clock: frame start), then ``rows * cols`` levels (u8, row 0 the front
    edge, column 0 the user's left). Flag bit 0: the sender's frame was not a
    number (a NaN frame; the levels are ignored). Exactly ``13 + rows * cols``
    bytes.
``A`` avatar frame: ``index`` i64 (60 Hz output index), ``pad_frame`` i64,
    ``time`` f64 (display time, s from the first pad frame), ``root`` 3 x f64
    (m), then ``J x 4`` f64 quaternions. Exactly ``48 + 32 J`` bytes.
``D`` decision: a UTF-8 JSON object (at most :data:`MAX_EVENT` bytes).
``E`` end of stream: empty, or a JSON object.

Validation is as strict as the file readers' (:mod:`footsee.io.limits`): the
header field by field, every frame's size, levels, flags and numbers. A
record with bad contents is a *record error* (a :class:`WireError` in the
decoder's output; the record is skipped, the stream goes on); a broken
framing (bad preamble, a length beyond the caps, a frame before the header)
is *fatal*: nothing after it can be trusted, the decoder stops. Memory is
bounded by the caps: a length field is checked before its payload is read.
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass

import numpy as np

from ..errors import FormatError
from ..io import fields as F
from ..io import limits as L
from ..io.fsdb_header import _parents as _parse_parents
from ..io.fsdb_header import _spec as _parse_spec
from ..io.safejson import loads as _safe_loads
from ..pressure import PadSpec

__all__ = [
    "MAGIC", "VERSION", "PAD", "AVATAR", "MAX_HEADER", "MAX_EVENT", "FLAG_INVALID", "WireError",
    "PadHeader", "PadFrameRecord", "AvatarHeader", "AvatarFrameRecord", "EventRecord", "EndRecord",
    "preamble", "encode_pad_header", "encode_pad_frame", "encode_avatar_header", "encode_avatar_frames",
    "encode_event", "encode_end", "Decoder",
]

MAGIC = b"FSEE"
VERSION = 1
PAD = b"P"
AVATAR = b"A"
#: Caps (bytes) of a header and of a decision or end record.
MAX_HEADER = 64 * 1024
MAX_EVENT = 16 * 1024
#: Flag bit 0 of a pad frame: the sender's frame was not a number.
FLAG_INVALID = 1
_REC = struct.Struct("<cI")
_PAD_FRAME = struct.Struct("<IBd")
_AVATAR_FRAME = struct.Struct("<qqd3d")
_MAX_TIME = 1e10  # s: a timestamp beyond ~300 years is not a clock reading


class WireError(FormatError):
    """A malformed stream or record: names the stream, the record and what is wrong."""

    def __init__(self, stream: str, record: int | None, message: str, fatal: bool = False):
        where = message if record is None else f"record {record}: {message}"
        super().__init__(stream, None, where)
        self.record = record
        self.fatal = fatal


@dataclass(frozen=True)
class PadHeader:
    """A pad stream's header: the pad's :class:`PadSpec`, the stream's speed, the source's name."""

    spec: PadSpec
    speed: float = 1.0
    source: str = ""


@dataclass(frozen=True, eq=False)
class PadFrameRecord:
    """One pad frame as sent: ``seq`` (the sender's count), ``timestamp`` (s), ``flags``, ``levels`` (rows, cols) uint8."""

    seq: int
    timestamp: float
    flags: int
    levels: np.ndarray

    @property
    def frame(self) -> np.ndarray:
        """The frame to hand on: the levels, or a frame of NaN when the sender flagged it invalid."""
        if self.flags & FLAG_INVALID:
            return np.full(self.levels.shape, np.nan, dtype=np.float32)
        return self.levels


@dataclass(frozen=True)
class AvatarHeader:
    """An avatar stream's header: the skeleton (names, parents, offsets in metres) and the timing."""

    names: tuple[str, ...]
    parents: tuple[int, ...]
    offsets: np.ndarray
    rate: float
    pad_rate: float
    look_ahead: int
    latency: float


@dataclass(frozen=True, eq=False)
class AvatarFrameRecord:
    """One 60 Hz avatar frame: output ``index``, ``pad_frame``, display ``time`` (s), ``root`` (3,), ``quats`` (J, 4) xyzw."""

    index: int
    pad_frame: int
    time: float
    root: np.ndarray
    quats: np.ndarray


@dataclass(frozen=True)
class EventRecord:
    """A decision (or any other event) as a JSON object."""

    data: dict


@dataclass(frozen=True)
class EndRecord:
    """The sender's end of stream, with its closing JSON (counts, reason) if any."""

    data: dict


# ---------------------------------------------------------------------------------------
# encoding
# ---------------------------------------------------------------------------------------
def preamble(kind: bytes) -> bytes:
    """The 8 bytes that open a stream of ``kind`` (:data:`PAD` or :data:`AVATAR`)."""
    if kind not in (PAD, AVATAR):
        raise ValueError(f"preamble: kind must be {PAD!r} or {AVATAR!r}, got {kind!r}")
    return MAGIC + bytes([VERSION]) + kind + b"\x00\x00"


def _record(kind: bytes, payload: bytes) -> bytes:
    return _REC.pack(kind, len(payload)) + payload


def _json(obj, cap: int) -> bytes:
    data = json.dumps(obj, allow_nan=False, separators=(",", ":")).encode("utf-8")
    if len(data) > cap:
        raise ValueError(f"wire: a JSON record of {len(data)} bytes exceeds the cap of {cap}")
    return data


def encode_pad_header(spec: PadSpec, speed: float = 1.0, source: str = "") -> bytes:
    """Preamble and header record of a pad stream."""
    from dataclasses import asdict

    head = {"format": "footsee-pad-stream", "version": VERSION, "spec": asdict(spec), "speed": float(speed),
            "source": str(source)}
    return preamble(PAD) + _record(b"H", _json(head, MAX_HEADER))


def encode_pad_frame(seq: int, timestamp: float, levels: np.ndarray, flags: int = 0) -> bytes:
    """One ``F`` record: a uint8 frame (rows, cols), its sender count and timestamp (s)."""
    body = np.ascontiguousarray(levels, dtype=np.uint8).tobytes()
    return _record(b"F", _PAD_FRAME.pack(int(seq) & 0xFFFFFFFF, int(flags), float(timestamp)) + body)


def encode_avatar_header(skeleton, rate: float, pad_rate: float, look_ahead: int) -> bytes:
    """Preamble and header record of an avatar stream for ``skeleton``."""
    head = {"format": "footsee-avatar-stream", "version": VERSION, "rate": float(rate),
            "pad_rate": float(pad_rate), "look_ahead": int(look_ahead),
            "latency": (int(look_ahead) + 2) / float(pad_rate),
            "skeleton": {"names": list(skeleton.names), "parents": list(skeleton.parents),
                         "offsets": np.asarray(skeleton.offsets, dtype=float).tolist()}}
    return preamble(AVATAR) + _record(b"H", _json(head, MAX_HEADER))


def encode_avatar_frames(block) -> bytes:
    """``A`` records of every frame of a :class:`~footsee.controller.FrameBlock`."""
    out = []
    quats = np.ascontiguousarray(block.quats, dtype="<f8")
    for n in range(len(block)):
        head = _AVATAR_FRAME.pack(int(block.index[n]), int(block.pad_frame[n]), float(block.display_time[n]),
                                  *map(float, block.root[n]))
        out.append(_record(b"A", head + quats[n].tobytes()))
    return b"".join(out)


def encode_event(data: dict) -> bytes:
    """A ``D`` record: a decision (or other event) as JSON."""
    return _record(b"D", _json(data, MAX_EVENT))


def encode_end(data: dict | None = None) -> bytes:
    """The ``E`` record that closes a stream."""
    return _record(b"E", b"" if not data else _json(data, MAX_EVENT))


# ---------------------------------------------------------------------------------------
# decoding
# ---------------------------------------------------------------------------------------
def _json_object(payload: bytes, stream: str, what: str, cap: int) -> dict:
    obj = _safe_loads(bytes(payload), stream, what, max_bytes=cap, max_depth=8)
    if not isinstance(obj, dict):
        raise FormatError(stream, None, f"{what} must be a JSON object, got {F.show(obj)}")
    return obj


def _pad_header(obj: dict, stream: str) -> PadHeader:
    d = F.mapping(obj, "header", stream, ("format", "version", "spec"), ("speed", "source"))
    if d["format"] != "footsee-pad-stream":
        raise F.fail(stream, "header.format", f"expected 'footsee-pad-stream', got {F.show(d['format'])}")
    F.integer(d["version"], "header.version", stream, 1, VERSION)
    spec = _parse_spec(d["spec"], "header.spec", stream)
    speed = F.number(d.get("speed", 1.0), "header.speed", stream, 1e-3, 1e3)
    return PadHeader(spec, speed, F.string(d.get("source", ""), "header.source", stream))


def _avatar_header(obj: dict, stream: str) -> AvatarHeader:
    d = F.mapping(obj, "header", stream, ("format", "version", "rate", "pad_rate", "look_ahead", "latency",
                                          "skeleton"))
    if d["format"] != "footsee-avatar-stream":
        raise F.fail(stream, "header.format", f"expected 'footsee-avatar-stream', got {F.show(d['format'])}")
    F.integer(d["version"], "header.version", stream, 1, VERSION)
    sk = F.mapping(d["skeleton"], "header.skeleton", stream, ("names", "parents", "offsets"))
    names = tuple(F.string(v, f"header.skeleton.names[{j}]", stream, allow_empty=False)
                  for j, v in enumerate(F.seq(sk["names"], "header.skeleton.names", stream, 1, L.MAX_JOINTS)))
    J = len(names)
    parents = _parse_parents(sk["parents"], "header.skeleton.parents", stream, J)
    offsets = np.array([[F.number(v, f"header.skeleton.offsets[{j}][{k}]", stream, -L.MAX_OFFSET, L.MAX_OFFSET, "m")
                         for k, v in enumerate(F.seq(row, f"header.skeleton.offsets[{j}]", stream, length=3))]
                        for j, row in enumerate(F.seq(sk["offsets"], "header.skeleton.offsets", stream, length=J))])
    return AvatarHeader(names, parents, offsets,
                        F.number(d["rate"], "header.rate", stream, *L.MOTION_RATE, "Hz"),
                        F.number(d["pad_rate"], "header.pad_rate", stream, *L.PAD_RATE, "Hz"),
                        F.integer(d["look_ahead"], "header.look_ahead", stream, 0, 10_000),
                        F.number(d["latency"], "header.latency", stream, 0.0, 3600.0, "s"))


def _finite(values, what: str, bound: float) -> str | None:
    a = np.asarray(values, dtype=float)
    bad = ~np.isfinite(a) | (np.abs(np.nan_to_num(a)) > bound)
    if bad.any():
        i = int(np.flatnonzero(bad.ravel())[0])
        return f"{what} value {float(a.ravel()[i])!r} at index {i} is not a finite number within +-{bound:g}"
    return None


class Decoder:
    """Incremental reader of one stream: :meth:`feed` it bytes as they come, get the records out.

    ``stream`` names the stream in errors (``"tcp://127.0.0.1:5577"``);
    ``kind``: the kind expected (:data:`PAD`, :data:`AVATAR`, or None for
    either). A record error comes out as a :class:`WireError` in place of
    the record (``errors`` counts them); a fatal one comes out last and sets
    ``fatal``; after it, or after the end record (``ended``), nothing more is
    read. A mutable helper at the io boundary: the buffer holds at most one
    record (the caps bound it).

    >>> d = Decoder("demo")
    >>> spec = PadSpec(rows=2, cols=3)
    >>> data = encode_pad_header(spec) + encode_pad_frame(0, 0.0, np.arange(6).reshape(2, 3)) + encode_end()
    >>> [type(r).__name__ for r in d.feed(data[:20]) + d.feed(data[20:])]
    ['PadHeader', 'PadFrameRecord', 'EndRecord']
    >>> Decoder("demo").feed(b"GET / HTTP/1.1")[0].args[0]
    "demo: not a FootSee stream (preamble b'GET / HT', expected b'FSEE' and version 1)"
    """

    def __init__(self, stream: str = "<stream>", kind: bytes | None = None) -> None:
        self.stream = stream
        self.kind = kind
        self.header: PadHeader | AvatarHeader | None = None
        self.n_records = 0
        self.errors = 0
        self.fatal: WireError | None = None
        self.ended = False
        self._buf = bytearray()
        self._pos = 0
        self._started = False

    @property
    def done(self) -> bool:
        return self.fatal is not None or self.ended

    def feed(self, data: bytes) -> list:
        """Records (and record errors) completed by ``data``, in order."""
        if self.done:
            return []
        self._buf += data
        out = []
        while not self.done:
            item = self._next()
            if item is None:
                break
            out.append(item)
        if self._pos:
            del self._buf[:self._pos]
            self._pos = 0
        return out

    # -- one step ----------------------------------------------------------------------
    def _fail(self, message: str, record: int | None = None) -> WireError:
        self.fatal = WireError(self.stream, record, message, fatal=True)
        return self.fatal

    def _available(self) -> int:
        return len(self._buf) - self._pos

    def _take(self, n: int) -> bytes:
        out = bytes(self._buf[self._pos:self._pos + n])
        self._pos += n
        return out

    def _next(self):
        if not self._started:
            if self._available() < 8:
                return None
            head = self._take(8)
            if head[:4] != MAGIC or head[4] != VERSION or head[6:] != b"\x00\x00":
                return self._fail(f"not a FootSee stream (preamble {head!r}, expected {MAGIC!r} and version {VERSION})")
            kind = head[5:6]
            if kind not in (PAD, AVATAR) or (self.kind is not None and kind != self.kind):
                want = self.kind or PAD + b"|" + AVATAR
                return self._fail(f"stream kind {kind!r}, expected {want!r}")
            self.kind = kind
            self._started = True
        if self._available() < _REC.size:
            return None
        rtype, length = _REC.unpack_from(self._buf, self._pos)
        number = self.n_records
        cap = self._cap(rtype)
        if length > cap:
            return self._fail(f"{rtype!r} record of {length:,} bytes is larger than its cap of {cap:,}", number)
        if rtype != b"H" and self.header is None:
            return self._fail(f"{rtype!r} record before the stream's header", number)
        if self._available() < _REC.size + length:
            return None
        self._pos += _REC.size
        payload = self._take(length)
        self.n_records += 1
        try:
            return self._parse(rtype, payload, number)
        except FormatError as exc:
            fatal = rtype == b"H" and self.header is None
            err = WireError(self.stream, number, exc.message, fatal=fatal)
            if fatal:
                self.fatal = err
            else:
                self.errors += 1
            return err

    def _frame_size(self) -> int:
        if isinstance(self.header, PadHeader):
            return _PAD_FRAME.size + self.header.spec.rows * self.header.spec.cols
        if isinstance(self.header, AvatarHeader):
            return _AVATAR_FRAME.size + 32 * len(self.header.names)
        return 0

    def _cap(self, rtype: bytes) -> int:
        """The largest length a record of ``rtype`` may declare and still be skipped over."""
        if rtype in (b"D", b"E"):
            return MAX_EVENT
        return max(MAX_HEADER, self._frame_size())

    def _parse(self, rtype: bytes, payload: bytes, number: int):
        s = self.stream
        if rtype == b"H":
            if self.header is not None:
                raise FormatError(s, None, "a second header record (ignored)")
            obj = _json_object(payload, s, "header", MAX_HEADER)
            self.header = _pad_header(obj, s) if self.kind == PAD else _avatar_header(obj, s)
            return self.header
        if rtype == b"F" and self.kind == PAD:
            return self._pad_frame(payload)
        if rtype == b"A" and self.kind == AVATAR:
            return self._avatar_frame(payload)
        if rtype == b"D":
            return EventRecord(_json_object(payload, s, "decision record", MAX_EVENT))
        if rtype == b"E":
            self.ended = True
            return EndRecord(_json_object(payload, s, "end record", MAX_EVENT) if payload else {})
        raise FormatError(s, None, f"unknown record type {rtype!r} in a {self.kind!r} stream (skipped)")

    def _pad_frame(self, payload: bytes) -> PadFrameRecord:
        spec = self.header.spec
        if len(payload) != self._frame_size():
            raise FormatError(self.stream, None, f"pad frame of {len(payload)} bytes, expected {self._frame_size()} "
                                                 f"(13 + {spec.rows} x {spec.cols})")
        seq, flags, ts = _PAD_FRAME.unpack_from(payload)
        if flags & ~FLAG_INVALID:
            raise FormatError(self.stream, None, f"pad frame {seq}: unknown flag bits {flags:#04x}")
        bad = _finite([ts], f"pad frame {seq}: timestamp", _MAX_TIME)
        if bad:
            raise FormatError(self.stream, None, bad)
        levels = np.frombuffer(payload, dtype=np.uint8, offset=_PAD_FRAME.size).reshape(spec.shape)
        if not flags & FLAG_INVALID and int(levels.max()) > spec.levels:
            r, c = np.argwhere(levels > spec.levels)[0]
            raise FormatError(self.stream, None, f"pad frame {seq}: sensel ({r}, {c}) has level {levels[r, c]}, "
                                                 f"above the pad's top level {spec.levels}")
        return PadFrameRecord(int(seq), float(ts), int(flags), levels)

    def _avatar_frame(self, payload: bytes) -> AvatarFrameRecord:
        J = len(self.header.names)
        if len(payload) != self._frame_size():
            raise FormatError(self.stream, None, f"avatar frame of {len(payload)} bytes, expected {self._frame_size()} "
                                                 f"(48 + 32 x {J} joints)")
        index, pad_frame, t, *root = _AVATAR_FRAME.unpack_from(payload)
        quats = np.frombuffer(payload, dtype="<f8", offset=_AVATAR_FRAME.size).reshape(J, 4)
        bad = (_finite([t], f"avatar frame {index}: time", _MAX_TIME)
               or _finite(root, f"avatar frame {index}: root", L.MAX_COORDINATE)
               or _finite(quats, f"avatar frame {index}: quaternion", 2.0))
        if bad:
            raise FormatError(self.stream, None, bad)
        norm = np.linalg.norm(quats, axis=1)
        if np.any(np.abs(norm - 1.0) > L.QUAT_NORM_TOL):
            j = int(np.argmax(np.abs(norm - 1.0)))
            raise FormatError(self.stream, None, f"avatar frame {index}: joint {j}'s quaternion has norm {norm[j]:.6g}, "
                                                 "not 1")
        return AvatarFrameRecord(int(index), int(pad_frame), float(t), np.array(root), quats)
