"""The recognition explorer (notebook 06): recognize a session under chosen ``(l, k, threshold)``, look at it.

A state object with plain methods -- :class:`Explorer` (``set_params``,
``set_frame``, ``figure_timeline``, ``figure_view``) that tests and scripts
drive without a browser -- and ``widget()``, which lays ipywidgets controls
over that state; every callback only calls one of those methods and redraws.

The explorer recognizes a test session (§5) under the activity threshold and
the window sizes ``l`` (look-back) and ``k`` (look-ahead) the researcher picks,
scores it as the paper counts (§7, :mod:`footsee.evaluation`), and shows the
activity timeline and, at the scrub position, the user's pressure with the
labelled feet beside the session's pose at motion frame ``5 i`` (§4.1's 5:1
clock). Recognition models are cached per ``(l, k, threshold)``: the onset
templates depend on ``l`` and ``k``, the threshold is a build-time setting.
ipywidgets and matplotlib are imported only when a widget or a figure is made.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..database import Database
from ..errors import ValidationError
from ..evaluation import Evaluation, evaluate
from ..features import FeatureSet
from ..pipeline import FootSeeModel, model_from_database, take_features
from ..recognition import Event, RecognitionParams, activity_score, recognize
from .curves import plot_activity_timeline
from .scrub import (RasterTimeline, TakeScrubber, draw_take_view, new_figure, one_take, png_bytes, recognized_at,
                    truth_at)

__all__ = ["ExplorerResult", "ViewInfo", "ExplorerControls", "Explorer", "ModelFactory"]

ModelFactory = Callable[[Database, RecognitionParams], FootSeeModel]


@dataclass(frozen=True, eq=False)
class ExplorerResult:
    """The session recognized under one setting of ``(l, k, threshold)`` and scored (§7).

    ``activity``: ``s_i`` per pad frame (§5); ``events``: every recognizer
    event; ``evaluation``: the paper's count over the session's actions.
    """

    look_back: int
    look_ahead: int
    threshold: float
    events: tuple[Event, ...]
    activity: np.ndarray
    evaluation: Evaluation

    @property
    def decisions(self) -> tuple[Event, ...]:
        return tuple(e for e in self.events if e.is_decision)

    @property
    def rate(self) -> float | None:
        return self.evaluation.rate

    @property
    def n_actions(self) -> int:
        return self.evaluation.n

    @property
    def n_correct(self) -> int:
        return self.evaluation.n_correct

    @property
    def false_alarms(self) -> int:
        return self.evaluation.false_alarms

    def summary(self) -> str:
        rate = "n/a" if self.rate is None else f"{100 * self.rate:.0f} %"
        return (f"l={self.look_back}, k={self.look_ahead}, threshold={self.threshold:.3g}: "
                f"{self.n_correct}/{self.n_actions} actions recognized ({rate}), "
                f"{len(self.decisions)} decisions, {self.false_alarms} false alarms")


@dataclass(frozen=True)
class ViewInfo:
    """What the view shows: pad frame, its first motion frame (5 i), time, truth, decision."""

    pad_frame: int
    motion_frame: int
    time: float
    truth: str
    recognized: str | None

    @property
    def title(self) -> str:
        return (f"pad frame {self.pad_frame} ({self.time:.2f} s), motion frame {self.motion_frame}\n"
                f"truth: {self.truth}   recognized: {self.recognized or '-'}")


@dataclass(eq=False)
class ExplorerControls:
    """The explorer widget's controls (for scripts and tests)."""

    scrub: object
    threshold: object
    look_ahead: object
    look_back: object
    status: object
    timeline: object
    view: object
    output: object


