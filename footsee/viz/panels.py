"""Composite figures: the paper's Fig. 6 panel and the explorer's pressure-beside-pose view.

Fig. 6 of the paper shows, at one moment of a live session, (a) the input
pressure, (b) the best-matching database pressure, (c) the avatar driven by the
system and (d) the user, whose video is delayed by the system's latency
(12 pad frames, 1 s, §6) so that (c) and (d) show the same moment. Here the two
bodies are stick figures seen from the front-left (:mod:`footsee.viz.stick`),
which need no VTK; ``renderer="pyvista"`` uses the 3D avatar
(:mod:`footsee.viz.avatar`) instead and ``"auto"`` falls back to stick figures
when VTK cannot render.
"""

from __future__ import annotations

import warnings

import numpy as np

from .pressure import display_range, draw_feet, draw_pressure
from .stick import draw_stick

__all__ = ["RENDERERS", "draw_pose", "fig6_panel", "pressure_beside_pose"]

RENDERERS = ("stick", "pyvista", "auto")


def _check_frame(frame, spec, what: str) -> np.ndarray:
    f = np.asarray(frame)
    if f.shape != spec.shape:
        raise ValueError(f"{what} must have the pad's shape {spec.shape}, got {f.shape}")
    return f


def draw_pose(ax, skeleton, positions, spec=None, view="oblique", renderer: str = "stick", pressure_frame=None,
              window_size=(360, 360), title: str | None = None) -> str:
    """Draw one pose on an axis as a stick figure or a pyvista image; returns the renderer used.

    ``renderer="auto"`` tries pyvista and falls back to the stick figure (with a
    warning) when the import or the offscreen render fails; ``"pyvista"`` lets
    the failure raise.
    """
    if renderer not in RENDERERS:
        raise ValueError(f"renderer must be one of {RENDERERS}, got {renderer!r}")
    used = "stick"
    if renderer in ("pyvista", "auto"):
        try:
            from .avatar import render_avatar

            img = render_avatar(skeleton, np.asarray(positions, dtype=float), spec=spec, window_size=window_size,
                                pressure_frame=pressure_frame)
            ax.imshow(img)
            ax.set_xticks([])
            ax.set_yticks([])
            used = "pyvista"
        except Exception as exc:  # VTK or EGL missing, no GL context...
            if renderer == "pyvista":
                raise
            warnings.warn(f"pyvista could not render ({exc}); drawing a stick figure instead", RuntimeWarning,
                          stacklevel=2)
    if used == "stick":
        draw_stick(ax, skeleton, positions, view=view, spec=spec, pressure_frame=pressure_frame)
    if title:
        ax.set_title(title, fontsize=9)
    return used


