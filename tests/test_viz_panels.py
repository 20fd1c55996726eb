"""Stick figures, the Fig. 6 panel, pressure beside pose, and the pyvista pad texture's orientation."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from footsee.motion import Motion
from footsee.pressure import PAPER_PAD
from footsee.skeleton import Skeleton, common_skeleton
from footsee.viz.panels import fig6_panel, pressure_beside_pose
from footsee.viz.stick import STICK_COLORS, draw_stick, joint_sides, stick_projection, update_stick, view_axes

SK = common_skeleton(1.75)


def _pose(knee_r_deg=0.0, root=(0.0, 0.98, 0.0)):
    q = np.tile(Rotation.identity().as_quat(), (1, SK.n_joints, 1))
    q[0, SK.index("knee_r")] = Rotation.from_euler("x", knee_r_deg, degrees=True).as_quat()
    return Motion(SK, Rotation.from_quat(q), np.array([root]), 60.0).positions()[0]


def _frame(blobs):
    f = np.zeros(PAPER_PAD.shape, np.uint8)
    for (r0, r1, c0, c1), level in blobs:
        f[r0:r1, c0:c1] = level
    return f


def _pixels(fig):
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(int)


def _crop(img, ax):
    """The pixels inside an axis (display coordinates have y up, the image rows go down)."""
    bb = ax.get_window_extent()
    H = img.shape[0]
    return img[int(H - bb.y1) + 2:int(H - bb.y0) - 2, int(bb.x0) + 2:int(bb.x1) - 2]


def _yellow(px):
    return (px[..., 0] > 200) & (px[..., 1] > 150) & (px[..., 2] < 90)


def _red(px):
    return (px[..., 0] > 170) & (px[..., 1] < 80) & (px[..., 2] < 80)


def _pressure_coloured(px):
    """The paper's level colours: R + G about 127, no blue."""
    s = px[..., 0] + px[..., 1]
    return (np.abs(s - 127) < 12) & (px[..., 2] < 20)


def test_joint_sides_by_name_pairs():
    s = dict(zip(SK.names, joint_sides(SK)))
    assert sum(v == "left" for v in s.values()) == 8 and sum(v == "right" for v in s.values()) == 8
    assert all(s[n] == "mid" for n in ("pelvis", "spine", "chest", "neck", "head"))
    # ASF-like names: "root" and "lowerback" start with r/l but have no counterpart
    names = ("root", "lowerback", "lfemur", "rfemur", "LeftFoot", "RightFoot")
    asf = Skeleton(names, (-1, 0, 0, 0, 2, 3), np.ones((6, 3)))
    assert joint_sides(asf) == ("mid", "mid", "left", "right", "left", "right")


def test_stick_colours_and_projection():
    pos = _pose(30.0)
    fig, ax = plt.subplots(figsize=(2, 3), dpi=50)
    art = draw_stick(ax, SK, pos, view="oblique", spec=PAPER_PAD)
    segs = art.bones.get_segments()
    colors = art.bones.get_colors()
    assert len(segs) == len(colors) == SK.n_joints - 1
    for (p, j), seg, col in zip(art.bone_joints, segs, colors):
        np.testing.assert_allclose(seg, stick_projection(pos[[p, j]], "oblique"), atol=1e-12)
        name = SK.names[j]
        want = STICK_COLORS["left" if name.endswith("_l") else "right" if name.endswith("_r") else "mid"]
        np.testing.assert_allclose(col[:3], want)
    r, g, b = STICK_COLORS["left"]
    assert r > 0.8 and g > 0.6 and b < 0.3  # yellow
    r, g, b = STICK_COLORS["right"]
    assert r > 0.7 and g < 0.3 and b < 0.3  # red
    x, y = art.joints.get_data()
    np.testing.assert_allclose(np.stack([x, y], -1), stick_projection(pos, "oblique"))
    # update_stick moves the drawing to the new pose's projection
    pos2 = _pose(60.0, root=(0.1, 0.9, 0.05))
    update_stick(art, pos2)
    np.testing.assert_allclose(art.bones.get_segments()[SK.index("ankle_r") - 1],
                               stick_projection(pos2[[SK.index("knee_r"), SK.index("ankle_r")]], "oblique"))
    plt.close(fig)


