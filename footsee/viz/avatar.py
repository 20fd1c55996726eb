"""The 3D avatar with pyvista: bones as tubes, joints as spheres, the pad on the floor.

Renders offscreen for files (VTK falls back to EGL on Mesa's software renderer
where there is no display; set ``VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow``)
and statically or interactively in notebooks (``PYVISTA_JUPYTER_BACKEND``).
The world is Y up; the camera looks at the avatar from its front-left.
"""

from __future__ import annotations

import os

import numpy as np

__all__ = ["avatar_meshes", "render_avatar", "avatar_plotter"]

_BONE_COLORS = {"left": (0.95, 0.8, 0.1), "right": (0.85, 0.15, 0.1), "mid": (0.55, 0.6, 0.7)}


def avatar_meshes(skeleton, positions: np.ndarray, radius: float = 0.025):
    """pyvista meshes for one pose: list of (mesh, rgb) pairs.

    ``positions`` is ``(J, 3)`` world joint positions of ``skeleton``.
    """
    import pyvista as pv

    from .stick import joint_sides

    pos = np.asarray(positions, dtype=float)
    sides = joint_sides(skeleton)  # by left/right name pairs: "root", "lowerback" stay mid
    out = []
    for j, p in enumerate(skeleton.parents):
        if p < 0:
            continue
        a, b = pos[p], pos[j]
        if np.linalg.norm(b - a) < 1e-6:
            continue
        line = pv.Line(a, b)
        out.append((line.tube(radius=radius * 0.8, n_sides=12), _BONE_COLORS[sides[j]]))
    for j in range(len(skeleton.names)):
        out.append((pv.Sphere(radius=radius, center=pos[j], theta_resolution=12, phi_resolution=12),
                    (0.2, 0.2, 0.25)))
    return out


def _pad_mesh(spec):
    """The pad as a textured quad on the floor: ``width`` along X, ``depth`` along Z.

    Texture coordinates put pad row 0 at the front edge (+Z) and column 0 at
    the avatar's left edge (+X), as ``docs/viz.md`` lays out the frames. pyvista
    turns a numpy image upside down into VTK's bottom-up image, so image row 0
    sits at t = 1 and column 0 at s = 0: a frame is used as the texture as it is.
    """
    import pyvista as pv

    hw, hd = spec.width / 2.0, spec.depth / 2.0
    x0, z0 = spec.x0, spec.z0
    pts = np.array([
        [x0 - hw, 0.0, z0 - hd],  # right-back: last column, last row
        [x0 + hw, 0.0, z0 - hd],  # left-back: column 0, last row
        [x0 + hw, 0.0, z0 + hd],  # left-front: column 0, row 0
        [x0 - hw, 0.0, z0 + hd],  # right-front: last column, row 0
    ])
    quad = pv.PolyData(pts, faces=[4, 0, 3, 2, 1])  # counter-clockwise from above: normal +Y
    quad.active_texture_coordinates = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    return quad


def _pad_image(frame, levels: int = 255) -> np.ndarray:
    """RGB uint8 texture of a pad frame: the paper's colours, unloaded sensels light grey."""
    from .pressure import pressure_rgba

    rgba = pressure_rgba(frame, levels)
    img = rgba[..., :3].copy()
    img[rgba[..., 3] == 0] = 235
    return np.ascontiguousarray(img)


def avatar_plotter(skeleton, positions: np.ndarray, spec=None, off_screen: bool = True,
                   window_size=(480, 480), pressure_frame=None, title: str | None = None, axes: bool = False):
    """A pyvista Plotter showing one pose (and the pad, optionally textured with a pressure frame).

    ``title``: text at the top; ``axes``: an orientation triad (world X = the
    avatar's left, Y up, Z = the way it faces).
    """
    import pyvista as pv

    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    pl = pv.Plotter(off_screen=off_screen, window_size=list(window_size))
    pl.set_background("white")
    for mesh, color in avatar_meshes(skeleton, positions):
        pl.add_mesh(mesh, color=color, smooth_shading=True)
    if spec is not None:
        plane = _pad_mesh(spec)
        if pressure_frame is not None:
            frame = np.asarray(pressure_frame)
            if frame.shape != spec.shape:
                raise ValueError(f"avatar_plotter: pressure_frame must have the pad's shape {spec.shape}, "
                                 f"got {frame.shape}")
            pl.add_mesh(plane, texture=pv.Texture(_pad_image(frame, spec.levels)))
        else:
            pl.add_mesh(plane, color=(0.85, 0.88, 0.9))
    if title:
        pl.add_text(title, font_size=9, color="black", position="upper_edge")
    if axes:
        pl.add_axes(xlabel="X (left)", ylabel="Y (up)", zlabel="Z (front)", color="black")
    centre = np.asarray(positions)[0]
    pl.camera.focal_point = (centre[0], 0.85, centre[2])
    pl.camera.position = (centre[0] + 2.2, 1.6, centre[2] + 3.0)
    pl.camera.up = (0.0, 1.0, 0.0)
    return pl


def render_avatar(skeleton, positions: np.ndarray, spec=None, path=None, window_size=(480, 480),
                  pressure_frame=None, title: str | None = None, axes: bool = False) -> np.ndarray:
    """Render one pose offscreen; returns the RGB image and writes it to ``path`` if given."""
    pl = avatar_plotter(skeleton, positions, spec, off_screen=True, window_size=window_size,
                        pressure_frame=pressure_frame, title=title, axes=axes)
    try:
        img = pl.screenshot(filename=None if path is None else str(path), return_img=True)
    finally:
        pl.close()
    return np.asarray(img)
