"""Fig. 6 on any recognized session: one moment with its verdict, and the paper's grid of twelve actions.

The paper's Fig. 6 shows, for moments of live sessions, (a) the input
pressure, (b) the best-matching database pressure, (c) the avatar driven by
the system and (d) the user (video delayed by the latency so that (c) and (d)
show the same moment). Here:

* :func:`fig6` draws one :class:`~footsee.reporting.recognition.Moment`
  (by default a correctly recognized one, :func:`footsee.reporting.recognition.fig6_moment`)
  and says in its title whether it was right, or which kind of error it was
  (§7's kinds, :data:`footsee.evaluation.ERROR_KINDS`, or a false alarm);
* :func:`fig6_grid` draws up to twelve actions of the sessions, one moment
  each, as the paper's figure does: each cell holds the four panels and a
  verdict.

The avatar is the matched database motion at its aligned frame (the
recognizer's playback, before the controller's editing); the user is the
session's ground-truth pose at the same moment. Pressure images share one
colour range with a colour bar in pad levels and kPa.
"""

from __future__ import annotations

import numpy as np

from ..reporting.recognition import CORRECT, QUIET_IDLE, Moment, RecognitionRun, fig6_moment, moment_at

__all__ = ["moment_pose", "matched_labels", "fig6", "grid_moments", "fig6_grid"]

VERDICT_COLORS = {True: (0.0, 0.5, 0.0), False: (0.8, 0.0, 0.0)}


