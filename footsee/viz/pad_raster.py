"""Pad frames as pixels, fast: the paper's colours, labelled-foot outlines and the COP track, no matplotlib.

The player redraws the pad on every scrub step, so it draws it as a numpy
image (a few milliseconds) instead of a matplotlib figure: each sensel is a
``scale x scale`` block in the paper's colours (:func:`footsee.viz.pressure.pressure_rgba`,
the same display range as the colour bar), the feet's boundaries in their
colours (left yellow, right red), and the centre of pressure of the last
second as a fading black track, the current COP as a ring. Row 0 (the pad's
front edge) is on top, column 0 (the user's left) on the left, as everywhere.
The colour bar, which does not change with the frame, is drawn once
(:func:`colorbar_image`).
"""

from __future__ import annotations

import io

import numpy as np

from .pressure import FOOT_COLORS, pressure_rgba

__all__ = ["UNLOADED_RGB", "pad_image", "colorbar_image", "encode_png"]

#: Colour of unloaded sensels (light grey, so the pad's extent shows).
UNLOADED_RGB = (242, 242, 242)


def _outline(img: np.ndarray, mask: np.ndarray, scale: int, rgb, width: int = 2) -> None:
    """Paint the inner boundary of ``mask`` (sensel grid) on the upscaled image, ``width`` pixels wide."""
    big = np.repeat(np.repeat(np.asarray(mask, bool), scale, axis=0), scale, axis=1)
    inner = big.copy()
    for _ in range(int(width)):
        shrunk = inner.copy()
        shrunk[1:] &= inner[:-1]
        shrunk[:-1] &= inner[1:]
        shrunk[:, 1:] &= inner[:, :-1]
        shrunk[:, :-1] &= inner[:, 1:]
        shrunk[0] = shrunk[-1] = False
        shrunk[:, 0] = shrunk[:, -1] = False
        inner = shrunk
    img[big & ~inner] = rgb


def _dot(img: np.ndarray, rc, scale: int, rgb, radius: float, ring: bool = False) -> None:
    r, c = (float(v) for v in rc)
    if not (np.isfinite(r) and np.isfinite(c)):
        return
    y, x = (r + 0.5) * scale, (c + 0.5) * scale
    h, w = img.shape[:2]
    y0, y1 = max(int(y - radius - 1), 0), min(int(y + radius + 2), h)
    x0, x1 = max(int(x - radius - 1), 0), min(int(x + radius + 2), w)
    if y0 >= y1 or x0 >= x1:
        return
    yy, xx = np.mgrid[y0:y1, x0:x1]
    d = np.hypot(yy + 0.5 - y, xx + 0.5 - x)
    m = (d <= radius) & (d >= radius - 2.0) if ring else d <= radius
    img[y0:y1, x0:x1][m] = rgb


def pad_image(frame: np.ndarray, levels: int = 255, top: int | None = None, labels: np.ndarray | None = None,
              cop_track=None, scale: int = 6) -> np.ndarray:
    """An RGB uint8 image ``(rows * scale, cols * scale, 3)`` of one pad frame.

    Parameters
    ----------
    frame
        ``(rows, cols)`` pad levels.
    top
        The level drawn red (see :func:`footsee.viz.pressure.level_colors`).
    labels
        ``(rows, cols)`` foot labels (0 none, 1 left, 2 right): outlined in the feet's colours.
    cop_track
        ``(n, 2)`` COP positions (row, col) in sensel coordinates, oldest
        first (NaN where there was no contact): drawn as dots fading from grey
        to black, the last one as a ring.

    >>> img = pad_image(np.array([[0, 255], [1, 0]]), scale=2)
    >>> img.shape, img[0, 3].tolist(), img[3, 0].tolist(), img[0, 0].tolist()
    ((4, 4, 3), [127, 0, 0], [0, 127, 0], [242, 242, 242])
    """
    f = np.asarray(frame)
    rgba = pressure_rgba(f, levels, top)
    rgb = np.where(rgba[..., 3:4] > 0, rgba[..., :3], np.array(UNLOADED_RGB, np.uint8))
    img = np.repeat(np.repeat(rgb, scale, axis=0), scale, axis=1)
    if labels is not None:
        lab = np.asarray(labels)
        for k, color in FOOT_COLORS.items():
            if np.any(lab == k):
                _outline(img, lab == k, scale, tuple(int(255 * v) for v in color))
    if cop_track is not None:
        track = np.asarray(cop_track, dtype=float).reshape(-1, 2)
        n = len(track)
        for j, p in enumerate(track[:-1]):
            g = int(170 * (1.0 - (j + 1) / max(n, 1)))
            _dot(img, p, scale, (g, g, g), radius=max(scale * 0.35, 1.5))
        if n:
            _dot(img, track[-1], scale, (0, 0, 0), radius=max(scale * 0.9, 3.0), ring=True)
    return img


def colorbar_image(spec, top: int, height: int = 384, width: int = 150, dpi: int = 100) -> np.ndarray:
    """The colour bar of the pad images (levels 1..top and kPa) as an RGB image, drawn once with matplotlib."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from .pressure import add_pressure_colorbar

    fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
    cax = fig.add_axes([0.42, 0.06, 0.14, 0.88])
    ax = fig.add_axes([0.0, 0.0, 0.01, 0.01])
    ax.set_axis_off()
    add_pressure_colorbar(ax, spec=spec, top=top, fig=fig, cax=cax)
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def encode_png(img: np.ndarray, compress_level: int = 1) -> bytes:
    """PNG bytes of an RGB(A) uint8 image (Pillow, fast compression)."""
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(img)).save(buf, format="png", compress_level=compress_level)
    return buf.getvalue()
