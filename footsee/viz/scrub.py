"""What the explorer, the labelling tool and the player share: one take looked at pad frame by pad frame.

* :func:`truth_at`, :func:`recognized_at` -- the labelled class and the decision in force at a pad frame;
* :class:`RasterTimeline` -- a drawn timeline kept as pixels, so that moving the cursor costs a PNG
  encode, not a redraw;
* :func:`draw_take_view` -- the pressure of pad frame ``i`` with the labelled feet beside the pose at
  motion frame ``5 i`` (§4.1's 5:1 clock);
* :class:`TakeScrubber` -- the scrub position over a take, clipped to it, with the take's joint
  positions computed once.

Figures are drawn on plain :class:`matplotlib.figure.Figure` objects (no pyplot
registry, so nothing pops up twice under ``%matplotlib inline``).
"""

from __future__ import annotations

import io

import numpy as np

from ..database import Database, Take
from ..errors import ValidationError
from ..features import FeatureSet
from ..labels import QUIET
from ..reporting.recognition import recognized_at
from .panels import pressure_beside_pose

__all__ = ["truth_at", "recognized_at", "new_figure", "png_bytes", "RasterTimeline", "draw_take_view", "one_take",
           "TakeScrubber"]


def truth_at(segments, frame: int) -> str:
    """The ground-truth label at pad frame ``frame``: an action covering it, else quiet standing."""
    label = QUIET
    for s in segments:
        if s.pad_start <= frame < s.pad_end:
            if not s.is_quiet:
                return s.label
            label = QUIET
    return label


def new_figure(figsize, dpi: int = 100):
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, dpi=dpi)


def png_bytes(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=fig.dpi)
    return buf.getvalue()


class RasterTimeline:
    """A drawn timeline kept as pixels, so that moving the cursor costs a PNG encode, not a redraw.

    ``ax``'s data x axis is time in seconds; the cursor is painted as a
    vertical line over the axis area at ``frame / rate``.
    """

    CURSOR_RGB = (25, 150, 25)

    def __init__(self, fig, ax, rate: float):
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        canvas = FigureCanvasAgg(fig)
        canvas.draw()
        self.rgba = np.asarray(canvas.buffer_rgba()).copy()
        h = self.rgba.shape[0]
        bb = ax.get_window_extent()
        self.rows = (int(np.clip(h - bb.y1, 0, h)), int(np.clip(h - bb.y0, 0, h)))
        self.cols = (int(np.floor(bb.x0)), int(np.ceil(bb.x1)))
        self.ax, self.rate = ax, float(rate)

    def cursor_column(self, frame: int) -> int:
        x = self.ax.transData.transform((frame / self.rate, 1.0))[0]
        return int(np.clip(round(x), self.cols[0], self.cols[1] - 1))

    def rgb(self, frame: int) -> np.ndarray:
        """The timeline's pixels (RGB) with the cursor at ``frame``."""
        img = self.rgba[..., :3].copy()
        c = self.cursor_column(frame)
        img[self.rows[0]:self.rows[1], max(c - 1, 0):c + 1] = self.CURSOR_RGB
        return img

    def png(self, frame: int) -> bytes:
        from .pad_raster import encode_png

        return encode_png(self.rgb(frame))


def _cell(spec, xz) -> np.ndarray:
    """World (x, z) -> (row, col) sensel coordinates; NaN stays NaN."""
    xz = np.asarray(xz, dtype=float)
    r, c = spec.world_to_cell(xz[..., 0], xz[..., 1])
    return np.stack([r, c], axis=-1)


def draw_take_view(fig, take: Take, fs: FeatureSet, positions: np.ndarray, i: int, title: str,
                    renderer: str, view) -> object:
    """Pressure of pad frame ``i`` with the labelled feet, COPs and ankles beside the pose at 5i."""
    spec = take.pressure.spec
    fc = _cell(spec, fs.foot_cop[i])
    return pressure_beside_pose(take.pressure.frames[i], take.motion.skeleton, positions[i * take.ratio], spec,
                                labels=fs.labels[i], cop=_cell(spec, fs.cop[i]), foot_cops=[fc[0], fc[1]],
                                ankle_pressure=[fs.ankle_cell[i, 0], fs.ankle_cell[i, 1]], view=view,
                                renderer=renderer, title=title, fig=fig)


def one_take(take) -> Take:
    if isinstance(take, Database):
        if len(take.takes) != 1:
            raise ValidationError(f"expected a one-take session, database {take.name!r} has {len(take.takes)} takes")
        return take.takes[0]
    if not isinstance(take, Take):
        raise ValidationError(f"expected a Take or a one-take Database, got {type(take).__name__}")
    return take


class TakeScrubber:
    """What :class:`Explorer` and :class:`Labeller` share: one take, looked at pad frame by pad frame.

    A subclass sets ``self.take`` (a :class:`~footsee.database.Take`) and
    ``self.frame`` (the scrub position, a pad frame).
    """

    take: Take
    frame: int = 0
    _positions: np.ndarray | None = None

    @property
    def n_frames(self) -> int:
        """Pad frames of the take."""
        return len(self.take.pressure)

    @property
    def rate(self) -> float:
        """The pad rate (Hz)."""
        return float(self.take.pressure.spec.rate)

    def _scrub_to(self, i: int) -> int:
        """Set the scrub position to pad frame ``i``, clipped to the take; returns it."""
        self.frame = int(np.clip(int(i), 0, self.n_frames - 1))
        return self.frame

    def _take_positions(self) -> np.ndarray:
        """The take's joint positions ``(T, J, 3)``, computed on first use."""
        if self._positions is None:
            self._positions = self.take.motion.positions()
        return self._positions

    def _finish_timeline(self, fig, ax, cursor: bool):
        """The scrub cursor (if ``cursor``) and the margins shared by both timelines; returns ``fig``."""
        if cursor:
            ax.axvline(self.frame / self.rate, color=(0.1, 0.6, 0.1), linewidth=1.2, gid="cursor")
        fig.subplots_adjust(left=0.07, right=0.99, bottom=0.3, top=0.9)  # the legend sits below the axis
        return fig
