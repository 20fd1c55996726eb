"""Fuzz tests of every reader (hypothesis): 0 non-domain exceptions, 0 garbage accepted, 0 hangs.

Seeds are real files cut to a few frames (the shared data's BVH, ASF, AMC,
Tekscan and MUN104 files, where the folder is present) and files the project
writes (a BVH, a Tekscan export, a pad recording, a database). The harness
and its oracle are in ``tests/fuzz_harness.py``. ``make test`` runs a few
dozen inputs per reader (derandomized, so it is reproducible);
``make fuzz`` runs ``FOOTSEE_FUZZ_EXAMPLES`` (10,000) per reader and prints
the counts.
"""

from __future__ import annotations

import io

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import fuzz_harness as H
from test_io_asf_amc import AMC, ASF
from footsee.database import Database, Take, load_database
from footsee.io.asf_amc import read_amc, read_asf
from footsee.io.bvh import read_bvh_take, write_bvh
from footsee.io.padfile import load_pad_recording, save_pad_recording
from footsee.io.plantar import read_mun104
from footsee.io.tekscan import read_tekscan, write_tekscan
from footsee.labels import Segment
from footsee.motion import Motion
from footsee.paths import shared_data_dir
from footsee.pressure import PadSpec, PressureField, PressureSequence
from footsee.skeleton import common_skeleton

SETTINGS = settings(max_examples=H.EXAMPLES, deadline=None, database=None, derandomize=H.EXAMPLES <= 200,
                    suppress_health_check=list(HealthCheck))

ASF_TEXT, AMC_TEXT = ASF, AMC  # the small hand-written pair of the ASF/AMC reader's tests


def _real(sub: str, pattern: str, n: int) -> list:
    folder = shared_data_dir() / sub
    return sorted(folder.glob(pattern))[:n] if folder.is_dir() else []


def _cut_bvh(text: str, n: int = 6) -> str:
    head, _, frames = text.partition("\nMOTION")
    lines = [ln for ln in frames.splitlines() if ln.strip()]
    return head + "\nMOTION\nFrames: %d\n%s\n%s\n" % (n, lines[1], "\n".join(lines[2:2 + n]))


def _cut_amc(raw: bytes, n: int = 3) -> bytes:
    lines = raw.split(b"\n")
    out, frames = [], 0
    for ln in lines:
        if ln.strip().isdigit():
            frames += 1
            if frames > n:
                break
        out.append(ln)
    return b"\n".join(out) + b"\n"


def _cut_tekscan(text: str, first: int = 100, n: int = 2) -> str:
    head, _, body = text.partition("ASCII_DATA @@")
    head = "\n".join(f"START_FRAME {first}" if ln.startswith("START_FRAME") else
                     f"END_FRAME {first + n - 1}" if ln.startswith("END_FRAME") else ln for ln in head.splitlines())
    blocks = [b for b in body.split("Frame ") if b.strip()]
    keep = [b for b in blocks if b.split()[0].isdigit() and first <= int(b.split()[0]) < first + n]
    return head + "\nASCII_DATA @@\n\n" + "".join("Frame " + b.split("@@")[0].rstrip() + "\n\n" for b in keep) + "@@\n"


def _small_motion(T: int, seed: int = 0) -> Motion:
    rng = np.random.default_rng(seed)
    sk = common_skeleton()
    root = np.column_stack([np.zeros(T), np.full(T, 0.9), np.linspace(0, 0.1, T)])
    return Motion(sk, Rotation.from_rotvec(rng.normal(0, 0.3, (T, sk.n_joints, 3))), root, 60.0, name="m")


