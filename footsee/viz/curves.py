"""Curves: joint angles of steps (paper Fig. 4) and the recognition timeline (§5).

:func:`plot_step_angles` draws, for each step type, the mean and spread of the
leg's knee flexion and hip flexion-extension, abduction-adduction and axial
rotation over its occurrences, time-normalized to 0-100 % of the step (Fig. 4
shows how consistently one performer repeats a step, which is what lets the
database motion stand in for the user's). Angles come from
:func:`footsee.angles.leg_angles` (geometric, so any skeleton gives comparable
curves).

:func:`plot_activity_timeline` shows a session as the recognizer sees it: the
activity score s_i (Mahalanobis distance to quiet standing, §5) on a log axis,
the threshold above which a search starts, the ground-truth action segments and
the decisions, green where right and red where wrong.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from ..angles import leg_angles
from ..labels import QUIET, Segment, parse_class

__all__ = [
    "ANGLE_NAMES",
    "ANGLE_TITLES",
    "step_angle_curves",
    "plot_step_angles",
    "event_correct",
    "plot_activity_timeline",
]

#: Keys of :func:`footsee.angles.leg_angles`, in panel order.
ANGLE_NAMES = ("knee flexion", "hip flexion", "hip abduction", "hip rotation")
#: Panel titles (Fig. 4's angles).
ANGLE_TITLES = {
    "knee flexion": "knee flexion",
    "hip flexion": "hip flexion-extension",
    "hip abduction": "hip abduction-adduction",
    "hip rotation": "hip axial rotation",
    "ankle flexion": "ankle dorsi-/plantarflexion",
}

RIGHT_COLOR = (0.0, 0.6, 0.0)
WRONG_COLOR = (0.85, 0.0, 0.0)


def _resolve_side(side: str, label: str) -> str:
    s = side.lower()
    if s in ("left", "right"):
        return s
    if s in ("leading", "trailing"):
        try:
            lead = parse_class(label)[1]
        except Exception:
            lead = "-"
        if lead not in ("left", "right"):
            raise ValueError(f"side={side!r} needs a class key with a left/right side part, got {label!r}")
        if s == "leading":
            return lead
        return "right" if lead == "left" else "left"
    raise ValueError(f"side must be 'left', 'right', 'leading' or 'trailing', got {side!r}")


def step_angle_curves(motions_by_label: Mapping[str, Sequence], side: str = "leading",
                      normalize_time: bool = True, n_samples: int = 101,
                      angles: Sequence[str] = ANGLE_NAMES) -> dict:
    """The curves behind :func:`plot_step_angles`, without drawing.

    Parameters
    ----------
    motions_by_label
        Class key -> the occurrences of that step (each a
        :class:`~footsee.motion.Motion` covering one step).
    side
        The leg: ``"left"``, ``"right"``, or ``"leading"``/``"trailing"`` to take
        the side from each class key (``step/left/forward`` leads with the left foot).
    normalize_time
        ``True``: each occurrence resampled to ``n_samples`` points over 0-100 %
        of its duration (linear interpolation); ``False``: seconds from the
        occurrence's first frame, on the grid of the first occurrence's rate up
        to the longest one (shorter occurrences stop contributing where they end).
    angles
        Keys of :func:`footsee.angles.leg_angles` to compute (default the four of
        :data:`ANGLE_NAMES`; ``"ankle flexion"`` is also available).

    Returns
    -------
    dict
        Class key -> ``{"x": (n,), "curves": {angle: (n_occ, n) with NaN past an
        occurrence's end}, "side": str}``. Angles in degrees.
    """
    if not motions_by_label:
        raise ValueError("step_angle_curves: no step types given")
    if int(n_samples) < 2:
        raise ValueError(f"step_angle_curves: n_samples must be at least 2, got {n_samples}")
    out = {}
    for label, motions in motions_by_label.items():
        motions = list(motions)
        if not motions:
            raise ValueError(f"step_angle_curves: no occurrences for {label!r}")
        leg = _resolve_side(side, label)
        per = [leg_angles(m, leg) for m in motions]
        if normalize_time:
            x = np.linspace(0.0, 100.0, int(n_samples))
            curves = {}
            for name in angles:
                rows = []
                for m, a in zip(motions, per):
                    y = np.asarray(a[name], dtype=float)
                    src = np.linspace(0.0, 100.0, len(y)) if len(y) > 1 else np.array([0.0])
                    rows.append(np.interp(x, src, y) if len(y) > 1 else np.full_like(x, y[0]))
                curves[name] = np.array(rows)
        else:
            rate = float(motions[0].rate)
            longest = max(m.duration for m in motions)
            x = np.arange(int(np.floor(longest * rate + 1e-9)) + 1) / rate
            curves = {}
            for name in angles:
                rows = np.full((len(motions), len(x)), np.nan)
                for k, (m, a) in enumerate(zip(motions, per)):
                    y = np.asarray(a[name], dtype=float)
                    t = m.times
                    inside = x <= t[-1] + 1e-9
                    rows[k, inside] = np.interp(x[inside], t, y) if len(y) > 1 else y[0]
                curves[name] = rows
        out[label] = {"x": x, "curves": curves, "side": leg}
    return out


def plot_step_angles(motions_by_label: Mapping[str, Sequence], side: str = "leading", normalize_time: bool = True,
                     ax_grid=None, n_samples: int = 101, band: str = "std", show_occurrences: bool = False,
                     colors: Mapping[str, object] | None = None, figsize=(8.0, 5.5), dpi: int = 100,
                     title: str | None = None):
    """Joint-angle curves of steps, one panel per angle, one colour per step type (Fig. 4).

    Each panel shows, per class key, the mean curve over the occurrences
    (a line labelled with the key) and a band of ± one standard deviation
    (``band="std"``), the min-max range (``"range"``) or nothing (``None``).

    Parameters
    ----------
    motions_by_label, side, normalize_time, n_samples
        See :func:`step_angle_curves`.
    ax_grid
        Four matplotlib axes to draw into (any array shape); default a new 2 x 2 figure.
    show_occurrences
        Also draw every occurrence as a thin line (labelled ``_occurrence`` so
        legends skip it).
    colors
        Class key -> colour; default matplotlib's ``tab10`` cycle.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    data = step_angle_curves(motions_by_label, side, normalize_time, n_samples)
    if ax_grid is None:
        fig, axs = plt.subplots(2, 2, figsize=figsize, dpi=dpi, sharex=True)
        axes = list(np.asarray(axs).ravel())
    else:
        axes = list(np.asarray(ax_grid, dtype=object).ravel())
        if len(axes) != len(ANGLE_NAMES):
            raise ValueError(f"plot_step_angles: ax_grid must hold {len(ANGLE_NAMES)} axes, got {len(axes)}")
        fig = axes[0].figure
    if band not in ("std", "range", None):
        raise ValueError(f"band must be 'std', 'range' or None, got {band!r}")
    cycle = plt.get_cmap("tab10")
    for k, (label, d) in enumerate(data.items()):
        color = (colors or {}).get(label, cycle(k % 10))
        x = d["x"]
        for ax, name in zip(axes, ANGLE_NAMES):
            c = d["curves"][name]
            valid = np.isfinite(c)
            n = valid.sum(axis=0)
            with np.errstate(invalid="ignore"):
                mean = np.where(n > 0, np.nansum(np.where(valid, c, 0.0), axis=0) / np.maximum(n, 1), np.nan)
            if show_occurrences:
                for row in c:
                    ax.plot(x, row, color=color, linewidth=0.5, alpha=0.35, label="_occurrence")
            if band is not None and c.shape[0] > 1:
                if band == "std":
                    dev = np.sqrt(np.where(n > 0, np.nansum(np.where(valid, (c - mean) ** 2, 0.0), axis=0)
                                           / np.maximum(n, 1), np.nan))
                    lo, hi = mean - dev, mean + dev
                else:
                    lo, hi = np.nanmin(c, axis=0), np.nanmax(c, axis=0)
                ax.fill_between(x, lo, hi, color=color, alpha=0.2, linewidth=0, label="_band")
            ax.plot(x, mean, color=color, linewidth=1.6, label=f"{label} (n={c.shape[0]})")
    for ax, name in zip(axes, ANGLE_NAMES):
        ax.set_title(ANGLE_TITLES[name], fontsize=9)
        ax.set_ylabel("degrees", fontsize=8)
        ax.set_xlabel("% of step" if normalize_time else "time (s)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, linewidth=0.3, alpha=0.5)
    axes[0].legend(fontsize=7, loc="best")
    sides = sorted({d["side"] for d in data.values()})
    head = title if title is not None else f"joint angles of the {'/'.join(sides)} leg"
    fig.suptitle(head, fontsize=10)
    return fig


def _segments_tuple(segments) -> list[tuple[str, int, int]]:
    out = []
    for s in segments or ():
        if isinstance(s, Segment):
            out.append((s.label, int(s.pad_start), int(s.pad_end)))
        else:
            label, a, b = s
            out.append((str(label), int(a), int(b)))
    return out


def _event_tuple(e):
    """(frame, label, correct-or-None) of an Event or a tuple; None for non-decisions."""
    from ..recognition import DECISION_KINDS

    if hasattr(e, "frame") and hasattr(e, "label"):
        if getattr(e, "kind", "start") not in DECISION_KINDS:
            return None
        return int(e.frame), str(e.label), getattr(e, "correct", None)
    if len(e) == 2:
        return int(e[0]), str(e[1]), None
    return int(e[0]), str(e[1]), bool(e[2])


def event_correct(frame: int, label: str, segments, look_back: int = 6) -> bool:
    """Whether a decision about pad frame ``frame`` names the action it belongs to.

    The attribution follows :func:`footsee.evaluation.score_session`: a decision
    inside an action's segment belongs to it; one in the ``look_back`` frames
    before an onset belongs to the action starting there; otherwise it is a
    false alarm (wrong). Right means type, side and extent all match (§7).
    """
    acts = [s for s in _segments_tuple(segments) if s[0] != QUIET]
    owner = next((s for s in acts if s[1] <= frame < s[2]), None)
    if owner is None:
        ahead = [s for s in acts if s[1] - look_back <= frame < s[1]]
        owner = min(ahead, key=lambda s: s[1]) if ahead else None
    return owner is not None and owner[0] == label


def plot_activity_timeline(activity, threshold: float, segments, events=None, rate: float = 12.0, ax=None,
                           look_back: int = 6, show_quiet: bool = False, colors: Mapping[str, object] | None = None,
                           floor: float | None = None, figsize=(10.0, 3.0), dpi: int = 100, title: str | None = None):
    """The recognition timeline of a session (§5).

    Parameters
    ----------
    activity
        ``(T,)`` activity score s_i per pad frame, drawn on a log axis against
        time ``i / rate`` (seconds at the start of each frame).
    threshold
        The activity threshold: a dashed horizontal line (``gid="threshold"``).
    segments
        Ground truth: :class:`~footsee.labels.Segment` objects or
        ``(label, pad_start, pad_end)`` tuples in pad frames. Each action is a
        coloured span (``gid="segment:<label>"``) with its label on top; quiet
        standing is left blank unless ``show_quiet``.
    events
        Decisions: recognizer :class:`~footsee.recognition.Event` objects (only
        ``start``/``switch`` are drawn) or ``(frame, label[, correct])`` tuples.
        Each is a marker on the activity curve at its frame, its label along
        the bottom of the axis, green when right and red when wrong (:func:`event_correct` unless the
        tuple says).
    floor
        Lowest value drawn on the log axis (zeros are clipped to it); default a
        tenth of the smallest positive score.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    from matplotlib.transforms import blended_transform_factory

    s = np.asarray(activity, dtype=float).ravel()
    if s.size == 0:
        raise ValueError("plot_activity_timeline: empty activity")
    if not (np.isfinite(threshold) and threshold > 0):
        raise ValueError(f"plot_activity_timeline: threshold must be positive for a log axis, got {threshold!r}")
    if not rate > 0:
        raise ValueError(f"plot_activity_timeline: rate must be positive, got {rate!r}")
    if ax is None:
        fig, ax = plt.subplots(figsize=figsize, dpi=dpi)
    else:
        fig = ax.figure
    pos = s[np.isfinite(s) & (s > 0)]
    lo = floor if floor is not None else (0.1 * pos.min() if pos.size else 0.1 * threshold)
    sd = np.clip(np.where(np.isfinite(s), s, lo), lo, None)
    t = np.arange(s.size) / rate
    ax.set_yscale("log")
    ax.plot(t, sd, color=(0.15, 0.15, 0.2), linewidth=0.9, label="activity $s_i$", gid="activity")
    ax.axhline(threshold, color=(0.3, 0.3, 0.9), linestyle="--", linewidth=1.0, label="threshold", gid="threshold")
    cycle = plt.get_cmap("tab20")
    palette: dict[str, object] = dict(colors or {})
    trans = blended_transform_factory(ax.transData, ax.transAxes)
    for label, a, b in _segments_tuple(segments):
        if label == QUIET and not show_quiet:
            continue
        if label not in palette:
            palette[label] = cycle(len(palette) % 20)
        ax.axvspan(a / rate, b / rate, color=palette[label], alpha=0.3, linewidth=0, gid=f"segment:{label}")
        ax.text(0.5 * (a + b) / rate, 0.98, label, transform=trans, ha="center", va="top", fontsize=6,
                rotation=90, clip_on=True, gid=f"segment-label:{label}")
    for e in events or ():
        ev = _event_tuple(e)
        if ev is None:
            continue
        frame, label, ok = ev
        if ok is None:
            ok = event_correct(frame, label, segments, look_back)
        color = RIGHT_COLOR if ok else WRONG_COLOR
        y = sd[min(max(frame, 0), s.size - 1)]
        ax.plot([frame / rate], [y], marker="v", color=color, markersize=6, linestyle="none",
                gid=f"event:{'right' if ok else 'wrong'}")
        # the decision's class along the bottom of the axis (the segment names run along the top)
        ax.text(frame / rate, 0.02, label, transform=trans, ha="center", va="bottom", fontsize=5.5, color=color,
                rotation=90, clip_on=True, gid=f"event-label:{label}")
    ax.set_xlim(0, s.size / rate)
    ax.set_xlabel("time (s)", fontsize=8)
    ax.set_ylabel("activity $s_i$", fontsize=8)
    ax.tick_params(labelsize=7)
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles, _ = ax.get_legend_handles_labels()
    handles += [Patch(color=(0.6, 0.6, 0.8), alpha=0.4, label="labelled action (span, name on top)"),
                Line2D([], [], marker="v", color=RIGHT_COLOR, ls="none", label="decision, right"),
                Line2D([], [], marker="v", color=WRONG_COLOR, ls="none", label="decision, wrong")]
    ax.legend(handles=handles, fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=5, frameon=False)
    if title:
        ax.set_title(title, fontsize=9)
    return fig
