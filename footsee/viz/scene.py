"""The player's bodies: the avatar beside the user, rendered again for every frame into one RGB image.

:class:`PyvistaScene` keeps one offscreen pyvista plotter with two views
(the avatar the system drives, left; the user's true motion, right), each a
set of bones (lines drawn as tubes, left yellow, right red, midline grey) and
joints, standing on the pad textured with the current pressure frame. A new
pose only moves the points of those meshes and re-renders (no plotter is
built per frame), which is what makes a scrub step cheap. Its ``plotter`` is
also what an interactive (trame) view shows.

:class:`StickScene` draws the same two bodies as 2D stick figures with
matplotlib (:mod:`footsee.viz.stick`) where VTK cannot render.

:func:`make_scene` picks one (``"pyvista"``, ``"stick"``, or ``"auto"``:
pyvista, falling back to sticks with a warning).
"""

from __future__ import annotations

import os
import warnings

import numpy as np

__all__ = ["SCENES", "PyvistaScene", "StickScene", "make_scene"]

SCENES = ("pyvista", "stick", "auto")
_TITLES = ("avatar (driven by the pad)", "user (true motion)")


def _bone_pairs(skeleton) -> np.ndarray:
    return np.array([(p, j) for j, p in enumerate(skeleton.parents) if p >= 0], dtype=int)


class PyvistaScene:
    """Two bodies on the pad in one offscreen pyvista plotter; :meth:`render` returns an RGB image."""

    def __init__(self, skeleton_avatar, skeleton_user, spec, size=(960, 480), titles=_TITLES):
        import pyvista as pv

        from .avatar import _BONE_COLORS, _pad_mesh
        from .stick import joint_sides

        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
        self.spec = spec
        self.plotter = pv.Plotter(shape=(1, 2), off_screen=True, window_size=list(size), border=False)
        self._bodies = []
        self._pads = []
        for k, sk in enumerate((skeleton_avatar, skeleton_user)):
            self.plotter.subplot(0, k)
            self.plotter.set_background("white")
            self.plotter.add_text(titles[k], font_size=9, color="black", position="upper_edge")
            pairs = _bone_pairs(sk)
            sides = joint_sides(sk)
            meshes = {}
            for side in ("left", "right", "mid"):
                sel = pairs[[sides[j] == side for _, j in pairs]]
                if len(sel) == 0:
                    continue
                pts = np.zeros((2 * len(sel), 3))
                lines = np.column_stack([np.full(len(sel), 2), np.arange(0, 2 * len(sel), 2),
                                         np.arange(1, 2 * len(sel), 2)]).ravel()
                mesh = pv.PolyData(pts, lines=lines)
                self.plotter.add_mesh(mesh, color=_BONE_COLORS[side], line_width=7, render_lines_as_tubes=True)
                meshes[side] = (mesh, sel)
            joints = pv.PolyData(np.zeros((sk.n_joints, 3)))
            self.plotter.add_mesh(joints, color=(0.2, 0.2, 0.25), point_size=11, render_points_as_spheres=True)
            pad = _pad_mesh(spec)
            tex = pv.Texture(np.full((spec.rows, spec.cols, 3), 235, np.uint8))
            self.plotter.add_mesh(pad, texture=tex)
            self._pads.append(self.plotter.renderer.actors[list(self.plotter.renderer.actors)[-1]])
            self._bodies.append((meshes, joints))
            self.plotter.camera.up = (0.0, 1.0, 0.0)
        self._centre = None

    def _camera(self, centre) -> None:
        for k in range(2):
            self.plotter.subplot(0, k)
            cam = self.plotter.camera
            cam.focal_point = (centre[k][0], 0.85, centre[k][2])
            cam.position = (centre[k][0] + 2.2, 1.6, centre[k][2] + 3.0)
            cam.up = (0.0, 1.0, 0.0)

    def render(self, avatar_positions, user_positions, pad_frame=None, top: int | None = None) -> np.ndarray:
        """The two poses ``(J, 3)`` (world, metres) on the pad textured with ``pad_frame``; an RGB image."""
        import pyvista as pv

        from .avatar import _pad_image

        for (meshes, joints), pos in zip(self._bodies, (avatar_positions, user_positions)):
            pos = np.asarray(pos, dtype=float)
            for mesh, sel in meshes.values():
                mesh.points = pos[sel.ravel()]
            joints.points = pos
        if pad_frame is not None:
            img = _pad_image(pad_frame, self.spec.levels) if top is None else _pad_texture(pad_frame, self.spec, top)
            for actor in self._pads:
                actor.texture = pv.Texture(img)
        if self._centre is None:  # the cameras follow the first pose: the pad stays put on screen
            self._centre = [np.asarray(avatar_positions)[0], np.asarray(user_positions)[0]]
            self._camera(self._centre)
        self.plotter.render()
        return np.asarray(self.plotter.screenshot(return_img=True))[..., :3]

    def close(self) -> None:
        self.plotter.close()


