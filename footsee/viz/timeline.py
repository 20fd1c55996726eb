"""The recognition timeline of a recognized take or of its excerpt (§5), with every mark explained.

:func:`timeline_figure` wraps :func:`footsee.viz.curves.plot_activity_timeline`
for a :class:`footsee.reporting.recognition.TakeRun`: the activity ``s_i`` on
a log axis, the threshold, the labelled actions as coloured spans, and the
decisions as triangles, green where right and red where wrong (judged on the
whole take as §7 counts: :func:`footsee.viz.curves.event_correct`).
"""

from __future__ import annotations

from ..labels import QUIET

__all__ = ["timeline_figure", "recognized_spans", "draw_session_timeline"]


def timeline_figure(run, threshold: float, t0: float = 0.0, t1: float | None = None, look_back: int = 6,
                    title: str | None = None, figsize=(10.0, 4.0)):
    """The recognition timeline (§5) of one take, or of its excerpt ``[t0, t1)`` seconds.

    ``run``: a :class:`~footsee.reporting.recognition.TakeRun`. The time axis
    reads seconds from the start of the take. Returns the figure.
    """
    from .curves import event_correct, plot_activity_timeline

    rate = run.take.pressure.spec.rate
    T = len(run.activity)
    a = max(int(round(t0 * rate)), 0)
    b = T if t1 is None else min(int(round(t1 * rate)), T)
    segs = [(s.label, s.pad_start - a, min(s.pad_end, b) - a) for s in run.take.segments
            if s.label != QUIET and s.pad_end > a and s.pad_start < b]
    segs = [(lab, max(s, 0), e) for lab, s, e in segs]
    evs = [(e.frame - a, e.label, event_correct(e.frame, e.label, run.take.segments, look_back))
           for e in run.decisions if a <= e.frame < b]
    fig = plot_activity_timeline(run.activity[a:b], threshold, segs, evs, rate=rate, look_back=look_back,
                                 figsize=figsize)
    ax = fig.axes[0]
    if a:
        ticks = ax.get_xticks()
        ax.set_xticks(ticks)
        ax.set_xticklabels([f"{t + a / rate:g}" for t in ticks])
        ax.set_xlim(0, (b - a) / rate)
    fig.suptitle(title or f"recognition timeline: {run.name}", fontsize=9)
    fig.tight_layout()
    fig.subplots_adjust(bottom=0.28)  # room for the legend below the axis
    return fig


def recognized_spans(events, n_frames: int) -> list[tuple[int, int, object]]:
    """``(start, end, event)`` pad-frame spans during which each decision (start/switch) is in force.

    A decision lasts until the next decision or ``end`` event, or the end of the take.
    """
    from ..recognition import DECISION_KINDS

    spans, current = [], None
    for e in sorted(events, key=lambda e: e.frame):
        if e.kind in DECISION_KINDS or e.kind == "end":
            if current is not None and e.frame > current.frame:
                spans.append((int(current.frame), int(e.frame), current))
            current = e if e.kind in DECISION_KINDS else None
    if current is not None:
        spans.append((int(current.frame), int(n_frames), current))
    return spans


def draw_session_timeline(ax, segments, events, rate: float, n_frames: int, look_back: int = 6,
                          look_ahead: int = 10, colors=None, legend: bool = True):
    """The player's timeline on ``ax``: truth and recognized actions in two lanes, right/wrong marks, latency.

    * lane "truth" (y = 1): every labelled action (:class:`~footsee.labels.Segment`) as a span with its
      class key (``gid="truth:<label>"``);
    * lane "recognized" (y = 0): every decision's span (:func:`recognized_spans`), green when it names
      the action it belongs to and red when not (:func:`footsee.viz.curves.event_correct`, §7's
      attribution), with a mark at the decision's pad frame: a dot for right, a cross for wrong
      (``gid="mark:right"``/``"mark:wrong"``);
    * under each decision a grey bar of the latency: from the start of the pad frame it is about to the
      moment its motion frames are emitted, ``(k + 2) / rate`` s later (§5; ``gid="latency"``).

    The x axis is seconds. Returns the list of recognized spans drawn.
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from .curves import RIGHT_COLOR, WRONG_COLOR, event_correct

    cycle = plt.get_cmap("tab20")
    palette = dict(colors or {})
    for s in segments:
        if s.is_quiet:
            continue
        palette.setdefault(s.label, cycle(len(palette) % 20))
        ax.axvspan(s.pad_start / rate, s.pad_end / rate, ymin=0.55, ymax=0.95, color=palette[s.label], alpha=0.55,
                   lw=0, gid=f"truth:{s.label}")
        ax.text(0.5 * (s.pad_start + s.pad_end) / rate, 1.0, s.label.replace("/-", "").replace("/", "\n"),
                ha="center", va="center", fontsize=5.5, clip_on=True)
    spans = recognized_spans(events, n_frames)
    lat = (look_ahead + 2) / rate
    for a, b, e in spans:
        ok = event_correct(a, e.label, segments, look_back)
        color = RIGHT_COLOR if ok else WRONG_COLOR
        ax.axvspan(a / rate, b / rate, ymin=0.2, ymax=0.45, color=color, alpha=0.35, lw=0,
                   gid=f"recognized:{'right' if ok else 'wrong'}")
        ax.plot([a / rate], [0.0], marker="o" if ok else "X", color=color, ms=6, ls="none",
                gid=f"mark:{'right' if ok else 'wrong'}")
        ax.text(0.5 * (a + b) / rate, -0.02, e.label.replace("/-", "").replace("/", "\n"), ha="center",
                va="center", fontsize=5.5, color=color, clip_on=True)
        ax.plot([a / rate, a / rate + lat], [-0.55, -0.55], color=(0.45, 0.45, 0.45), lw=2.5,
                solid_capstyle="butt", gid="latency")
    ax.set_xlim(0, n_frames / rate)
    ax.set_ylim(-0.8, 1.35)
    ax.set_yticks([1.0, 0.0, -0.55])
    ax.set_yticklabels(["truth", "recognized", "latency"], fontsize=7)
    ax.set_xlabel("time (s)", fontsize=7)
    ax.tick_params(axis="x", labelsize=6)
    ax.grid(True, axis="x", lw=0.3, alpha=0.5)
    if legend:
        handles = [Patch(color=(0.6, 0.6, 0.8), alpha=0.6, label="labelled action"),
                   Line2D([], [], marker="o", color=RIGHT_COLOR, ls="none", label="decision, right"),
                   Line2D([], [], marker="X", color=WRONG_COLOR, ls="none", label="decision, wrong"),
                   Line2D([], [], color=(0.45, 0.45, 0.45), lw=2.5,
                          label=f"latency: shown (k + 2) / {rate:g} Hz = {lat:.2f} s later")]
        ax.legend(handles=handles, fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.28), ncol=4,
                  frameon=False)
    return spans
