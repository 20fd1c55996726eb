"""The workbench's interactive tools: the recognition explorer and the labelling tool.

Two small classes, each in two layers:

* a state object with plain methods -- :class:`Explorer` (``set_params``,
  ``set_frame``, ``figure_timeline``, ``figure_view``) and :class:`Labeller`
  (``mark``, ``suggest``, ``remove``, ``segments``, ``save``) -- that tests and
  scripts drive without a browser;
* ``widget()``, which lays ipywidgets controls over that state; every callback
  only calls one of the methods above and redraws.

The explorer recognizes a test session (§5) under the activity threshold and
the window sizes ``l`` (look-back) and ``k`` (look-ahead) the researcher picks,
scores it as the paper counts (§7, :mod:`footsee.evaluation`), and shows the
activity timeline and, at the scrub position, the user's pressure with the
labelled feet beside the session's pose at motion frame ``5 i`` (§4.1's 5:1
clock). Recognition models are cached per ``(l, k, threshold)``: the onset
templates depend on ``l`` and ``k``, the threshold is a build-time setting.

The labelling tool turns a captured take into a database take (§4.1: the
recording "is segmented into quiet and action stretches"): the researcher marks
action stretches in pad frames with a type, side and extent; quiet standing
fills the gaps; stretches where the activity score (§5) stays above the
threshold are proposed as actions.

Figures are drawn on plain :class:`matplotlib.figure.Figure` objects (no
pyplot registry, so nothing pops up twice under ``%matplotlib inline``) and
shown in the widgets as PNG images; an ``Output`` widget collects messages and
the tracebacks of failed callbacks. ipywidgets and matplotlib are imported only
when a widget or a figure is made.
"""

from __future__ import annotations

import io
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

import numpy as np

from ..database import Database, Take
from ..errors import ValidationError
from ..evaluation import Evaluation, evaluate
from ..features import FeatureParams, FeatureSet
from ..labels import QUIET, Segment, all_classes, class_key, parse_class
from ..normalization import NormalizationParams, normalize
from ..paths import data_dir
from ..pipeline import FootSeeModel, model_from_database, take_features
from ..recognition import (DECISION_KINDS, Event, LabelledFeatures, QuietModel, RecognitionParams, activity_score,
                           quiet_model, recognize)
from .curves import plot_activity_timeline
from .panels import pressure_beside_pose

__all__ = [
    "ExplorerResult",
    "ViewInfo",
    "ExplorerControls",
    "Explorer",
    "Mark",
    "LabellerControls",
    "Labeller",
    "LABELLER_FEATURES",
    "active_runs",
    "tile_segments",
    "label_options",
    "recognized_at",
    "truth_at",
]

ModelFactory = Callable[[Database, RecognitionParams], FootSeeModel]


# ---------------------------------------------------------------------------------------
# pure helpers
# ---------------------------------------------------------------------------------------
def active_runs(activity, threshold: float, padding: int = 0, min_length: int = 1) -> list[tuple[int, int]]:
    """Contiguous runs of frames whose activity exceeds ``threshold``, as ``[start, end)``.

    Runs with fewer than ``min_length`` frames above the threshold are dropped;
    the rest are widened by ``padding`` frames on each side (clipped to the
    take) and merged where they then overlap or touch. This is the labelling
    tool's proposal of action stretches: an action starts where the activity
    score ``s_i`` leaves quiet standing (§5).

    >>> active_runs([0, 5, 6, 0, 0, 0, 9, 0], 1.0)
    [(1, 3), (6, 7)]
    >>> active_runs([0, 5, 6, 0, 0, 0, 9, 0], 1.0, padding=1, min_length=2)
    [(0, 4)]
    """
    s = np.asarray(activity, dtype=float).ravel()
    if padding < 0 or min_length < 1:
        raise ValidationError(f"active_runs: need padding >= 0 and min_length >= 1, got {padding}, {min_length}")
    above = np.concatenate([[False], s > threshold, [False]])
    edges = np.flatnonzero(np.diff(above.astype(np.int8)))
    runs = [(int(a), int(b)) for a, b in zip(edges[0::2], edges[1::2]) if b - a >= min_length]
    out: list[tuple[int, int]] = []
    for a, b in runs:
        a, b = max(a - padding, 0), min(b + padding, s.size)
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


