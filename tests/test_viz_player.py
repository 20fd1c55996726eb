"""The session player driven headless: play, scrub, step, parameters, MP4 export; its raster pad and adapter."""

from __future__ import annotations

import doctest
import io

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from PIL import Image

from footsee import controller
from footsee.errors import ValidationError
from footsee.reporting.recognition import tiny_example
from footsee.viz import pad_raster
from footsee.viz.controller_log import session_log
from footsee.viz.pad_raster import UNLOADED_RGB, colorbar_image, pad_image
from footsee.viz.player import Player
from footsee.viz.timeline import recognized_spans

TINY = ("step/left/forward", "weight-transfer/-/left")


@pytest.fixture(scope="module")
def data():
    return tiny_example(TINY, seed=1)


@pytest.fixture(scope="module")
def player(data):
    db, session = data
    return Player(db, session, scene="stick", size=(480, 240))


def _decode(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def _busy_frames(take, n=2):
    """Pad frames whose pressure differs from the frame before (something moved)."""
    f = take.pressure.frames.astype(int)
    d = np.abs(np.diff(f, axis=0)).sum(axis=(1, 2))
    return [int(i) + 1 for i in np.argsort(d)[::-1][:n]]


# --------------------------------------------------------------------------- the raster pad
def test_pad_raster_docstring_examples():
    res = doctest.testmod(pad_raster)
    assert res.attempted >= 1 and res.failed == 0


def test_pad_image_colours_outlines_and_cop():
    frame = np.zeros((8, 10), np.uint8)
    frame[2:6, 1:4] = 200
    labels = np.zeros_like(frame)
    labels[2:6, 1:4] = 1
    img = pad_image(frame, top=200, labels=labels, cop_track=[(3.5, 2.0)], scale=6)
    assert img.shape == (48, 60, 3)
    assert img[0, 0].tolist() == list(UNLOADED_RGB)
    assert img[2 * 6 + 3, 1 * 6].tolist() == [255, 255, 0]  # the left foot's outline is yellow
    assert img[5 * 6 + 5, 3 * 6 + 3].tolist() == [255, 255, 0]
    assert img[4 * 6 + 3, 2 * 6 + 3 - 6].tolist() == [127, 0, 0]  # inside, level 200 = top: red
    ring = np.all(img == 0, axis=-1)
    assert ring.any() and np.abs(np.argwhere(ring).mean(axis=0) - [(3.5 + 0.5) * 6, (2.0 + 0.5) * 6]).max() < 1.0


def test_colorbar_image_is_an_image():
    from footsee.pressure import PAPER_PAD

    img = colorbar_image(PAPER_PAD, top=120, height=200, width=100)
    assert img.shape == (200, 100, 3) and img.std() > 10


# --------------------------------------------------------------------------- the adapter
def test_session_log_shows_pad_frame_i_at_motion_frame_5i(data, player):
    db, session = data
    run = controller.run(db, player.explorer.model(), session.takes[0].pressure)
    log = session_log(run)
    pos = run.motion().positions()
    assert log.ratio == 5 and log.latency == pytest.approx((run.look_ahead + 2) / 12.0)
    for i in (0, 7, len(session.takes[0].pressure) - 1):
        assert np.array_equal(log.pose(i), pos[min(5 * i, len(pos) - 1)])
    assert np.array_equal(player.log.positions, log.positions)  # the player drove the same avatar


def test_recognized_spans_last_until_the_next_decision_or_end(player):
    events = player.result.events
    spans = recognized_spans(events, player.n_frames)
    for a, b, e in spans:
        assert e.is_decision and a == e.frame and b > a
        later = [x for x in events if a < x.frame < b and (x.is_decision or x.kind == "end")]
        assert later == []


# --------------------------------------------------------------------------- driving the widget
def test_play_advances_the_frame_shown(player):
    box = player.widget()
    c = player.controls
    assert box is player.widget()  # built once
    c.play.value = 5
    assert c.scrub.value == 5 and player.frame == 5
    assert "pad frame 5 " in c.caption.value
    assert c.pad.value == player.pad_png(5)
    c.forward.click()
    assert player.frame == 6 and "pad frame 6 " in c.caption.value
    c.back.click()
    c.back.click()
    assert player.frame == 4
    c.speed.value = 2.0
    assert c.play.interval == round(1000 / 24)


def test_scrubbing_shows_frame_is_pad_and_pose(player):
    take = player.take
    player.widget()
    c = player.controls
    pos = take.motion.positions()
    shown = {}
    for i in _busy_frames(take):
        c.scrub.value = i
        v = player.view()
        assert v.pad_frame == i and v.motion_frame == 5 * i
        assert np.array_equal(v.pad, take.pressure.frames[i])
        assert np.array_equal(v.user_pose, pos[5 * i])
        assert np.array_equal(v.avatar_pose, player.log.positions[5 * i])
        assert np.array_equal(_decode(c.pad.value), player.pad_rgb(i))
        assert np.array_equal(_decode(c.bodies.value), _decode(player.bodies_png(i)))
        shown[i] = (c.pad.value, c.bodies.value)
    a, b = shown.values()
    assert a[0] != b[0]  # the pressure image changed
    assert a[1] != b[1]  # and the bodies


def test_the_cursor_moves_on_the_timeline(player):
    player.widget()
    c = player.controls
    c.scrub.value = 2
    left = _decode(c.timeline.value)
    c.scrub.value = player.n_frames - 3
    right = _decode(c.timeline.value)
    green = np.array(player._raster.CURSOR_RGB)
    cols_l = np.flatnonzero(np.all(left == green, axis=-1).any(axis=0))
    cols_r = np.flatnonzero(np.all(right == green, axis=-1).any(axis=0))
    assert cols_l.size and cols_r.size and cols_r.min() > cols_l.max()


def test_a_parameter_change_reruns_recognition(player):
    player.widget()
    c = player.controls
    before = player.result
    tl_before = c.timeline.value
    c.threshold.value = before.threshold * 8
    after = player.result
    assert after is not before and after.threshold == pytest.approx(before.threshold * 8, rel=1e-6)
    assert player.key == (before.look_back, before.look_ahead, after.threshold)
    assert f"threshold={after.threshold:.3g}" in c.status.value
    player.wait(120)
    assert player.avatar_setting == player.key  # the avatar was driven again with the new setting
    assert f"threshold={after.threshold:.3g}" in c.status.value and "driving" not in c.status.value
    if [(e.frame, e.kind, e.label) for e in after.events] != [(e.frame, e.kind, e.label) for e in before.events]:
        assert c.timeline.value != tl_before
    c.look_ahead.value = 6
    assert player.result.look_ahead == 6 and "k=6" in c.status.value
    player.wait(120)
    assert player.log.look_ahead == 6


def test_set_params_rejects_a_bad_drive_mode(player):
    with pytest.raises(ValidationError, match="drive"):
        player.set_params(drive="sometime")


# --------------------------------------------------------------------------- MP4
def test_mp4_has_the_right_frames_size_and_duration(player, tmp_path):
    import imageio_ffmpeg

    path = player.export_mp4(tmp_path / "range.mp4", 10, 34)
    n, secs = imageio_ffmpeg.count_frames_and_secs(str(path))
    assert n == 24 and secs == pytest.approx(2.0, abs=0.1)
    gen = imageio_ffmpeg.read_frames(str(path))
    meta = next(gen)
    assert tuple(meta["size"]) == (1280, 720) and meta["fps"] == pytest.approx(12.0)
    first = np.frombuffer(next(gen), np.uint8).reshape(720, 1280, 3)
    assert first.std() > 10  # not blank
    path2 = player.export_mp4(tmp_path / "fast.mp4", 0, 12, fps=24, size=(1920, 1080))
    n2, secs2 = imageio_ffmpeg.count_frames_and_secs(str(path2))
    assert n2 == 24 and secs2 == pytest.approx(1.0, abs=0.1)
    with pytest.raises(ValidationError, match="1280 x 720"):
        player.export_mp4(tmp_path / "small.mp4", 0, 5, size=(640, 360))
    with pytest.raises(ValidationError, match="start < end"):
        player.export_mp4(tmp_path / "empty.mp4", 5, 5)