def _pad_texture(frame, spec, top: int) -> np.ndarray:
    from .pressure import pressure_rgba

    rgba = pressure_rgba(frame, spec.levels, top)
    img = rgba[..., :3].copy()
    img[rgba[..., 3] == 0] = 235
    return np.ascontiguousarray(img)


class StickScene:
    """The same two bodies as 2D stick figures (matplotlib, no VTK); :meth:`render` returns an RGB image."""

    def __init__(self, skeleton_avatar, skeleton_user, spec, size=(960, 480), titles=_TITLES, view="oblique",
                 extent=None):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.spec, self.view, self.titles = spec, view, titles
        self.skeletons = (skeleton_avatar, skeleton_user)
        self.fig = Figure(figsize=(size[0] / 100.0, size[1] / 100.0), dpi=100)
        FigureCanvasAgg(self.fig)
        self.axes = self.fig.subplots(1, 2)
        self.fig.subplots_adjust(left=0.01, right=0.99, bottom=0.01, top=0.92, wspace=0.02)
        self._sticks = None
        # page limits from every pose to come (``extent``: the avatar's and the user's (T, J, 3)), so the
        # figures keep their scale while they move
        self._bounds = None if extent is None else [_bounds(e, view, spec) for e in extent]

    def render(self, avatar_positions, user_positions, pad_frame=None, top: int | None = None) -> np.ndarray:
        from .stick import draw_stick, stick_bounds, update_stick

        poses = (np.asarray(avatar_positions, float), np.asarray(user_positions, float))
        if self._sticks is None:
            if self._bounds is None:
                self._bounds = [stick_bounds(p, self.view, self.spec) for p in poses]
            self._sticks = []
            for ax, sk, p, b, t in zip(self.axes, self.skeletons, poses, self._bounds, self.titles):
                self._sticks.append(draw_stick(ax, sk, p, view=self.view, spec=self.spec, bounds=b,
                                               pressure_frame=pad_frame, linewidth=2.2, joint_size=3.0))
                ax.set_title(t, fontsize=9)
        else:
            for st, p in zip(self._sticks, poses):
                update_stick(st, p, pressure_frame=pad_frame)
        self.fig.canvas.draw()
        return np.asarray(self.fig.canvas.buffer_rgba())[..., :3].copy()

    def close(self) -> None:
        pass


def _bounds(positions, view, spec):
    from .stick import stick_bounds

    p = np.asarray(positions, dtype=float)
    step = max(len(p) // 200, 1)  # a few hundred poses bound the motion well enough
    return stick_bounds(p[::step].reshape(-1, p.shape[-1]), view, spec)


def make_scene(kind: str, skeleton_avatar, skeleton_user, spec, size=(960, 480), extent=None):
    """A :class:`PyvistaScene` or a :class:`StickScene`; ``"auto"`` falls back to sticks when VTK cannot render.

    ``extent``: the avatar's and the user's joint positions over the whole range (stick figures' page limits).
    """
    if kind not in SCENES:
        raise ValueError(f"scene must be one of {SCENES}, got {kind!r}")
    if kind == "stick":
        return StickScene(skeleton_avatar, skeleton_user, spec, size, extent=extent)
    try:
        scene = PyvistaScene(skeleton_avatar, skeleton_user, spec, size)
        scene.plotter.render()
        return scene
    except Exception as exc:  # VTK or EGL missing, no GL context...
        if kind == "pyvista":
            raise
        warnings.warn(f"pyvista could not render ({exc}); drawing stick figures instead", RuntimeWarning,
                      stacklevel=2)
        return StickScene(skeleton_avatar, skeleton_user, spec, size, extent=extent)