@dataclass(frozen=True)
class Mark:
    """A marked stretch of a take: pad frames ``[start, end)`` with a class key."""

    label: str
    start: int
    end: int

    def __post_init__(self) -> None:
        parse_class(self.label)
        if not (0 <= self.start < self.end):
            raise ValidationError(f"Mark {self.label}: pad frames [{self.start}, {self.end}) are empty or negative")

    def __str__(self) -> str:
        return f"{self.label} [{self.start}, {self.end})"


def tile_segments(marks, n_pad: int, n_motion: int | None = None, ratio: int = 5) -> tuple[Segment, ...]:
    """Segments tiling a take: the marks, and quiet standing in every gap.

    ``marks``: non-overlapping :class:`Mark` s (or ``(label, start, end)``)
    in pad frames. Pad frame ``i`` covers motion frames ``[ratio i, ratio (i+1))``
    (§4.1), so a mark ``[a, b)`` becomes motion frames ``[ratio a, ratio b)``;
    the last segment runs to ``n_motion`` (default ``ratio * n_pad``), which
    takes in the motion frames after the last whole pad frame. Adjacent quiet
    stretches are merged.

    >>> [(s.label, s.start, s.end) for s in tile_segments([("kick/left/low", 2, 4)], 6, 32)]
    [('quiet/-/-', 0, 10), ('kick/left/low', 10, 20), ('quiet/-/-', 20, 32)]
    """
    n_motion = ratio * n_pad if n_motion is None else int(n_motion)
    if n_pad < 1 or n_motion < ratio * n_pad:
        raise ValidationError(f"tile_segments: need n_pad >= 1 and n_motion >= {ratio} * n_pad, "
                              f"got {n_pad}, {n_motion}")
    ms = sorted((m if isinstance(m, Mark) else Mark(*m) for m in marks), key=lambda m: m.start)
    pieces: list[tuple[str, int, int]] = []
    pos = 0
    for m in ms:
        if m.start < pos:
            raise ValidationError(f"tile_segments: mark {m} overlaps the one before (which ends at {pos})")
        if m.end > n_pad:
            raise ValidationError(f"tile_segments: mark {m} ends past the take's {n_pad} pad frames")
        if m.start > pos:
            pieces.append((QUIET, pos, m.start))
        pieces.append((m.label, m.start, m.end))
        pos = m.end
    if pos < n_pad:
        pieces.append((QUIET, pos, n_pad))
    merged: list[tuple[str, int, int]] = []
    for lab, a, b in pieces:
        if merged and lab == QUIET and merged[-1][0] == QUIET:
            merged[-1] = (QUIET, merged[-1][1], b)
        else:
            merged.append((lab, a, b))
    return tuple(Segment.from_motion_frames(lab, ratio * a, n_motion if b == n_pad else ratio * b, ratio)
                 for lab, a, b in merged)


def label_options(classes=None) -> dict[str, dict[str, tuple[str, ...]]]:
    """``type -> side -> extents`` of the registered classes (:func:`footsee.labels.all_classes`).

    The labelling tool's dropdowns: picking a type restricts the sides,
    picking a side the extents.
    """
    out: dict[str, dict[str, list[str]]] = {}
    for key in (all_classes() if classes is None else classes):
        t, s, e = parse_class(key)
        out.setdefault(t, {}).setdefault(s, []).append(e)
    return {t: {s: tuple(sorted(set(es))) for s, es in sorted(sides.items())} for t, sides in sorted(out.items())}


def truth_at(segments, frame: int) -> str:
    """The ground-truth label at pad frame ``frame``: an action covering it, else quiet standing."""
    label = QUIET
    for s in segments:
        if s.pad_start <= frame < s.pad_end:
            if not s.is_quiet:
                return s.label
            label = QUIET
    return label


def recognized_at(events, frame: int) -> Event | None:
    """The decision in force at pad frame ``frame``: the last ``start``/``switch`` about a frame
    ``<= frame`` not followed (up to ``frame``) by an ``end``; ``None`` while idle."""
    current = None
    for e in sorted(events, key=lambda e: e.frame):
        if e.frame > frame:
            break
        if e.kind in DECISION_KINDS:
            current = e
        elif e.kind == "end":
            current = None
    return current


# ---------------------------------------------------------------------------------------
# drawing helpers (matplotlib without pyplot)
# ---------------------------------------------------------------------------------------
def _new_figure(figsize, dpi: int = 100):
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, dpi=dpi)


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=fig.dpi)
    return buf.getvalue()


