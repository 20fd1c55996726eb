"""The live wire format and the serial protocol (footsee.live.wire, footsee.live.serial_proto).

Round trips (split at every byte), malformed records (logged as record errors, the stream goes on),
broken framings (fatal: the decoder stops), the size caps checked before a payload is read, and the
serial protocol over pyserial's ``loop://`` and a pseudo-terminal.
"""

from __future__ import annotations

import dataclasses
import json
import os
import struct
import threading

import numpy as np
import pytest

from footsee.controller import FrameBlock
from footsee.live import wire
from footsee.live.serial_proto import SerialDecoder, crc16, encode_serial_frame
from footsee.live.sources import SerialSource, open_source
from footsee.pressure import PadSpec
from footsee.skeleton import common_skeleton

SMALL = PadSpec(rows=4, cols=5, levels=120)


def _frames(n, spec=SMALL, seed=0):
    return np.random.default_rng(seed).integers(0, spec.levels + 1, size=(n, *spec.shape), dtype=np.uint8)


def _pad_stream(frames, spec=SMALL):
    data = wire.encode_pad_header(spec, 2.0, "test")
    for i, f in enumerate(frames):
        data += wire.encode_pad_frame(i, i / spec.rate, f, wire.FLAG_INVALID if i == 2 else 0)
    return data + wire.encode_end({"sent": len(frames)})


def test_pad_stream_round_trip_split_anywhere():
    frames = _frames(6)
    data = _pad_stream(frames)
    for cut in range(len(data) + 1):
        d = wire.Decoder("t", wire.PAD)
        out = d.feed(data[:cut]) + d.feed(data[cut:])
        assert [type(r).__name__ for r in out] == ["PadHeader"] + ["PadFrameRecord"] * 6 + ["EndRecord"]
        assert out[0].spec == SMALL and out[0].speed == 2.0 and out[0].source == "test"
        for i, r in enumerate(out[1:-1]):
            assert r.seq == i and r.timestamp == i / SMALL.rate
            np.testing.assert_array_equal(r.levels, frames[i])
        assert np.isnan(out[3].frame).all() and out[3].frame.shape == SMALL.shape  # the flagged frame
        assert out[-1].data == {"sent": 6} and d.ended and d.errors == 0
    d = wire.Decoder("t")
    assert all(len(d.feed(bytes([b]))) <= 1 for b in data)  # byte by byte
    assert d.ended and d.n_records == 8


def test_avatar_stream_round_trip():
    sk = common_skeleton()
    J = sk.n_joints
    rng = np.random.default_rng(1)
    q = rng.normal(size=(7, J, 4))
    q /= np.linalg.norm(q, axis=2, keepdims=True)
    block = _block(q, rng)
    data = wire.encode_avatar_header(sk, 60.0, 12.0, 10) + wire.encode_avatar_frames(block) \
        + wire.encode_event({"label": "step/left/forward", "frame": 3}) + wire.encode_end()
    out = wire.Decoder("a", wire.AVATAR).feed(data)
    head = out[0]
    assert head.names == tuple(sk.names) and head.parents == tuple(sk.parents) and head.latency == 1.0
    np.testing.assert_allclose(head.offsets, sk.offsets)
    frames = out[1:8]
    for n, f in enumerate(frames):
        assert (f.index, f.pad_frame, f.time) == (int(block.index[n]), int(block.pad_frame[n]),
                                                  float(block.display_time[n]))
        np.testing.assert_array_equal(f.quats, block.quats[n])
        np.testing.assert_array_equal(f.root, block.root[n])
    assert out[8].data == {"label": "step/left/forward", "frame": 3} and isinstance(out[9], wire.EndRecord)


def _block(q, rng):
    """A FrameBlock of the given quaternions (the controller's frame arrays)."""
    fields = {f.name for f in dataclasses.fields(FrameBlock)}
    n = len(q)
    values = {"index": np.arange(n) + 100, "pad_frame": (np.arange(n) + 100) // 5,
              "display_time": (np.arange(n) + 100) / 60.0 + 1.0, "quats": q, "root": rng.normal(size=(n, 3))}
    empty = FrameBlock.empty(q.shape[1])
    kw = {}
    for name in fields:
        if name in values:
            kw[name] = values[name]
        else:
            a = getattr(empty, name)
            kw[name] = np.resize(a, (n, *np.shape(a)[1:])) if isinstance(a, np.ndarray) else a
    return FrameBlock(**kw)


def _rec(kind: bytes, payload: bytes) -> bytes:
    return kind + struct.pack("<I", len(payload)) + payload


