"""Pressure images in the paper's colours with a colour bar, labelled feet, COP and ankle marks (Fig. 3).

Colours (paper, Fig. 3): level 0 is not drawn; level 1 is RGB (0, 127, 0),
the top of the range (127, 0, 0), linear in between. The paper's range is the
pad's full scale (levels 1..255); a frame whose loaded sensels use only a few
levels would then be all green, so :func:`display_range` picks a top level
that shows the distribution (a high quantile of the loaded sensels) and every
level above it is drawn in the top colour (the colour bar's ``extend="max"``
arrow says so). :func:`add_pressure_colorbar` labels the bar in pad levels
and, with the pad's linear calibration (:class:`footsee.pressure.PadSpec`:
``saturation_kpa`` at the top level, a level's mid pressure by
``PadSpec.to_kpa``), in kPa on its other side.

Feet: left bordered yellow, right red. COP dots: overall black, per foot in
the foot's colour. Ankles: from pressure cyan, from the avatar blue.

The image is drawn in sensel coordinates with row 0 on top, so the pad is
seen from above with the user facing up (row 0 is the front edge, column 0 the
user's left: ``docs/viz.md``).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "LOW_RGB",
    "HIGH_RGB",
    "level_colors",
    "pressure_rgba",
    "pressure_cmap",
    "display_range",
    "add_pressure_colorbar",
    "draw_pressure",
    "draw_feet",
    "FOOT_COLORS",
    "outline_segments",
]

LOW_RGB = (0, 127, 0)
HIGH_RGB = (127, 0, 0)
FOOT_COLORS = {1: (1.0, 1.0, 0.0), 2: (1.0, 0.0, 0.0)}  # left yellow, right red
ANKLE_PRESSURE_COLOR = (0.0, 1.0, 1.0)  # cyan
ANKLE_AVATAR_COLOR = (0.0, 0.0, 1.0)  # blue


def level_colors(levels: int = 255, top: int | None = None) -> np.ndarray:
    """RGB (0..255, uint8) of every level 0..levels; row 0 (no contact) is unused.

    The palette runs linearly from green at level 1 to red at level ``top``
    (default ``levels``, the paper's full scale); levels above ``top`` are red.

    >>> c = level_colors()
    >>> c[1].tolist(), c[255].tolist()
    ([0, 127, 0], [127, 0, 0])
    >>> level_colors(255, top=3)[[2, 3, 200]].tolist()
    [[64, 64, 0], [127, 0, 0], [127, 0, 0]]
    """
    top = int(levels if top is None else top)
    if not 1 <= top <= levels:
        raise ValueError(f"level_colors: top must be in 1..{levels}, got {top}")
    v = np.arange(levels + 1, dtype=float)
    t = np.clip((v - 1) / max(top - 1, 1), 0.0, 1.0)
    rgb = (1 - t)[:, None] * np.array(LOW_RGB, float) + t[:, None] * np.array(HIGH_RGB, float)
    out = np.rint(rgb).astype(np.uint8)
    out[0] = 0
    return out


def pressure_rgba(frame: np.ndarray, levels: int = 255, top: int | None = None) -> np.ndarray:
    """An RGBA uint8 image ``(rows, cols, 4)`` of one pad frame; level 0 fully transparent.

    ``top``: the level drawn red (see :func:`level_colors`).
    """
    f = np.asarray(frame)
    if f.ndim != 2:
        raise ValueError(f"pressure_rgba: expected one frame (rows, cols), got shape {f.shape}")
    idx = np.clip(f.astype(int), 0, levels)
    rgba = np.zeros(f.shape + (4,), dtype=np.uint8)
    rgba[..., :3] = level_colors(levels, top)[idx]
    rgba[..., 3] = np.where(idx > 0, 255, 0)
    return rgba


def pressure_cmap(levels: int = 255, top: int | None = None):
    """A matplotlib colormap for levels 1..top (use with ``vmin=1, vmax=top`` and 0 masked)."""
    from matplotlib.colors import ListedColormap

    top = int(levels if top is None else top)
    cols = level_colors(levels, top)[1:top + 1] / 255.0
    return ListedColormap(cols, name="footsee-pressure").with_extremes(bad=(0, 0, 0, 0), under=(0, 0, 0, 0),
                                                                        over=tuple(np.array(HIGH_RGB) / 255.0))


def display_range(frames, levels: int = 255, quantile: float = 0.995, floor: int = 8) -> int:
    """The level to draw red so that the colours show the loaded sensels' distribution.

    The ``quantile`` of the loaded (non-zero) sensels of ``frames`` (one frame
    or a stack), rounded up, and at least ``floor`` (so a barely loaded pad
    is not stretched over two levels); ``levels`` when nothing is loaded.

    >>> display_range(np.array([[0, 5, 10], [20, 0, 40]]), quantile=1.0)
    40
    >>> display_range(np.zeros((2, 3)))
    255
    """
    f = np.asarray(frames)
    loaded = f[f > 0]
    if loaded.size == 0:
        return int(levels)
    q = float(np.quantile(loaded.astype(float), float(quantile)))
    return int(np.clip(np.ceil(q), min(int(floor), levels), levels))


def add_pressure_colorbar(ax, levels: int = 255, top: int | None = None, spec=None, fig=None,
                          label: str = "pad level", **kwargs):
    """A colour bar beside ``ax`` in pad levels 1..top and, given the pad's ``spec``, in kPa.

    The kPa axis (on the bar's other side) follows the pad's linear
    calibration, level ``v`` at ``(v - 0.5) * saturation_kpa / levels`` kPa
    (``PadSpec.to_kpa``). When ``top < levels`` the bar ends in an arrow: the
    levels above ``top`` are drawn in the top colour. Returns the colour bar;
    its kPa axis, if any, is ``colorbar.kpa_axis``.
    """
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    levels = int(spec.levels if spec is not None else levels)
    top = int(levels if top is None else top)
    fig = ax.figure if fig is None else fig
    sm = ScalarMappable(norm=Normalize(vmin=1, vmax=top), cmap=pressure_cmap(levels, top))
    extend = "max" if top < levels else "neither"
    if kwargs.get("cax") is not None:
        cb = fig.colorbar(sm, extend=extend, **kwargs)
    else:
        kwargs.setdefault("fraction", 0.046)
        kwargs.setdefault("pad", 0.04)
        cb = fig.colorbar(sm, ax=ax, extend=extend, **kwargs)
    cb.set_label(label, fontsize=7)
    cb.ax.tick_params(labelsize=6)
    cb.kpa_axis = None
    if spec is not None:
        kpl = float(spec.kpa_per_level)
        sec = cb.ax.secondary_yaxis("left", functions=(lambda v: (v - 0.5) * kpl, lambda p: p / kpl + 0.5))
        sec.set_ylabel("kPa", fontsize=7)
        sec.tick_params(labelsize=6)
        cb.kpa_axis = sec
    return cb


def draw_pressure(ax, frame: np.ndarray, levels: int = 255, background="white", grid=False, title=None,
                  top: int | None = None, colorbar: bool = False, spec=None):
    """Draw one pad frame on a matplotlib axis (row 0 on top); returns the image artist.

    ``top``: the level drawn red (default the full scale; ``"auto"``:
    :func:`display_range` of this frame). ``colorbar``: add
    :func:`add_pressure_colorbar` (in kPa too when ``spec`` is given); the
    bar is then ``image.colorbar_``. ``spec`` also sets ``levels``.
    """
    if spec is not None:
        levels = int(spec.levels)
    rows, cols = np.asarray(frame).shape
    if isinstance(top, str):
        if top != "auto":
            raise ValueError(f"draw_pressure: top must be a level or 'auto', got {top!r}")
        top = display_range(frame, levels)
    ax.set_facecolor(background)
    im = ax.imshow(pressure_rgba(frame, levels, top), interpolation="nearest", origin="upper",
                   extent=(-0.5, cols - 0.5, rows - 0.5, -0.5))
    im.pressure_top = int(levels if top is None else top)
    ax.set_xlim(-0.5, cols - 0.5)
    ax.set_ylim(rows - 0.5, -0.5)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if grid:
        ax.set_xticks(np.arange(-0.5, cols, 1), minor=True)
        ax.set_yticks(np.arange(-0.5, rows, 1), minor=True)
        ax.grid(which="minor", color=(0.9, 0.9, 0.9), linewidth=0.3)
    if title:
        ax.set_title(title, fontsize=9)
    im.colorbar_ = add_pressure_colorbar(ax, levels, top, spec) if colorbar else None
    return im


def outline_segments(mask: np.ndarray):
    """Line segments (in sensel coordinates) along the boundary of a boolean mask."""
    m = np.pad(mask.astype(bool), 1)
    segs = []
    # vertical edges: between (r, c-1) and (r, c)
    dv = m[1:-1, 1:] != m[1:-1, :-1]
    for r, c in np.argwhere(dv):
        x = c - 0.5
        segs.append(((x, r - 0.5), (x, r + 0.5)))
    dh = m[1:, 1:-1] != m[:-1, 1:-1]
    for r, c in np.argwhere(dh):
        y = r - 0.5
        segs.append(((c - 0.5, y), (c + 0.5, y)))
    return segs


def draw_feet(ax, labels: np.ndarray, cop=None, foot_cops=None, ankle_pressure=None, ankle_avatar=None,
              linewidth=1.5, markersize=5):
    """Overlay labelled feet on a pressure image (Fig. 3c).

    Parameters
    ----------
    labels
        ``(rows, cols)`` int image: 0 none, 1 left foot, 2 right foot.
    cop
        Overall COP as (row, col) in sensel coordinates, drawn black.
    foot_cops
        Per-foot COPs ``[(row, col) | None, (row, col) | None]`` (left, right).
    ankle_pressure, ankle_avatar
        Per-foot ankle estimates from pressure (cyan) and from the avatar (blue),
        each ``[(row, col) | None, (row, col) | None]``.
    """
    from matplotlib.collections import LineCollection

    for lab, color in FOOT_COLORS.items():
        segs = outline_segments(np.asarray(labels) == lab)
        if segs:
            ax.add_collection(LineCollection(segs, colors=[color], linewidths=linewidth))

    def dot(p, color, marker="o"):
        if p is None:
            return
        p = np.asarray(p, dtype=float)
        if p.shape == (2,) and np.all(np.isfinite(p)):
            ax.plot([p[1]], [p[0]], marker=marker, color=color, markersize=markersize,
                    markeredgecolor="k" if color != (0, 0, 0) else "w", linestyle="none")

    dot(cop, (0, 0, 0))
    for i, lab in enumerate((1, 2)):
        if foot_cops is not None:
            dot(foot_cops[i], FOOT_COLORS[lab])
        if ankle_pressure is not None:
            dot(ankle_pressure[i], ANKLE_PRESSURE_COLOR, "s")
        if ankle_avatar is not None:
            dot(ankle_avatar[i], ANKLE_AVATAR_COLOR, "D")
