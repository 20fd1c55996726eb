"""Reading a pad file in chunks and writing a BVH in batches give what the whole-file paths give.

:class:`footsee.io.padfile.PadStream` against :func:`load_pad_recording` (the
same frames and timestamps for any chunk size; the same refusals, named the
same way); :func:`footsee.io.npz.iter_rows` against ``read_array``;
:class:`footsee.io.bvh.spool.BvhSpoolWriter` against :func:`write_bvh`, byte
for byte, and an interrupted write leaves the old file.
"""

from __future__ import annotations

import zipfile

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from footsee.errors import FormatError
from footsee.io.bvh import read_bvh, write_bvh
from footsee.io.bvh.spool import BvhSpoolWriter
from footsee.io.npz import iter_rows, open_archive, read_array, write_archive
from footsee.io.padfile import load_pad_recording, open_pad_stream, save_pad_recording
from footsee.motion import Motion
from footsee.pressure import PadSpec, PressureSequence
from footsee.skeleton import common_skeleton


@pytest.fixture
def recording(tmp_path):
    rng = np.random.default_rng(5)
    spec = PadSpec(rows=6, cols=7, levels=200)
    seq = PressureSequence.from_array(rng.integers(0, 201, (23, 6, 7)), spec, t0=2.5)
    return seq, save_pad_recording(seq, tmp_path / "p.fspad.npz")


@pytest.mark.parametrize("size", [1, 4, 23, 1000])
def test_chunks_give_the_whole_recording(recording, size):
    seq, path = recording
    with open_pad_stream(path) as s:
        assert s.spec == seq.spec and s.n_frames == len(seq)
        blocks = list(s.chunks(size))
    assert all(len(b) <= size for b, _ in blocks)
    assert np.array_equal(np.concatenate([b for b, _ in blocks]), seq.frames)
    assert np.array_equal(np.concatenate([t for _, t in blocks]), seq.timestamps)


def _rewrite(path, **arrays):
    with zipfile.ZipFile(path) as zf:
        members = {n[:-4]: np.load(zf.open(n), allow_pickle=False) for n in zf.namelist()}
    members.update(arrays)
    with open(path, "wb") as fh:
        write_archive(fh, members)


def test_a_level_above_the_top_is_refused_at_its_frame(recording):
    seq, path = recording
    frames = np.array(seq.frames)
    frames[17, 2, 3] = 250
    _rewrite(path, frames=frames)
    with pytest.raises(FormatError, match="level 250"):
        load_pad_recording(path)
    with open_pad_stream(path) as s, pytest.raises(FormatError, match=r"frame 17, sensel \(2, 3\)"):
        list(s.chunks(5))


def test_bad_headers_are_refused_on_opening(recording, tmp_path):
    seq, path = recording
    _rewrite(path, timestamps=seq.timestamps[::-1].copy())
    with pytest.raises(FormatError, match="timestamps must increase"):
        open_pad_stream(path)
    _rewrite(path, frames=np.zeros((23, 6, 8), np.uint8))
    with pytest.raises(FormatError, match="shape"):
        open_pad_stream(path)
    (tmp_path / "e.npz").write_bytes(b"")
    with pytest.raises(FormatError, match="empty"):
        open_pad_stream(tmp_path / "e.npz")


def test_iter_rows_matches_read_array(tmp_path):
    a = np.random.default_rng(1).normal(size=(11, 3))
    p = tmp_path / "a.npz"
    with open(p, "wb") as fh:
        write_archive(fh, {"x": a})
    with open_archive(p, "test") as zf:
        for rows in (1, 2, 11, 50):
            assert np.array_equal(np.concatenate(list(iter_rows(zf, "x", p, rows))), read_array(zf, "x", p))


def _motion(n=37, seed=0):
    sk = common_skeleton()
    rng = np.random.default_rng(seed)
    rot = Rotation.from_rotvec(rng.normal(scale=0.4, size=(n, sk.n_joints, 3)))
    root = rng.normal(size=(n, 3)) * 0.1 + [0.0, 0.9, 0.0]
    return Motion(sk, rot, root, 60.0, name="avatar")


@pytest.mark.parametrize("batch", [1, 5, 37])
def test_the_spooled_bvh_is_write_bvh_byte_for_byte(tmp_path, batch):
    m = _motion()
    q, r = m.rotations.as_quat(), m.root_positions
    with BvhSpoolWriter(tmp_path / "s.bvh", m.skeleton, m.rate, name="avatar") as w:
        for a in range(0, m.n_frames, batch):
            w.write(q[a:a + batch], r[a:a + batch])
    write_bvh(m, tmp_path / "w.bvh")
    assert (tmp_path / "s.bvh").read_bytes() == (tmp_path / "w.bvh").read_bytes()
    assert read_bvh(tmp_path / "s.bvh").n_frames == m.n_frames


def test_an_interrupted_spool_leaves_the_old_file(tmp_path):
    target = tmp_path / "a.bvh"
    target.write_text("old\n")
    m = _motion(4)
    with pytest.raises(RuntimeError), BvhSpoolWriter(target, m.skeleton, m.rate) as w:
        w.write(m.rotations.as_quat(), m.root_positions)
        raise RuntimeError("stopped")
    assert target.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["a.bvh"]
