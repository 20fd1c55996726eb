"""2D stick figures with matplotlib: the avatar without VTK.

An orthographic camera looks at the body from the front, the side or the
front-left (the pyvista avatar's viewpoint, :mod:`footsee.viz.avatar`). Bones
are coloured by side as in the paper's figures and the 3D avatar: left yellow,
right red, the midline grey. The pad is drawn as its outline on the floor,
optionally with the sensels of a pressure frame in the paper's colours
(Fig. 3), so a stick figure can stand on the pressure it makes.

World frame (``docs/viz.md``): Y up, the avatar faces +Z, +X is its left.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

__all__ = [
    "STICK_COLORS",
    "VIEWS",
    "joint_sides",
    "view_axes",
    "stick_projection",
    "stick_bounds",
    "StickArtists",
    "draw_stick",
    "update_stick",
]

#: Bone colours by side (RGB 0..1): left yellow, right red, midline grey.
STICK_COLORS = {"left": (0.95, 0.78, 0.05), "right": (0.85, 0.12, 0.10), "mid": (0.40, 0.43, 0.50)}

#: Named camera directions as (azimuth, elevation) in degrees. Azimuth turns the
#: camera from in front of the avatar (+Z) toward its left (+X); elevation lifts
#: it above the floor. ``"side"`` looks from the avatar's right so that it faces
#: right on the page; ``"oblique"`` matches the pyvista camera (front-left,
#: slightly above).
VIEWS = {"front": (0.0, 0.0), "side": (-90.0, 0.0), "oblique": (36.0, 12.0)}

# (pattern of a left name, its right counterpart) and the reverse; a joint is
# lateral only if the counterpart exists in the skeleton.
_LEFT_PATTERNS = ((r"_l$", "_r"), (r"_L$", "_R"), (r"^l(?=[a-z])", "r"), (r"Left", "Right"),
                  (r"left", "right"), (r"^L_", "R_"))
_RIGHT_PATTERNS = ((r"_r$", "_l"), (r"_R$", "_L"), (r"^r(?=[a-z])", "l"), (r"Right", "Left"),
                   (r"right", "left"), (r"^R_", "L_"))


def joint_sides(skeleton) -> tuple[str, ...]:
    """``"left"``, ``"right"`` or ``"mid"`` for every joint of a skeleton.

    A joint is lateral when its name has a left/right counterpart in the same
    skeleton (``hip_l``/``hip_r``, ``LeftUpLeg``/``RightUpLeg``,
    ``lfemur``/``rfemur``); names such as ``root`` or ``lowerback`` stay on the
    midline.

    >>> from footsee.skeleton import common_skeleton
    >>> s = joint_sides(common_skeleton())
    >>> s[0], s[5], s[9]
    ('mid', 'left', 'right')
    """
    names = set(skeleton.names)
    out = []
    for n in skeleton.names:
        side = "mid"
        for pats, which in ((_LEFT_PATTERNS, "left"), (_RIGHT_PATTERNS, "right")):
            for pat, rep in pats:
                if re.search(pat, n) and re.sub(pat, rep, n, count=1) in names:
                    side = which
                    break
            if side != "mid":
                break
        out.append(side)
    return tuple(out)


def view_axes(view="oblique") -> tuple[np.ndarray, np.ndarray]:
    """The page's (right, up) unit vectors in the world for a view.

    ``view`` is a name of :data:`VIEWS` or an ``(azimuth, elevation)`` pair in
    degrees. The camera sits at direction ``(sin az cos el, sin el, cos az cos el)``
    from the body and looks back at it.

    >>> r, u = view_axes("front")
    >>> r.round(6).tolist(), u.round(6).tolist()
    ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    """
    if isinstance(view, str):
        try:
            az, el = VIEWS[view]
        except KeyError:
            raise ValueError(f"view must be one of {sorted(VIEWS)} or (azimuth, elevation), got {view!r}") from None
    else:
        az, el = (float(v) for v in view)
    if not -89.0 <= el <= 89.0:
        raise ValueError(f"view elevation must be within +-89 degrees, got {el}")
    a, e = np.radians(az), np.radians(el)
    d = -np.array([np.sin(a) * np.cos(e), np.sin(e), np.cos(a) * np.cos(e)])  # looking direction
    right = np.cross(d, [0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, d)
    return right, up


def stick_projection(points: np.ndarray, view="oblique") -> np.ndarray:
    """Orthographic projection of world points ``(..., 3)`` to page coordinates ``(..., 2)``."""
    p = np.asarray(points, dtype=float)
    if p.shape[-1] != 3:
        raise ValueError(f"stick_projection: points must have a last dimension of 3, got shape {p.shape}")
    r, u = view_axes(view)
    return np.stack([p @ r, p @ u], axis=-1)


def _pad_corners(spec) -> np.ndarray:
    """The pad's four floor corners (front-left, front-right, back-right, back-left), world."""
    hw, hd = spec.width / 2.0, spec.depth / 2.0
    return np.array([[spec.x0 + hw, 0.0, spec.z0 + hd], [spec.x0 - hw, 0.0, spec.z0 + hd],
                     [spec.x0 - hw, 0.0, spec.z0 - hd], [spec.x0 + hw, 0.0, spec.z0 - hd]])


