"""Motion recognition from pad features: quiet model, onset search, monitoring (§5, eqs. 1-2).

Scope: given a database of pad-rate feature streams with labelled segments,
decide online -- one pad frame at a time, with ``k`` frames of look-ahead --
when the user starts an action, which database action it is, how fast the user
performs it (timewarp) and when it ends.

The pieces, named as in the paper:

* :func:`mahalanobis_sq` -- ``d`` of eq. 1 with the diagonal covariance of all
  database features (:func:`database_variance`);
* :func:`quiet_model` / :func:`activity_score` -- quiet standing as
  ``N(mu, sigma^2)``; ``s_i`` is the squared Mahalanobis distance of frame ``i``
  to ``mu`` under the quiet variances; above the chi-square threshold
  (:func:`activity_threshold`) something happens;
* :func:`hat_weights`, :func:`feature_window`, :func:`window_distance` -- the
  window ``X_i = (x_{i-l} ... x_{i+k})`` and ``D`` of eq. 2;
* :func:`onset_templates`, :func:`quiet_template` -- the database windows the
  user's window is compared with, and the quiet-standing pseudo-template that
  rejects false positives;
* beyond the paper, the onset search's alignment tolerance and deferred
  commitment (``RecognitionParams.onset_shifts``, ``commit_ratio``,
  ``max_defer``): compare with the database windows a few frames around the
  onset, and wait while the best match is not clearly better than another
  label's, until the footwork tells;
* :func:`build_model` -- all of the above fitted once on a database;
* :func:`initial_state`, :func:`step`, :func:`finish` -- the online recognizer
  as a pure streaming function; :func:`recognize` the batch path (identical
  events).

Clocks: everything here counts *pad* frames. A decision about frame ``i`` is
made when frame ``i + k`` arrives (``Event.decided_at``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from functools import cached_property, lru_cache
from typing import Iterable, Sequence

import numpy as np
from scipy.stats import chi2

from .errors import ValidationError
from .labels import QUIET, Segment
from .matchers import MATCHERS, Matcher, inverse_variance, make_matcher

__all__ = [
    "RecognitionParams",
    "LabelledFeatures",
    "QuietModel",
    "OnsetTemplate",
    "RecognitionModel",
    "Event",
    "RecognizerState",
    "EVENT_KINDS",
    "DECISION_KINDS",
    "mahalanobis_sq",
    "database_variance",
    "activity_threshold",
    "quiet_model",
    "activity_score",
    "hat_weights",
    "label_scores",
    "feature_window",
    "feature_windows",
    "window_distance",
    "quiet_template",
    "onset_frame",
    "onset_templates",
    "tempo_variant",
    "build_model",
    "initial_state",
    "step",
    "finish",
    "recognize",
]

EVENT_KINDS = ("start", "rejected", "warp", "research", "switch", "end")
#: the kinds that commit to an action label (what evaluation counts)
DECISION_KINDS = ("start", "switch")


# ---------------------------------------------------------------------------------------
# parameters and data
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RecognitionParams:
    """Every setting of the recognizer (defaults: the paper's, §5, unless noted).

    The measured figures below were taken before the COP-offset features
    (``FeatureParams.offset_features``, :mod:`footsee.features`) joined the
    default vector; the current rates are in ``figures/real_mocap_table.csv``.

    Windows and activity (§5)
        ``look_back`` l = 6 and ``look_ahead`` k = 10 pad frames;
        ``activity_quantile`` 0.999 of chi-square with as many degrees of
        freedom as used feature dimensions (the paper's 10 -> 29.59; 14 with
        the default load and COP-offset features -> 36.12), or a fixed
        ``activity_threshold``; ``min_variance``: database variances at or below
        it mark a dimension as uninformative (ignored in eq. 1);
        ``quiet_variance_floor``: quiet variances are at least this fraction of
        the database variance (quiet standing can leave a feature exactly
        constant; without a floor any change of it would be infinitely active).
        Default 0.01 (was 1e-4): a quiet standard deviation of at least a
        tenth of the database's. The load features barely move in quiet
        standing, so under the old floor a little sway made frames "active"
        (3 % of the default database's quiet frames, 7.6 % of HDM05's, above
        the threshold) and triggered searches before the action. Measured
        (hat, floor 1e-4 -> 0.001 / 0.003 / 0.01 / 0.03 / 0.1): default
        benchmark 0.47 -> 0.49 / - / 0.61 / 0.64 / 0.63 (false alarms 3 -> 3 / - / 3 / 1 / 0);
        HDM05 same subject 0.567 -> - / 0.570 / 0.578 / 0.574 / -, cross
        subject (``label_neighbours = 3``) 0.339 -> - / 0.339 / 0.339 /
        0.336 / -.
    Triggering
        ``refractory_frames``: after a rejection or an end, this many decision
        frames pass before a new search (so one disturbance triggers once).
    Search
        ``matcher``: ``"hat"`` (eq. 2), ``"dtw"`` or ``"frame"``
        (:mod:`footsee.matchers`); ``dtw_window`` its band.
        ``cop_prefilter`` (§5's pre-filter, off by default): an onset template
        is considered only when the direction of its window's hat-weighted mean
        COP velocity (dims ``cop_dims``, whitened) agrees with the user's:
        cosine >= ``cop_min_cos``; directions shorter than ``cop_min_speed``
        (whitened units) count as undefined and always agree. The quiet template
        is always considered.
        ``force_first_template``: a debugging/what-if hook: the first onset
        search returns this template index (``len(templates)`` = quiet).
    Monitoring during playback
        ``normalizer``: how ``D`` is normalized, ``D / (s_i + s_i')``.
        ``"window"`` (default, changed from the paper's literal reading):
        ``s`` measured in the metric of ``D`` -- ``S_i = sum_j w_j d(x_{i+j}, mu)``
        -- so the ratio is scale free and lies in [0, 2]; ``"frame"``: the
        paper's activity scores ``s_i + s_i'`` (quiet variances), whose ratio to
        ``D`` carries the arbitrary factor quiet/database variance. Measured
        (``benchmarks/bench_recognition.py --quality``, synthetic streams,
        before the tempo variants):
        right vs wrong alignments separate with AUC 0.997 / 0.911 ("window")
        against 0.971 / 0.861 ("frame") on an easy / hard data set, and the best
        threshold stays at 0.3-0.6 for "window" but moves tenfold
        (0.010 -> 0.107) for "frame". ``mismatch_threshold`` on that ratio,
        ``mismatch_frames`` consecutive frames above it (while the user or the
        database frame is active) trigger a re-search.
    Label scores (beyond the paper)
        ``label_neighbours`` k: when the nearest template is an action's,
        the onset search scores each action label by the mean of its k
        smallest template distances (:func:`label_scores`: as many for every
        label; a recorded action counts once, by its nearest tempo variant)
        and takes the label with the lowest score, then that label's
        nearest template; the commit margin compares that score with the
        next label's (or the quiet template's distance, if smaller), and the
        ``start`` event's ``distance`` is the label score. Quiet against
        action stays the nearest template's call; the re-search is not
        affected. ``1`` (default)
        is the paper's nearest template. Where the database holds several
        performers and the user is none of them, the single nearest
        template is often one performer's idiosyncrasy; voting over a
        label's k nearest pools them. Measured (hat matcher, the HDM05
        sessions of ``experiments/real_mocap.py`` through
        :func:`footsee.protocols.run_protocol`, the other defaults as
        committed): cross subject 0.30 -> 0.33 / 0.35 / 0.37 for k = 2 / 3
        / 4 (footwork 0.49 -> 0.53 / 0.55 / 0.56), but same subject 0.58 ->
        0.51 (k = 3), where the nearest example of the same performer is the
        best guide; the default benchmark does not change (one class has a
        single example, which caps k at 1). So k = 1 stays the default, and
        :func:`footsee.protocols.default_params` uses k = 3 for the
        cross-subject and train/test evaluations (``footsee evaluate
        --train-mocap/--test-mocap``; ``--label-neighbours`` overrides).
    Tempo variants (beyond the paper)
        ``tempo_variants``: rates ``r`` (default ``(0.8, 1.25)``); every
        database take is added once per rate as performed ``r`` times as
        fast (:func:`tempo_variant`: features resampled at ``i r``, the COP
        velocity ``cop_dims`` times ``r``), so each action has onset (and
        segment) templates at 0.8x, 1x and 1.25x its recorded tempo. The
        paper warps only once an action plays; at the onset a user faster or
        slower than the database meets templates whose look-ahead frames are
        out of step with his (a kick's lift-off falls outside the window and
        its weight shift reads as a weight transfer). The covariance, the
        quiet model and the threshold come from the recorded takes alone;
        events about a variant are told in its recorded take's clock
        (``take_id`` the recorded take, ``take_frame`` times ``r``,
        ``warp_rate`` starting at ``r``), so the avatar plays the recorded
        motion at the user's tempo. ``()``: the recorded takes only. Measured
        (hat matcher, other defaults as committed): default benchmark 0.61 ->
        0.67 (false alarms 3 -> 5; DTW matcher 0.63 -> 0.70); HDM05
        (``figures/real_mocap_table.csv``, raw features) same subject 0.578
        -> 0.592 (footwork 0.750 -> 0.756, false alarms 38 -> 40), cross
        subject (label scores over 3 recorded actions) 0.354 -> 0.372
        (footwork 0.551 -> 0.590); DTW same subject 0.588 -> 0.603 (footwork
        0.782 -> 0.756), cross 0.350 -> 0.350. Other rates on the
        default benchmark: (0.85, 1.18) 0.67, (0.75, 1.33) 0.69, (0.8, 0.9,
        1.11, 1.25) 0.68, (0.7, 0.85, 1.18, 1.4) 0.69; on cached HDM05
        sessions (0.75, 1.33) lowered the same-subject rate (0.585 -> 0.563,
        footwork 0.756 -> 0.744) where (0.8, 1.25) raised it (-> 0.599 /
        0.776). The wider pairs help the synthetic test performer, who is
        1.2x slower than the database's by design, not the real performers,
        so the symmetric pair 0.8 = 1 / 1.25 stays. With the variants a
        higher activity threshold helps the default benchmark (50: 0.73, 100:
        0.69 before the COP offsets, 0.73 / 0.71 with them;
        ``figures/sweep_threshold.csv``) but not HDM05 (50: same
        subject 0.599 -> 0.567, cross unchanged, cached sessions), so the
        chi-square default stays. The templates triple:
        the onset search and the model building take about three times as
        long (the per-frame figures: ``benchmarks/bench_recognition.py``).
    Timewarp
        The rate ``r`` is database frames advanced per pad frame (a user at 0.7x
        the database speed gets r = 0.7). It is searched in the clock of the
        template playing, so with tempo variants the reported rate (in the
        recorded take's clock) ranges over ``[min(1, variants) warp_min,
        max(1, variants) warp_max]``. Every ``warp_interval`` frames the
        recent user frames ``u in [max(start - l, i - warp_window), i + k]`` are
        compared, frame by frame (eq. 1, mean), with the database at
        ``p + delta + r (u - i)`` (linear interpolation between database frames)
        for ``r`` on a geometric grid of ``warp_steps`` values in
        [``warp_min``, ``warp_max``] and ``delta`` in ``+-warp_offsets`` (step
        ``warp_offset_step``); the best pair is taken when it lowers the cost of
        the current alignment by at least the fraction ``warp_gain`` and changes
        the rate by at least ``warp_min_change`` (relative). The re-search first
        tries the same action with ``+-research_offsets``.
    Re-search and end
        ``research_positions``: ``"segment"`` (default) compares the user window
        with the database windows at every frame of every action segment
        (the user is mid-action, onset windows would be misaligned) plus the
        quiet template; ``"onset"`` uses the onset templates only.
        ``end_hold``: when the database segment has ended but the user is still
        active, wait at most this many frames for quiet before ending anyway.
    Onset alignment and deferred commitment (beyond the paper; defaults changed, see below)
        ``onset_shifts = (lo, hi)``: alignment tolerance of the onset search.
        The user's window at the trigger frame is compared with each database
        action's windows at ``onset + delta`` for every ``delta`` in
        ``lo..hi`` (the windows at every segment position, as the re-search
        uses; positions are clipped to the action's segment), the best
        per template counts (ties: smallest ``|delta|``), and the ``start``
        event's ``take_frame`` is the matched position. Detection jitter and a
        re-trigger a few frames after a rejection then no longer misalign the
        windows. ``(0, 0)``: the paper's single onset window.
        ``commit_ratio``, ``max_defer``: "wait until the footwork tells".
        When the best template's margin over the best template of another
        label (the quiet pseudo-template included) is small --
        ``runner_up / best < commit_ratio`` -- no ``start`` is emitted yet: the
        trigger stays pending and at each following frame ``i = i0 + m`` the
        user's window at ``i`` is compared with every action's windows at
        ``onset + m`` (``+- onset_shifts``) and the quiet template, until the
        margin is large enough or ``m = max_defer`` (then the best commits).
        The quiet template can still reject (a ``rejected`` event at ``i``).
        The ``start`` is about frame ``i`` (``decided_at = i + k``) with
        ``take_frame`` aligned to ``i``, so the avatar joins the action
        mid-way; the output latency stays ``k + 2`` frames. ``max_defer = 0``
        or ``commit_ratio = 1`` is the paper's immediate commitment; with
        ``onset_shifts = (0, 0)`` and ``tempo_variants = ()`` as well the
        recognizer is exactly the paper's. A trigger still pending when the stream ends emits nothing.

        Defaults (paper -> chosen): ``onset_shifts`` (0, 0) -> (-2, 4),
        ``commit_ratio`` 1 -> 1.5, ``max_defer`` 0 -> 12 frames (1 s). Why:
        the footwork that tells classes apart often comes after the 0.83 s
        look-ahead (a kick's leg lift 1-1.5 s after the first weight shift).
        Measured (``benchmarks/bench_recognition_quality.py``, matcher
        ``hat``, rate as the paper counts it, paper -> chosen; these
        figures on the paper's 10-vector -- with the default load features
        of :mod:`footsee.features` the default benchmark goes 0.22 -> 0.47,
        false alarms 7 -> 3, and with the quiet-variance floor 0.01 as well
        0.23 -> 0.61, false alarms 8 -> 3): the
        procedural default data, same subject (n = 50, two sessions of the
        database's performer then drawn from seeds 7101-7102) 0.44 -> 0.66 (raw
        features) and 0.42 -> 0.64 (quiet normalization), false alarms
        17 -> 14 and 22 -> 20; cross subject (n = 100) 0.26 -> 0.22 (raw; the
        quiet model fits the other body badly, so most first decisions are
        re-search switches, which these settings do not touch) and 0.20 ->
        0.32 (quiet), false alarms 102 -> 68 and 95 -> 59. HDM05 real takes
        (``experiments/real_mocap.py``): same subject 0.43 -> 0.54 (raw) and
        0.33 -> 0.41 (quiet), cross subject 0.25 -> 0.29 and 0.22 -> 0.28,
        false alarms lower in all four. The mean first decision comes
        0.15-0.33 s after the labelled onset with the paper's setting,
        0.2-0.55 s (default data) and 0.6-0.95 s (HDM05) with the chosen one;
        the output latency is unchanged. Shifts alone gain
        less (same subject 0.54 / 0.56; HDM05 0.46 / 0.37); ``commit_ratio``
        1.2 commits earlier with more false alarms and a lower rate on the
        default data; 2.0, ``max_defer`` 16-20 and waiting always
        (``commit_ratio = inf``) lose on HDM05. The paper's values reproduce
        the paper's recognizer exactly (tested).
    """

    look_back: int = 6
    look_ahead: int = 10
    activity_quantile: float = 0.999
    activity_threshold: float | None = None
    min_variance: float = 0.0
    quiet_variance_floor: float = 0.01
    refractory_frames: int = 3
    matcher: str = "hat"
    dtw_window: int | None = None
    cop_prefilter: bool = False
    cop_dims: tuple[int, int] = (0, 1)
    cop_min_cos: float = 0.0
    cop_min_speed: float = 0.5
    force_first_template: int | None = None
    normalizer: str = "window"
    mismatch_threshold: float = 0.5
    mismatch_frames: int = 3
    warp_min: float = 0.5
    warp_max: float = 2.0
    warp_steps: int = 29
    warp_window: int = 16
    warp_offsets: float = 2.0
    warp_offset_step: float = 0.5
    warp_gain: float = 0.1
    warp_min_change: float = 0.05
    warp_interval: int = 1
    research_offsets: float = 6.0
    research_positions: str = "segment"
    end_hold: int = 10
    onset_shifts: tuple[int, int] = (-2, 4)
    commit_ratio: float = 1.5
    max_defer: int = 12
    label_neighbours: int = 1
    tempo_variants: tuple[float, ...] = (0.8, 1.25)

    def __post_init__(self) -> None:
        def need(cond: bool, msg: str) -> None:
            if not cond:
                raise ValidationError(f"RecognitionParams: {msg}")

        need(int(self.look_back) == self.look_back and self.look_back >= 0, f"look_back must be an int >= 0, got {self.look_back}")
        need(int(self.look_ahead) == self.look_ahead and self.look_ahead >= 0, f"look_ahead must be an int >= 0, got {self.look_ahead}")
        need(0.0 < self.activity_quantile < 1.0, f"activity_quantile must be in (0, 1), got {self.activity_quantile}")
        need(self.activity_threshold is None or self.activity_threshold > 0, "activity_threshold must be > 0 or None")
        need(self.min_variance >= 0, "min_variance must be >= 0")
        need(self.quiet_variance_floor >= 0, "quiet_variance_floor must be >= 0")
        need(self.refractory_frames >= 0, "refractory_frames must be >= 0")
        need(self.matcher in MATCHERS, f"matcher must be one of {sorted(MATCHERS)}, got {self.matcher!r}")
        need(len(self.cop_dims) == 2 and self.cop_dims[0] != self.cop_dims[1], f"cop_dims must be two distinct indices, got {self.cop_dims}")
        need(-1.0 <= self.cop_min_cos <= 1.0, "cop_min_cos must be in [-1, 1]")
        need(self.cop_min_speed >= 0, "cop_min_speed must be >= 0")
        need(self.normalizer in ("window", "frame"), f"normalizer must be 'window' or 'frame', got {self.normalizer!r}")
        need(self.mismatch_threshold > 0, "mismatch_threshold must be > 0")
        need(self.mismatch_frames >= 1, "mismatch_frames must be >= 1")
        need(0 < self.warp_min <= 1.0 <= self.warp_max, f"need 0 < warp_min <= 1 <= warp_max, got {self.warp_min}, {self.warp_max}")
        need(self.warp_steps >= 2, "warp_steps must be >= 2")
        need(self.warp_window >= 0, "warp_window must be >= 0")
        need(self.warp_offsets >= 0 and self.research_offsets >= 0, "warp/research offsets must be >= 0")
        need(self.warp_offset_step > 0, "warp_offset_step must be > 0")
        need(0 <= self.warp_gain < 1, "warp_gain must be in [0, 1)")
        need(self.warp_min_change >= 0, "warp_min_change must be >= 0")
        need(self.warp_interval >= 1, "warp_interval must be >= 1")
        need(self.research_positions in ("segment", "onset"), "research_positions must be 'segment' or 'onset'")
        need(self.end_hold >= 0, "end_hold must be >= 0")
        sh = tuple(self.onset_shifts)
        need(len(sh) == 2 and all(int(v) == v for v in sh) and sh[0] <= 0 <= sh[1],
             f"onset_shifts must be two ints (lo, hi) with lo <= 0 <= hi, got {self.onset_shifts}")
        need(self.commit_ratio >= 1.0, f"commit_ratio must be >= 1, got {self.commit_ratio}")
        need(int(self.max_defer) == self.max_defer and self.max_defer >= 0,
             f"max_defer must be an int >= 0, got {self.max_defer}")
        need(int(self.label_neighbours) == self.label_neighbours and self.label_neighbours >= 1,
             f"label_neighbours must be an int >= 1, got {self.label_neighbours}")
        object.__setattr__(self, "label_neighbours", int(self.label_neighbours))
        tv = tuple(float(r) for r in self.tempo_variants)
        need(all(np.isfinite(r) and r > 0 and r != 1.0 for r in tv) and len(set(tv)) == len(tv),
             f"tempo_variants must be distinct positive rates other than 1, got {self.tempo_variants}")
        object.__setattr__(self, "tempo_variants", tv)
        object.__setattr__(self, "cop_dims", tuple(int(c) for c in self.cop_dims))
        object.__setattr__(self, "onset_shifts", tuple(int(v) for v in sh))
        object.__setattr__(self, "max_defer", int(self.max_defer))

    @property
    def defers(self) -> bool:
        """Whether a weak onset match may wait (``max_defer > 0`` and ``commit_ratio > 1``)."""
        return self.max_defer > 0 and self.commit_ratio > 1.0

    @property
    def aligned_search(self) -> bool:
        """Whether the onset search uses the segment windows (shifts or deferral on)."""
        return tuple(self.onset_shifts) != (0, 0) or self.defers

    @property
    def window_length(self) -> int:
        return self.look_back + self.look_ahead + 1

    def to_dict(self) -> dict:
        """JSON-ready dict of all settings."""
        d = asdict(self)
        d["cop_dims"] = list(self.cop_dims)
        d["onset_shifts"] = list(self.onset_shifts)
        d["tempo_variants"] = list(self.tempo_variants)
        return d


#: the fields a model's templates and matchers depend on (must agree between model and state)
_MODEL_FIELDS = ("look_back", "look_ahead", "activity_quantile", "activity_threshold", "min_variance",
                 "quiet_variance_floor", "matcher", "dtw_window", "cop_dims", "research_positions", "tempo_variants")


@dataclass(frozen=True, eq=False)
class LabelledFeatures:
    """One database take in the pad clock: features and labelled segments.

    ``features``: (T, D) pad-rate feature vectors (the paper: D = 10,
    ``[cop_vx, cop_vz, area_left, area_right, hu1..hu6]``; the workbench's
    default adds ``load_share_left, load_total`` and ``cop_offset_x,
    cop_offset_z``: D = 14, :mod:`footsee.features`). ``segments``: the
    take's labelled :class:`~footsee.labels.Segment` s; only ``pad_start`` /
    ``pad_end`` are used (``pad_end`` beyond ``T`` is clipped to ``T``).
    """

    take_id: str
    features: np.ndarray
    segments: tuple[Segment, ...] = ()

    def __post_init__(self) -> None:
        x = np.asarray(self.features, dtype=float)
        if x.ndim != 2 or x.shape[0] == 0 or x.shape[1] == 0:
            raise ValidationError(f"take {self.take_id!r}: features must be (T, D) with T, D > 0, got shape {x.shape}")
        bad = ~np.isfinite(x)
        if bad.any():
            r, c = np.argwhere(bad)[0]
            raise ValidationError(f"take {self.take_id!r}: feature [{r}, {c}] is {x[r, c]} (NaN/inf not allowed)")
        segs = tuple(self.segments)
        for s in segs:
            if not isinstance(s, Segment):
                raise ValidationError(f"take {self.take_id!r}: segments must be Segment, got {type(s).__name__}")
            if s.pad_start >= x.shape[0]:
                raise ValidationError(
                    f"take {self.take_id!r}: segment {s.label} starts at pad frame {s.pad_start}, take has {x.shape[0]}")
        x.setflags(write=False)
        object.__setattr__(self, "features", x)
        object.__setattr__(self, "segments", segs)

    @property
    def n_frames(self) -> int:
        return self.features.shape[0]

    def pad_range(self, seg: Segment) -> tuple[int, int]:
        """``[pad_start, pad_end)`` clipped to the take."""
        return seg.pad_start, min(seg.pad_end, self.n_frames)


@dataclass(frozen=True, eq=False)
class QuietModel:
    """Quiet standing as N(mean, diag(variance)); ``threshold`` on the activity score (§5)."""

    mean: np.ndarray
    variance: np.ndarray
    threshold: float
    dof: int


@dataclass(frozen=True, eq=False)
class OnsetTemplate:
    """A database action's onset window (§5).

    ``onset`` is the take pad frame aligned with the window's ``j = 0``;
    ``segment_start``/``segment_end`` the segment's pad range ``[start, end)``.
    """

    label: str
    take_id: str
    take_index: int
    segment_index: int
    onset: int
    segment_start: int
    segment_end: int
    window: np.ndarray


@dataclass(frozen=True, eq=False)
class RecognitionModel:
    """Everything fitted on a database; read only, shared by recognizer states.

    ``matcher`` holds the onset templates followed by the quiet template (index
    ``len(templates)``); ``research_matcher`` the windows at every position of
    every action segment (``research_index[m] = (template, take frame)``) plus
    the quiet template last (``research_positions = "onset"``: the onset
    templates again). ``position_matcher`` always holds the windows at every
    segment position plus the quiet template (the same object as
    ``research_matcher`` under ``"segment"``), for the aligned onset search
    (``onset_shifts``, ``max_defer``); ``template_spans[n] = (first row,
    onset, segment_start, segment_end)`` locates template ``n``'s rows in it
    (contiguous, one per segment frame). ``offset_matchers[o - lo]``: the
    windows at ``onset + o`` (clipped to the segment) of every template, quiet
    last, for ``o`` in ``offset_range = (lo, hi)`` -- the offsets the model's
    ``onset_shifts`` and ``max_defer`` reach (empty when they are off); the
    same distances as ``position_matcher``, for a fraction of the rows
    (runtime settings reaching further fall back to ``position_matcher``).
    ``takes`` (and ``activity``) are the recorded takes followed by their
    tempo variants (``RecognitionParams.tempo_variants``);
    ``take_sources[n] = (recorded take index, rate)`` for each of them
    (``(n, 1.0)`` for a recorded take). ``template_groups[n]``: the recorded
    action (take and segment) template ``n`` was cut from, the same number
    for its tempo variants; ``group_labels`` their labels.
    """

    params: RecognitionParams
    variance: np.ndarray
    quiet: QuietModel
    takes: tuple[LabelledFeatures, ...]
    activity: tuple[np.ndarray, ...]
    templates: tuple[OnsetTemplate, ...]
    quiet_window: np.ndarray
    weights: np.ndarray
    matcher: Matcher
    research_matcher: Matcher
    research_index: np.ndarray
    template_cop: np.ndarray
    inv_variance: np.ndarray
    quiet_inv: np.ndarray
    position_matcher: Matcher | None = None
    template_spans: np.ndarray | None = None
    offset_matchers: tuple[Matcher, ...] = ()
    offset_range: tuple[int, int] = (0, -1)
    take_sources: tuple[tuple[int, float], ...] = ()
    template_groups: np.ndarray | None = None
    group_labels: tuple[str, ...] = ()

    @property
    def n_features(self) -> int:
        return self.variance.shape[0]

    @property
    def quiet_index(self) -> int:
        return len(self.templates)

    @property
    def n_recorded(self) -> int:
        """How many of ``takes`` are recorded (the rest are tempo variants)."""
        return sum(1 for n, (src, _) in enumerate(self.take_sources) if src == n) if self.take_sources else len(self.takes)

    @cached_property
    def _source_by_id(self) -> dict[str, tuple[str, float]]:
        return {t.take_id: (self.takes[src].take_id, r) for t, (src, r) in zip(self.takes, self.take_sources)}

    def source_of(self, take_id: str) -> tuple[str, float]:
        """``(recorded take id, its frames per frame of take_id)``: ``(take_id, 1.0)`` unless a tempo variant."""
        return self._source_by_id.get(take_id, (take_id, 1.0))

    @property
    def threshold(self) -> float:
        return self.quiet.threshold


@dataclass(frozen=True)
class Event:
    """A recognizer decision about pad frame ``frame``.

    ``kind``: ``start`` (a new action), ``rejected`` (the quiet template won),
    ``warp`` (new timewarp rate), ``research`` (a mismatch re-search kept the
    action, realigned and/or re-warped), ``switch`` (the re-search chose another
    database action), ``end`` (the database segment is over and the user quiet,
    or the re-search found quiet standing).
    ``take_frame``: database pad frame aligned with ``frame`` (fractional under a
    warp); ``warp_rate``: database frames per pad frame; ``distance``: the
    matcher's distance for search events (eq. 2 for the default matcher; with
    ``label_neighbours`` > 1 the chosen label's score, the mean of its nearest
    templates' distances), eq. 2 at the current alignment otherwise; ``normalized``: ``D / (s_i + s_i')``
    (see ``RecognitionParams.normalizer``); ``activity``: ``s_i``;
    ``decided_at``: the newest pad frame when the decision was made
    (``frame + k``); ``runner_up``: the nearest template of another label and
    its distance (search events; the next label's score with ``label_neighbours`` > 1). A deferred ``start``
    (``RecognitionParams.max_defer``) is about a frame after the trigger, its
    ``take_frame`` aligned with that frame.
    """

    frame: int
    kind: str
    label: str
    take_id: str | None
    take_frame: float | None
    warp_rate: float
    distance: float
    normalized: float
    activity: float
    decided_at: int
    runner_up: str = ""
    runner_up_distance: float = float("inf")

    @property
    def is_decision(self) -> bool:
        return self.kind in DECISION_KINDS


@dataclass(frozen=True)
class _Playback:
    template: int
    take: int
    label: str
    take_id: str
    segment_end: int
    p: float
    rate: float
    start: int
    mismatch: int = 0
    hold: int = 0
    since_warp: int = 0


@dataclass(frozen=True, eq=False)
class RecognizerState:
    """The recognizer's whole state between two pad frames (small, immutable).

    ``frames``/``act``/``base``: the last ``H`` feature vectors, their quiet
    activity ``s`` and their eq.-1 distance to ``mu`` (newest last; before the
    first frame the buffer repeats frame 0, the same edge rule as
    :func:`feature_window`). ``n``: frames received so far. ``pending``: the
    trigger frame ``i0`` of a deferred onset search (``RecognitionParams.max_defer``).
    """

    model: RecognitionModel
    params: RecognitionParams
    n: int = 0
    frames: np.ndarray | None = None
    act: np.ndarray | None = None
    base: np.ndarray | None = None
    cooldown: int = 0
    forced_done: bool = False
    play: _Playback | None = None
    pending: int | None = None

    @property
    def mode(self) -> str:
        """``"idle"``, ``"pending"`` (a trigger waits for a clear match) or ``"playing"``."""
        if self.play is not None:
            return "playing"
        return "idle" if self.pending is None else "pending"


# ---------------------------------------------------------------------------------------
# eq. 1, quiet model, activity
# ---------------------------------------------------------------------------------------
def mahalanobis_sq(x, y, variance) -> np.ndarray:
    """Squared Mahalanobis distance with a diagonal covariance (eq. 1).

    ``d(x, y) = sum_k (x_k - y_k)^2 / variance_k``, broadcast over leading
    axes; dimensions of zero variance are ignored (contribute 0).

    >>> float(mahalanobis_sq([1.0, 2.0], [0.0, 0.0], [1.0, 4.0]))
    2.0
    """
    inv = inverse_variance(np.asarray(variance, dtype=float))
    diff = np.asarray(x, dtype=float) - np.asarray(y, dtype=float)
    return np.einsum("...d,...d,d->...", diff, diff, inv)


def _all_frames(database: Sequence[LabelledFeatures]) -> np.ndarray:
    if len(database) == 0:
        raise ValidationError("the database holds no takes")
    dims = {t.features.shape[1] for t in database}
    if len(dims) != 1:
        raise ValidationError(f"database takes have different feature dimensions: {sorted(dims)}")
    return np.concatenate([t.features for t in database], axis=0)


def database_variance(database: Sequence[LabelledFeatures], min_variance: float = 0.0) -> np.ndarray:
    """Per-dimension variance over all frames of all takes (the covariance of eq. 1).

    Dimensions whose variance is ``<= min_variance`` are set to 0, which
    :func:`mahalanobis_sq` treats as "ignore".
    """
    x = _all_frames(database)
    var = x.var(axis=0)
    var[var <= min_variance] = 0.0
    return var


def activity_threshold(params: RecognitionParams, dof: int) -> float:
    """``params.activity_threshold`` or the ``activity_quantile`` of chi-square(dof) (§5).

    >>> round(activity_threshold(RecognitionParams(), 10), 2)
    29.59
    """
    if params.activity_threshold is not None:
        return float(params.activity_threshold)
    return float(chi2.ppf(params.activity_quantile, max(int(dof), 1)))


def quiet_model(database: Sequence[LabelledFeatures], variance: np.ndarray | None = None,
                params: RecognitionParams = RecognitionParams()) -> QuietModel:
    """Quiet standing as N(mu, sigma^2) from the frames of all QUIET segments (§5).

    ``variance`` is the database variance (computed when omitted); the quiet
    variance is floored at ``params.quiet_variance_floor * variance`` and is 0
    exactly where the database variance is 0 (ignored dimension).
    """
    if variance is None:
        variance = database_variance(database, params.min_variance)
    rows = []
    for t in database:
        for s in t.segments:
            if s.is_quiet:
                a, b = t.pad_range(s)
                rows.append(t.features[a:b])
    if not rows:
        raise ValidationError("the database has no QUIET segment: the quiet-standing model needs some")
    q = np.concatenate(rows, axis=0)
    mu = q.mean(axis=0)
    var = np.maximum(q.var(axis=0), params.quiet_variance_floor * variance)
    var[variance == 0] = 0.0
    if np.any(var[variance > 0] <= 0):
        raise ValidationError("quiet-standing variance is 0 in a used dimension; set quiet_variance_floor > 0")
    dof = int(np.count_nonzero(var))
    return QuietModel(mu, var, activity_threshold(params, dof), dof)


def activity_score(x, quiet: QuietModel) -> np.ndarray:
    """Activity ``s_i``: squared Mahalanobis distance of frame(s) ``x`` to the quiet mean (§5)."""
    return mahalanobis_sq(x, quiet.mean, quiet.variance)


# ---------------------------------------------------------------------------------------
# windows, eq. 2, templates
# ---------------------------------------------------------------------------------------
def hat_weights(look_back: int = 6, look_ahead: int = 10) -> np.ndarray:
    """Linear hat weights centred on ``j = 0`` for ``j = -l..k``, summing to 1 (eq. 2).

    ``w_j = 1 - |j| / (max(l, k) + 1)``, then normalized.

    >>> w = hat_weights(1, 1); [round(float(v), 3) for v in w]
    [0.25, 0.5, 0.25]
    """
    l, k = int(look_back), int(look_ahead)
    if l < 0 or k < 0:
        raise ValidationError(f"look_back and look_ahead must be >= 0, got {l}, {k}")
    j = np.arange(-l, k + 1)
    w = 1.0 - np.abs(j) / (max(l, k) + 1)
    return w / w.sum()


def feature_windows(features, centers, look_back: int = 6, look_ahead: int = 10) -> np.ndarray:
    """Windows ``X_i = (x_{i-l} .. x_{i+k})`` for every ``i`` in ``centers``: (n, l+k+1, D).

    Frames outside the take repeat the edge frame (frame 0 before the start,
    the last frame after the end) -- the same rule the streaming recognizer
    uses at the start of a stream and :func:`finish` at its end.
    """
    x = np.asarray(features, dtype=float)
    c = np.asarray(centers, dtype=int).reshape(-1)
    idx = c[:, None] + np.arange(-look_back, look_ahead + 1)[None, :]
    return x[np.clip(idx, 0, x.shape[0] - 1)]


def feature_window(features, i: int, look_back: int = 6, look_ahead: int = 10) -> np.ndarray:
    """The window ``X_i`` around frame ``i``, shape (l+k+1, D) (§5; edges repeated)."""
    return feature_windows(features, [i], look_back, look_ahead)[0]


def window_distance(a, b, variance, weights) -> np.ndarray:
    """``D(X, X') = sum_j w_j d(x_j, x'_j)`` (eq. 2); broadcasts over leading axes."""
    return mahalanobis_sq(a, b, variance) @ np.asarray(weights, dtype=float)


def quiet_template(mean, look_back: int = 6, look_ahead: int = 10) -> np.ndarray:
    """The quiet-standing pseudo-template: ``mu`` repeated ``l + k + 1`` times (§5)."""
    mu = np.asarray(mean, dtype=float).reshape(1, -1)
    return np.repeat(mu, look_back + look_ahead + 1, axis=0)


def onset_frame(activity: np.ndarray, start: int, end: int, threshold: float) -> int:
    """First frame in ``[start, end)`` whose activity exceeds ``threshold``; ``start`` if none."""
    above = np.flatnonzero(np.asarray(activity[start:end]) > threshold)
    return int(start + above[0]) if above.size else int(start)


def onset_templates(database: Sequence[LabelledFeatures], quiet: QuietModel,
                    params: RecognitionParams = RecognitionParams()) -> tuple[OnsetTemplate, ...]:
    """One onset window per labelled database action (§5).

    The onset is the first frame of the segment whose activity exceeds the
    quiet threshold (the segment start when none does); the window around it
    is cut from the take's features with the edge rule of :func:`feature_windows`.
    """
    out = []
    for ti, t in enumerate(database):
        act = activity_score(t.features, quiet)
        for si, s in enumerate(t.segments):
            if s.is_quiet:
                continue
            a, b = t.pad_range(s)
            on = onset_frame(act, a, b, quiet.threshold)
            win = feature_window(t.features, on, params.look_back, params.look_ahead)
            win.setflags(write=False)
            out.append(OnsetTemplate(s.label, t.take_id, ti, si, on, a, b, win))
    return tuple(out)


def _scaled_index(v: int, rate: float) -> int:
    return int(np.floor(v / rate + 0.5))


def tempo_variant(take: LabelledFeatures, rate: float, velocity_dims: Sequence[int] = (0, 1)) -> LabelledFeatures:
    """The take as performed ``rate`` times as fast: frame ``i`` is the take at ``i * rate`` (beyond the paper).

    Features are linearly interpolated at ``i * rate`` (``i = 0 ..
    floor((T - 1) / rate)``), the velocity columns ``velocity_dims`` (the COP
    velocity) multiplied by ``rate``; segment bounds (both clocks) are divided
    by ``rate`` and rounded (half up), at least one frame long. The other
    features are kept as they are (a faster squat's larger load swing is
    not modelled; a compressed COP velocity, the protocols' ``coplog``
    transform, is scaled only approximately; the COP offsets are resampled
    as they are, although a slower performance would let their 4 s
    reference drift further).
    ``RecognitionParams.tempo_variants`` adds such copies of every database
    take as templates; the take id is ``"<id>@x<rate>"``.

    >>> t = LabelledFeatures("a", np.arange(5.0)[:, None] * [1.0, 1.0, 2.0])
    >>> tempo_variant(t, 2.0).features.tolist()
    [[0.0, 0.0, 0.0], [4.0, 4.0, 4.0], [8.0, 8.0, 8.0]]
    """
    r = float(rate)
    if not (np.isfinite(r) and r > 0):
        raise ValidationError(f"tempo_variant: rate must be a positive number, got {rate!r}")
    x = take.features
    T = x.shape[0]
    q = np.arange(int(np.floor((T - 1) / r + 1e-9)) + 1) * r
    y = _interp_rows(x, q)
    dims = list(velocity_dims)
    y[:, dims] *= r
    Tn = y.shape[0]
    segs = []
    for sg in take.segments:
        ps = min(_scaled_index(sg.pad_start, r), Tn - 1)
        pe = max(ps + 1, _scaled_index(sg.pad_end, r))
        ms = _scaled_index(sg.start, r)
        me = max(ms + 1, _scaled_index(sg.end, r))
        segs.append(replace(sg, start=ms, end=me, pad_start=ps, pad_end=pe))
    return LabelledFeatures(f"{take.take_id}@x{r:g}", y, tuple(segs))


def _cop_direction(windows: np.ndarray, variance: np.ndarray, weights: np.ndarray, dims) -> np.ndarray:
    """Hat-weighted mean of the whitened COP velocity of windows (..., L, D) -> (..., 2)."""
    scale = np.sqrt(inverse_variance(variance))[list(dims)]
    v = windows[..., list(dims)] * scale
    return np.einsum("...ld,l->...d", v, weights)


# ---------------------------------------------------------------------------------------
# the model
# ---------------------------------------------------------------------------------------
def build_model(database: Iterable[LabelledFeatures], params: RecognitionParams = RecognitionParams(),
                matcher: Matcher | None = None) -> RecognitionModel:
    """Fit the recognizer on a database (§5): covariance, quiet model, templates, matchers.

    Parameters
    ----------
    database : iterable of LabelledFeatures
    params : RecognitionParams
    matcher : Matcher, optional
        An (unconfigured) matcher instance; default ``params.matcher`` by name.
        It is bound to the database covariance, the hat weights and ``l``, and
        fitted twice (onset templates; all segment positions for the re-search
        and the aligned onset search).
    """
    db = tuple(database)
    for t in db:
        if not isinstance(t, LabelledFeatures):
            raise ValidationError(f"database entries must be LabelledFeatures, got {type(t).__name__}")
    var = database_variance(db, params.min_variance)
    if not np.any(var > 0):
        raise ValidationError("every feature dimension is constant over the database")
    quiet = quiet_model(db, var, params)
    # the metric and quiet standing come from the recorded takes; tempo variants add templates only
    variants = [(n, r, tempo_variant(t, r, params.cop_dims)) for r in params.tempo_variants for n, t in enumerate(db)]
    sources = tuple((n, 1.0) for n in range(len(db))) + tuple((n, r) for n, r, _ in variants)
    db = db + tuple(v for _, _, v in variants)
    ids = [t.take_id for t in db]
    if len(set(ids)) != len(ids):
        dup = next(i for i in ids if ids.count(i) > 1)
        raise ValidationError(f"database take ids must be unique (tempo variants included), {dup!r} is not")
    l, k = params.look_back, params.look_ahead
    w = hat_weights(l, k)
    templates = onset_templates(db, quiet, params)
    if not templates:
        raise ValidationError("the database has no labelled action segments (only quiet standing)")
    qwin = quiet_template(quiet.mean, l, k)
    qwin.setflags(write=False)
    if matcher is None:
        proto = make_matcher(params.matcher, **({"window": params.dtw_window} if params.matcher == "dtw" else {}))
    else:
        proto = matcher
    onset_stack = np.stack([t.window for t in templates] + [qwin])
    m = proto.bind(var, w, l).fit(onset_stack)

    # the windows at every position of every action segment (re-search; aligned onset search)
    spans = np.array([[0, t.onset, t.segment_start, t.segment_end] for t in templates], dtype=int)
    index, wins = [], []
    row = 0
    for n, t in enumerate(templates):
        pos = np.arange(t.segment_start, t.segment_end)
        wins.append(feature_windows(db[t.take_index].features, pos, l, k))
        index.append(np.column_stack([np.full(pos.size, n), pos]))
        spans[n, 0] = row
        row += pos.size
    pm = proto.bind(var, w, l).fit(np.concatenate(wins + [qwin[None]]))
    # the aligned onset search's windows, one matcher per offset from the onset (model's settings)
    if params.aligned_search:
        orange = (params.onset_shifts[0], params.onset_shifts[1] + (params.max_defer if params.defers else 0))
        offs = []
        for o in range(orange[0], orange[1] + 1):
            stack = [feature_window(db[t.take_index].features, min(max(t.onset + o, t.segment_start),
                                                                   t.segment_end - 1), l, k) for t in templates]
            offs.append(proto.bind(var, w, l).fit(np.stack(stack + [qwin])))
        omatchers = tuple(offs)
    else:
        orange, omatchers = (0, -1), ()
    if params.research_positions == "segment":
        rindex, rm = np.concatenate(index), pm
    else:
        rindex, rm = np.array([[n, t.onset] for n, t in enumerate(templates)], dtype=int), m
    rindex.setflags(write=False)
    spans.setflags(write=False)
    acts = []
    for t in db:
        a = activity_score(t.features, quiet)
        a.setflags(write=False)
        acts.append(a)
    cop = _cop_direction(onset_stack[:-1], var, w, params.cop_dims)  # always: runtime params may enable the filter
    inv, qinv = inverse_variance(var), inverse_variance(quiet.variance)
    for a in (var, w, cop, inv, qinv, quiet.mean, quiet.variance):
        a.setflags(write=False)
    group_of: dict[tuple[int, int], int] = {}
    groups = np.array([group_of.setdefault((sources[t.take_index][0], t.segment_index), len(group_of))
                       for t in templates], dtype=int)
    glabels = [""] * len(group_of)
    for t, g in zip(templates, groups):
        glabels[g] = t.label
    groups.setflags(write=False)
    return RecognitionModel(params, var, quiet, db, tuple(acts), templates, qwin, w, m, rm, rindex, cop, inv, qinv,
                            pm, spans, omatchers, orange, sources, groups, tuple(glabels))


# ---------------------------------------------------------------------------------------
# the online recognizer
# ---------------------------------------------------------------------------------------
def _history(params: RecognitionParams) -> int:
    return max(params.look_back, params.warp_window) + params.look_ahead + 1


def initial_state(model: RecognitionModel, params: RecognitionParams | None = None) -> RecognizerState:
    """The recognizer before the first pad frame (idle, nothing buffered).

    ``params`` defaults to the model's; runtime settings (thresholds of the
    monitor, warp grid, refractory...) may differ from the model's, the
    template-defining ones (``look_back``, ``look_ahead``, activity, matcher...)
    may not.
    """
    p = model.params if params is None else params
    for f in _MODEL_FIELDS:
        if getattr(p, f) != getattr(model.params, f):
            raise ValidationError(f"params.{f} = {getattr(p, f)!r} differs from the model's "
                                  f"{getattr(model.params, f)!r}; rebuild the model with these params")
    return RecognizerState(model, p)


def _interp_rows(x: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Rows of ``x`` at fractional indices ``q`` (linear, clamped to the take)."""
    q = np.clip(q, 0.0, x.shape[0] - 1.0)
    q0 = np.floor(q).astype(int)
    q1 = np.minimum(q0 + 1, x.shape[0] - 1)
    f = (q - q0)[..., None]
    return x[q0] * (1.0 - f) + x[q1] * f


def _buffer_slice(state: RecognizerState, first: int, last: int) -> slice:
    """Buffer positions of stream frames ``first..last`` (inclusive)."""
    h = state.frames.shape[0]
    a = h - state.n + first
    b = h - state.n + last + 1
    if a < 0 or b > h:
        raise AssertionError(f"frames {first}..{last} are not buffered (n={state.n}, H={h})")
    return slice(a, b)


def _user_window(state: RecognizerState, i: int):
    p = state.params
    sl = _buffer_slice(state, i - p.look_back, i + p.look_ahead)
    return state.frames[sl], state.base[sl]


def _monitor(state: RecognizerState, i: int, take: int, pos: float, rate: float):
    """Eq. 2 at the alignment (i <-> pos, rate), its normalized value and the database activity."""
    m, p = state.model, state.params
    win, base = _user_window(state, i)
    j = np.arange(-p.look_back, p.look_ahead + 1)
    rows = _interp_rows(m.takes[take].features, pos + rate * j)
    inv = m.inv_variance
    dist = float(np.einsum("ld,ld,d->l", win - rows, win - rows, inv) @ m.weights)
    dq = rows[p.look_back] - m.quiet.mean
    s_db = float(np.dot(dq * dq, m.quiet_inv))
    s_i = float(state.act[_buffer_slice(state, i, i)][0])
    if p.normalizer == "window":
        dev = rows - m.quiet.mean
        norm = float(base @ m.weights) + float(np.einsum("ld,ld,d->l", dev, dev, inv) @ m.weights)
    else:
        norm = s_i + s_db
    if norm > 0:
        nd = dist / norm
    else:
        nd = 0.0 if dist == 0 else float("inf")
    return dist, nd, s_db


@lru_cache(maxsize=32)
def _warp_grid(rmin: float, rmax: float, steps: int, offsets: float, step_: float):
    rates = np.geomspace(rmin, rmax, steps)
    deltas = np.arange(-offsets, offsets + 0.5 * step_, step_)
    rates.setflags(write=False)
    deltas.setflags(write=False)
    return rates, deltas


def _warp_fit(state: RecognizerState, i: int, play: _Playback, offsets: float):
    """Best (delta, rate) over the recent window and the cost of the current alignment."""
    m, p = state.model, state.params
    first = max(play.start - p.look_back, i - p.warp_window, state.n - state.frames.shape[0])
    last = i + p.look_ahead
    user = state.frames[_buffer_slice(state, first, last)]
    o = np.arange(first, last + 1) - i
    x = m.takes[play.take].features
    inv = m.inv_variance
    rates, deltas = _warp_grid(p.warp_min, p.warp_max, p.warp_steps, offsets, p.warp_offset_step)
    q = play.p + deltas[:, None, None] + rates[None, :, None] * o[None, None, :]
    diff = _interp_rows(x, q) - user
    cost = np.einsum("abud,abud,d->ab", diff, diff, inv) / o.size
    a, b = np.unravel_index(int(np.argmin(cost)), cost.shape)
    cur = _interp_rows(x, play.p + play.rate * o) - user
    cur_cost = float(np.einsum("ud,ud,d->", cur, cur, inv)) / o.size
    return float(deltas[a]), float(rates[b]), float(cost[a, b]), cur_cost


def _runner_up(labels: Sequence[str], d: np.ndarray, best: int) -> tuple[str, float]:
    other = [n for n in range(d.size) if labels[n] != labels[best] and np.isfinite(d[n])]
    if not other:
        return "", float("inf")
    n = min(other, key=lambda n: d[n])
    return labels[n], float(d[n])


def _labels(model: RecognitionModel) -> list[str]:
    return [t.label for t in model.templates] + [QUIET]


def label_scores(labels: Sequence[str], d, k: int) -> dict[str, float]:
    """Each label's score: the mean of its ``k'`` smallest finite distances (``label_neighbours``).

    ``k' = min(k, the fewest finite distances any label has)``, so that every
    label is scored by as many neighbours: the mean of more neighbours is
    never below the nearest one's, and scoring a sparse label by fewer would
    favour it. Labels without a finite distance get no score.

    >>> label_scores(["a", "a", "b", "b", "b"], [1.0, 3.0, 0.5, 4.0, 6.0], 3)
    {'a': 2.0, 'b': 2.25}
    """
    by: dict[str, list[float]] = {}
    for lab, v in zip(labels, np.asarray(d, dtype=float)):
        if np.isfinite(v):
            by.setdefault(lab, []).append(float(v))
    if not by:
        return {}
    k_eff = max(1, min(int(k), min(len(v) for v in by.values())))
    return {lab: float(np.mean(sorted(v)[:k_eff])) for lab, v in by.items()}


def _choose(state: RecognizerState, win: np.ndarray, d: np.ndarray):
    """Pick among template distances ``d`` (quiet last): the §5 COP pre-filter, the forced
    first template, the label scores (``label_neighbours``), the runner-up of another label.

    Returns ``(best template, its score, forced, (runner-up label, its score))``; the
    score is ``d[best]`` unless labels are scored by several neighbours. ``d`` is
    modified in place (the pre-filter's exclusions)."""
    m, p = state.model, state.params
    if p.cop_prefilter:
        u = _cop_direction(win, m.variance, m.weights, p.cop_dims)
        un = float(np.linalg.norm(u))
        tn = np.linalg.norm(m.template_cop, axis=1)
        if un >= p.cop_min_speed:
            cos = (m.template_cop @ u) / np.maximum(tn * un, 1e-300)
            excluded = (tn >= p.cop_min_speed) & (cos < p.cop_min_cos)
            d[:-1][excluded] = np.inf
    best = int(np.argmin(d))
    forced = False
    if p.force_first_template is not None and not state.forced_done:
        if not 0 <= p.force_first_template <= m.quiet_index:
            raise ValidationError(f"force_first_template {p.force_first_template} outside 0..{m.quiet_index}")
        best, forced = int(p.force_first_template), True
    labels = _labels(m)
    if p.label_neighbours == 1 or forced or best == m.quiet_index:
        # quiet against action is the nearest template's call (the quiet pseudo-template is one window)
        return best, float(d[best]), forced, _runner_up(labels, d, best)
    # the action labels only, each recorded action once (its nearest tempo variant)
    g = m.template_groups
    dg = np.full(len(m.group_labels), np.inf)
    np.minimum.at(dg, g, d[:-1])
    scores = label_scores(m.group_labels, dg, p.label_neighbours)
    ranked = sorted(scores, key=lambda lab: (scores[lab], lab))
    top = ranked[0]
    best = min((n for n in range(d.size - 1) if labels[n] == top), key=lambda n: d[n])
    # the runner-up: the next action label, or quiet standing if its window is nearer
    ru = (ranked[1], scores[ranked[1]]) if len(ranked) > 1 else ("", float("inf"))
    if d[-1] < ru[1]:
        ru = (QUIET, float(d[-1]))
    return best, scores[top], False, ru


def _search_onset(state: RecognizerState, i: int):
    """Onset search (§5): nearest of the onset templates and the quiet template."""
    m = state.model
    win, _ = _user_window(state, i)
    d = m.matcher.distances(win).astype(float, copy=True)
    best, score, forced, ru = _choose(state, win, d)
    return best, score, ru, forced


@lru_cache(maxsize=32)
def _shift_order(lo: int, hi: int) -> np.ndarray:
    """``lo..hi`` ordered by ``|delta|`` (0, -1, 1, -2, 2, ...): argmin ties go to the smallest shift."""
    d = np.array(sorted(range(lo, hi + 1), key=lambda v: (abs(v), v)), dtype=int)
    d.setflags(write=False)
    return d


def _search_aligned(state: RecognizerState, i: int, m_after: int):
    """Onset search with alignment tolerance, ``m_after`` frames after the trigger (see ``onset_shifts``).

    The user's window at ``i`` against each action's windows at
    ``onset + m_after + delta`` (``delta`` in ``onset_shifts``, clipped to the
    segment; ``model.offset_matchers`` or ``model.position_matcher``) and the
    quiet template. Returns the best
    index (``len(templates)`` = quiet), its distance, the runner-up of another
    label, whether it was forced, and the matched take frame per template.
    """
    m, p = state.model, state.params
    win, _ = _user_window(state, i)
    sp = m.template_spans
    deltas = _shift_order(*p.onset_shifts)
    offsets = m_after + deltas
    pos = np.clip(sp[:, 1, None] + offsets[None, :], sp[:, 2, None], sp[:, 3, None] - 1)
    lo, hi = m.offset_range
    if m.offset_matchers and lo <= offsets.min() and offsets.max() <= hi:
        # fast path: only the windows at these offsets (one small matcher per offset)
        cols = [m.offset_matchers[o - lo].distances(win) for o in offsets]
        dd = np.stack([c[:-1] for c in cols], axis=1)
        d_quiet = cols[0][-1]
    else:  # runtime settings beyond the model's offsets: every segment window
        d_all = m.position_matcher.distances(win)
        dd = d_all[sp[:, 0, None] + pos - sp[:, 2, None]]
        d_quiet = d_all[-1]
    j = np.argmin(dd, axis=1)
    rows = np.arange(sp.shape[0])
    d = np.append(dd[rows, j], d_quiet).astype(float)
    positions = pos[rows, j]
    best, score, forced, ru = _choose(state, win, d)
    return best, score, ru, forced, positions


def _start_event(state, i, kind, play: _Playback, dist, s_i, ru=("", float("inf"))) -> Event:
    _, nd, _ = _monitor(state, i, play.take, play.p, play.rate)
    return Event(i, kind, play.label, play.take_id, float(play.p), float(play.rate), float(dist), float(nd),
                 float(s_i), state.n - 1, ru[0], ru[1])


def _new_playback(model: RecognitionModel, template: int, pos: float, start: int) -> _Playback:
    t = model.templates[template]
    return _Playback(template, t.take_index, t.label, t.take_id, t.segment_end, float(pos), 1.0, start)


def _decide(state: RecognizerState, i: int) -> tuple[RecognizerState, tuple[Event, ...]]:
    m, p = state.model, state.params
    s_i = float(state.act[_buffer_slice(state, i, i)][0])
    thr = m.quiet.threshold
    play = state.play

    # ---- idle: wait for activity, then search the onset templates ----
    if play is None:
        if state.pending is None:
            if state.cooldown > 0:
                return replace(state, cooldown=state.cooldown - 1), ()
            if s_i <= thr:
                return state, ()
        trigger = i if state.pending is None else state.pending
        if not p.aligned_search:  # the paper's search: the onset windows only, commit at once
            best, dist, ru, forced = _search_onset(state, i)
            positions = [t.onset for t in m.templates]
            wait = False
        else:  # alignment tolerance; a weak margin may wait (RecognitionParams.onset_shifts, max_defer)
            after = i - trigger
            best, dist, ru, forced, positions = _search_aligned(state, i, after)
            margin = ru[1] / dist if dist > 0 else float("inf")
            wait = p.defers and not forced and after < p.max_defer and margin < p.commit_ratio
        state = replace(state, forced_done=state.forced_done or forced)
        if best == m.quiet_index:
            _, base = _user_window(state, i)
            s_u = float(base @ m.weights)  # the user's own S_i: D to the quiet template under eq. 2
            nd = dist / s_u if s_u > 0 else 0.0
            ev = Event(i, "rejected", QUIET, None, None, 1.0, dist, nd, s_i, state.n - 1, ru[0], ru[1])
            return replace(state, cooldown=p.refractory_frames, pending=None), (ev,)
        if wait:  # ambiguous: let the footwork tell (RecognitionParams.max_defer)
            return replace(state, pending=trigger), ()
        new = _new_playback(m, best, float(positions[best]), trigger)
        state = replace(state, play=new, pending=None)
        return state, (_start_event(state, i, "start", new, dist, s_i, ru),)

    # ---- playing: advance, end, warp, monitor, re-search ----
    events = []
    pos = play.p + play.rate
    if pos >= play.segment_end - 1:
        pos = float(play.segment_end - 1)
        if s_i <= thr or play.hold >= p.end_hold:
            cooldown = p.refractory_frames if s_i <= thr else 0
            dist, nd, _ = _monitor(state, i, play.take, pos, play.rate)
            ev = Event(i, "end", play.label, play.take_id, pos, play.rate, dist, nd, s_i, state.n - 1)
            return replace(state, play=None, cooldown=cooldown), (ev,)
        return replace(state, play=replace(play, p=pos, hold=play.hold + 1)), ()
    play = replace(play, p=pos, since_warp=play.since_warp + 1)

    if play.since_warp >= p.warp_interval:
        delta, rate, cost, cur = _warp_fit(state, i, play, p.warp_offsets)
        play = replace(play, since_warp=0)
        if cost < (1.0 - p.warp_gain) * cur and abs(rate - play.rate) >= p.warp_min_change * play.rate:
            play = replace(play, p=play.p + delta, rate=rate)
            dist, nd, _ = _monitor(state, i, play.take, play.p, play.rate)
            events.append(Event(i, "warp", play.label, play.take_id, play.p, play.rate, dist, nd, s_i, state.n - 1))

    dist, nd, s_db = _monitor(state, i, play.take, play.p, play.rate)
    active = s_i > thr or s_db > thr
    mismatch = play.mismatch + 1 if (active and nd > p.mismatch_threshold) else 0
    play = replace(play, mismatch=mismatch)
    if mismatch < p.mismatch_frames:
        return replace(state, play=play), tuple(events)

    # (a) the same action with a (wider) warp search
    delta, rate, _, _ = _warp_fit(state, i, play, p.research_offsets)
    dist2, nd2, _ = _monitor(state, i, play.take, play.p + delta, rate)
    if nd2 <= p.mismatch_threshold:
        play = replace(play, p=play.p + delta, rate=rate, mismatch=0, since_warp=0)
        events.append(Event(i, "research", play.label, play.take_id, play.p, rate, dist2, nd2, s_i, state.n - 1))
        return replace(state, play=play), tuple(events)

    # (b) all templates (every position of every action segment) and quiet standing
    win, _ = _user_window(state, i)
    d = m.research_matcher.distances(win)
    best = int(np.argmin(d))
    if best == d.size - 1:
        dist, nd, _ = _monitor(state, i, play.take, play.p, play.rate)
        events.append(Event(i, "end", play.label, play.take_id, play.p, play.rate, dist, nd, s_i, state.n - 1))
        return replace(state, play=None, cooldown=p.refractory_frames), tuple(events)
    tmpl, pos = (int(v) for v in m.research_index[best])
    rlabels = [m.templates[int(t)].label for t in m.research_index[:, 0]] + [QUIET]
    ru = _runner_up(rlabels, d, best)
    if m.template_groups[tmpl] == m.template_groups[play.template]:  # the same action (maybe another tempo)
        t = m.templates[tmpl]
        play = replace(play, template=tmpl, take=t.take_index, take_id=t.take_id, segment_end=t.segment_end,
                       p=float(pos), rate=1.0, mismatch=0, since_warp=0)
        events.append(_start_event(state, i, "research", play, float(d[best]), s_i, ru))
        return replace(state, play=play), tuple(events)
    new = _new_playback(m, tmpl, pos, i)
    state = replace(state, play=new)
    events.append(_start_event(state, i, "switch", new, float(d[best]), s_i, ru))
    return state, tuple(events)


def step(state: RecognizerState, x_new) -> tuple[RecognizerState, tuple[Event, ...]]:
    """Feed the newest pad frame's feature vector; returns the new state and its events (§5).

    Pure: ``state`` is not modified. With ``n`` frames received, the decision
    concerns frame ``i = n - 1 - k`` (none while ``n <= k``).
    """
    m, p = state.model, state.params
    x = np.asarray(x_new, dtype=float).reshape(-1)
    if x.shape != (m.n_features,):
        raise ValidationError(f"frame {state.n}: feature vector has {x.size} values, the model expects {m.n_features}")
    if not np.all(np.isfinite(x)):
        raise ValidationError(f"frame {state.n}: feature vector contains NaN/inf: {x}")
    dx = x - m.quiet.mean
    s = float(np.dot(dx * dx, m.quiet_inv))   # activity s (quiet variances)
    b = float(np.dot(dx * dx, m.inv_variance))  # eq. 1 distance to mu (database variances)
    if state.n == 0:
        h = _history(p)
        frames = np.repeat(x[None], h, axis=0)
        act = np.full(h, s)
        base = np.full(h, b)
    else:
        frames = np.concatenate([state.frames[1:], x[None]])
        act = np.append(state.act[1:], s)
        base = np.append(state.base[1:], b)
    for a in (frames, act, base):
        a.setflags(write=False)
    state = replace(state, n=state.n + 1, frames=frames, act=act, base=base)
    i = state.n - 1 - p.look_ahead
    if i < 0:
        return state, ()
    state, events = _decide(state, i)
    if p.tempo_variants and events:
        events = tuple(_in_source_clock(m, e) for e in events)
    return state, events


def _in_source_clock(model: RecognitionModel, ev: Event) -> Event:
    """An event about a tempo variant, told in its recorded take's clock (take id, frame, warp rate)."""
    if ev.take_id is None:
        return ev
    src, r = model.source_of(ev.take_id)
    if r == 1.0:
        return ev
    return replace(ev, take_id=src, take_frame=None if ev.take_frame is None else float(ev.take_frame) * r,
                   warp_rate=float(ev.warp_rate) * r)


def finish(state: RecognizerState) -> tuple[RecognizerState, tuple[Event, ...]]:
    """End of stream: decide the last ``k`` frames by repeating the last frame (edge rule)."""
    if state.n == 0:
        return state, ()
    last = state.frames[-1]
    events: list[Event] = []
    for _ in range(state.params.look_ahead):
        state, ev = step(state, last)
        events.extend(ev)
    return state, tuple(events)


def recognize(model: RecognitionModel, features, params: RecognitionParams | None = None) -> list[Event]:
    """Batch path: all events for a whole feature stream (T, D), identical to streaming + :func:`finish`."""
    x = np.asarray(features, dtype=float)
    if x.ndim != 2:
        raise ValidationError(f"features must be (T, D), got shape {x.shape}")
    state = initial_state(model, params)
    out: list[Event] = []
    for row in x:
        state, ev = step(state, row)
        out.extend(ev)
    state, ev = finish(state)
    out.extend(ev)
    return out