class Explorer(TakeScrubber):
    """Recognize a session under chosen ``(l, k, threshold)`` and look at it frame by frame.

    Parameters
    ----------
    db : Database
        The motion database the recognizer is built on.
    session_take : Take or one-take Database
        The test session (labelled, so that it can be scored).
    model_factory : callable ``(db, RecognitionParams) -> FootSeeModel``, optional
        How a model is built; default :func:`footsee.pipeline.model_from_database`
        with the database's features computed once. Called once per
        ``(l, k, threshold)``; the models are cached.
    threshold, look_back, look_ahead
        The starting setting (threshold ``None``: the chi-square default of
        :class:`~footsee.recognition.RecognitionParams`).
    base_params : RecognitionParams, optional
        Every other recognizer setting (matcher, monitoring...).
    renderer, view
        For the pose (:func:`footsee.viz.panels.draw_pose`).
    """

    def __init__(self, db: Database, session_take, model_factory: ModelFactory | None = None,
                 threshold: float | None = None, look_back: int = 6, look_ahead: int = 10,
                 base_params: RecognitionParams | None = None, renderer: str = "stick", view="oblique"):
        self.db = db
        self.take = one_take(session_take)
        self._factory = model_factory
        self.base_params = base_params or RecognitionParams()
        self.renderer, self.view = renderer, view
        self._models: dict[tuple, FootSeeModel] = {}
        self._results: dict[tuple, ExplorerResult] = {}
        self._db_features: list[FeatureSet] | None = None
        self._features: FeatureSet | None = None
        self.threshold: float | None = threshold
        self.look_back, self.look_ahead = int(look_back), int(look_ahead)
        self.frame = 0
        self.view_info: ViewInfo | None = None
        self.controls: ExplorerControls | None = None
        self._layout = None
        self._figs: dict[str, object] = {}
        self._raster: RasterTimeline | None = None
        self.result: ExplorerResult = self.set_params()

    # -- state ------------------------------------------------------------------------
    @property
    def features(self) -> FeatureSet:
        """The session's features, computed once (with the models' feature parameters)."""
        if self._features is None:
            self._features = take_features(self.take, self.model().features)
        return self._features

    def _database_features(self) -> list[FeatureSet]:
        if self._db_features is None:
            self._db_features = [take_features(t) for t in self.db.takes]
        return self._db_features

    def model(self, look_back: int | None = None, look_ahead: int | None = None,
              threshold: float | None = None) -> FootSeeModel:
        """The recognition model for ``(l, k, threshold)`` (current values where omitted), cached."""
        l = self.look_back if look_back is None else int(look_back)
        k = self.look_ahead if look_ahead is None else int(look_ahead)
        thr = self.threshold if threshold is None else float(threshold)
        key = (l, k, thr)
        if key not in self._models:
            rp = self.base_params.with_(look_back=l, look_ahead=k, activity_threshold=thr)
            if self._factory is None:
                self._models[key] = model_from_database(self.db, rp, features=self._database_features())
            else:
                self._models[key] = self._factory(self.db, rp)
        return self._models[key]

    def set_params(self, threshold: float | None = None, look_back: int | None = None,
                   look_ahead: int | None = None) -> ExplorerResult:
        """Recognize the session with these settings (``None`` keeps the current one) and score it.

        Returns the :class:`ExplorerResult`, also kept in ``self.result``; results
        are cached per setting like the models.
        """
        if threshold is not None and not (np.isfinite(threshold) and threshold > 0):
            raise ValidationError(f"Explorer: threshold must be a positive number, got {threshold!r}")
        if look_back is not None and int(look_back) < 0 or look_ahead is not None and int(look_ahead) < 0:
            raise ValidationError(f"Explorer: l and k must be >= 0, got {look_back}, {look_ahead}")
        m = self.model(look_back, look_ahead, threshold)
        if threshold is not None:
            self.threshold = float(threshold)
        if look_back is not None:
            self.look_back = int(look_back)
        if look_ahead is not None:
            self.look_ahead = int(look_ahead)
        key = (self.look_back, self.look_ahead, self.threshold)
        if key not in self._results:
            if self._features is not None and self._features.params != m.features:
                self._features = None
            X = m.vectors(self.features)
            events = tuple(recognize(m.recognition, X))
            act = activity_score(X, m.recognition.quiet)
            act.setflags(write=False)
            ev = evaluate([(self.take.name, events, self.take.segments)], params=m.params)
            self._results[key] = ExplorerResult(m.params.look_back, m.params.look_ahead,
                                                float(m.recognition.threshold), events, act, ev)
        self.result = self._results[key]
        return self.result

    def set_frame(self, i: int) -> ViewInfo:
        """Move the scrub position to pad frame ``i`` (clipped to the session)."""
        self._scrub_to(i)
        return self.info()

    def info(self, i: int | None = None) -> ViewInfo:
        """What the view shows at pad frame ``i`` (default: the scrub position)."""
        i = self.frame if i is None else int(i)
        dec = recognized_at(self.result.events, i)
        return ViewInfo(i, i * self.take.ratio, i / self.rate, truth_at(self.take.segments, i),
                        None if dec is None else dec.label)

    # -- figures ----------------------------------------------------------------------
    def figure_timeline(self, fig=None, cursor: bool = True):
        """The recognition timeline (activity, threshold, truth, decisions) with the scrub cursor."""
        r = self.result
        fig = new_figure((10.0, 3.2)) if fig is None else fig
        fig.clear()
        ax = fig.add_subplot()
        plot_activity_timeline(r.activity, r.threshold, self.take.segments, r.events, self.rate, ax=ax,
                               look_back=r.look_back, title=r.summary())
        return self._finish_timeline(fig, ax, cursor)

    def figure_view(self, fig=None):
        """The user's pressure with labelled feet beside the session's pose at motion frame 5 i."""
        info = self.info()
        fig = new_figure((7.0, 3.4)) if fig is None else fig
        draw_take_view(fig, self.take, self.features, self._take_positions(), info.pad_frame, info.title,
                        self.renderer, self.view)
        self.view_info = info
        return fig

    # -- widget -----------------------------------------------------------------------
    def _redraw_timeline(self) -> None:
        c = self.controls
        fig = self._figs["timeline"] = self.figure_timeline(self._figs.get("timeline"), cursor=False)
        self._raster = RasterTimeline(fig, fig.axes[0], self.rate)
        c.timeline.value = self._raster.png(self.frame)
        c.status.value = self.result.summary()

    def _move_cursor(self) -> None:
        self.controls.timeline.value = self._raster.png(self.frame)

    def _redraw_view(self) -> None:
        self._figs["view"] = self.figure_view(self._figs.get("view"))
        self.controls.view.value = png_bytes(self._figs["view"])

    def widget(self):
        """An ipywidgets layout: scrub, threshold, ``k`` and ``l`` sliders, the timeline and the view.

        The controls are also in ``self.controls``; setting a slider's value
        (by hand or from code) calls :meth:`set_params` / :meth:`set_frame`
        and redraws.
        """
        if self._layout is not None:
            return self._layout
        import ipywidgets as w

        r = self.result
        top = float(np.nanmax(r.activity)) if r.activity.size else 1.0
        hi = max(3.0, float(np.ceil(np.log10(max(top, r.threshold, 1.0)) + 0.5)))
        c = ExplorerControls(
            scrub=w.IntSlider(value=self.frame, min=0, max=self.n_frames - 1, description="pad frame",
                              continuous_update=False, layout=w.Layout(width="95%")),
            threshold=w.FloatLogSlider(value=r.threshold, base=10, min=0.0, max=hi, step=0.02,
                                       description="threshold", continuous_update=False, readout_format=".3g"),
            look_ahead=w.IntSlider(value=self.look_ahead, min=0, max=20, description="k (ahead)",
                                   continuous_update=False),
            look_back=w.IntSlider(value=self.look_back, min=0, max=20, description="l (back)",
                                  continuous_update=False),
            status=w.Label(value=r.summary()),
            timeline=w.Image(format="png"),
            view=w.Image(format="png"),
            output=w.Output(),
        )
        self.controls = c

        def on_params(_change):
            with c.output:
                self.set_params(threshold=c.threshold.value, look_back=c.look_back.value,
                                look_ahead=c.look_ahead.value)
                self._redraw_timeline()
                self._redraw_view()

        def on_scrub(change):
            with c.output:
                self.set_frame(change["new"])
                self._redraw_view()
                self._move_cursor()

        for s in (c.threshold, c.look_ahead, c.look_back):
            s.observe(on_params, names="value")
        c.scrub.observe(on_scrub, names="value")
        self._redraw_timeline()
        self._redraw_view()
        self._layout = w.VBox([w.HBox([c.threshold, c.look_ahead, c.look_back]), c.status, c.timeline, c.scrub,
                               c.view, c.output])
        return self._layout
