"""The recognizer's settings, grouped by the stage of §5 they belong to.

:class:`RecognitionParams` holds five small frozen groups:

* :class:`ActivityParams` -- quiet standing and the activity threshold (eq. 1);
* :class:`OnsetParams` -- the window ``X_i``, the onset templates and their
  tempo variants, the onset search's alignment tolerance and deferral (eq. 2);
* :class:`LabelParams` -- how a label is chosen among the templates (matcher,
  label scores, the COP pre-filter);
* :class:`MonitorParams` -- monitoring a playing action, ``D / (s_i + s_i')``,
  the re-search and the end;
* :class:`WarpParams` -- the timewarp fit during playback.

Every setting has a unique name across the groups, so a setting can be read
by its flat name (``p.look_ahead`` is ``p.onset.look_ahead``) and changed by it
(``p.with_(look_ahead=4, matcher="dtw")``); :meth:`RecognitionParams.to_dict`
and :meth:`RecognitionParams.from_dict` write and read the flat names (JSON).
:meth:`RecognitionParams.paper` is the paper's system; the default
constructor is the workbench's system (``docs/decisions.md`` lists each
choice beyond the paper).

>>> p = RecognitionParams().with_(look_ahead=4, matcher="dtw")
>>> p.onset.look_ahead, p.look_ahead, p.label.matcher
(4, 4, 'dtw')
>>> RecognitionParams.from_dict(p.to_dict()) == p
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from operator import attrgetter
from typing import Any, Mapping

from ..errors import ValidationError
from ..matchers import MATCHERS

__all__ = [
    "ActivityParams",
    "OnsetParams",
    "LabelParams",
    "MonitorParams",
    "WarpParams",
    "RecognitionParams",
    "MODEL_FIELDS",
    "NORMALIZERS",
    "RESEARCH_POSITIONS",
]

NORMALIZERS = ("window", "frame")
RESEARCH_POSITIONS = ("segment", "onset")

#: the settings a model's templates and matchers depend on (a recognizer state must agree with its model)
MODEL_FIELDS = ("look_back", "look_ahead", "activity_quantile", "activity_threshold", "min_variance",
                "quiet_variance_floor", "matcher", "dtw_window", "cop_dims", "research_positions", "tempo_variants")


def _need(group: str, cond: bool, msg: str) -> None:
    if not cond:
        raise ValidationError(f"RecognitionParams.{group}: {msg}")


def _is_int(v, lo: int = 0) -> bool:
    return not isinstance(v, bool) and isinstance(v, (int, float)) and int(v) == v and v >= lo


@dataclass(frozen=True)
class ActivityParams:
    """Quiet standing as ``N(mu, sigma^2)`` and the activity threshold (§5, eq. 1).

    ``activity_quantile``: the threshold on the activity score ``s_i`` is this
    quantile of chi-square with as many degrees of freedom as used feature
    dimensions, unless ``activity_threshold`` fixes it. ``min_variance``:
    database variances at or below it mark a dimension as uninformative
    (ignored in eq. 1). ``quiet_variance_floor``: quiet variances are at least
    this fraction of the database variance (a feature exactly constant in
    quiet standing would make any change of it infinitely active).
    ``refractory_frames``: after a rejection or an end, this many decision
    frames pass before a new search.
    """

    activity_quantile: float = 0.999
    activity_threshold: float | None = None
    min_variance: float = 0.0
    quiet_variance_floor: float = 0.01
    refractory_frames: int = 3

    def __post_init__(self) -> None:
        g = "activity"
        _need(g, 0.0 < self.activity_quantile < 1.0, f"activity_quantile must be in (0, 1), got {self.activity_quantile}")
        _need(g, self.activity_threshold is None or self.activity_threshold > 0, "activity_threshold must be > 0 or None")
        _need(g, self.min_variance >= 0, "min_variance must be >= 0")
        _need(g, self.quiet_variance_floor >= 0, "quiet_variance_floor must be >= 0")
        _need(g, _is_int(self.refractory_frames), f"refractory_frames must be an int >= 0, got {self.refractory_frames}")
        object.__setattr__(self, "refractory_frames", int(self.refractory_frames))


@dataclass(frozen=True)
class OnsetParams:
    """The window, the onset templates and the onset search (§5, eq. 2).

    ``look_back`` l and ``look_ahead`` k pad frames: the window ``X_i = (x_{i-l}
    .. x_{i+k})``; a decision about frame ``i`` waits for frame ``i + k``.
    ``onset_shifts = (lo, hi)``: the user's window at the trigger is compared
    with each action's windows at ``onset + delta`` for ``delta`` in
    ``lo..hi`` (``(0, 0)``: the onset window alone). ``commit_ratio``,
    ``max_defer``: while the runner-up of another label is within
    ``commit_ratio`` of the best (``runner_up / best < commit_ratio``), the
    decision waits, at most ``max_defer`` frames (either at its off value, 1
    or 0: commit at once). ``tempo_variants``: rates ``r``; every database take
    is added as performed ``r`` times as fast (:func:`~footsee.recognition.windows.tempo_variant`).
    ``cop_dims``: the feature columns of the COP velocity (scaled by ``r`` in a
    tempo variant; the direction of the COP pre-filter).
    """

    look_back: int = 6
    look_ahead: int = 10
    onset_shifts: tuple[int, int] = (-2, 4)
    commit_ratio: float = 1.5
    max_defer: int = 12
    tempo_variants: tuple[float, ...] = (0.8, 1.25)
    cop_dims: tuple[int, int] = (0, 1)

    def __post_init__(self) -> None:
        g = "onset"
        _need(g, _is_int(self.look_back), f"look_back must be an int >= 0, got {self.look_back}")
        _need(g, _is_int(self.look_ahead), f"look_ahead must be an int >= 0, got {self.look_ahead}")
        sh = tuple(self.onset_shifts)
        _need(g, len(sh) == 2 and all(_is_int(v, -10**9) for v in sh) and sh[0] <= 0 <= sh[1],
              f"onset_shifts must be two ints (lo, hi) with lo <= 0 <= hi, got {self.onset_shifts}")
        _need(g, self.commit_ratio >= 1.0, f"commit_ratio must be >= 1, got {self.commit_ratio}")
        _need(g, _is_int(self.max_defer), f"max_defer must be an int >= 0, got {self.max_defer}")
        tv = tuple(float(r) for r in self.tempo_variants)
        _need(g, all(math.isfinite(r) and r > 0 and r != 1.0 for r in tv) and len(set(tv)) == len(tv),
              f"tempo_variants must be distinct positive rates other than 1, got {self.tempo_variants}")
        cd = tuple(self.cop_dims)
        _need(g, len(cd) == 2 and all(_is_int(c) for c in cd) and cd[0] != cd[1],
              f"cop_dims must be two distinct indices, got {self.cop_dims}")
        for name, v in (("look_back", int(self.look_back)), ("look_ahead", int(self.look_ahead)),
                        ("onset_shifts", tuple(int(v) for v in sh)), ("max_defer", int(self.max_defer)),
                        ("tempo_variants", tv), ("cop_dims", tuple(int(c) for c in cd))):
            object.__setattr__(self, name, v)

    @property
    def defers(self) -> bool:
        """Whether a weak onset match may wait (``max_defer > 0`` and ``commit_ratio > 1``)."""
        return self.max_defer > 0 and self.commit_ratio > 1.0

    @property
    def aligned_search(self) -> bool:
        """Whether the onset search uses the segment windows (shifts or deferral on)."""
        return self.onset_shifts != (0, 0) or self.defers

    @property
    def window_length(self) -> int:
        """``l + k + 1``, the frames of a window."""
        return self.look_back + self.look_ahead + 1


@dataclass(frozen=True)
class LabelParams:
    """How the onset search chooses a label among the templates (§5).

    ``matcher``: ``"hat"`` (eq. 2), ``"dtw"`` or ``"frame"``
    (:mod:`footsee.matchers`); ``dtw_window`` the DTW band. ``label_neighbours``
    k: each action label is scored by the mean of its k smallest template
    distances (:func:`~footsee.recognition.label.label_scores`; 1: the nearest
    template). ``cop_prefilter``: a template is considered only when the
    direction of its window's hat-weighted mean COP velocity (whitened) agrees
    with the user's, cosine >= ``cop_min_cos``; directions shorter than
    ``cop_min_speed`` (whitened units) always agree.
    """

    matcher: str = "hat"
    dtw_window: int | None = None
    label_neighbours: int = 1
    cop_prefilter: bool = False
    cop_min_cos: float = 0.0
    cop_min_speed: float = 0.5

    def __post_init__(self) -> None:
        g = "label"
        _need(g, self.matcher in MATCHERS, f"matcher must be one of {sorted(MATCHERS)}, got {self.matcher!r}")
        _need(g, self.dtw_window is None or _is_int(self.dtw_window, 1), f"dtw_window must be an int >= 1 or None, got {self.dtw_window}")
        _need(g, _is_int(self.label_neighbours, 1), f"label_neighbours must be an int >= 1, got {self.label_neighbours}")
        _need(g, isinstance(self.cop_prefilter, bool), f"cop_prefilter must be True or False, got {self.cop_prefilter!r}")
        _need(g, -1.0 <= self.cop_min_cos <= 1.0, "cop_min_cos must be in [-1, 1]")
        _need(g, self.cop_min_speed >= 0, "cop_min_speed must be >= 0")
        object.__setattr__(self, "label_neighbours", int(self.label_neighbours))


@dataclass(frozen=True)
class MonitorParams:
    """Monitoring a playing action: the normalized distance, re-search and end (§5).

    ``normalizer``: how ``D`` is normalized, ``D / (s_i + s_i')``: ``"frame"``
    the activity scores of the user's and the database frame (quiet
    variances, the paper's), ``"window"`` the same measured in the metric of
    ``D``, ``S_i = sum_j w_j d(x_{i+j}, mu)`` (scale free, in [0, 2]).
    ``mismatch_frames`` consecutive frames with the ratio above
    ``mismatch_threshold`` (while the user or the database frame is active)
    trigger a re-search: first the playing action re-warped within
    ``+-research_offsets`` frames, then a new search, over the windows at every
    position of every action segment (``research_positions = "segment"``) or
    the onset templates (``"onset"``), and the quiet template. ``end_hold``:
    when the database segment is over but the user still active, at most this
    many frames pass before the action ends anyway.
    """

    normalizer: str = "window"
    mismatch_threshold: float = 0.5
    mismatch_frames: int = 3
    research_positions: str = "segment"
    research_offsets: float = 6.0
    end_hold: int = 10

    def __post_init__(self) -> None:
        g = "monitor"
        _need(g, self.normalizer in NORMALIZERS, f"normalizer must be 'window' or 'frame', got {self.normalizer!r}")
        _need(g, self.mismatch_threshold > 0, "mismatch_threshold must be > 0")
        _need(g, _is_int(self.mismatch_frames, 1), "mismatch_frames must be an int >= 1")
        _need(g, self.research_positions in RESEARCH_POSITIONS, "research_positions must be 'segment' or 'onset'")
        _need(g, self.research_offsets >= 0, "research_offsets must be >= 0")
        _need(g, _is_int(self.end_hold), "end_hold must be an int >= 0")


@dataclass(frozen=True)
class WarpParams:
    """The timewarp fit of a playing action (§5).

    The rate ``r`` is database frames advanced per pad frame. Every
    ``warp_interval`` frames the recent user frames ``u`` in ``[max(start - l,
    i - warp_window), i + k]`` are compared frame by frame (eq. 1, mean) with
    the database at ``p + delta + r (u - i)`` for ``r`` on a geometric grid of
    ``warp_steps`` values in [``warp_min``, ``warp_max``] and ``delta`` in
    ``+-warp_offsets`` (step ``warp_offset_step``); the best pair is taken when
    it lowers the cost of the current alignment by at least the fraction
    ``warp_gain`` and changes the rate by at least ``warp_min_change``
    (relative).
    """

    warp_min: float = 0.5
    warp_max: float = 2.0
    warp_steps: int = 29
    warp_window: int = 16
    warp_offsets: float = 2.0
    warp_offset_step: float = 0.5
    warp_gain: float = 0.1
    warp_min_change: float = 0.05
    warp_interval: int = 1

    def __post_init__(self) -> None:
        g = "warp"
        _need(g, 0 < self.warp_min <= 1.0 <= self.warp_max,
              f"need 0 < warp_min <= 1 <= warp_max, got {self.warp_min}, {self.warp_max}")
        _need(g, _is_int(self.warp_steps, 2), "warp_steps must be an int >= 2")
        _need(g, _is_int(self.warp_window), "warp_window must be an int >= 0")
        _need(g, self.warp_offsets >= 0, "warp_offsets must be >= 0")
        _need(g, self.warp_offset_step > 0, "warp_offset_step must be > 0")
        _need(g, 0 <= self.warp_gain < 1, "warp_gain must be in [0, 1)")
        _need(g, self.warp_min_change >= 0, "warp_min_change must be >= 0")
        _need(g, _is_int(self.warp_interval, 1), "warp_interval must be an int >= 1")


_GROUPS = {"activity": ActivityParams, "onset": OnsetParams, "label": LabelParams,
           "monitor": MonitorParams, "warp": WarpParams}
#: flat setting name -> its group's name on RecognitionParams
_GROUP_OF = {f.name: g for g, cls in _GROUPS.items() for f in fields(cls)}


@dataclass(frozen=True)
class RecognitionParams:
    """Every setting of the recognizer (§5), in five groups.

    The defaults are the workbench's system; :meth:`paper` is the paper's.
    A setting reads by its flat name as well (``p.look_ahead``); change
    settings with :meth:`with_`.
    """

    activity: ActivityParams = ActivityParams()
    onset: OnsetParams = OnsetParams()
    label: LabelParams = LabelParams()
    monitor: MonitorParams = MonitorParams()
    warp: WarpParams = WarpParams()

    def __post_init__(self) -> None:
        for name, cls in _GROUPS.items():
            v = getattr(self, name)
            if not isinstance(v, cls):
                raise ValidationError(f"RecognitionParams.{name} must be a {cls.__name__}, got {type(v).__name__}")

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """Every flat setting name, group by group."""
        return tuple(_GROUP_OF)

    def with_(self, **changes) -> "RecognitionParams":
        """A copy with settings changed by flat name, or whole groups replaced by group name.

        >>> RecognitionParams().with_(max_defer=0, refractory_frames=0).onset.max_defer
        0
        """
        groups = {g: getattr(self, g) for g in _GROUPS}
        flat: dict[str, dict] = {}
        for name, v in changes.items():
            if name in _GROUPS:
                groups[name] = v
            elif name in _GROUP_OF:
                flat.setdefault(_GROUP_OF[name], {})[name] = v
            else:
                raise ValidationError(f"RecognitionParams has no setting {name!r}; "
                                      f"settings: {', '.join(_GROUP_OF)}")
        for g, kw in flat.items():
            groups[g] = replace(groups[g], **kw)
        return RecognitionParams(**groups)

    def to_dict(self) -> dict:
        """JSON-ready dict of every setting by flat name (tuples as lists)."""
        out = {}
        for g in _GROUPS:
            grp = getattr(self, g)
            for f in fields(grp):
                v = getattr(grp, f.name)
                out[f.name] = list(v) if isinstance(v, tuple) else v
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], *, strict: bool = True) -> "RecognitionParams":
        """The settings of :meth:`to_dict` (missing names keep their defaults).

        ``strict=False`` ignores names that are not settings (e.g. the other
        entries of an evaluation's ``params``).
        """
        unknown = [k for k in d if k not in _GROUP_OF]
        if unknown and strict:
            raise ValidationError(f"RecognitionParams.from_dict: unknown setting(s) {unknown}")
        return cls().with_(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items() if k in _GROUP_OF})

    @classmethod
    def paper(cls) -> "RecognitionParams":
        """The paper's recognizer (§5), literal wherever the paper says how.

        One onset window (``onset_shifts = (0, 0)``), immediate commitment
        (``max_defer = 0``, ``commit_ratio = 1``), the recorded takes only (no
        tempo variants), the nearest template decides (``label_neighbours =
        1``, no COP pre-filter), the monitor's ``D / (s_i + s_i')`` with the
        frames' activity scores (``normalizer = "frame"``), a mismatch searches
        the onset templates anew (``research_positions = "onset"``), no
        refractory frames. Readings where the paper is silent: the chi-square
        0.999 threshold, the hat of :func:`~footsee.recognition.windows.hat_weights`,
        a quiet-variance floor of 1e-4 of the database variance (keeps eq. 1
        finite where a feature barely moves in quiet standing), a mismatch threshold
        of 0.02 on the frame-normalized ratio, the warp grid and re-search
        numbers of the defaults.
        """
        return cls(
            activity=ActivityParams(quiet_variance_floor=1e-4, refractory_frames=0),
            onset=OnsetParams(onset_shifts=(0, 0), commit_ratio=1.0, max_defer=0, tempo_variants=()),
            label=LabelParams(),
            monitor=MonitorParams(normalizer="frame", mismatch_threshold=0.02, research_positions="onset"),
            warp=WarpParams(),
        )

    # derived settings, read from their group
    @property
    def defers(self) -> bool:
        """See :attr:`OnsetParams.defers`."""
        return self.onset.defers

    @property
    def aligned_search(self) -> bool:
        """See :attr:`OnsetParams.aligned_search`."""
        return self.onset.aligned_search

    @property
    def window_length(self) -> int:
        """See :attr:`OnsetParams.window_length`."""
        return self.onset.window_length


def _flat_reader(group: str, name: str) -> property:
    get = attrgetter(f"{group}.{name}")
    return property(get, doc=f"``{group}.{name}`` (read only; change it with :meth:`RecognitionParams.with_`).")


for _name, _group in _GROUP_OF.items():  # every setting reads by its flat name: p.look_ahead is p.onset.look_ahead
    setattr(RecognitionParams, _name, _flat_reader(_group, _name))
del _name, _group
