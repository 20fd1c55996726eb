"""The player's composed frame -- pad, colour bar, bodies, timeline, caption -- and its MP4 export.

:class:`Composer` lays one matplotlib figure of ``size`` pixels (at least
1280 x 720): the caption on top (session, time, pad frame; truth, recognized,
right/wrong, latency), the pad image and its colour bar (levels and kPa) on
the left, the avatar beside the user on the right, the timeline with the
cursor below. :meth:`Composer.frame` updates the images and texts for a pad
frame and returns the pixels; :func:`write_mp4` streams those frames to
ffmpeg (H.264, yuv420p, the binary ``imageio-ffmpeg`` ships) through
matplotlib's ``FFMpegWriter``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ValidationError
from .pad_raster import colorbar_image

__all__ = ["Composer", "write_mp4"]

_VERDICT_COLORS = {"right": (0.0, 0.5, 0.0), "wrong": (0.8, 0.0, 0.0)}


def _check_size(size) -> tuple[int, int]:
    W, H = (int(v) for v in size)
    if W < 1280 or H < 720 or W % 2 or H % 2:
        raise ValidationError(f"Player.export_mp4: size must be even and at least 1280 x 720, got {W} x {H}")
    return W, H


class Composer:
    """One figure that shows the player's view of any pad frame (see the module)."""

    def __init__(self, player, size=(1280, 720)):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.player = player
        W, H = self.size = _check_size(size)
        self.fig = Figure(figsize=(W / 100.0, H / 100.0), dpi=100)
        FigureCanvasAgg(self.fig)
        ax_pad = self.fig.add_axes([0.01, 0.30, 0.33, 0.56])
        ax_cb = self.fig.add_axes([0.345, 0.30, 0.09, 0.56])
        ax_body = self.fig.add_axes([0.44, 0.30, 0.55, 0.56])
        ax_tl = self.fig.add_axes([0.0, 0.0, 1.0, 0.28])
        for a in (ax_pad, ax_cb, ax_body, ax_tl):
            a.set_axis_off()
        i = player.frame
        self.im_pad = ax_pad.imshow(player.pad_rgb(i), interpolation="nearest")
        ax_cb.imshow(colorbar_image(player.take.pressure.spec, player.top, height=380))
        self.im_body = ax_body.imshow(player.bodies_rgb(i))
        self.im_tl = ax_tl.imshow(self._timeline(), aspect="auto")
        self.head = self.fig.text(0.01, 0.975, "", fontsize=13, va="top", ha="left", family="monospace")
        self.sub = self.fig.text(0.01, 0.925, "", fontsize=11, va="top", ha="left")

    def _timeline(self) -> np.ndarray:
        p = self.player
        p.timeline_png()  # (re)draws the raster when the setting changed
        return p._raster.rgb(p.frame)

    def update(self, i: int) -> None:
        """Show pad frame ``i`` (moves the player there)."""
        p = self.player
        v = p.set_frame(i)
        i = v.pad_frame
        self.im_pad.set_data(p.pad_rgb(i))
        self.im_body.set_data(p.bodies_rgb(i))
        self.im_tl.set_data(self._timeline())
        self.head.set_text(f"{p.take.name}   t = {v.time:6.2f} s   pad frame {i}")
        mark = {"right": "RIGHT", "wrong": "WRONG"}.get(v.verdict, "")
        self.sub.set_text(f"truth: {v.truth}     recognized: {v.recognized or '-'}  {mark}     "
                          f"latency {p.log.latency:.2f} s")
        self.sub.set_color(_VERDICT_COLORS.get(v.verdict, "black"))

    def frame(self, i: int) -> np.ndarray:
        """The composed RGB image ``(H, W, 3)`` of pad frame ``i``."""
        self.update(i)
        self.fig.canvas.draw()
        return np.asarray(self.fig.canvas.buffer_rgba())[..., :3].copy()


def write_mp4(player, path, start: int = 0, end: int | None = None, fps: float | None = None, size=(1280, 720),
              crf: int = 28) -> Path:
    """:meth:`footsee.viz.player.Player.export_mp4` (see there)."""
    import imageio_ffmpeg
    import matplotlib
    import matplotlib.animation as manim

    from .animation import frame_schedule

    _check_size(size)
    n = player.n_frames
    end = n if end is None else min(int(end), n)
    start = int(start)
    if not 0 <= start < end:
        raise ValidationError(f"Player.export_mp4: need 0 <= start < end <= {n}, got [{start}, {end})")
    fps = float(player.rate if fps is None else fps)
    ratio = player.take.ratio
    pad_idx, _ = frame_schedule(end - start, (end - start) * ratio, fps, player.rate, player.rate * ratio)
    path = Path(path)
    keep = player.frame
    player._scrub_to(start)
    comp = Composer(player, size)
    writer = manim.FFMpegWriter(fps=fps, codec="h264",
                                extra_args=["-crf", str(int(crf)), "-preset", "veryfast", "-pix_fmt", "yuv420p"])
    try:
        with matplotlib.rc_context({"animation.ffmpeg_path": imageio_ffmpeg.get_ffmpeg_exe()}):
            with writer.saving(comp.fig, str(path), 100):
                for p in pad_idx:
                    comp.update(start + int(p))
                    writer.grab_frame()
    finally:
        player._scrub_to(keep)
    return path
