"""Fig. 4 on any data: hip, knee and ankle angles per step type, both legs, mean +- 1 SD, n per class.

The paper's Fig. 4 plots the joint angles of repeated steps of one performer
to show that a step type is repeated consistently -- which is what lets a
database step stand in for the user's. :func:`fig4` draws, for every class,
the mean over its occurrences (time-normalized to 0-100 % of the action) with
a band of +- one standard deviation, one row per angle (hip flexion, knee
flexion, ankle flexion: :func:`footsee.angles.leg_angles`) and one column per
leg, each line labelled with its class and number of occurrences ``n``.

The occurrences come from anywhere:

* :func:`step_occurrences` -- procedural steps (:func:`footsee.synth.behaviours.generate`);
* :func:`database_occurrences` -- the labelled action segments of a database
  or session (the default data, a labelled real session);
* :func:`real_take_occurrences` -- real takes (HDM05 through
  :func:`footsee.synth.real_sessions.load_real_takes`), each cut to where its
  body moves (:func:`footsee.synth.real_sessions.active_range`).

:func:`angle_spread` tabulates Fig. 4's point: the spread across repetitions
against the range of the mean curve.
"""

from __future__ import annotations

from typing import Iterable, Mapping, Sequence

import numpy as np

from ..labels import parse_class, procedural_classes
from ..motion import Motion
from ..synth.behaviours import generate
from ..synth.subject import DATABASE_SUBJECT, Subject

__all__ = ["STEP_CLASSES", "FIG4_ANGLES", "step_occurrences", "database_occurrences", "real_take_occurrences",
           "fig4", "angle_spread"]

#: The left-leading steps (the right-leading ones are their mirror images).
STEP_CLASSES = tuple(c for c in procedural_classes() if parse_class(c)[:2] == ("step", "left"))
#: The angles of Fig. 4, one row each (keys of :func:`footsee.angles.leg_angles`).
FIG4_ANGLES = ("hip flexion", "knee flexion", "ankle flexion")


def step_occurrences(classes: Sequence[str] = STEP_CLASSES, per_class: int = 5, seed: int = 4,
                     subject: Subject = DATABASE_SUBJECT) -> dict[str, list[Motion]]:
    """``per_class`` generated occurrences of each class, each cut to its action ``[onset, end)``."""
    rng = np.random.default_rng(seed)
    out: dict[str, list[Motion]] = {}
    for label in classes:
        occ = []
        for _ in range(int(per_class)):
            b = generate(label, subject, rng)
            occ.append(b.motion[b.onset:b.end])
        out[label] = occ
    return out


def database_occurrences(db, types: Iterable[str] | None = ("step",), min_frames: int = 3) -> dict[str, list[Motion]]:
    """The motion of every labelled action segment of a database (or session), by class key.

    ``types``: the class types kept (``None``: every action); segments shorter
    than ``min_frames`` motion frames are skipped. Classes come sorted.
    """
    keep = None if types is None else set(types)
    out: dict[str, list[Motion]] = {}
    for take in db.takes:
        for s in take.actions:
            if keep is not None and parse_class(s.label)[0] not in keep:
                continue
            if s.end - s.start >= min_frames:
                out.setdefault(s.label, []).append(take.motion[s.start:s.end])
    return dict(sorted(out.items()))


def real_take_occurrences(takes, kinds: Iterable[str] | None = ("footwork",),
                          speed: float = 0.15) -> dict[str, list[Motion]]:
    """Real takes (:class:`footsee.synth.real_sessions.RealTake`) by class, each cut to its moving part.

    ``kinds``: the label kinds kept (``None``: all). The cut is
    :func:`footsee.synth.real_sessions.active_range` at ``speed`` m/s.
    """
    from ..synth.real_sessions import active_range

    keep = None if kinds is None else set(kinds)
    out: dict[str, list[Motion]] = {}
    for t in takes:
        if keep is not None and t.kind not in keep:
            continue
        a, b = active_range(t.motion, speed)
        if b - a >= 3:
            out.setdefault(t.label, []).append(t.motion[a:b])
    return dict(sorted(out.items()))


