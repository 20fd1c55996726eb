"""Animations of a session excerpt: synchronization, GIF and MP4 files read back, the length cap."""

import matplotlib

matplotlib.use("Agg")
import numpy as np
import pytest
from PIL import Image
from scipy.spatial.transform import Rotation

from footsee.motion import Motion
from footsee.pressure import PAPER_PAD
from footsee.skeleton import common_skeleton
from footsee.viz.animation import animate_session, frame_schedule

SK = common_skeleton(1.75)


def _session(n_pad):
    """Pad frames with a blob moving 10 columns per frame toward the pad's right edge (higher columns),
    and a 60 Hz motion whose root sits at x = +0.3 during odd pad frames (motion frames 5i..5i+4, i odd)
    and at x = -0.3 during even ones."""
    frames = np.zeros((n_pad,) + PAPER_PAD.shape, np.uint8)
    for i in range(n_pad):
        frames[i, 24:40, 4 + 10 * i:12 + 10 * i] = 150
    T = 5 * n_pad
    root = np.zeros((T, 3))
    root[:, 1] = 0.98
    root[:, 0] = np.where((np.arange(T) // 5) % 2 == 1, 0.3, -0.3)
    m = Motion(SK, Rotation.identity(shape=(T, SK.n_joints)), root, 60.0)
    labels = np.where(frames > 0, 1, 0).astype(np.int8)
    return frames, m.positions(), labels


def test_frame_schedule_keeps_the_5_to_1_sync():
    p, m = frame_schedule(6, 30, fps=12)
    np.testing.assert_array_equal(p, np.arange(6))
    np.testing.assert_array_equal(m, 5 * np.arange(6))
    p, m = frame_schedule(6, 30, fps=30)  # 0.5 s -> 15 frames at 30 fps
    n = np.arange(15)
    np.testing.assert_array_equal(p, (n * 12) // 30)
    np.testing.assert_array_equal(m, 2 * n)
    assert np.all(m // 5 == p)  # the motion frame shown always belongs to the pad frame shown
    with pytest.raises(ValueError, match="need at least 26"):
        frame_schedule(6, 25, fps=12)


def test_gif_frames_follow_the_pad_and_the_motion(tmp_path):
    frames, pos, labels = _session(6)
    seen = []

    def title(i, t):
        seen.append((i, round(t, 6)))
        return f"frame {i}"

    out = animate_session(frames, SK, pos, PAPER_PAD, tmp_path / "a.gif", fps=12, labels=labels, title_fn=title,
                          figsize=(4.8, 2.0), dpi=50)
    assert out == tmp_path / "a.gif"
    assert seen == [(i, round(i / 12, 6)) for i in range(6)]
    with Image.open(out) as im:
        assert im.format == "GIF" and im.n_frames == 6
        assert im.size == (240, 100)
        blob_x, body_x = [], []
        for k in range(im.n_frames):
            im.seek(k)
            px = np.asarray(im.convert("RGB")).astype(int)
            w = px.shape[1]
            left, right = px[:, : w // 2], px[:, w // 2:]
            green = (np.abs(left[..., 0] + left[..., 1] - 127) < 15) & (left[..., 2] < 30) & (left[..., 1] > 40)
            ys, xs = np.nonzero(green)
            assert len(xs) > 10
            blob_x.append(xs.mean())
            bones = (right[..., 0] > 170) & (right[..., 2] < 90) & ((right[..., 1] > 150) | (right[..., 1] < 80))
            body_x.append(np.nonzero(bones)[1].mean())
    assert np.all(np.diff(blob_x) > 0)  # GIF frame k shows pad frame k
    body_x = np.array(body_x)
    # GIF frame k shows motion frame 5k: the body is at +X (the page's right) on odd k
    assert body_x[1::2].min() > body_x[0::2].max() + 3


def test_mp4_is_written_and_reads_back(tmp_path):
    frames, pos, _ = _session(6)
    out = animate_session(frames, SK, pos, PAPER_PAD, tmp_path / "a.mp4", fps=30, figsize=(4.8, 2.0), dpi=50)
    data = out.read_bytes()
    assert len(data) > 1000
    assert data[4:8] == b"ftyp"  # an ISO base media (MP4) file
    import imageio.v2 as iio  # the test extra
    reader = iio.get_reader(str(out), "ffmpeg")
    try:
        assert reader.count_frames() == 15  # 0.5 s at 30 fps
        first = reader.get_data(0)
        assert first.shape[:2] == (100, 240)
        assert first.std() > 5  # not a blank frame
    finally:
        reader.close()


def test_long_excerpts_and_bad_arguments_are_refused(tmp_path):
    frames = np.zeros((13 * 12,) + PAPER_PAD.shape, np.uint8)  # 13 s
    pos = np.zeros((13 * 60, SK.n_joints, 3))
    with pytest.raises(ValueError, match="13.00 s.*max_seconds=12"):
        animate_session(frames, SK, pos, PAPER_PAD, tmp_path / "long.gif", max_seconds=12)
    assert not (tmp_path / "long.gif").exists()
    short, spos, _ = _session(2)
    with pytest.raises(ValueError, match="suffix"):
        animate_session(short, SK, spos, PAPER_PAD, tmp_path / "a.avi")
    with pytest.raises(ValueError, match="need at least"):
        animate_session(short, SK, spos[:5], PAPER_PAD, tmp_path / "a.gif")
    with pytest.raises(ValueError, match="shape"):
        animate_session(short[:, :10], SK, spos, PAPER_PAD, tmp_path / "a.gif")