class _RasterTimeline:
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

    def png(self, frame: int) -> bytes:
        from matplotlib.image import imsave

        img = self.rgba.copy()
        c = self.cursor_column(frame)
        img[self.rows[0]:self.rows[1], max(c - 1, 0):c + 1, :3] = self.CURSOR_RGB
        buf = io.BytesIO()
        imsave(buf, img, format="png")
        return buf.getvalue()


def _cell(spec, xz) -> np.ndarray:
    """World (x, z) -> (row, col) sensel coordinates; NaN stays NaN."""
    xz = np.asarray(xz, dtype=float)
    r, c = spec.world_to_cell(xz[..., 0], xz[..., 1])
    return np.stack([r, c], axis=-1)


def _draw_take_view(fig, take: Take, fs: FeatureSet, positions: np.ndarray, i: int, title: str,
                    renderer: str, view) -> object:
    """Pressure of pad frame ``i`` with the labelled feet, COPs and ankles beside the pose at 5i."""
    spec = take.pressure.spec
    fc = _cell(spec, fs.foot_cop[i])
    return pressure_beside_pose(take.pressure.frames[i], take.motion.skeleton, positions[i * take.ratio], spec,
                                labels=fs.labels[i], cop=_cell(spec, fs.cop[i]), foot_cops=[fc[0], fc[1]],
                                ankle_pressure=[fs.ankle_cell[i, 0], fs.ankle_cell[i, 1]], view=view,
                                renderer=renderer, title=title, fig=fig)


def _one_take(take) -> Take:
    if isinstance(take, Database):
        if len(take.takes) != 1:
            raise ValidationError(f"expected a one-take session, database {take.name!r} has {len(take.takes)} takes")
        return take.takes[0]
    if not isinstance(take, Take):
        raise ValidationError(f"expected a Take or a one-take Database, got {type(take).__name__}")
    return take


class _TakeScrubber:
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
        fig.subplots_adjust(left=0.07, right=0.99, bottom=0.15, top=0.9)
        return fig


# ---------------------------------------------------------------------------------------
# the explorer (notebook 06)
# ---------------------------------------------------------------------------------------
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


class Explorer(_TakeScrubber):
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
        self.take = _one_take(session_take)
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
        self._raster: _RasterTimeline | None = None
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
        fig = _new_figure((10.0, 3.2)) if fig is None else fig
        fig.clear()
        ax = fig.add_subplot()
        plot_activity_timeline(r.activity, r.threshold, self.take.segments, r.events, self.rate, ax=ax,
                               look_back=r.look_back, title=r.summary())
        return self._finish_timeline(fig, ax, cursor)

    def figure_view(self, fig=None):
        """The user's pressure with labelled feet beside the session's pose at motion frame 5 i."""
        info = self.info()
        fig = _new_figure((7.0, 3.4)) if fig is None else fig
        _draw_take_view(fig, self.take, self.features, self._take_positions(), info.pad_frame, info.title,
                        self.renderer, self.view)
        self.view_info = info
        return fig

    # -- widget -----------------------------------------------------------------------
    def _redraw_timeline(self) -> None:
        c = self.controls
        fig = self._figs["timeline"] = self.figure_timeline(self._figs.get("timeline"), cursor=False)
        self._raster = _RasterTimeline(fig, fig.axes[0], self.rate)
        c.timeline.value = self._raster.png(self.frame)
        c.status.value = self.result.summary()

    def _move_cursor(self) -> None:
        self.controls.timeline.value = self._raster.png(self.frame)

    def _redraw_view(self) -> None:
        self._figs["view"] = self.figure_view(self._figs.get("view"))
        self.controls.view.value = _png(self._figs["view"])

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


# ---------------------------------------------------------------------------------------
# the labelling tool (notebook 08)
# ---------------------------------------------------------------------------------------
@dataclass(eq=False)
class LabellerControls:
    """The labelling widget's controls (for scripts and tests)."""

    scrub: object
    span: object
    type: object
    side: object
    extent: object
    marks: object
    mark: object
    suggest: object
    remove: object
    save: object
    path: object
    status: object
    timeline: object
    view: object
    output: object


#: The Labeller's feature parameters when it has no model: the defaults without the COP offsets.
LABELLER_FEATURES = FeatureParams(offset_features=False)