@pytest.mark.parametrize("record, words", [
    (wire.encode_pad_frame(9, 0.5, np.zeros((4, 4))), "pad frame of 29 bytes, expected 33"),
    (wire.encode_pad_frame(9, 0.5, np.full((4, 5), 200)), "sensel (0, 0) has level 200, above the pad's top"),
    (wire.encode_pad_frame(9, 0.5, np.zeros((4, 5)), flags=6), "unknown flag bits 0x06"),
    (wire.encode_pad_frame(9, float("nan"), np.zeros((4, 5))), "timestamp value nan"),
    (wire.encode_pad_frame(9, 1e300, np.zeros((4, 5))), "timestamp value 1e+300"),
    (_rec(b"Z", b"abc"), "unknown record type b'Z'"),
    (_rec(b"D", b"[1, 2]"), "decision record must be a JSON object"),
    (_rec(b"D", b"{bad json"), "decision record"),
    (wire.encode_pad_header(SMALL)[8:], "a second header record"),
])
def test_a_malformed_record_is_an_error_and_the_stream_goes_on(record, words):
    frames = _frames(2)
    head = wire.encode_pad_header(SMALL)
    data = head + wire.encode_pad_frame(0, 0.0, frames[0]) + record + wire.encode_pad_frame(1, 0.1, frames[1])
    d = wire.Decoder("tcp://127.0.0.1:1", wire.PAD)
    out = d.feed(data + wire.encode_end())
    kinds = [type(r).__name__ for r in out]
    assert kinds == ["PadHeader", "PadFrameRecord", "WireError", "PadFrameRecord", "EndRecord"], out
    err = out[2]
    assert not err.fatal and words in str(err) and str(err).startswith("tcp://127.0.0.1:1: record 2: ")
    assert "\n" not in str(err) and d.errors == 1 and d.fatal is None


@pytest.mark.parametrize("data, words", [
    (b"GET / HTTP/1.1\r\n\r\n", "not a FootSee stream"),
    (wire.preamble(wire.AVATAR) + _rec(b"H", b"{}"), "stream kind b'A', expected b'P'"),
    (wire.preamble(wire.PAD) + wire.encode_pad_frame(0, 0.0, np.zeros((4, 5))), "before the stream's header"),
    (wire.preamble(wire.PAD) + b"H" + struct.pack("<I", 2**31), "larger than its cap of 65,536"),
    (wire.encode_pad_header(SMALL) + b"F" + struct.pack("<I", 10**8), "larger than its cap"),
    (wire.encode_pad_header(SMALL) + b"D" + struct.pack("<I", wire.MAX_EVENT + 1), "larger than its cap of 16,384"),
    (wire.preamble(wire.PAD) + _rec(b"H", b"[]"), "header must be a JSON object"),
    (wire.preamble(wire.PAD) + _rec(b"H", json.dumps({"format": "x", "version": 1, "spec": {}}).encode()),
     "header.format"),
    (wire.preamble(wire.PAD) + _rec(b"H", json.dumps({"format": "footsee-pad-stream", "version": 1,
                                                      "spec": {"rows": -4}}).encode()), "header.spec"),
    (wire.preamble(wire.PAD) + _rec(b"H", json.dumps({"format": "footsee-pad-stream", "version": 1,
                                                      "spec": dataclasses.asdict(SMALL), "speed": 1e9}).encode()),
     "header.speed"),
])
def test_a_broken_framing_is_fatal_and_bounded(data, words):
    d = wire.Decoder("s", wire.PAD)
    out = d.feed(data + b"\x00" * 64)
    assert out and isinstance(out[-1], wire.WireError) and out[-1].fatal and d.done
    assert words in str(out[-1]), str(out[-1])
    assert d.feed(_pad_stream(_frames(1))) == []  # nothing after a fatal error is read
    assert len(d._buf) < wire.MAX_HEADER + 1024  # a length is checked before its payload is waited for


def test_the_header_of_an_avatar_stream_is_checked_field_by_field():
    sk = common_skeleton()
    good = json.loads(wire.encode_avatar_header(sk, 60.0, 12.0, 10)[13:])
    for path, value, words in [(("rate",), 1e9, "header.rate"), (("look_ahead",), -1, "header.look_ahead"),
                               (("skeleton", "parents"), [5] * sk.n_joints, "header.skeleton.parents"),
                               (("skeleton", "offsets"), [[0, 0]] * sk.n_joints, "header.skeleton.offsets[0]")]:
        head = json.loads(json.dumps(good))
        node = head
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
        body = json.dumps(head).encode()
        out = wire.Decoder("a", wire.AVATAR).feed(wire.preamble(wire.AVATAR) + _rec(b"H", body))
        assert out[-1].fatal and words in str(out[-1]), (path, str(out[-1]))


def test_avatar_frames_with_bad_numbers_are_record_errors():
    sk = common_skeleton()
    J = sk.n_joints
    q = np.tile([0.0, 0.0, 0.0, 1.0], (2, J, 1))
    block = _block(q, np.random.default_rng(0))
    good = wire.encode_avatar_frames(block)
    half = len(good) // 2
    bad_norm = bytearray(good[:half])
    struct.pack_into("<d", bad_norm, 5 + 48 + 24, 3.0)  # joint 0's w
    bad_root = bytearray(good[:half])
    struct.pack_into("<d", bad_root, 5 + 24, float("nan"))
    out = wire.Decoder("a").feed(wire.encode_avatar_header(sk, 60.0, 12.0, 10) + bytes(bad_norm) + bytes(bad_root)
                                 + good[half:])
    assert "quaternion value 3.0" in str(out[1]) and "root value nan" in str(out[2])
    assert isinstance(out[3], wire.AvatarFrameRecord)