@pytest.fixture(scope="module")
def seeds(tmp_path_factory) -> dict:
    """Per reader: the seed files' bytes (real ones where the shared data is present)."""
    d = tmp_path_factory.mktemp("seeds")
    out = {k: [] for k in ("bvh", "asf", "amc", "tekscan", "mun104", "padfile", "fsdb")}
    out["bvh"] += [_cut_bvh(p.read_text()).encode() for p in _real("mocap/bandai", "*.bvh", 2)]
    out["bvh"].append(write_bvh(_small_motion(4), d / "w.bvh").read_bytes())
    out["asf"] += [p.read_bytes() for p in _real("mocap/hdm05", "*.asf", 2)] + [ASF_TEXT.encode("latin-1")]
    out["amc"] += [_cut_amc(p.read_bytes()) for p in _real("mocap/hdm05", "HDM_bd_*.amc", 2)]
    out["tekscan"] += [_cut_tekscan(p.read_text()).encode()
                       for p in _real("pressure/footpress_fscan", "FrasP01*.asf", 2)]
    f = PressureField(np.array([[[0.0, 12.5, np.nan], [3.0, 250.0, 0.0]]] * 2), 0.00508, 0.00508, 31.25)
    out["tekscan"].append(write_tekscan(f, d / "w.asf").read_bytes())
    out["mun104"] += [p.read_bytes() for p in _real("pressure/mun104_template", "*.csv", 2)]
    out["mun104"].append(b"0,1.5,2\n3,40,0\n0,0,7.25\n")
    rng = np.random.default_rng(0)
    for spec, T in ((PadSpec(rows=6, cols=7, levels=200, x0=0.25), 4), (PadSpec(), 2)):
        seq = PressureSequence.from_array(rng.integers(0, spec.levels + 1, (T,) + spec.shape), spec)
        out["padfile"].append(save_pad_recording(seq, d / "p.npz").read_bytes())
    spec = PadSpec(rows=8, cols=10)
    m = _small_motion(15, seed=1)
    pressure = PressureSequence.from_array(rng.integers(0, 256, (3, 8, 10)), spec)
    take = Take("a", m, pressure, (Segment("quiet/-/-", 0, 5, 0, 1), Segment("kick/left/high", 5, 15, 1, 3,
                                                                              (("speed", 1.0),))), "p", (("seed", 3),))
    out["fsdb"].append(Database((take,), "tiny", (("kind", "test"),)).save(d / "db.fsdb").read_bytes())
    return out


@pytest.fixture(scope="module")
def amc_skeleton(tmp_path_factory):
    real = _real("mocap/hdm05", "HDM_bd.asf", 1)
    return read_asf(real[0]) if real else None


def _tiny_skeleton(tmp_path):
    p = tmp_path / "tiny.asf"
    p.write_bytes(ASF_TEXT.encode("latin-1"))
    return read_asf(p)


READERS = {
    "bvh": (lambda p, _: read_bvh_take(p), lambda t: H.motion_garbage(t.motion) or next(
        (f"translation of {k} not finite" for k, v in t.translations.items() if not np.all(np.isfinite(v))), None)),
    "asf": (lambda p, _: read_asf(p), H.skeleton_garbage),
    "amc": (lambda p, sk: read_amc(p, sk), H.motion_garbage),
    "tekscan": (lambda p, _: read_tekscan(p), H.field_garbage),
    "mun104": (lambda p, _: read_mun104(p, expected_shape=None), H.field_garbage),
    "padfile": (lambda p, _: load_pad_recording(p), H.pressure_garbage),
    "fsdb": (lambda p, _: load_database(p), H.database_garbage),
}


def test_the_seeds_are_read_cleanly(seeds, amc_skeleton, tmp_path):
    """Every seed is accepted and holds no garbage (else the fuzzing would start from broken inputs)."""
    sk = amc_skeleton or _tiny_skeleton(tmp_path)
    seeds = dict(seeds, amc=seeds["amc"] if amc_skeleton else [AMC_TEXT.encode("latin-1")])
    for name, (read, garbage) in READERS.items():
        for n, data in enumerate(seeds[name]):
            p = tmp_path / f"{name}{n}"
            p.write_bytes(data)
            assert garbage(read(p, sk)) is None, (name, n)


@pytest.mark.parametrize("reader", sorted(READERS))
def test_fuzz(reader, seeds, amc_skeleton, tmp_path):
    read, garbage = READERS[reader]
    sk = amc_skeleton or _tiny_skeleton(tmp_path)
    pool = seeds[reader] if reader != "amc" or amc_skeleton else [AMC_TEXT.encode("latin-1")]
    stats = H.Stats(reader)
    path = tmp_path / f"input.{reader}"
    binary = reader in ("padfile", "fsdb")

    @SETTINGS
    @given(st.data())
    def run(data):
        if binary:
            payload = H.npz_input(data.draw, pool, header="header" if reader == "fsdb" else None)
        else:
            payload = H.text_input(data.draw, pool)
        stats.run(lambda p: read(p, sk), payload, path, garbage)

    run()
    stats.record()
    print(stats.summary())
    assert stats.bad == 0, stats.summary()
    assert stats.counts["refused"] > 0  # the mutations do reach the checks


def test_a_deep_json_header_and_a_text_database(tmp_path, seeds):
    """Two inputs the issue names, outside the random draws."""
    from footsee.io.npz import write_archive

    arrays = H.read_members(seeds["fsdb"][0])
    for text in (b"[" * 200_000, b'{"format": "footsee-database", "version": 1, "takes": [' + b"[" * 50_000):
        buf = io.BytesIO()
        write_archive(buf, dict(arrays, header=np.frombuffer(text, dtype=np.uint8)))
        stats = H.Stats("fsdb")
        stats.run(load_database, buf.getvalue(), tmp_path / "deep.fsdb", H.database_garbage)
        assert stats.counts == {"refused": 1}, stats.summary()