def fig6_panel(input_frame, matched_frame, avatar_skeleton, avatar_positions, user_skeleton, user_positions, spec,
               labels=None, matched_labels=None, title: str | None = "FootSee at one moment (Fig. 6)",
               view="oblique", renderer: str = "stick", floor_pressure: bool = True, figsize=(11.0, 3.0),
               dpi: int = 100, titles=None, top: int | None = None, colorbar: bool = True):
    """The paper's Fig. 6: input pressure, matched database pressure, avatar, delayed user.

    Parameters
    ----------
    input_frame, matched_frame
        ``(rows, cols)`` pad frames: what the user makes now and the
        best-matching database frame.
    avatar_skeleton, avatar_positions
        The avatar's skeleton and ``(J, 3)`` world joint positions (the
        system's output for this moment).
    user_skeleton, user_positions
        The user's ground-truth pose at the same moment, i.e. delayed by the
        latency like the paper's video.
    spec
        The :class:`~footsee.pressure.PadSpec` of both frames.
    labels, matched_labels
        Optional ``(rows, cols)`` foot label images (0 none, 1 left, 2 right) of
        the two frames, drawn as yellow/red borders (Fig. 3c).
    view, renderer
        See :func:`draw_pose`.
    floor_pressure
        Show the matched frame under the avatar and the input frame under the user.
    titles
        Four panel titles replacing the defaults.
    top, colorbar
        The level drawn red in both pressure images (default
        :func:`~footsee.viz.pressure.display_range` of the two) and whether
        the matched image gets a colour bar in levels and kPa.

    Returns
    -------
    matplotlib.figure.Figure
        With four axes in the order above.
    """
    import matplotlib.pyplot as plt

    fin = _check_frame(input_frame, spec, "fig6_panel: input_frame")
    fmat = _check_frame(matched_frame, spec, "fig6_panel: matched_frame")
    heads = tuple(titles) if titles is not None else (
        "(a) input pressure", "(b) best-matching database pressure", "(c) avatar", "(d) user, delayed by latency")
    if len(heads) != 4:
        raise ValueError(f"fig6_panel: titles must hold 4 strings, got {len(heads)}")
    fig, axes = plt.subplots(1, 4, figsize=figsize, dpi=dpi, gridspec_kw={"width_ratios": [1.25, 1.25, 1.0, 1.0]})
    top = display_range(np.stack([fin, fmat]), spec.levels) if top is None else int(top)
    for ax, frame, lab, head in ((axes[0], fin, labels, heads[0]), (axes[1], fmat, matched_labels, heads[1])):
        draw_pressure(ax, frame, spec=spec, title=head, top=top, colorbar=colorbar and ax is axes[1])
        if lab is not None:
            draw_feet(ax, _check_frame(lab, spec, "fig6_panel: labels"))
        _pad_border(ax, spec)
    draw_pose(axes[2], avatar_skeleton, avatar_positions, spec, view, renderer,
              fmat if floor_pressure else None, title=heads[2])
    draw_pose(axes[3], user_skeleton, user_positions, spec, view, renderer,
              fin if floor_pressure else None, title=heads[3])
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def _pad_border(ax, spec) -> None:
    from matplotlib.patches import Rectangle

    ax.add_patch(Rectangle((-0.5, -0.5), spec.cols, spec.rows, fill=False, edgecolor=(0.6, 0.6, 0.6),
                           linewidth=0.6))


def pressure_beside_pose(frame, skeleton, positions, spec, labels=None, cop=None, foot_cops=None,
                         ankle_pressure=None, ankle_avatar=None, view="oblique", renderer: str = "stick",
                         floor_pressure: bool = True, title: str | None = None, figsize=(7.0, 3.0), dpi: int = 100,
                         fig=None, top: int | str | None = "auto", colorbar: bool = True):
    """The explorer's view: a pad frame on the left, the pose at that moment on the right.

    ``labels``, ``cop``, ``foot_cops``, ``ankle_pressure``, ``ankle_avatar`` are
    drawn over the pressure image as in :func:`footsee.viz.pressure.draw_feet`
    (sensel coordinates, (row, col)). ``fig`` reuses a figure (cleared), as an
    interactive explorer does on every slider move. ``top``: the level drawn
    red (``"auto"``: :func:`~footsee.viz.pressure.display_range` of the frame);
    ``colorbar``: a colour bar in levels and kPa.

    Returns
    -------
    matplotlib.figure.Figure
        With two axes: pressure, pose.
    """
    import matplotlib.pyplot as plt

    f = _check_frame(frame, spec, "pressure_beside_pose: frame")
    if fig is None:
        fig = plt.figure(figsize=figsize, dpi=dpi)
    else:
        fig.clear()
    ax_p, ax_s = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.25, 1.0]})
    draw_pressure(ax_p, f, spec=spec, title="pressure", top=top, colorbar=colorbar)
    _pad_border(ax_p, spec)
    if labels is not None or cop is not None or foot_cops is not None or ankle_pressure is not None \
            or ankle_avatar is not None:
        lab = np.zeros(spec.shape, np.int8) if labels is None else _check_frame(labels, spec,
                                                                                "pressure_beside_pose: labels")
        draw_feet(ax_p, lab, cop=cop, foot_cops=foot_cops, ankle_pressure=ankle_pressure, ankle_avatar=ankle_avatar)
    draw_pose(ax_s, skeleton, positions, spec, view, renderer, f if floor_pressure else None, title="pose")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig
