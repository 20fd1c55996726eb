"""The labelling tool (notebook 08): mark quiet and action stretches of a captured take (§4.1).

The labelling tool turns a captured take into a database take (§4.1: the
recording "is segmented into quiet and action stretches"): the researcher marks
action stretches in pad frames with a type, side and extent; quiet standing
fills the gaps; stretches where the activity score (§5) stays above the
threshold are proposed as actions (:func:`footsee.runs.active_runs`).

A state object with plain methods -- :class:`Labeller` (``mark``, ``suggest``,
``remove``, ``segments``, ``save``) that tests and scripts drive without a
browser -- and ``widget()``, which lays ipywidgets controls over it. An
``Output`` widget collects messages and the tracebacks of failed callbacks.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..database import Database, Take
from ..errors import ValidationError
from ..features import FeatureParams
from ..labels import QUIET, Segment, all_classes, class_key, parse_class
from ..normalization import NormalizationParams, normalize
from ..paths import data_dir
from ..pipeline import FootSeeModel, take_features
from ..recognition import LabelledFeatures, QuietModel, RecognitionParams, activity_score, quiet_model
from ..runs import active_runs
from .curves import plot_activity_timeline
from .scrub import RasterTimeline, TakeScrubber, draw_take_view, new_figure, one_take, png_bytes

__all__ = ["Mark", "tile_segments", "label_options", "LabellerControls", "Labeller", "LABELLER_FEATURES",
           "active_runs"]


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


class Labeller(TakeScrubber):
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
        self.take = one_take(take)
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
        self._raster: RasterTimeline | None = None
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
        fig = new_figure((10.0, 3.0)) if fig is None else fig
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
        fig = new_figure((7.0, 3.4)) if fig is None else fig
        return draw_take_view(fig, self.take, self.features, self._take_positions(), i, title,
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
            self._raster = RasterTimeline(fig, fig.axes[0], self.rate)
        c.timeline.value = self._raster.png(self.frame)
        if view:
            self._figs["view"] = self.figure_view(self._figs.get("view"))
            c.view.value = png_bytes(self._figs["view"])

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