def moment_pose(take, pad_frame: int) -> np.ndarray:
    """World joint positions ``(J, 3)`` of a take at the middle of pad frame ``pad_frame``."""
    r = take.ratio
    m = min(int(pad_frame) * r + r // 2, take.motion.n_frames - 1)
    return take.motion[m].positions()[0]


def matched_labels(rr: RecognitionRun, mo: Moment) -> np.ndarray:
    """Foot labels of the matched database frame (features over two seconds before it, for the left/right memory)."""
    from ..features import extract_features

    p = mo.db_frame
    lo = max(p - 24, 0)
    spec = mo.db_take.pressure.spec
    return extract_features(mo.db_take.pressure.frames[lo:p + 1], spec, rr.model.features).labels[-1]


def _verdict_text(mo: Moment) -> str:
    if mo.verdict == CORRECT:
        return f"correct: {mo.truth}"
    if mo.verdict == QUIET_IDLE:
        return "quiet standing, idle (correct)"
    return mo.describe


def fig6(rr: RecognitionRun, moment: Moment | None = None, renderer: str = "stick", frame: int | None = None,
         run=0):
    """The Fig. 6 panel at a moment, with its verdict in the title.

    ``moment``: a :class:`~footsee.reporting.recognition.Moment`; or ``frame``
    (a pad frame of ``run``, an index or name of ``rr.runs``); default the first
    correctly recognized action's moment (:func:`~footsee.reporting.recognition.fig6_moment`).
    Raises ``ValueError`` when the moment has no database motion playing (nothing to match).
    """
    from .panels import fig6_panel
    from .pressure import display_range

    if moment is None:
        moment = moment_at(rr, run, frame) if frame is not None else fig6_moment(rr)
    if moment is None:
        raise ValueError("fig6: no correctly recognized action to show")
    mo = moment
    if mo.db_take is None:
        raise ValueError(f"fig6: nothing plays at pad frame {mo.frame} of {mo.run.name} ({_verdict_text(mo)})")
    run, i, db_take, p = mo.run, mo.frame, mo.db_take, mo.db_frame
    spec = run.take.pressure.spec
    said = mo.event.label if mo.event is not None else "-"
    titles = (f"(a) input pressure, t = {i / spec.rate:.1f} s", f"(b) matched: {said}",
              "(c) avatar (database motion)", "(d) user, delayed by the latency")
    top = display_range(np.stack([run.take.pressure.frames[i], db_take.pressure.frames[p]]), spec.levels)
    fig = fig6_panel(run.take.pressure.frames[i], db_take.pressure.frames[p], db_take.motion.skeleton,
                     moment_pose(db_take, p), run.take.motion.skeleton, moment_pose(run.take, i), spec,
                     labels=run.features.labels[i], matched_labels=matched_labels(rr, mo), renderer=renderer,
                     titles=titles, title=f"FootSee at one moment (Fig. 6): {run.name}, pad frame {i}",
                     top=top, colorbar=True)
    fig.text(0.5, 0.005, f"verdict: {_verdict_text(mo)}", ha="center", va="bottom", fontsize=9,
             color=VERDICT_COLORS[mo.correct], gid="verdict")
    return fig


def grid_moments(rr: RecognitionRun, n: int = 12, into: float = 0.45) -> list[Moment]:
    """Up to ``n`` moments for :func:`fig6_grid`: one per action, distinct classes first, in session order.

    Each is ``into`` of the way through the action; actions with nothing
    playing there are skipped.
    """
    firsts, rest, seen = [], [], set()
    for run in rr.runs:
        for seg in run.take.actions:
            mo = moment_at(rr, run, int(round(seg.pad_start + into * (seg.pad_end - seg.pad_start))))
            if mo.db_take is None or mo.segment is None:
                continue
            (rest if seg.label in seen else firsts).append(mo)
            seen.add(seg.label)
    return (firsts + rest)[:int(n)]


def fig6_grid(rr: RecognitionRun, moments=None, n: int = 12, cols: int = 3, title: str | None = None, dpi: int = 80):
    """The paper's Fig. 6: a grid of actions, each with input and matched pressure, the avatar and the user.

    ``moments``: :class:`~footsee.reporting.recognition.Moment` s (default
    :func:`grid_moments`, twelve actions). Each cell's caption names the true
    class and the verdict (green right, red wrong, with the error kind). The
    pressure images share one colour range; one colour bar (levels and kPa)
    is drawn at the right. Returns the figure.
    """
    import matplotlib.pyplot as plt

    from .panels import _pad_border
    from .pressure import add_pressure_colorbar, display_range, draw_feet, draw_pressure
    from .stick import draw_stick

    mos = list(grid_moments(rr, n) if moments is None else moments)
    if not mos:
        raise ValueError("fig6_grid: no action with database motion playing to show")
    spec = mos[0].run.take.pressure.spec
    top = display_range(np.stack([m.run.take.pressure.frames[m.frame] for m in mos]
                                 + [m.db_take.pressure.frames[m.db_frame] for m in mos]), spec.levels)
    rows = int(np.ceil(len(mos) / cols))
    fig = plt.figure(figsize=(4.6 * cols + 0.6, 1.5 * rows + 0.7), dpi=dpi)
    outer = fig.add_gridspec(rows, cols, left=0.01, right=0.93, top=1 - 0.55 / (1.5 * rows + 0.7), bottom=0.01,
                             wspace=0.06, hspace=0.32)
    last = None
    for k, mo in enumerate(mos):
        inner = outer[k // cols, k % cols].subgridspec(1, 4, wspace=0.04, width_ratios=[1.25, 1.25, 0.8, 0.8])
        axs = [fig.add_subplot(inner[0, j]) for j in range(4)]
        run, i = mo.run, mo.frame
        draw_pressure(axs[0], run.take.pressure.frames[i], spec=spec, top=top)
        draw_feet(axs[0], run.features.labels[i], linewidth=0.8)
        draw_pressure(axs[1], mo.db_take.pressure.frames[mo.db_frame], spec=spec, top=top)
        for a in axs[:2]:
            _pad_border(a, spec)
        draw_stick(axs[2], mo.db_take.motion.skeleton, moment_pose(mo.db_take, mo.db_frame), spec=spec,
                   linewidth=1.2, joint_size=1.0)
        draw_stick(axs[3], run.take.motion.skeleton, moment_pose(run.take, i), spec=spec, linewidth=1.2,
                   joint_size=1.0)
        for a, h in zip(axs, ("input", "matched", "avatar", "user")):
            a.set_title(h, fontsize=6, pad=1)
            a.set_xticks([])
            a.set_yticks([])
        axs[0].text(0.0, 1.25, f"{k + 1}. {_verdict_text(mo)}", transform=axs[0].transAxes, fontsize=7,
                    ha="left", va="bottom", color=VERDICT_COLORS[mo.correct], gid=f"verdict:{k}")
        last = axs[1]
    cax = fig.add_axes([0.945, 0.15, 0.012, 0.7])
    cb = add_pressure_colorbar(last, spec=spec, top=top, fig=fig, cax=cax)
    cb.ax.yaxis.set_ticks_position("right")
    n_ok = sum(m.correct for m in mos)
    fig.suptitle(title or f"Fig. 6: {len(mos)} actions, input and matched pressure, avatar and user "
                          f"({n_ok} right, {len(mos) - n_ok} wrong)", fontsize=10)
    return fig
