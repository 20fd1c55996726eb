"""The live view: the pressure image and the avatar updating as a session runs, with the recognition and activity.

:class:`LiveView` is one matplotlib figure built from :mod:`footsee.viz`
functions -- the pad frame in the paper's colours with a colour bar
(:func:`~footsee.viz.pressure.draw_pressure`,
:func:`~footsee.viz.pressure.pressure_cmap`), the avatar as a stick figure
over the pad (:func:`~footsee.viz.stick.draw_stick`,
:func:`~footsee.viz.stick.update_stick`), the label the avatar shows and the
activity score of the last seconds against the threshold -- updated from
:class:`~footsee.live.sinks.Snapshot` s. The pad frame shown is the one the
avatar's frame shows (the avatar runs ``(k + 2) / R`` behind the pad).

:func:`show_window` runs it in a window (``footsee live --view``) in the
calling thread while the loop runs in another; the notebook (12_live)
redraws it into its output instead. Headless, with the Agg backend,
:meth:`LiveView.png` renders the current view.
"""

from __future__ import annotations

import io
import threading
import time
from collections import deque

import numpy as np

from ..skeleton import fk_arrays
from ..viz.pressure import draw_pressure, pressure_cmap, pressure_rgba
from ..viz.stick import draw_stick, stick_bounds, update_stick
from .sinks import Snapshot, StreamInfo

__all__ = ["LiveView", "show_window"]


class LiveView:
    """A figure of pressure, avatar, label and activity for one live session (``info``: the stream's).

    ``history``: seconds of activity drawn. :meth:`update` moves the
    artists to a snapshot; it returns False when the snapshot is the one shown.
    """

    def __init__(self, info: StreamInfo, figsize=(9.5, 4.2), view="oblique", history: float = 8.0, fig=None) -> None:
        import matplotlib.pyplot as plt
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize

        self.info = info
        spec, sk = info.spec, info.skeleton
        self.fig = fig if fig is not None else plt.figure(figsize=figsize)
        gs = self.fig.add_gridspec(2, 2, width_ratios=(1.0, 1.1), height_ratios=(4, 1.3), hspace=0.35, wspace=0.12)
        self.ax_pad = self.fig.add_subplot(gs[0, 0])
        self.ax_body = self.fig.add_subplot(gs[:, 1])
        self.ax_act = self.fig.add_subplot(gs[1, 0])
        self._blank = np.zeros(spec.shape, dtype=np.uint8)
        self._image = draw_pressure(self.ax_pad, self._blank, spec.levels, title="pad")
        sm = ScalarMappable(norm=Normalize(vmin=1, vmax=spec.levels), cmap=pressure_cmap(spec.levels))
        cb = self.fig.colorbar(sm, ax=self.ax_pad, fraction=0.046, pad=0.03)
        cb.set_label("pad level", fontsize=7)
        cb.ax.tick_params(labelsize=6)
        rest = fk_arrays(sk, np.tile([0.0, 0.0, 0.0, 1.0], (sk.n_joints, 1)), np.array([spec.x0, 1.0, spec.z0]))
        rest = rest - np.array([0.0, rest[:, 1].min(), 0.0])
        self._bounds = stick_bounds(rest, view, spec, margin=0.35)
        self._stick = draw_stick(self.ax_body, sk, rest, view=view, spec=spec, bounds=self._bounds)
        self._title = self.ax_body.set_title("waiting for frames", fontsize=9)
        self._hist: deque = deque(maxlen=max(2, int(history * info.pad_rate)))
        (self._act_line,) = self.ax_act.plot([], [], color=(0.2, 0.35, 0.7), linewidth=1.2)
        self.ax_act.axhline(info.threshold, color=(0.8, 0.2, 0.2), linewidth=0.8, linestyle="--")
        self.ax_act.set_xlim(-history, 0.0)
        self.ax_act.set_yscale("log")  # actions score 10-100 x the threshold, quiet standing below it
        self.ax_act.set_ylim(info.threshold / 10.0, 10.0 * info.threshold)
        self.ax_act.set_xlabel("s (avatar time)", fontsize=7)
        self.ax_act.set_ylabel("activity (log)", fontsize=7)
        self.ax_act.tick_params(labelsize=6)
        self._shown: tuple | None = None

    def update(self, snap: Snapshot | None) -> bool:
        """Show ``snap``; False when there is nothing new."""
        if snap is None or self._shown == (snap.n, snap.frame.index):
            return False
        self._shown = (snap.n, snap.frame.index)
        f, spec = snap.frame, self.info.spec
        frame = self._blank if snap.pressure is None or not np.all(np.isfinite(snap.pressure)) else snap.pressure
        self._image.set_data(pressure_rgba(np.asarray(frame, dtype=np.uint8), spec.levels))
        pos = fk_arrays(self.info.skeleton, f.quats, f.root)
        update_stick(self._stick, pos)
        t = f.pad_frame / self.info.pad_rate
        for slot, act in snap.history:  # every pad frame since the last view, not just the one shown
            if not self._hist or self._hist[-1][0] < slot / self.info.pad_rate:
                self._hist.append((slot / self.info.pad_rate, act))
        if snap.activity is not None and (not self._hist or self._hist[-1][0] < t):
            self._hist.append((t, snap.activity))
        if self._hist:
            h = np.array(self._hist)
            floor = self.info.threshold / 10.0
            self._act_line.set_data(h[:, 0] - t, np.maximum(h[:, 1], floor))
            self.ax_act.set_ylim(floor, max(10.0 * self.info.threshold, float(h[:, 1].max()) * 1.5))
        act = "" if snap.activity is None else f", activity {snap.activity:.1f} (threshold {snap.threshold:.1f})"
        self.ax_pad.set_title(f"pad frame {f.pad_frame}" + (" (missing)" if snap.pressure is None else ""), fontsize=8)
        self._title.set_text(f"{f.label}  [{f.mode}: {f.source}]  t = {t:.2f} s{act}")
        return True

    def png(self) -> bytes:
        """The current view as PNG bytes."""
        buf = io.BytesIO()
        self.fig.savefig(buf, format="png", dpi=80)
        return buf.getvalue()

    def close(self) -> None:
        import matplotlib.pyplot as plt

        plt.close(self.fig)


def show_window(sink, stop: threading.Event, done: threading.Event | None = None, fps: float = 20.0,
                max_frames: int | None = None) -> int:
    """Show ``sink``'s snapshots in a matplotlib window until it is closed, ``stop`` or ``done`` is set.

    Runs in the calling thread (GUI toolkits want the main thread); closing
    the window sets ``stop``. Under the Agg backend (no display) it draws
    without showing, at most ``max_frames`` times. Returns the frames drawn.
    """
    import matplotlib
    import matplotlib.pyplot as plt

    while not sink.__dict__.get("info") and not (stop.is_set() or (done is not None and done.is_set())):
        time.sleep(0.05)
    if stop.is_set() or (done is not None and done.is_set()):
        return 0
    view = LiveView(sink.info)
    interactive = matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "ps", "cairo", "template")
    if interactive:
        view.fig.canvas.mpl_connect("close_event", lambda _e: stop.set())
        plt.show(block=False)
    drawn = 0
    try:
        while not stop.is_set() and not (done is not None and done.is_set()):
            if view.update(sink.take()):
                drawn += 1
                if interactive:
                    view.fig.canvas.draw_idle()
                else:
                    view.fig.canvas.draw()
            if interactive:
                plt.pause(1.0 / fps)
            else:
                time.sleep(1.0 / fps)
            if max_frames is not None and drawn >= max_frames:
                break
    finally:
        view.close()
    return drawn
