"""The database file format (footsee.io.fsdb): every malformed file is a FormatError naming the file and field.

The cases are the ones a mutation fuzzer found (each raised a non-domain
exception or was accepted as garbage before): wrong JSON types, Infinity in
the parents, damaged zip members, a deeply nested header, a 0-byte file, a
text file, non-unit quaternions, NaN site offsets, ``true`` as a foot width,
NaN pad placement, an infinite saturation load and a zip bomb.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from footsee.database import Database, Take, load_database
from footsee.errors import FormatError
from footsee.io.fsdb import save_database
from footsee.io.fsdb_header import header_of
from footsee.io.npz import write_archive
from footsee.labels import Segment
from footsee.motion import Motion
from footsee.pressure import PadSpec, PressureSequence
from footsee.skeleton import common_skeleton
from scipy.spatial.transform import Rotation

SPEC = PadSpec(rows=8, cols=10)


def _take(name="a", n_pad=6, seed=0) -> Take:
    rng = np.random.default_rng(seed)
    sk = common_skeleton()
    T = 5 * n_pad
    rot = Rotation.from_rotvec(rng.normal(0, 0.2, (T, sk.n_joints, 3)))
    root = np.column_stack([np.zeros(T), np.full(T, 0.9), np.linspace(0, 0.1, T)])
    motion = Motion(sk, rot, root, 60.0, name=name, performer="p")
    frames = rng.integers(0, 256, (n_pad, SPEC.rows, SPEC.cols)).astype(np.uint8)
    pressure = PressureSequence(frames, np.arange(n_pad) / 12.0, SPEC)
    segs = (Segment("quiet/-/-", 0, 10, 0, 2), Segment("kick/left/high", 10, T, 2, n_pad, (("speed", 1.0),)))
    return Take(name, motion, pressure, segs, "p", (("seed", 3), ("list", (1.0, 2.0))))


@pytest.fixture(scope="module")
def db() -> Database:
    return Database((_take("a"), _take("b", seed=1)), name="tiny", meta=(("kind", "test"),))


def _parts(db: Database):
    header = header_of(db)
    arrays = {}
    for i, t in enumerate(db.takes):
        arrays[f"t{i}_offsets"] = np.asarray(t.motion.skeleton.offsets)
        arrays[f"t{i}_quats"] = t.motion.quats()
        arrays[f"t{i}_root"] = np.asarray(t.motion.root_positions)
        arrays[f"t{i}_frames"] = t.pressure.frames
        arrays[f"t{i}_timestamps"] = t.pressure.timestamps
    return header, arrays


def _write(path, header, arrays, header_bytes: bytes | None = None):
    raw = header_bytes if header_bytes is not None else json.dumps(header).encode()
    with open(path, "wb") as fh:
        write_archive(fh, {"header": np.frombuffer(raw, dtype=np.uint8), **arrays})
    return path


def _error(path) -> str:
    with pytest.raises(FormatError) as exc:
        load_database(path)
    msg = str(exc.value)
    assert msg.startswith(str(path)), msg
    assert "\n" not in msg
    return msg


def test_round_trip_is_exact_and_the_bytes_are_reproducible(tmp_path, db):
    p = save_database(db, tmp_path / "db.fsdb")
    back = load_database(p)
    assert [t.name for t in back] == ["a", "b"] and back.name == "tiny" and back.get("kind") == "test"
    for t, u in zip(db.takes, back.takes):
        np.testing.assert_array_equal(t.motion.quats(), u.motion.quats())
        np.testing.assert_array_equal(t.motion.root_positions, u.motion.root_positions)
        np.testing.assert_array_equal(t.pressure.frames, u.pressure.frames)
        assert t.segments == u.segments and t.motion.skeleton.foot == u.motion.skeleton.foot
        assert u.get("seed") == 3 and u.get("list") == [1.0, 2.0]
    first = p.read_bytes()
    save_database(db, p)
    assert p.read_bytes() == first  # fixed time stamps, fixed member order
    umask = os.umask(0)
    os.umask(umask)
    assert p.stat().st_mode & 0o777 == 0o666 & ~umask  # a normal file, not a temporary file's 0600


@pytest.mark.parametrize("edit, words", [
    (lambda h: h["takes"][0]["segments"][1].__setitem__(1, [10]), "takes[0].segments[1][1]: expected an integer"),
    (lambda h: h["takes"][0].__setitem__("spec", 5), "takes[0].spec: expected an object, got 5"),
    (lambda h: h["takes"][0]["segments"][1].__setitem__(0, True), "takes[0].segments[1][0]: expected a string"),
    (lambda h: h["takes"][0].__setitem__("meta", [["a", 1, 2]]), "takes[0].meta[0]: expected 2 items"),
    (lambda h: h["takes"][0].__setitem__("meta", [["a"]]), "takes[0].meta[0]: expected 2 items"),
    (lambda h: h["takes"][0]["segments"].__setitem__(0, ["quiet/-/-", 0]), "takes[0].segments[0]: expected 6 items"),
    (lambda h: h["takes"][0]["motion"]["skeleton"]["foot"].__setitem__("width", True),
     "foot.width: expected a number, got true"),
    (lambda h: h["takes"][0]["motion"]["skeleton"]["foot"].__setitem__("length", 3.0),
     "foot.length: 3.0 m is outside the plausible range 0.05..0.6 m"),
    (lambda h: h["takes"][0]["motion"]["skeleton"]["parents"].__setitem__(3, 7),
     "skeleton.parents[3]: 7 is outside 0..2"),
    (lambda h: h["takes"][0]["motion"]["skeleton"]["sites"][0].__setitem__(1, 99), "sites[0][1]: 99 is outside"),
    (lambda h: h["takes"][1]["spec"].__setitem__("pitch", 3000.0), "takes[1].spec.pitch: 3000.0 m is outside"),
    (lambda h: h["takes"][0]["spec"].__setitem__("saturation_kpa", 1e300), "saturation_kpa: 1e+300 kPa is outside"),
    (lambda h: h["takes"][0]["motion"].__setitem__("rate", 1e-300), "motion.rate: 1e-300 Hz is outside"),
    (lambda h: h["takes"][0]["motion"]["skeleton"]["names"].__setitem__(1, "pelvis"), "a joint name is given twice"),
    (lambda h: h["takes"][1].__setitem__("name", "a"), "take name 'a' is given twice"),
    (lambda h: h.__setitem__("takes", {"0": 1}), "field takes: expected a list"),
    (lambda h: h["takes"][0]["segments"][1].__setitem__(0, "kick/nowhere"), "class key"),
    (lambda h: h["takes"][0]["segments"][1].__setitem__(2, 10**6), "past the take"),
    (lambda h: h.__setitem__("version", True), "version true is not supported"),
])
def test_every_header_field_is_checked(tmp_path, db, edit, words):
    header, arrays = _parts(db)
    edit(header)
    msg = _error(_write(tmp_path / "bad.fsdb", header, arrays))
    assert words in msg, msg


def test_json_that_python_would_misread(tmp_path, db):
    header, arrays = _parts(db)
    text = json.dumps(header)
    for bad, words in ((text.replace('"parents": [-1,', '"parents": [Infinity,', 1), "Infinity is not allowed"),
                       (text.replace('"parents": [-1,', '"parents": [-1e400,', 1), "out of range"),
                       (text.replace('"rate": 60.0', '"rate": NaN', 1), "NaN is not allowed"),
                       ("[" * 100_000 + "]" * 100_000, "nested 100000 levels deep"),
                       (text[: len(text) // 2], "not valid JSON"),
                       ("\udcff".encode("utf-8", "surrogatepass").decode("latin-1"), "not UTF-8")):
        raw = bad.encode("latin-1") if "not UTF-8" == words else bad.encode()
        assert words in _error(_write(tmp_path / "bad.fsdb", None, arrays, raw))


def test_arrays_are_checked_against_the_header(tmp_path, db):
    header, arrays = _parts(db)
    q = arrays["t0_quats"].copy()
    cases = [
        (dict(arrays, t0_quats=q * 2), "quaternion norm 2"),
        (dict(arrays, t0_quats=np.zeros_like(q)), "quaternion norm 0"),
        (dict(arrays, t0_quats=np.where(np.arange(4) == 0, np.nan, q)), "quaternion norm inf"),
        (dict(arrays, t0_quats=q[:, :5]), "expected (T, 21, 4)"),
        (dict(arrays, t0_root=arrays["t0_root"][:-1]), "expected (30, 3)"),
        (dict(arrays, t0_root=arrays["t0_root"] + 1e4), "outside +-1000 m"),
        (dict(arrays, t0_offsets=np.full((21, 3), np.nan)), "'t0_offsets'[0, 0] = nan"),
        (dict(arrays, t0_frames=arrays["t0_frames"].astype(np.int16)), "dtype int16, expected uint8"),
        (dict(arrays, t0_frames=arrays["t0_frames"][:, :4]), "expected (6, 8, 10)"),
        (dict(arrays, t0_timestamps=arrays["t0_timestamps"] * 7), "pad frame 1 is stamped"),
        (dict(arrays, t1_timestamps=np.array(["x"] * 6)), "dtype <U1, expected float"),
        ({k: v for k, v in arrays.items() if k != "t1_root"}, "missing array 't1_root'"),
    ]
    for n, (arrs, words) in enumerate(cases):
        msg = _error(_write(tmp_path / f"bad{n}.fsdb", header, arrs))
        assert words in msg, (n, msg)


def test_files_that_are_not_databases(tmp_path):
    empty = tmp_path / "empty.fsdb"
    empty.write_bytes(b"")
    assert "is empty (0 bytes)" in _error(empty)
    text = tmp_path / "notes.fsdb"
    text.write_text("some notes\n")
    msg = _error(text)
    assert "not a zip archive" in msg and "pickle" not in msg
    assert "is a folder" in _error(tmp_path)
    assert "no such file" in _error(tmp_path / "absent.fsdb")
    npy = tmp_path / "array.fsdb"
    np.save(open(npy, "wb"), np.zeros(3))
    assert "not a zip archive" in _error(npy)
    with open(tmp_path / "plain.fsdb", "wb") as fh:
        np.savez(fh, x=np.zeros(2))
    assert "no header" in _error(tmp_path / "plain.fsdb")


def test_damaged_members(tmp_path, db):
    p = save_database(db, tmp_path / "db.fsdb")
    raw = bytearray(p.read_bytes())
    with zipfile.ZipFile(p) as zf:
        h = zf.getinfo("t0_quats.npy").header_offset  # the local header gives the data's start
        start = h + 30 + int.from_bytes(raw[h + 26:h + 28], "little") + int.from_bytes(raw[h + 28:h + 30], "little")
    for n, (offset, value) in enumerate(((start + 200, 0xFF), (start + 5, 0x00), (len(raw) - 30, 0x7F))):
        bad = bytearray(raw)
        bad[offset] ^= value or 0xFF
        q = tmp_path / f"bad{n}.fsdb"
        q.write_bytes(bytes(bad))
        _error(q)
    cut = tmp_path / "cut.fsdb"
    cut.write_bytes(bytes(raw[: len(raw) // 2]))
    _error(cut)


_BOMB = r"""
import json, os, resource, sys, time, zipfile
import numpy as np
from footsee.database import load_database
from footsee.errors import FormatError
path, mode = sys.argv[1], sys.argv[2]
header = json.loads(open(sys.argv[3]).read())
frames = (4 * 2**30 if mode == "huge" else 200 * 2**20) // (21 * 4 * 8)  # the array header declares 4 GiB / 200 MiB
written = 2**20 if mode == "huge" else frames * 21 * 4 * 8              # bytes of zeros actually compressed
with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
    with zf.open("header.npy", "w") as fh:
        np.lib.format.write_array(fh, np.frombuffer(json.dumps(header).encode(), dtype=np.uint8))
    with zf.open("t0_offsets.npy", "w") as fh:
        np.lib.format.write_array(fh, np.zeros((21, 3)))
    zi = zipfile.ZipInfo("t0_quats.npy")
    zi.compress_type = zipfile.ZIP_DEFLATED
    with zf.open(zi, "w", force_zip64=True) as fh:
        np.lib.format.write_array_header_2_0(fh, {"descr": "<f8", "fortran_order": False, "shape": (frames, 21, 4)})
        chunk = bytes(2**20)
        for _ in range(written // len(chunk)):
            fh.write(chunk)
        fh.write(bytes(written % len(chunk)))
size = os.path.getsize(path)


def peak_rss_mb():  # this process image's peak (VmHWM); ru_maxrss would include the forking parent's
    try:
        for line in open("/proc/self/status"):
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


t = time.perf_counter()
try:
    load_database(path)
    print(json.dumps({"ok": True}))
except FormatError as e:
    print(json.dumps({"ok": False, "seconds": time.perf_counter() - t, "size": size, "message": str(e),
                      "max_rss_mb": peak_rss_mb()}))
"""


@pytest.mark.parametrize("mode", ["huge", "zeros"])
def test_a_zip_bomb_fails_fast_and_small(tmp_path, db, mode):
    """A small file declaring 4 GiB is refused on its declared size, before any data are read (huge); one
    that inflates to 200 MiB of zeros within the cap is refused on its first chunk of quaternions (zeros)."""
    header, _ = _parts(Database(db.takes[:1]))
    hpath = tmp_path / "header.json"
    hpath.write_text(json.dumps(header))
    out = subprocess.run([sys.executable, "-c", _BOMB, str(tmp_path / "bomb.fsdb"), mode, str(hpath)],
                         capture_output=True, text=True, timeout=600, check=True)
    r = json.loads(out.stdout.strip().splitlines()[-1])
    assert r["ok"] is False
    assert r["size"] < 2 * 2**20
    words = "more than the cap" if mode == "huge" else "quaternion norm 0"
    assert words in r["message"], r["message"]
    assert r["max_rss_mb"] < 250  # the interpreter and numpy take ~100 MB; the bomb would take 200 MB+
    print(f"zip bomb ({mode}): {r['size'] / 2**20:.1f} MB file, refused in {r['seconds']:.2f} s, "
          f"peak RSS {r['max_rss_mb']:.0f} MB: {r['message'][-80:]}")


def test_array_headers_numpy_chokes_on(tmp_path, db):
    """.npy headers that numpy's own parser fails on (tokenize, literal_eval) are FormatErrors too (found by fuzzing)."""
    header, _ = _parts(db)
    for text in (b"{'descr': '<f8', 'fortran_order': False, 'shape': (3,), 'x': '''}",
                 b"{'descr': '<f8', 'fortran_order': False, 'shape': " + b"(" * 300 + b")" * 300 + b"}",
                 b"{'descr': [('a', '<f8', (2,)), 7], 'fortran_order': False, 'shape': (3,)}",
                 b"not a dict at all"):
        text = text + b" " * (-(10 + len(text) + 1) % 64) + b"\n"
        p = tmp_path / "bad.fsdb"
        with zipfile.ZipFile(p, "w") as zf:
            zf.writestr("header.npy", b"\x93NUMPY\x01\x00" + len(text).to_bytes(2, "little") + text + bytes(24))
        assert "header" in _error(p)