def test_views_are_hand_computable():
    p = np.array([[0.3, 1.2, -0.4], [-0.1, 0.0, 0.7]])
    np.testing.assert_allclose(stick_projection(p, "front"), p[:, [0, 1]], atol=1e-12)  # +X (left) to the right
    np.testing.assert_allclose(stick_projection(p, "side"), p[:, [2, 1]], atol=1e-12)  # faces right on the page
    r, u = view_axes("oblique")
    assert abs(np.dot(r, u)) < 1e-12 and np.isclose(np.linalg.norm(r), 1) and np.isclose(np.linalg.norm(u), 1)
    assert r[1] == pytest.approx(0.0) and r[0] > 0 and r[2] < 0  # front-left camera: +X right, +Z slightly left
    assert u[1] > 0.95
    with pytest.raises(ValueError):
        view_axes("top")


def test_stick_left_side_drawn_yellow_on_the_avatars_left():
    fig, ax = plt.subplots(figsize=(3, 4), dpi=60)
    fig.subplots_adjust(0, 0, 1, 1)
    draw_stick(ax, SK, _pose(), view="front", linewidth=4)
    img = _pixels(fig)
    plt.close(fig)
    w = img.shape[1]
    ys, xs = np.nonzero(_yellow(img))
    yr, xr = np.nonzero(_red(img))
    assert len(xs) > 30 and len(xr) > 30
    # seen from the front the avatar's left (+X) is on the page's right
    assert xs.mean() > 0.55 * w and xr.mean() < 0.45 * w


def test_fig6_panel_has_four_non_blank_axes():
    fin = _frame([((20, 44, 20, 28), 120), ((20, 44, 52, 60), 200)])
    fmat = _frame([((22, 46, 22, 30), 90), ((18, 40, 50, 58), 160)])
    labels = np.zeros(PAPER_PAD.shape, np.int8)
    labels[fin > 0] = 1
    labels[:, 40:][fin[:, 40:] > 0] = 2
    fig = fig6_panel(fin, fmat, SK, _pose(20.0), SK, _pose(35.0), PAPER_PAD, labels=labels,
                     figsize=(8, 2.4), dpi=60)
    assert len(fig.axes) == 5 and fig.axes[4].get_ylabel() == "pad level"  # four panels and a colour bar
    img = _pixels(fig)
    crops = [_crop(img, ax) for ax in fig.axes[:4]]
    for c in crops[:2]:
        assert _pressure_coloured(c).mean() > 0.03  # the feet are drawn in the paper's colours
    assert _yellow(crops[0]).sum() > 20 and _yellow(crops[1]).sum() == 0  # labelled feet only on the input
    for c in crops[2:]:
        assert _yellow(c).sum() > 20 and _red(c).sum() > 20  # both legs of a stick figure
    assert [ax.get_title() for ax in fig.axes][2] == "(c) avatar"
    plt.close(fig)
    with pytest.raises(ValueError, match="input_frame"):
        fig6_panel(np.zeros((10, 10)), fmat, SK, _pose(), SK, _pose(), PAPER_PAD)