def stick_bounds(positions: np.ndarray, view="oblique", spec=None, margin: float = 0.08):
    """Page limits ``(umin, umax, vmin, vmax)`` holding every pose in ``positions``
    (``(J, 3)`` or ``(T, J, 3)``), the pad (if ``spec``) and the floor, plus a margin (m)."""
    pts = np.asarray(positions, dtype=float).reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    extra = [_pad_corners(spec)] if spec is not None else []
    floor = pts.copy()
    floor[:, 1] = 0.0  # the floor under the body
    uv = stick_projection(np.concatenate([pts, floor] + extra), view)
    lo, hi = uv.min(axis=0) - margin, uv.max(axis=0) + margin
    return float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1])


@dataclass(frozen=True)
class StickArtists:
    """The matplotlib artists of one stick figure, for :func:`update_stick`.

    ``bones`` is one ``LineCollection`` with a segment per bone in the order of
    ``bone_joints`` (parent, child) pairs; ``sides`` the side of each bone (of its
    child joint); ``joints`` the joint dots; ``floor`` the floor line and pad
    outline; ``pressure`` the floor pressure dots (``None`` when not drawn).
    """

    bones: object
    joints: object
    floor: tuple
    bone_joints: tuple[tuple[int, int], ...]
    sides: tuple[str, ...]
    view: object
    pressure: object = None
    spec: object = None
    levels: int = 255


def _bones(skeleton):
    return tuple((p, j) for j, p in enumerate(skeleton.parents) if p >= 0)


def _floor_pressure_points(frame, spec, levels):
    """World points and RGB colours of a frame's loaded sensels."""
    from .pressure import level_colors

    f = np.asarray(frame)
    r, c = np.nonzero(f)
    x, z = spec.cell_to_world(r, c)
    pts = np.stack([x, np.zeros_like(x), z], axis=-1)
    rgb = level_colors(levels)[np.clip(f[r, c].astype(int), 0, levels)] / 255.0
    return pts, rgb


