"""Joint-angle curves of steps (Fig. 4) and the recognition timeline: known angles read back from the Axes."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from footsee.labels import Segment
from footsee.motion import Motion
from footsee.recognition import Event
from footsee.skeleton import common_skeleton
from footsee.viz.curves import (ANGLE_NAMES, ANGLE_TITLES, RIGHT_COLOR, WRONG_COLOR, event_correct,
                                plot_activity_timeline, plot_step_angles)

SK = common_skeleton(1.75)


def _motion(knee_deg, hip_flex_deg=0.0, side="r", rate=60.0):
    """A standing motion whose knee (and hip) on one side bend about X by the given angles per frame.

    A rotation of -a about X turns the downward thigh forward (+Z): hip flexion a.
    A knee rotation of a about X bends the shank by a relative to the thigh: knee flexion a.
    """
    knee = np.atleast_1d(np.asarray(knee_deg, float))
    hip = np.broadcast_to(np.asarray(hip_flex_deg, float), knee.shape)
    T = knee.size
    q = np.tile(Rotation.identity().as_quat(), (T, SK.n_joints, 1))
    zeros = np.zeros(T)
    q[:, SK.index(f"knee_{side}")] = Rotation.from_rotvec(np.stack([np.radians(knee), zeros, zeros], -1)).as_quat()
    q[:, SK.index(f"hip_{side}")] = Rotation.from_rotvec(np.stack([-np.radians(hip), zeros, zeros], -1)).as_quat()
    return Motion(SK, Rotation.from_quat(q), np.tile([0.0, 0.98, 0.0], (T, 1)), rate)


def _named_lines(ax):
    return {ln.get_label(): ln for ln in ax.get_lines() if not ln.get_label().startswith("_")}


def test_one_line_per_step_type_with_known_angles():
    steps = {
        # constant 30 deg knee, 20 deg hip flexion, two occurrences of different lengths
        "step/right/forward": [_motion(np.full(40, 30.0), 20.0), _motion(np.full(70, 30.0), 20.0)],
        # knee ramps 0 -> 60 deg over each occurrence: normalized, 0.6 deg per percent
        "kick/right/low": [_motion(np.linspace(0, 60, 61)), _motion(np.linspace(0, 60, 121))],
    }
    fig = plot_step_angles(steps, side="right", normalize_time=True, figsize=(5, 4), dpi=50)
    axes = fig.axes
    assert len(axes) == 4
    assert [ax.get_title() for ax in axes] == [ANGLE_TITLES[n] for n in ANGLE_NAMES]
    for ax in axes:
        lines = _named_lines(ax)
        assert sorted(lines) == ["kick/right/low (n=2)", "step/right/forward (n=2)"]
        assert lines["kick/right/low (n=2)"].get_color() != lines["step/right/forward (n=2)"].get_color()
    knee, hip = _named_lines(axes[0]), _named_lines(axes[1])
    x, y = knee["step/right/forward (n=2)"].get_data()
    np.testing.assert_allclose(x, np.linspace(0, 100, 101))
    np.testing.assert_allclose(y, 30.0, atol=1e-6)
    np.testing.assert_allclose(hip["step/right/forward (n=2)"].get_ydata(), 20.0, atol=1e-6)
    x, y = knee["kick/right/low (n=2)"].get_data()
    np.testing.assert_allclose(y, 0.6 * x, atol=1e-6)
    np.testing.assert_allclose(hip["kick/right/low (n=2)"].get_ydata(), 0.0, atol=1e-6)
    # abduction and rotation stay zero for a bend in the sagittal plane
    for ax in axes[2:]:
        for ln in _named_lines(ax).values():
            np.testing.assert_allclose(ln.get_ydata(), 0.0, atol=1e-6)
    plt.close(fig)


def test_band_is_mean_plus_minus_std():
    steps = {"step/left/backward": [_motion(np.full(30, 20.0), side="l"), _motion(np.full(30, 40.0), side="l")]}
    fig = plot_step_angles(steps, side="left", figsize=(5, 4), dpi=50)
    ax = fig.axes[0]
    np.testing.assert_allclose(_named_lines(ax)["step/left/backward (n=2)"].get_ydata(), 30.0, atol=1e-6)
    bands = [c for c in ax.collections if c.get_label() == "_band"]
    assert len(bands) == 1
    ys = bands[0].get_paths()[0].vertices[:, 1]
    assert ys.min() == pytest.approx(20.0, abs=1e-6) and ys.max() == pytest.approx(40.0, abs=1e-6)
    plt.close(fig)


def test_leading_side_follows_the_class_key():
    steps = {"step/left/forward": [_motion(np.full(20, 25.0), side="l")],
             "step/right/forward": [_motion(np.full(20, 45.0), side="r")]}
    fig = plot_step_angles(steps, side="leading", figsize=(5, 4), dpi=50)
    lines = _named_lines(fig.axes[0])
    np.testing.assert_allclose(lines["step/left/forward (n=1)"].get_ydata(), 25.0, atol=1e-6)
    np.testing.assert_allclose(lines["step/right/forward (n=1)"].get_ydata(), 45.0, atol=1e-6)
    plt.close(fig)
    with pytest.raises(ValueError, match="left/right side"):
        plot_step_angles({"weight-transfer/-/down": [_motion(np.zeros(5))]}, side="leading")


def test_seconds_axis_and_given_axes():
    fig0, axs = plt.subplots(2, 2, figsize=(5, 4), dpi=50)
    m = _motion(np.full(31, 10.0))  # 0.5 s at 60 Hz
    fig = plot_step_angles({"kick/right/high": [m]}, side="right", normalize_time=False, ax_grid=axs)
    assert fig is fig0
    x, y = _named_lines(axs[0, 0])["kick/right/high (n=1)"].get_data()
    assert x[0] == 0.0 and x[-1] == pytest.approx(0.5)
    np.testing.assert_allclose(y, 10.0, atol=1e-6)
    assert axs[0, 0].get_xlabel() == "time (s)"
    plt.close(fig)
    with pytest.raises(ValueError, match="4 axes"):
        plot_step_angles({"kick/right/high": [m]}, ax_grid=axs[0])
    with pytest.raises(ValueError):
        plot_step_angles({})


def _event(frame, label, kind="start"):
    return Event(frame=frame, kind=kind, label=label, take_id="db0", take_frame=0.0, warp_rate=1.0, distance=1.0,
                 normalized=1.0, activity=10.0, decided_at=frame + 10)


def test_timeline_threshold_spans_and_events():
    rate = 12.0
    s = np.linspace(0.5, 40.0, 120)
    s[3] = 0.0  # clipped onto the log axis, not dropped
    segs = [Segment("kick/left/high", 100, 250, 20, 50), Segment("quiet/-/-", 250, 400, 50, 80),
            Segment("step/right/forward", 400, 550, 80, 110)]
    events = [_event(25, "kick/left/high"),       # inside its segment, right label
              _event(85, "kick/left/high"),       # inside the step, wrong label
              _event(60, "punch/left/low"),       # in quiet standing: a false alarm
              _event(30, "kick/left/high", kind="rejected")]  # not a decision: not drawn
    fig = plot_activity_timeline(s, 7.5, segs, events, rate=rate, figsize=(6, 2), dpi=50)
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"
    thr = [ln for ln in ax.get_lines() if ln.get_gid() == "threshold"]
    assert len(thr) == 1
    np.testing.assert_allclose(thr[0].get_ydata(), [7.5, 7.5])
    act = next(ln for ln in ax.get_lines() if ln.get_gid() == "activity")
    np.testing.assert_allclose(act.get_xdata(), np.arange(120) / rate)
    assert act.get_ydata()[3] > 0 and np.allclose(np.delete(act.get_ydata(), 3), np.delete(s, 3))
    spans = [p for p in ax.patches if (p.get_gid() or "").startswith("segment:")]
    assert sorted(p.get_gid() for p in spans) == ["segment:kick/left/high", "segment:step/right/forward"]
    for p in spans:
        xs = p.get_path().transformed(p.get_patch_transform()).vertices[:, 0]  # data x of the span's corners
        lo, hi = (20 / rate, 50 / rate) if "kick" in p.get_gid() else (80 / rate, 110 / rate)
        assert xs.min() == pytest.approx(lo) and xs.max() == pytest.approx(hi)
    texts = {t.get_text() for t in ax.texts if (t.get_gid() or "").startswith("segment-label")}
    assert texts == {"kick/left/high", "step/right/forward"}
    marks = [ln for ln in ax.get_lines() if (ln.get_gid() or "").startswith("event:")]
    assert [m.get_gid() for m in marks] == ["event:right", "event:wrong", "event:wrong"]
    np.testing.assert_allclose([m.get_xdata()[0] for m in marks], np.array([25, 85, 60]) / rate)
    labels = [(t.get_text(), t.get_color()) for t in ax.texts if (t.get_gid() or "").startswith("event-label")]
    assert [lab for lab, _ in labels] == ["kick/left/high", "kick/left/high", "punch/left/low"]
    assert [matplotlib.colors.to_rgb(c) for _, c in labels] == [RIGHT_COLOR, WRONG_COLOR, WRONG_COLOR]
    plt.close(fig)


def test_event_attribution_matches_evaluation():
    segs = [("kick/left/high", 20, 50), ("step/right/forward", 80, 110)]
    assert event_correct(25, "kick/left/high", segs)
    assert event_correct(16, "kick/left/high", segs, look_back=6)  # in the look-back before the onset
    assert not event_correct(12, "kick/left/high", segs, look_back=6)  # too early: a false alarm
    assert not event_correct(90, "step/right/backward", segs)  # extent differs
    # tuples with an explicit verdict override the attribution
    fig = plot_activity_timeline(np.ones(60), 2.0, segs, [(25, "kick/left/high", False)], figsize=(4, 2), dpi=50)
    assert [ln.get_gid() for ln in fig.axes[0].get_lines() if (ln.get_gid() or "").startswith("event:")] == \
        ["event:wrong"]
    plt.close(fig)
    with pytest.raises(ValueError, match="threshold"):
        plot_activity_timeline(np.ones(5), 0.0, segs)
