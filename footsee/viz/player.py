"""The session player (notebook 09): the user's pressure, the avatar and the user, in step, over a timeline.

One synchronized view of a session as the online system (§5-§6) saw it:

* the pad frame (the paper's colours with a colour bar in pad levels and kPa,
  the labelled feet, the COP track of the last second:
  :func:`footsee.viz.pad_raster.pad_image`);
* the avatar the controller drives (:func:`footsee.controller.run`, read
  through :mod:`footsee.viz.controller_log`) beside the user's true motion,
  in 3D with pyvista (:class:`footsee.viz.scene.PyvistaScene`; stick figures
  where VTK cannot render);
* a timeline with the labelled actions, the recognized ones, right and wrong
  marks and the latency (:func:`footsee.viz.timeline.draw_session_timeline`).

Pad frame ``i`` (12 Hz) shows motion frame ``5 i`` (60 Hz) of both bodies
(§4.1). Recognition under the parameters the researcher picks (threshold,
look-back ``l``, look-ahead ``k``) is the explorer's
(:class:`footsee.viz.explorer.Explorer`: models and results cached per
setting); the avatar is driven again for a new setting, synchronously or
in a worker process (the widget's default), and cached per setting too.
Rendered frames are cached, so a scrub back to a frame already seen costs a
dictionary look-up; :meth:`Player.prerender` fills the cache for a range.

Two layers, as the other tools: :class:`Player` with plain methods
(``set_frame``, ``set_params``, ``view``, ``export_mp4``) that tests and
scripts drive without a browser, and :meth:`Player.widget`, ipywidgets
controls over it (Play, a scrub slider, step buttons, speed, the parameter
panel). :meth:`Player.export_mp4` writes any range as an MP4 of at least
1280 x 720 with the labels burned in.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..database import Database
from ..errors import ValidationError
from ..recognition import RecognitionParams
from .controller_log import SessionLog, drive
from .explorer import Explorer
from .pad_raster import colorbar_image, encode_png, pad_image
from .pressure import display_range
from .scene import make_scene
from .scrub import RasterTimeline, TakeScrubber, new_figure, one_take, recognized_at, truth_at
from .timeline import draw_session_timeline

__all__ = ["FrameView", "PlayerControls", "Player", "SPEEDS"]

#: Playback speeds offered (x real time).
SPEEDS = (0.25, 0.5, 1.0, 2.0)


def _ignore_interrupts() -> None:
    """The worker leaves Ctrl-C (a kernel interrupt reaches the whole process group) to its parent."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _drive_job(db, model, frames, params) -> SessionLog:
    """:func:`footsee.viz.controller_log.drive` in the worker process."""
    return drive(db, model, frames, params)


def _on_main_thread(fn) -> None:
    """Run ``fn`` on the kernel's event loop (the main thread) when in a Jupyter kernel, else here and now.

    Rendering (OpenGL contexts) and widget updates belong to the main thread;
    outside a kernel ``fn`` runs on the calling thread and renders nothing
    (the next frame shown is rendered afresh).
    """
    try:
        from IPython import get_ipython

        kernel = getattr(get_ipython(), "kernel", None)
        loop = getattr(kernel, "io_loop", None)
    except ImportError:  # pragma: no cover
        loop = None
    if loop is not None:
        loop.add_callback(fn)
    else:
        fn()


@dataclass(frozen=True, eq=False)
class FrameView:
    """What the player shows at one pad frame.

    ``motion_frame``: ``5 i``, the motion frame of both bodies; ``verdict``:
    ``"right"``/``"wrong"`` for the decision in force (by §7's attribution),
    ``""`` while idle.
    """

    pad_frame: int
    motion_frame: int
    time: float
    truth: str
    recognized: str | None
    verdict: str
    pad: np.ndarray
    avatar_pose: np.ndarray
    user_pose: np.ndarray

    @property
    def caption(self) -> str:
        rec = self.recognized or "-"
        mark = {"right": " (right)", "wrong": " (wrong)"}.get(self.verdict, "")
        return (f"pad frame {self.pad_frame}  t = {self.time:6.2f} s  motion frame {self.motion_frame}   "
                f"truth: {self.truth}   recognized: {rec}{mark}")