def test_fig6_auto_renderer_falls_back_to_sticks(monkeypatch):
    import footsee.viz.avatar as avatar

    def broken(*a, **k):
        raise RuntimeError("no OpenGL context")

    monkeypatch.setattr(avatar, "render_avatar", broken)
    f = _frame([((20, 44, 20, 28), 120)])
    with pytest.warns(RuntimeWarning, match="stick figure"):
        fig = fig6_panel(f, f, SK, _pose(), SK, _pose(), PAPER_PAD, renderer="auto", figsize=(6, 2), dpi=40)
    assert all(len(ax.collections) >= 1 for ax in fig.axes[2:])  # the bones' LineCollection
    plt.close(fig)
    with pytest.raises(RuntimeError, match="OpenGL"):
        fig6_panel(f, f, SK, _pose(), SK, _pose(), PAPER_PAD, renderer="pyvista", figsize=(6, 2), dpi=40)
    plt.close("all")


def test_pressure_beside_pose_two_axes_and_reuse():
    f = _frame([((20, 44, 20, 28), 120), ((20, 44, 52, 60), 200)])
    fig = pressure_beside_pose(f, SK, _pose(), PAPER_PAD, cop=(32.0, 40.0), figsize=(5, 2.2), dpi=60)
    assert len(fig.axes) == 3 and fig.axes[2].get_ylabel() == "pad level"  # pressure, pose, colour bar
    img = _pixels(fig)
    left, right = (_crop(img, ax) for ax in fig.axes[:2])
    assert _pressure_coloured(left).mean() > 0.03
    assert _yellow(right).sum() > 20 and _red(right).sum() > 20
    # the COP dot sits at (row 32, col 40)
    dots = [ln for ln in fig.axes[0].get_lines() if ln.get_marker() == "o"]
    assert len(dots) == 1 and dots[0].get_xdata()[0] == 40.0 and dots[0].get_ydata()[0] == 32.0
    again = pressure_beside_pose(f, SK, _pose(10.0), PAPER_PAD, fig=fig)
    assert again is fig and len(fig.axes) == 3
    plt.close(fig)


def test_pad_texture_orientation_matches_the_pad():
    """Seen from above with +Z up on the screen and +X to the left, the pad must look like its image:
    row 0 (front, +Z) on top and column 0 (the avatar's left, +X) on the left."""
    pytest.importorskip("pyvista")
    from footsee.viz.avatar import _pad_mesh, avatar_plotter

    quad = _pad_mesh(PAPER_PAD)
    b = quad.bounds
    assert b[1] - b[0] == pytest.approx(PAPER_PAD.width, abs=1e-6)  # 80 sensels run left-right (X)
    assert b[5] - b[4] == pytest.approx(PAPER_PAD.depth, abs=1e-6)  # 64 front-back (Z)
    frame = _frame([((0, 10, 0, 16), 250), ((54, 64, 64, 80), 1)])  # red front-left, green back-right
    far_away = np.tile([0.0, 50.0, 0.0], (SK.n_joints, 1))  # keep the avatar out of the picture
    try:
        pl = avatar_plotter(SK, far_away, PAPER_PAD, window_size=(200, 160), pressure_frame=frame)
        pl.camera.position = (0.0, 5.0, 0.0)
        pl.camera.focal_point = (0.0, 0.0, 0.0)
        pl.camera.up = (0.0, 0.0, 1.0)
        pl.enable_parallel_projection()
        pl.reset_camera(bounds=quad.bounds)
        shot = np.asarray(pl.screenshot(return_img=True)).astype(int)
        pl.close()
    except Exception as exc:  # no OpenGL here
        pytest.skip(f"VTK cannot render offscreen: {exc}")
    h, w = shot.shape[:2]
    red = (shot[..., 0] > 60) & (shot[..., 1] < 40) & (shot[..., 2] < 40)
    green = (shot[..., 1] > 60) & (shot[..., 0] < 40) & (shot[..., 2] < 40)
    ys, xs = np.nonzero(red)
    yg, xg = np.nonzero(green)
    assert len(xs) > 20 and len(xg) > 20
    assert ys.mean() < 0.5 * h and xs.mean() < 0.5 * w  # front-left corner: top-left
    assert yg.mean() > 0.5 * h and xg.mean() > 0.5 * w  # back-right corner: bottom-right