def fig4(occurrences: Mapping[str, Sequence[Motion]] | None = None, sides: Sequence[str] = ("left", "right"),
         angles: Sequence[str] = FIG4_ANGLES, title: str | None = None, n_samples: int = 101,
         colors: Mapping[str, object] | None = None, figsize=None, dpi: int = 100):
    """Fig. 4: mean +- 1 SD of hip, knee and ankle angles per class, both legs (0-100 % of the action).

    Parameters
    ----------
    occurrences
        Class key -> motions, one per occurrence (default :func:`step_occurrences`).
    sides
        The legs, one column each (``"left"``, ``"right"``, ``"leading"``, ``"trailing"``).
    angles
        The angles, one row each.

    Returns
    -------
    matplotlib.figure.Figure
        Axes row-major (angle, side). Every mean line is labelled
        ``"<class> (n=<occurrences>)"`` (gid ``mean:<class>:<side>:<angle>``),
        every band is ``gid="sd:<class>:<side>:<angle>"``; one legend below the
        panels names the classes and says what the bands are.
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    from .curves import ANGLE_TITLES, step_angle_curves

    occ = occurrences if occurrences is not None else step_occurrences()
    if not occ:
        raise ValueError("fig4: no occurrences to draw")
    nr, nc = len(angles), len(sides)
    fig, axes = plt.subplots(nr, nc, figsize=figsize or (4.2 * nc, 2.4 * nr + 1.3), dpi=dpi, squeeze=False,
                             sharex=True)
    cycle = plt.get_cmap("tab10")
    colors = dict(colors or {})
    for k, label in enumerate(occ):
        colors.setdefault(label, cycle(k % 10))
    for j, side in enumerate(sides):
        data = step_angle_curves(occ, side=side, n_samples=n_samples, angles=angles)
        for label, d in data.items():
            for i, name in enumerate(angles):
                ax = axes[i, j]
                c = d["curves"][name]
                mean = np.nanmean(c, axis=0)
                ax.plot(d["x"], mean, color=colors[label], lw=1.5, label=f"{label} (n={c.shape[0]})",
                        gid=f"mean:{label}:{side}:{name}")
                if c.shape[0] > 1:
                    sd = np.nanstd(c, axis=0)
                    ax.fill_between(d["x"], mean - sd, mean + sd, color=colors[label], alpha=0.18, lw=0,
                                    gid=f"sd:{label}:{side}:{name}")
        for i, name in enumerate(angles):
            ax = axes[i, j]
            ax.set_title(f"{side} leg: {ANGLE_TITLES.get(name, name)}", fontsize=8)
            ax.set_ylabel(f"{name} (deg)", fontsize=7)
            ax.tick_params(labelsize=6)
            ax.grid(True, lw=0.3, alpha=0.5)
        axes[-1, j].set_xlabel("% of the action", fontsize=7)
    handles = list(axes[0, 0].get_lines())  # one mean line per class, labelled with its n
    handles.append(Patch(color="0.6", alpha=0.35, label="band: mean +- 1 SD over the occurrences"))
    fig.legend(handles=handles, loc="lower center", ncol=min(3, len(handles)), fontsize=7, frameon=False)
    n_min = min(len(v) for v in occ.values())
    fig.suptitle(title or f"joint angles per class (Fig. 4), {len(occ)} classes, n >= {n_min} each", fontsize=10)
    rows_legend = int(np.ceil(len(handles) / 3.0))
    fig.tight_layout(rect=(0, 0.035 * rows_legend + 0.02, 1, 0.97))
    return fig


def angle_spread(occurrences: Mapping[str, Sequence[Motion]], side: str = "leading",
                 angles: Sequence[str] | None = None):
    """Per class and angle: the range of the mean curve and the mean across-occurrence SD (degrees).

    A small SD against the range is Fig. 4's point: repetitions of a step type look alike.
    """
    import pandas as pd

    from .curves import ANGLE_NAMES, step_angle_curves

    names = tuple(ANGLE_NAMES if angles is None else angles)
    data = step_angle_curves(occurrences, side=side, angles=names)
    recs = []
    for label, d in data.items():
        for name in names:
            c = d["curves"][name]
            mean = np.nanmean(c, axis=0)
            recs.append({"class": label, "angle": name, "n": c.shape[0],
                         "range_deg": float(np.nanmax(mean) - np.nanmin(mean)),
                         "mean_sd_deg": float(np.nanmean(np.nanstd(c, axis=0)))})
    return pd.DataFrame(recs).set_index(["class", "angle"])