@dataclass(eq=False)
class PlayerControls:
    """The player widget's controls (for scripts and tests)."""

    play: object
    scrub: object
    back: object
    forward: object
    speed: object
    threshold: object
    look_ahead: object
    look_back: object
    pad: object
    colorbar: object
    bodies: object
    timeline: object
    caption: object
    status: object
    output: object


class Player(TakeScrubber):
    """Play a recognized session: pressure, avatar and user in step, with the timeline (see the module).

    Parameters
    ----------
    db : Database
        The motion database the recognizer and the controller use.
    session_take : Take or one-take Database
        The labelled test session.
    threshold, look_back, look_ahead, base_params
        The starting recognizer setting (as :class:`footsee.viz.explorer.Explorer`).
    controller_params : footsee.controller.ControllerParams, optional
        The controller's other settings.
    scene : ``"auto"``, ``"pyvista"`` or ``"stick"``
        How the bodies are drawn (:func:`footsee.viz.scene.make_scene`).
    size : (width, height)
        Pixels of the bodies' image; the pad image is ``6 x`` the pad's sensels.
    cop_seconds : float
        Length of the COP track drawn on the pad.
    log : SessionLog, optional
        The controller's run of the starting setting, when the caller has it
        (:func:`footsee.viz.controller_log.session_log`); skips the first drive.
    """

    def __init__(self, db: Database, session_take, threshold: float | None = None, look_back: int = 6,
                 look_ahead: int = 10, base_params: RecognitionParams | None = None, controller_params=None,
                 scene: str = "auto", size=(960, 480), cop_seconds: float = 1.0, pad_scale: int = 6,
                 log: SessionLog | None = None):
        self.db = db
        self.take = one_take(session_take)
        self.explorer = Explorer(db, self.take, threshold=threshold, look_back=look_back, look_ahead=look_ahead,
                                 base_params=base_params)
        self.controller_params = controller_params
        self.scene_kind, self.size, self.pad_scale = scene, tuple(size), int(pad_scale)
        self.cop_frames = max(int(round(cop_seconds * self.rate)), 1)
        self.frame = 0
        self.top = display_range(self.take.pressure.frames, self.take.pressure.spec.levels)
        self._logs: dict[tuple, SessionLog] = {}
        self._bodies: dict[tuple, bytes] = {}
        self._pads: dict[int, bytes] = {}
        self._scene = None
        self._lock = threading.Lock()
        self._pool = None
        self._pending: dict = {}
        self._drive_error = ""
        self.controls: PlayerControls | None = None
        self._layout = None
        self._raster: RasterTimeline | None = None
        self._fig = None
        if log is not None:
            self._logs[self.key] = log
        self.log = self._drive(self.key)

    # -- state --------------------------------------------------------------------------
    @property
    def key(self) -> tuple:
        """The current recognizer setting ``(l, k, threshold)``."""
        ex = self.explorer
        return (ex.look_back, ex.look_ahead, ex.threshold)

    @property
    def result(self):
        """The recognition of the session under the current setting (:class:`~footsee.viz.explorer.ExplorerResult`)."""
        return self.explorer.result

    def _drive(self, key: tuple) -> SessionLog:
        if key not in self._logs:
            model = self.explorer.model(*key)
            self._logs[key] = drive(self.db, model, self.take.pressure, self.controller_params)
        return self._logs[key]

    def set_params(self, threshold: float | None = None, look_back: int | None = None,
                   look_ahead: int | None = None, drive: str = "now"):
        """Recognize the session under a new setting (``None`` keeps a value) and drive the avatar with it.

        ``drive``: ``"now"`` runs the controller before returning;
        ``"background"`` in a worker process (one, kept for the player's
        life, so the recognizer in this process does not share the
        interpreter lock with it; :meth:`wait` waits for it; the avatar shown
        until then is the previous setting's; the latest setting wins).
        Returns the recognition result.
        """
        if drive not in ("now", "background"):
            raise ValidationError(f"Player.set_params: drive must be 'now' or 'background', got {drive!r}")
        res = self.explorer.set_params(threshold, look_back, look_ahead)
        key = self.key
        if drive == "now" or key in self._logs:
            self.log = self._drive(key)
        elif key not in self._pending:
            fut = self._executor().submit(_drive_job, self.db, self.explorer.model(*key), self.take.pressure,
                                          self.controller_params)
            self._pending[key] = fut
            fut.add_done_callback(lambda f, key=key: self._driven(key, f))
        return res

    def _executor(self):
        if self._pool is None:
            import multiprocessing as mp
            import weakref
            from concurrent.futures import ProcessPoolExecutor

            self._pool = ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn"),
                                             initializer=_ignore_interrupts)
            weakref.finalize(self, self._pool.shutdown, wait=False, cancel_futures=True)
        return self._pool

    def _driven(self, key: tuple, fut) -> None:
        """A background drive finished (on the executor's thread): keep its log, show it if still wanted."""
        try:
            log = fut.result()
        except Exception as exc:  # shown in the widget's status, not raised on a thread
            self._drive_error = f"driving the avatar failed: {type(exc).__name__}: {exc}"
            self._pending.pop(key, None)
            _on_main_thread(lambda: self._on_driven(key))
            return
        with self._lock:
            self._logs[key] = log
            if self.key == key:
                self.log = log
        self._pending.pop(key, None)
        _on_main_thread(lambda: self._on_driven(key))

    def wait(self, timeout: float | None = None) -> None:
        """Wait for the background drives of the avatar to finish (and their results to be kept)."""
        from concurrent.futures import wait as _wait

        futs = list(self._pending.values())
        if futs:
            _wait(futs, timeout)
        deadline = None if timeout is None else time.monotonic() + timeout
        while self._pending and (deadline is None or time.monotonic() < deadline):
            time.sleep(0.01)  # the done-callbacks run on the executor's thread

    def close(self) -> None:
        """Stop the background worker and release the 3D scene."""
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None
        if self._scene is not None:
            self._scene.close()
            self._scene = None

    @property
    def avatar_setting(self) -> tuple:
        """The recognizer setting the avatar shown was driven with."""
        return next((k for k, v in self._logs.items() if v is self.log), self.key)

    def set_frame(self, i: int) -> FrameView:
        """Move to pad frame ``i`` (clipped to the session); what is shown there."""
        self._scrub_to(i)
        return self.view()

    def view(self, i: int | None = None) -> FrameView:
        """What the player shows at pad frame ``i`` (default the current one)."""
        from .curves import event_correct

        i = self.frame if i is None else int(np.clip(int(i), 0, self.n_frames - 1))
        dec = recognized_at(self.result.events, i)
        verdict = ""
        if dec is not None:
            ok = event_correct(dec.frame, dec.label, self.take.segments, self.result.look_back)
            verdict = "right" if ok else "wrong"
        m = i * self.take.ratio
        user = self._take_positions()[min(m, self.take.motion.n_frames - 1)]
        return FrameView(i, m, i / self.rate, truth_at(self.take.segments, i), None if dec is None else dec.label,
                         verdict, self.take.pressure.frames[i], self.log.pose(i), user)

    # -- images -------------------------------------------------------------------------
    def pad_rgb(self, i: int) -> np.ndarray:
        """The pad image of frame ``i``: pressure, labelled feet, the COP track of the last second."""
        fs = self.explorer.features
        lo = max(i - self.cop_frames + 1, 0)
        r, c = self.take.pressure.spec.world_to_cell(fs.cop[lo:i + 1, 0], fs.cop[lo:i + 1, 1])
        return pad_image(self.take.pressure.frames[i], self.take.pressure.spec.levels, self.top, fs.labels[i],
                         np.column_stack([r, c]), self.pad_scale)

    def pad_png(self, i: int) -> bytes:
        """PNG of :meth:`pad_rgb`, cached."""
        if i not in self._pads:
            self._pads[i] = encode_png(self.pad_rgb(i))
        return self._pads[i]

    def scene(self):
        """The bodies' renderer (made on first use)."""
        if self._scene is None:
            user_all = self._take_positions()
            self._scene = make_scene(self.scene_kind, self.log.skeleton, self.take.motion.skeleton,
                                     self.take.pressure.spec, self.size, extent=(self.log.positions, user_all))
        return self._scene

    def bodies_rgb(self, i: int) -> np.ndarray:
        """The avatar beside the user at pad frame ``i`` (their motion frame ``5 i``), as an RGB image."""
        v = self.view(i)
        with self._lock:
            return self.scene().render(v.avatar_pose, v.user_pose, v.pad, self.top)

    def bodies_png(self, i: int) -> bytes:
        """PNG of :meth:`bodies_rgb`, cached per avatar setting and frame."""
        key = (self.avatar_setting, i)
        if key not in self._bodies:
            self._bodies[key] = encode_png(self.bodies_rgb(i))
        return self._bodies[key]

    def prerender(self, start: int = 0, end: int | None = None) -> int:
        """Render (and cache) pad frames ``[start, end)``; returns how many."""
        end = self.n_frames if end is None else min(int(end), self.n_frames)
        for i in range(int(start), end):
            self.pad_png(i)
            self.bodies_png(i)
        return max(end - int(start), 0)

    def figure_timeline(self, fig=None, cursor: bool = True):
        """The session timeline (truth, recognized, right/wrong, latency) with the cursor at the current frame."""
        r = self.result
        fig = new_figure((10.0, 2.1)) if fig is None else fig
        fig.clear()
        ax = fig.add_subplot()
        draw_session_timeline(ax, self.take.segments, r.events, self.rate, self.n_frames, r.look_back,
                              r.look_ahead)
        ax.set_title(r.summary(), fontsize=7)
        fig.subplots_adjust(left=0.09, right=0.99, bottom=0.42, top=0.86)
        if cursor:
            ax.axvline(self.frame / self.rate, color=(0.1, 0.6, 0.1), lw=1.2, gid="cursor")
        return fig

    def timeline_png(self) -> bytes:
        """PNG of the timeline at the current frame (redrawn only when the setting changed)."""
        if self._raster is None or self._raster_key != self.key:
            self._fig = self.figure_timeline(self._fig, cursor=False)
            self._raster = RasterTimeline(self._fig, self._fig.axes[0], self.rate)
            self._raster_key = self.key
        return self._raster.png(self.frame)

    # -- widget -------------------------------------------------------------------------
    def _on_driven(self, key: tuple) -> None:
        """After a background drive (on the main thread: OpenGL renders there): show the new avatar."""
        c = self.controls
        if c is None or self.key != key:
            return
        c.status.value = self._status()
        if threading.current_thread() is threading.main_thread():
            c.bodies.value = self.bodies_png(self.frame)

    def _status(self) -> str:
        l, k, thr = self.avatar_setting
        s = f"{self.result.summary()} | avatar driven with l={l}, k={k}"
        if self._pending:
            s += " (driving the avatar with the new setting...)"
        return s + (f" | {self._drive_error}" if self._drive_error else "")

    def _show_frame(self) -> None:
        c = self.controls
        i = self.frame
        c.pad.value = self.pad_png(i)
        c.bodies.value = self.bodies_png(i)
        c.timeline.value = self.timeline_png()
        c.caption.value = self.view(i).caption

    def widget(self):
        """ipywidgets: Play, scrub, step, speed, the parameter panel, the pad, the bodies and the timeline.

        The controls are in ``self.controls``; setting a value from code
        (``controls.scrub.value = 40``, ``controls.back.click()``) does what the
        mouse does. A parameter change re-runs recognition at once and drives
        the avatar in a worker process.
        """
        if self._layout is not None:
            return self._layout
        import ipywidgets as w

        r = self.result
        top = float(np.nanmax(r.activity)) if r.activity.size else 1.0
        hi = max(3.0, float(np.ceil(np.log10(max(top, r.threshold, 1.0)) + 0.5)))
        n = self.n_frames
        c = PlayerControls(
            play=w.Play(value=self.frame, min=0, max=n - 1, step=1, interval=int(round(1000 / self.rate)),
                        description="play"),
            scrub=w.IntSlider(value=self.frame, min=0, max=n - 1, description="pad frame", continuous_update=True,
                              layout=w.Layout(width="60%")),
            back=w.Button(description="< step", layout=w.Layout(width="70px")),
            forward=w.Button(description="step >", layout=w.Layout(width="70px")),
            speed=w.Dropdown(options=[(f"{s:g}x", s) for s in SPEEDS], value=1.0, description="speed",
                             layout=w.Layout(width="150px")),
            threshold=w.FloatLogSlider(value=r.threshold, base=10, min=0.0, max=hi, step=0.02, description="threshold",
                                       continuous_update=False, readout_format=".3g"),
            look_ahead=w.IntSlider(value=r.look_ahead, min=0, max=20, description="k (ahead)",
                                   continuous_update=False),
            look_back=w.IntSlider(value=r.look_back, min=0, max=20, description="l (back)", continuous_update=False),
            pad=w.Image(format="png", layout=w.Layout(width="400px")),
            colorbar=w.Image(value=encode_png(colorbar_image(self.take.pressure.spec, self.top, height=320)),
                             format="png", layout=w.Layout(width="125px")),
            bodies=w.Image(format="png", layout=w.Layout(width="640px")),
            timeline=w.Image(format="png", layout=w.Layout(width="100%")),
            caption=w.HTML(value=""),
            status=w.Label(value=self._status()),
            output=w.Output(),
        )
        self.controls = c
        w.link((c.play, "value"), (c.scrub, "value"))

        def on_frame(change):
            with c.output:
                self._scrub_to(change["new"])
                self._show_frame()

        def on_step(delta):
            def go(_b):
                with c.output:
                    c.scrub.value = int(np.clip(c.scrub.value + delta, 0, n - 1))
            return go

        def on_speed(change):
            c.play.interval = int(round(1000 / (self.rate * float(change["new"]))))

        def on_params(_change):
            with c.output:
                self.set_params(c.threshold.value, c.look_back.value, c.look_ahead.value, drive="background")
                c.status.value = self._status()
                self._show_frame()

        c.scrub.observe(on_frame, names="value")
        c.back.on_click(on_step(-1))
        c.forward.on_click(on_step(+1))
        c.speed.observe(on_speed, names="value")
        for s in (c.threshold, c.look_ahead, c.look_back):
            s.observe(on_params, names="value")
        self._show_frame()
        self._layout = w.VBox([
            w.HBox([c.play, c.back, c.forward, c.scrub, c.speed]),
            w.HBox([c.threshold, c.look_ahead, c.look_back]),
            c.caption,
            w.HBox([c.pad, c.colorbar, c.bodies]),
            c.timeline, c.status, c.output,
        ])
        return self._layout

    # -- interactive 3D -----------------------------------------------------------------
    def interactive_view(self, backend: str | None = None):
        """The 3D scene at the current frame through pyvista's notebook backend.

        ``backend``: ``"trame"`` (rotate and zoom in the browser; needs
        pyvista's trame packages), ``"static"`` (an image), or ``None``: the
        ``PYVISTA_JUPYTER_BACKEND`` environment variable, else ``"trame"``
        where it is installed and ``"static"`` where not. Returns what
        pyvista's ``show`` returns (a widget or an image) to display.
        """
        import importlib.util
        import os

        scene = self.scene()
        if not hasattr(scene, "plotter"):
            raise ValidationError("Player.interactive_view: the bodies are stick figures here (VTK cannot render)")
        if backend is None:
            backend = os.environ.get("PYVISTA_JUPYTER_BACKEND") or (
                "trame" if importlib.util.find_spec("trame_vtk") is not None else "static")
        self.bodies_rgb(self.frame)  # pose the scene at the current frame
        return scene.plotter.show(jupyter_backend=backend, return_viewer=True, auto_close=False)

    # -- export -------------------------------------------------------------------------
    def snapshot(self, i: int | None = None, size=(1280, 720)) -> np.ndarray:
        """The composed view at pad frame ``i`` (default the current one) as an RGB image: the MP4's frame."""
        from .player_export import Composer

        keep = self.frame
        try:
            comp = Composer(self, size)
            return comp.frame(self.frame if i is None else int(i))
        finally:
            self._scrub_to(keep)

    def export_mp4(self, path, start: int = 0, end: int | None = None, fps: float | None = None,
                   size=(1280, 720), crf: int = 28) -> Path:
        """Write pad frames ``[start, end)`` as an MP4 (H.264) of ``size`` pixels, the labels burned in.

        Each video frame is :meth:`snapshot`: the pad image with its colour
        bar, the avatar beside the user, the timeline with the cursor, and a
        caption (time, truth, recognized, right/wrong, latency). ``fps``
        defaults to the pad rate (one video frame per pad frame, so the video
        lasts ``(end - start) / 12`` s); ``size`` must be even and at least
        1280 x 720. Returns the path.
        """
        from .player_export import write_mp4

        return write_mp4(self, path, start, end, fps, size, crf)