class Labeller(_TakeScrubber):
    """Mark quiet and action stretches of a take, with suggestions from the activity score.

    Parameters
    ----------
    take : Take or one-take Database
        The recording to label (its motion, pressure and, optionally, segments).
    model : FootSeeModel, optional
        Its quiet-standing model, feature parameters and normalization give the
        activity score (§5). Without one, quiet standing is estimated from the
        take's first ``quiet_seconds`` seconds (the capture protocol starts
        every take standing still, §4.1), its variances floored as in
        :func:`footsee.recognition.quiet_model` against the whole take's spread.
    features : FeatureParams, optional
        The feature parameters when no ``model`` is given; a model brings its
        own. Default: :data:`LABELLER_FEATURES`, the defaults without the COP
        offsets, whose slow reference lets an action's offset linger after it
        and adds tails to the suggestions (measured on
        ``small_example(1)``: 10 suggestions, each on one action, without
        them; 12 with them, four of them 6-7 frame tails after an action and
        one merging two actions).
    threshold : float, optional
        Activity threshold for suggestions (default: the quiet model's).
    padding, min_length
        Suggestions: frames added on each side of a run above the threshold;
        shortest run kept (pad frames).
    existing : bool
        Start from the take's own action segments (in pad frames).
    """

    def __init__(self, take, model: FootSeeModel | None = None, threshold: float | None = None,
                 padding: int = 2, min_length: int = 2, quiet_seconds: float = 2.0, existing: bool = True,
                 renderer: str = "stick", view="oblique", features: FeatureParams | None = None):
        self.take = _one_take(take)
        self.model = model
        self.padding, self.min_length = int(padding), int(min_length)
        self.renderer, self.view = renderer, view
        if model is not None and features is not None and features != model.features:
            raise ValidationError("Labeller: give either a model or feature parameters, not both")
        if model is None and features is None:
            features = LABELLER_FEATURES
        self.features = take_features(self.take, features if model is None else model.features)
        if model is not None:
            X = model.vectors(self.features)
            self.quiet: QuietModel = model.recognition.quiet
        else:
            X = normalize(self.features.vector, NormalizationParams())
            self.quiet = self.estimate_quiet(X, quiet_seconds, threshold)
        self.threshold = float(self.quiet.threshold if threshold is None else threshold)
        if not self.threshold > 0:
            raise ValidationError(f"Labeller: threshold must be > 0, got {threshold!r}")
        self.activity = activity_score(X, self.quiet)
        self.activity.setflags(write=False)
        self._marks: list[Mark] = []
        self.suggestions: tuple[tuple[int, int], ...] = ()
        self.frame = 0
        self.selection = (0, min(self.n_frames, int(round(self.rate))))
        self.controls: LabellerControls | None = None
        self._layout = None
        self._figs: dict[str, object] = {}
        self._raster: _RasterTimeline | None = None
        self._next = 0
        if existing:
            for s in self.take.actions:
                self.mark(s.pad_start, min(s.pad_end, self.n_frames), s.label)

    def estimate_quiet(self, X: np.ndarray, seconds: float, threshold: float | None = None) -> QuietModel:
        """Quiet standing N(mu, sigma^2) from the first ``seconds`` of the take (§5)."""
        n = int(np.clip(round(seconds * self.rate), 2, self.n_frames))
        r = self.take.ratio
        lf = LabelledFeatures(self.take.name, X, (Segment.from_motion_frames(QUIET, 0, n * r, r),))
        return quiet_model([lf], params=RecognitionParams().with_(activity_threshold=threshold))

    # -- marks ------------------------------------------------------------------------
    def marks(self) -> tuple[Mark, ...]:
        """The marks so far, by start frame."""
        return tuple(self._marks)

    def mark(self, start_pad: int, end_pad: int, label: str) -> int:
        """Label pad frames ``[start_pad, end_pad)``; returns the new mark's index in :meth:`marks`.

        A new mark replaces what was marked there before: older marks are cut
        back (or split) around it. Marking quiet standing (``quiet/-/-``)
        records the stretch as checked quiet and clears actions from it.
        """
        a, b = int(start_pad), int(end_pad)
        if not (0 <= a < b <= self.n_frames):
            raise ValidationError(f"Labeller.mark: pad frames [{a}, {b}) must lie in [0, {self.n_frames}) "
                                  "and be non-empty")
        new = Mark(label, a, b)
        kept: list[Mark] = []
        for m in self._marks:
            if m.end <= a or m.start >= b:
                kept.append(m)
                continue
            if m.start < a:
                kept.append(Mark(m.label, m.start, a))
            if m.end > b:
                kept.append(Mark(m.label, b, m.end))
        kept.append(new)
        kept.sort(key=lambda m: m.start)
        self._marks = kept
        return kept.index(new)

    def remove(self, index: int) -> Mark:
        """Remove mark ``index`` of :meth:`marks` (its stretch becomes quiet standing)."""
        if not (-len(self._marks) <= int(index) < len(self._marks)):
            raise IndexError(f"Labeller.remove: no mark {index} (there are {len(self._marks)})")
        return self._marks.pop(int(index))

    def suggest(self, threshold: float | None = None, padding: int | None = None,
                min_length: int | None = None) -> tuple[tuple[int, int], ...]:
        """Proposed action stretches ``[start, end)``: runs of activity above the threshold (§5).

        See :func:`active_runs`; kept in ``self.suggestions``.
        """
        self.suggestions = tuple(active_runs(self.activity, self.threshold if threshold is None else threshold,
                                             self.padding if padding is None else padding,
                                             self.min_length if min_length is None else min_length))
        self._next = 0
        return self.suggestions

    def accept(self, index: int, label: str) -> int:
        """Mark suggestion ``index`` with ``label``."""
        a, b = self.suggestions[index]
        return self.mark(a, b, label)

    def segments(self) -> tuple[Segment, ...]:
        """The marks tiled with quiet standing, in motion frames (pad frame i -> motion frames 5i..)."""
        return tile_segments(self._marks, self.n_frames, self.take.motion.n_frames, self.take.ratio)

    def labelled_take(self) -> Take:
        """The take with the new segments."""
        return replace(self.take, segments=self.segments())

    def save(self, path: str | Path) -> Path:
        """Write the labelled take as a one-take database (atomic, :meth:`footsee.database.Database.save`)."""
        db = Database((self.labelled_take(),), name=self.take.name,
                      meta=(("labelled_with", "footsee.viz.widgets.Labeller"),))
        return db.save(path)

    def set_frame(self, i: int) -> int:
        return self._scrub_to(i)

    def set_selection(self, start_pad: int, end_pad: int) -> tuple[int, int]:
        a = int(np.clip(start_pad, 0, self.n_frames))
        b = int(np.clip(end_pad, a, self.n_frames))
        self.selection = (a, b)
        return self.selection

    # -- figures ----------------------------------------------------------------------
    def figure_timeline(self, fig=None, cursor: bool = True):
        """Activity with the threshold, the marks, the suggestions (hatched), the selection and the cursor."""
        fig = _new_figure((10.0, 3.0)) if fig is None else fig
        fig.clear()
        ax = fig.add_subplot()
        segs = [(m.label, m.start, m.end) for m in self._marks]
        plot_activity_timeline(self.activity, self.threshold, segs, None, self.rate, ax=ax,
                               title=f"{self.take.name}: {sum(not m.label == QUIET for m in self._marks)} actions "
                                     f"marked, {len(self.suggestions)} suggestions")
        for a, b in self.suggestions:
            ax.axvspan(a / self.rate, b / self.rate, facecolor="none", edgecolor=(0.4, 0.4, 0.4), hatch="//",
                       linewidth=0.0, gid="suggestion")
        a, b = self.selection
        if b > a:
            ax.axvspan(a / self.rate, b / self.rate, color=(0.2, 0.5, 1.0), alpha=0.15, gid="selection")
        return self._finish_timeline(fig, ax, cursor)

    def figure_view(self, fig=None):
        """The take's pressure at the scrub position beside its pose (motion frame 5 i)."""
        i = self.frame
        title = (f"pad frame {i} ({i / self.rate:.2f} s), motion frame {i * self.take.ratio}, "
                 f"activity {self.activity[i]:.3g}")
        fig = _new_figure((7.0, 3.4)) if fig is None else fig
        return _draw_take_view(fig, self.take, self.features, self._take_positions(), i, title,
                               self.renderer, self.view)

    # -- widget -----------------------------------------------------------------------
    def current_label(self) -> str:
        """The class key the dropdowns spell."""
        c = self.controls
        return class_key(c.type.value, c.side.value, c.extent.value)

    def _redraw(self, timeline: bool = True, view: bool = False) -> None:
        c = self.controls
        if timeline or self._raster is None:
            fig = self._figs["timeline"] = self.figure_timeline(self._figs.get("timeline"), cursor=False)
            self._raster = _RasterTimeline(fig, fig.axes[0], self.rate)
        c.timeline.value = self._raster.png(self.frame)
        if view:
            self._figs["view"] = self.figure_view(self._figs.get("view"))
            c.view.value = _png(self._figs["view"])

    def _refresh_marks(self) -> None:
        c = self.controls
        c.marks.options = [(f"{n}: {m}", n) for n, m in enumerate(self._marks)]
        c.marks.value = c.marks.options[0][1] if self._marks else None

    def widget(self, path: str | Path | None = None):
        """An ipywidgets layout: scrub slider, segment range, type/side/extent, Mark/Suggest/Remove/Save.

        ``path``: where Save writes (default ``data/labels/<take>.fsdb``, see
        :func:`footsee.paths.data_dir`). The range slider selects pad frames
        ``[start, end)``. Suggest moves the
        range (and the scrub) to the next proposed stretch. The controls are
        also in ``self.controls``; ``button.click()`` runs a button from code.
        """
        if self._layout is not None:
            return self._layout
        import ipywidgets as w

        opts = label_options()
        types = list(opts)
        t0 = "kick" if "kick" in opts else types[0]
        s0 = next(iter(opts[t0]))
        save_to = Path(path) if path is not None else data_dir() / "labels" / f"{self.take.name}.fsdb"
        wide = w.Layout(width="95%")
        c = LabellerControls(
            scrub=w.IntSlider(value=self.frame, min=0, max=self.n_frames - 1, description="pad frame",
                              continuous_update=False, layout=wide),
            span=w.IntRangeSlider(value=self.selection, min=0, max=self.n_frames, description="[start, end)",
                                  continuous_update=False, layout=wide),
            type=w.Dropdown(options=types, value=t0, description="type"),
            side=w.Dropdown(options=list(opts[t0]), value=s0, description="side"),
            extent=w.Dropdown(options=list(opts[t0][s0]), description="extent"),
            marks=w.Dropdown(options=[], description="marks"),
            mark=w.Button(description="Mark", button_style="primary"),
            suggest=w.Button(description="Suggest"),
            remove=w.Button(description="Remove"),
            save=w.Button(description="Save", button_style="success"),
            path=w.Text(value=str(save_to), description="save to"),
            status=w.Label(value=""),
            timeline=w.Image(format="png"),
            view=w.Image(format="png"),
            output=w.Output(),
        )
        self.controls = c

        def on_type(change):
            sides = list(opts[change["new"]])
            c.side.options = sides
            c.side.value = sides[0]
            c.extent.options = list(opts[change["new"]][c.side.value])

        def on_side(change):
            if change["new"] is not None:
                c.extent.options = list(opts[c.type.value][change["new"]])

        def on_scrub(change):
            with c.output:
                self.set_frame(change["new"])
                self._redraw(timeline=False, view=True)

        def on_span(change):
            with c.output:
                self.set_selection(*change["new"])
                self._redraw()

        def on_mark(_b):
            with c.output:
                a, b = c.span.value
                label = self.current_label()
                n = self.mark(a, b, label)
                self._refresh_marks()
                c.marks.value = n
                c.status.value = f"marked {self._marks[n]}"
                self._redraw()

        def on_suggest(_b):
            with c.output:
                if not self.suggestions:
                    self.suggest()
                if not self.suggestions:
                    c.status.value = f"no activity above the threshold {self.threshold:.3g}"
                    return
                n = self._next % len(self.suggestions)
                self._next = n + 1
                a, b = self.suggestions[n]
                c.status.value = f"suggestion {n + 1}/{len(self.suggestions)}: pad frames [{a}, {b})"
                c.span.value = (a, b)
                c.scrub.value = a

        def on_remove(_b):
            with c.output:
                if c.marks.value is None:
                    c.status.value = "nothing to remove"
                    return
                m = self.remove(c.marks.value)
                self._refresh_marks()
                c.status.value = f"removed {m}"
                self._redraw()

        def on_save(_b):
            with c.output:
                p = self.save(c.path.value)
                c.status.value = f"saved {len(self.segments())} segments to {p}"

        c.type.observe(on_type, names="value")
        c.side.observe(on_side, names="value")
        c.scrub.observe(on_scrub, names="value")
        c.span.observe(on_span, names="value")
        c.mark.on_click(on_mark)
        c.suggest.on_click(on_suggest)
        c.remove.on_click(on_remove)
        c.save.on_click(on_save)
        self._refresh_marks()
        self._redraw(view=True)
        self._layout = w.VBox([
            c.timeline, c.scrub, c.span,
            w.HBox([c.type, c.side, c.extent]),
            w.HBox([c.mark, c.suggest, c.marks, c.remove]),
            w.HBox([c.path, c.save]), c.status, c.view, c.output,
        ])
        return self._layout