# ---------------------------------------------------------------------------------------
# the serial protocol
# ---------------------------------------------------------------------------------------
def test_crc_is_ccitt_false_by_hand():
    # CRC-16/CCITT-FALSE check value of "123456789" is 0x29B1; the empty message leaves the init value.
    assert crc16(b"123456789") == 0x29B1 and crc16(b"") == 0xFFFF
    packet = encode_serial_frame(np.zeros((1, 1)), 0)
    assert packet[:2] == b"\xa5\x5a" and len(packet) == 12 + 1 + 2
    assert struct.unpack("<H", packet[-2:])[0] == crc16(packet[2:-2])


def test_serial_decoder_resynchronizes_after_noise_torn_and_corrupt_packets():
    frames = _frames(5)
    good = [encode_serial_frame(f, 1000 + 100 * i) for i, f in enumerate(frames)]
    corrupt = bytearray(good[2])
    corrupt[20] ^= 0xFF
    data = (b"\x00\xa5noise" + good[0] + good[1][:9] + good[1] + bytes(corrupt) + good[3]
            + encode_serial_frame(np.zeros((3, 3)), 0) + encode_serial_frame(np.full(SMALL.shape, 250), 5) + good[4])
    d = SerialDecoder(SMALL, "serial:test")
    out = []
    for i in range(0, len(data), 7):  # torn across reads
        out += d.feed(data[i:i + 7])
    recs = [r for r in out if not isinstance(r, wire.WireError)]
    errs = [str(r) for r in out if isinstance(r, wire.WireError)]
    assert [r.seq for r in recs] == [0, 1, 2, 3]
    for r, i in zip(recs, (0, 1, 3, 4)):
        np.testing.assert_array_equal(r.levels, frames[i])
        assert r.timestamp == (1000 + 100 * i) / 1000
    assert any("bad checksum" in e for e in errs) and any("3 x 3 sensels" in e for e in errs)
    assert any("level 250" in e for e in errs) and any("before a sync" in e for e in errs)
    assert all(e.startswith("serial:test: ") for e in errs)


def test_serial_device_clock_unwraps():
    d = SerialDecoder(SMALL)
    f = _frames(1)[0]
    ts = [r.timestamp for r in d.feed(b"".join(encode_serial_frame(f, t) for t in
                                              (0xFFFFFF00, 0xFFFFFFF0, 0x10, 0x90)))]
    assert np.allclose(np.diff(ts), [0.24, 0.032, 0.128])


def test_serial_source_over_pyserial_loop():
    import serial

    port = serial.serial_for_url("loop://", timeout=0.05)
    frames = _frames(4)
    port.write(b"junk" + b"".join(encode_serial_frame(f, 83 * i) for i, f in enumerate(frames)))
    src = SerialSource(port, SMALL)
    got = []
    for pf in src:
        got.append(pf)
        if len(got) == len(frames):
            src.close()
    assert [p.seq for p in got] == [0, 1, 2, 3] and src.counts["errors"] == 1
    np.testing.assert_array_equal(np.stack([p.frame for p in got]), frames)
    assert [p.timestamp for p in got] == [0.0, 0.083, 0.166, 0.249]


def test_serial_source_over_a_pseudo_terminal():
    """A device emulated on the master side of a pty; the source opens the slave as a serial port."""
    master, slave = os.openpty()
    name = os.ttyname(slave)
    frames = _frames(6, seed=4)
    src = open_source(f"serial:{name}?baud=115200&rows=4&cols=5&rate=12&levels=120")
    assert src.spec.shape == SMALL.shape and src.name == f"serial:{name}"

    def device():
        for i, f in enumerate(frames):
            os.write(master, encode_serial_frame(f, 1000 * i // 12))

    got = []
    timer = threading.Timer(10.0, src.close)  # bounded: the test stops by itself
    timer.start()
    writer = threading.Thread(target=device)
    writer.start()
    try:
        for pf in src:
            got.append(pf)
            if len(got) == len(frames):
                break
    finally:
        timer.cancel()
        src.close()
        writer.join()
        os.close(master)
        os.close(slave)
    np.testing.assert_array_equal(np.stack([p.frame for p in got]), frames)


def test_open_source_refuses_bad_text(tmp_path):
    from footsee.errors import FormatError, ValidationError

    for text, words in [("tcp://nohost", "expected tcp://HOST:PORT"), ("serial:/dev/x?baud=fast", "whole number"),
                        ("serial:/dev/x?colour=3", "unknown option 'colour'"), (str(tmp_path / "x.npz"), "no such")]:
        with pytest.raises(ValidationError, match=words):
            open_source(text)
    with pytest.raises(FormatError, match="cannot open the serial port"):
        open_source(f"serial:{tmp_path / 'no-device'}")
