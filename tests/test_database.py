"""Takes and databases: synchronization checks, exact save/load, atomic save, bad input."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from footsee.database import Database, Take, covering_segments, load_database
from footsee.errors import FormatError, ValidationError
from footsee.labels import QUIET, Segment
from footsee.motion import Motion
from footsee.pressure import PadSpec, PressureSequence
from footsee.skeleton import common_skeleton


def make_take(name="t0", T=60, seed=0, spec=PadSpec()):
    rng = np.random.default_rng(seed)
    sk = common_skeleton(1.7)
    rots = Rotation.from_rotvec(rng.normal(scale=0.1, size=(T, 21, 3)))
    root = rng.normal(size=(T, 3))
    m = Motion(sk, rots, root, 60.0, name=name, performer="p1")
    n = T // 5
    frames = rng.integers(0, 256, size=(n, spec.rows, spec.cols), dtype=np.uint8)
    seq = PressureSequence.from_array(frames, spec)
    segs = (Segment.from_motion_frames(QUIET, 0, 20), Segment.from_motion_frames("kick/left/high", 20, T,
                                                                                   meta={"speed": 1.25}))
    return Take(name, m, seq, segs, "p1", (("source", "test"),))


def test_take_sync_checks():
    t = make_take()
    assert t.ratio == 5 and len(t.pressure) == 12
    assert covering_segments(t.segments, t.motion.n_frames)
    with pytest.raises(ValidationError, match="covers with 12 frames"):
        Take("bad", t.motion, t.pressure[:11], t.segments)
    with pytest.raises(ValidationError, match="not a whole multiple"):
        Take("bad", t.motion.with_(rate=50.0), t.pressure, ())
    bad_seg = Segment("quiet/-/-", 10, 20, 1, 4)
    with pytest.raises(ValidationError, match="pad frame 2"):
        Take("bad", t.motion, t.pressure, (bad_seg,))


def test_save_load_exact(tmp_path):
    db = Database((make_take("a", seed=1), make_take("b", T=75, seed=2)), name="tiny", meta=(("seed", 7),))
    p = db.save(tmp_path / "x.fsdb")
    assert [f.name for f in tmp_path.iterdir()] == ["x.fsdb"]  # no temporary left behind
    db2 = load_database(p)
    assert db2.name == "tiny" and db2.get("seed") == 7 and len(db2) == 2
    for t, u in zip(db, db2):
        assert t.name == u.name and t.performer == u.performer and t.meta == u.meta
        np.testing.assert_array_equal(t.motion.quats(), u.motion.quats())
        np.testing.assert_array_equal(t.motion.root_positions, u.motion.root_positions)
        np.testing.assert_array_equal(t.motion.skeleton.offsets, u.motion.skeleton.offsets)
        assert t.motion.skeleton.sites == u.motion.skeleton.sites
        assert t.motion.skeleton.foot == u.motion.skeleton.foot
        np.testing.assert_array_equal(t.pressure.frames, u.pressure.frames)
        np.testing.assert_array_equal(t.pressure.timestamps, u.pressure.timestamps)
        assert t.pressure.spec == u.pressure.spec
        assert t.segments == u.segments
    assert db2.counts() == {"kick/left/high": 2}


def test_atomic_save_leaves_old_file_on_failure(tmp_path, monkeypatch):
    db = Database((make_take("a"),))
    p = db.save(tmp_path / "db.fsdb")
    before = p.read_bytes()

    def boom(*a, **k):
        raise RuntimeError("disk full")

    import footsee.io.fsdb

    monkeypatch.setattr(footsee.io.fsdb, "write_archive", boom)
    with pytest.raises(RuntimeError):
        Database((make_take("b"),)).save(p)
    assert p.read_bytes() == before
    assert sorted(f.name for f in tmp_path.iterdir()) == ["db.fsdb"]


def test_load_errors_name_the_file(tmp_path):
    with pytest.raises(FormatError, match="no such file"):
        load_database(tmp_path / "missing.fsdb")
    junk = tmp_path / "junk.fsdb"
    junk.write_bytes(b"not a zip at all")
    with pytest.raises(FormatError, match="junk.fsdb"):
        load_database(junk)
    other = tmp_path / "other.fsdb"
    np.savez(open(other, "wb"), header=np.frombuffer(b'{"format": "x", "version": 1}', dtype=np.uint8))
    with pytest.raises(FormatError, match="not a footsee database"):
        load_database(other)


def test_duplicate_take_names_rejected():
    with pytest.raises(ValidationError, match="duplicate"):
        Database((make_take("a"), make_take("a")))