def draw_stick(ax, skeleton, positions: np.ndarray, view="oblique", color_by_side: bool = True, spec=None,
               pressure_frame=None, bounds=None, linewidth: float = 2.5, joint_size: float = 3.0,
               floor: bool = True, levels: int = 255) -> StickArtists:
    """Draw one pose as a stick figure on a matplotlib axis.

    Parameters
    ----------
    ax
        A matplotlib 2D axis.
    skeleton
        The :class:`~footsee.skeleton.Skeleton` whose joints ``positions`` holds.
    positions
        ``(J, 3)`` world joint positions (metres).
    view
        ``"front"``, ``"side"``, ``"oblique"`` (front-left, the default) or an
        ``(azimuth, elevation)`` pair in degrees; see :data:`VIEWS`.
    color_by_side
        Left bones yellow, right bones red, the midline grey
        (:data:`STICK_COLORS`); otherwise all grey.
    spec
        A :class:`~footsee.pressure.PadSpec`: draws the pad's outline on the floor.
    pressure_frame
        A ``(rows, cols)`` pad frame drawn on the floor in the paper's colours
        (needs ``spec``).
    bounds
        Page limits ``(umin, umax, vmin, vmax)``; default :func:`stick_bounds`
        of this pose (pass common bounds to keep several frames aligned).
    floor
        Draw a floor line across the axis.

    Returns
    -------
    StickArtists
    """
    from matplotlib.collections import LineCollection

    pos = np.asarray(positions, dtype=float)
    J = skeleton.n_joints
    if pos.shape != (J, 3):
        raise ValueError(f"draw_stick: positions must have shape ({J}, 3) for skeleton "
                         f"{skeleton.name or ''!r}, got {pos.shape}")
    if pressure_frame is not None and spec is None:
        raise ValueError("draw_stick: a pressure_frame needs the pad's spec to place it on the floor")
    bones = _bones(skeleton)
    sides_j = joint_sides(skeleton)
    sides = tuple(sides_j[j] for _, j in bones)
    colors = [STICK_COLORS[s] if color_by_side else STICK_COLORS["mid"] for s in sides]
    uv = stick_projection(pos, view)
    if bounds is None:
        bounds = stick_bounds(pos, view, spec)
    floor_artists = []
    if floor:
        # The world origin projects to (0, 0): in a level view the floor is the line v = 0.
        (fl,) = ax.plot([bounds[0], bounds[1]], [0.0, 0.0], color=(0.75, 0.75, 0.75), linewidth=0.8, zorder=0)
        floor_artists.append(fl)
    if spec is not None:
        from matplotlib.patches import Polygon

        corners = stick_projection(_pad_corners(spec), view)
        pad = Polygon(corners, closed=True, facecolor=(0.93, 0.94, 0.96), edgecolor=(0.45, 0.45, 0.5),
                      linewidth=0.8, zorder=1)
        ax.add_patch(pad)
        floor_artists.append(pad)
    sc = None
    if pressure_frame is not None:
        pts, rgb = _floor_pressure_points(pressure_frame, spec, levels)
        puv = stick_projection(pts, view)
        sc = ax.scatter(puv[:, 0], puv[:, 1], s=1.5, marker="s", linewidths=0, zorder=2)
        sc.set_facecolors(rgb)
    segs = [uv[[p, j]] for p, j in bones]
    lc = LineCollection(segs, colors=colors, linewidths=linewidth, capstyle="round", zorder=3)
    ax.add_collection(lc)
    (dots,) = ax.plot(uv[:, 0], uv[:, 1], linestyle="none", marker="o", markersize=joint_size,
                      color=(0.15, 0.15, 0.2), zorder=4)
    ax.set_xlim(bounds[0], bounds[1])
    ax.set_ylim(bounds[2], bounds[3])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    return StickArtists(lc, dots, tuple(floor_artists), bones, sides, view, sc, spec, levels)


def update_stick(artists: StickArtists, positions: np.ndarray, pressure_frame=None) -> None:
    """Move a drawn stick figure to a new pose ``(J, 3)`` (for animations).

    ``pressure_frame`` replaces the floor pressure (only if the figure was drawn with one).
    """
    uv = stick_projection(np.asarray(positions, dtype=float), artists.view)
    artists.bones.set_segments([uv[[p, j]] for p, j in artists.bone_joints])
    artists.joints.set_data(uv[:, 0], uv[:, 1])
    if pressure_frame is not None:
        if artists.pressure is None:
            raise ValueError("update_stick: the figure was drawn without floor pressure")
        pts, rgb = _floor_pressure_points(pressure_frame, artists.spec, artists.levels)
        artists.pressure.set_offsets(stick_projection(pts, artists.view))
        artists.pressure.set_facecolors(rgb)
