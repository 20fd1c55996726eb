"""Regenerate the workbench's figures and tables in ``figures/`` (``make figures``).

``python -m experiments.make_figures [--only NAME,...] [--quick] [--out DIR]``

=======================  =====================================================================
name                     writes
=======================  =====================================================================
``fig3``                 ``fig3_pressure_pose.png``: a procedural kick's pad frames in the paper's
                         colours, labelled feet, COP dots, ankles from pressure (cyan) and of the
                         avatar (blue), beside the pose (Fig. 3); ``fig3_hdm05_kick.png`` the same
                         for a real HDM05 kick when the shared data is present
``fig4``                 ``fig4_step_angles.png`` + ``.csv``: hip, knee and ankle angles of both legs
                         per step type, mean +- 1 SD (Fig. 4), and their spread across repetitions
``fig5``                 ``fig5_two_leg_ik.png``: the two-leg split of the stepping IK drawn from a
                         solve on a procedural step (Fig. 5)
``recognition``          on the default data (§7): ``recognition_rates.csv`` (per class, with the
                         error kinds; the test sessions of the other performer),
                         ``recognition_rates_same_performer.csv`` (the same for the paper's protocol,
                         sessions by the database's performer), ``recognition_matchers.csv`` (both
                         sets of sessions x three matchers x normalization on/off),
                         ``recognition_summary.json``, ``recognition_timeline.png`` (§5),
                         ``fig6_panel.png`` (Fig. 6 at one moment, with its verdict),
                         ``fig6_grid.png`` (Fig. 6 as in the paper: twelve actions) and
                         ``confusion.png`` (by class and by kind), on the first test session
``pad``                  ``pad_comparison.csv`` + ``.png``: the paper's pad against 0.25 in and/or
                         24 Hz (§8), re-simulated on the small example data (the full version on the
                         default data is ``python -m experiments.sweeps --only pad``)
``avatar``               ``avatar_3d.png``: the 3D avatar (pyvista, offscreen) at a kick's peak
``explorer``             ``explorer_view.png`` + ``explorer_timeline.png``: the explorer's figures
                         (notebook 06) on the small example, scrubbed to a step
``latency``              ``rate_latency.png``: accuracy against latency from every tidy table in
                         ``figures/`` with the columns protocol, matcher, k, rate (and the window
                         sweep, ``sweep_window.csv``, at l = 6)
``player``               ``player_frame.png``: the session player's composed view (notebook 09) at
                         one moment of the small example
``ablation``             ``recognition_ablation.csv``: from the paper's system to the defaults, one
                         choice at a time, rate and false alarms on the paper's protocol and the
                         default benchmark (:mod:`experiments.recognition_ablation`; skipped with
                         ``--quick``)
=======================  =====================================================================

``--quick`` runs the recognition figures on the small example instead of the
default data (which is built under ``data/default`` on first use, ~25 s).
Everything is deterministic (fixed seeds). Prints each file with its size and
the time each step took.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Callable, Sequence

_ROOT = Path(__file__).resolve().parent.parent
if str(_ROOT) not in sys.path:  # run as a file
    sys.path.insert(0, str(_ROOT))

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from footsee.database import Database  # noqa: E402

from experiments.fig_common import (describe, figures_dir, recognition_data, save_figure, save_json,  # noqa: E402
                                    save_table)

__all__ = ["STEPS", "make_fig3", "make_fig4", "make_fig5", "make_recognition", "make_pad", "make_avatar",
           "make_explorer", "make_latency", "make_player", "make_ablation", "main"]


def make_fig3(out: Path) -> list[Path]:
    from footsee.reporting.takes import hdm05_kick, procedural_take, simulate_take
    from footsee.viz.fig3 import fig3

    _, take = procedural_take("kick/left/middle", seed=3)
    paths = [save_figure(fig3(take, title="Fig. 3: procedural kick/left/middle on the simulated pad"),
                         out / "fig3_pressure_pose.png")]
    motion = hdm05_kick()
    if motion is None:
        print("  fig3: no HDM05 takes in the shared data folder (footsee.paths.shared_data_dir()); "
              "skipping fig3_hdm05_kick.png")
    else:
        real = simulate_take(motion, name=motion.name)
        paths.append(save_figure(fig3(real, title=f"Fig. 3: real HDM05 kick {motion.name} (retargeted, 60 Hz)"),
                                 out / "fig3_hdm05_kick.png"))
    return paths


def make_fig4(out: Path) -> list[Path]:
    from footsee.viz.curves import ANGLE_NAMES
    from footsee.viz.fig4 import angle_spread, fig4, step_occurrences

    occ = step_occurrences(per_class=5, seed=4)
    title = "Fig. 4: joint angles of procedural steps (left-leading step types, 5 occurrences each)"
    return [save_figure(fig4(occ, title=title), out / "fig4_step_angles.png"),
            save_table(angle_spread(occ, angles=ANGLE_NAMES + ("ankle flexion",)).round(2),
                       out / "fig4_step_angles.csv")]


def make_fig5(out: Path) -> list[Path]:
    from footsee.synth.behaviours import generate
    from footsee.synth.subject import DATABASE_SUBJECT
    from footsee.viz.fig5 import fig5, fig5_solve

    step = generate("step/left/forward", DATABASE_SUBJECT, np.random.default_rng(5))
    touch = int(np.flatnonzero(np.diff(step.contacts[:, 0].astype(int)) == 1)[0] + 1)
    g, _ = fig5_solve(step.motion, touch, "left", (0.05, 0.10))
    return [save_figure(fig5(g), out / "fig5_two_leg_ik.png")]


def _paper_system():
    """The paper's system: ``FeatureParams.paper()``, raw features, ``RecognitionParams.paper()``
    (the one definition, :func:`experiments.recognition_ablation.paper_setting`)."""
    from experiments.recognition_ablation import paper_setting

    return paper_setting()


#: Seeds of two more sets of the four same-performer sessions, beside the embedded ones (8101-8104).
SAME_PERFORMER_OTHER_SEEDS = ((8201, 8202, 8203, 8204), (8301, 8302, 8303, 8304))


def make_recognition(out: Path, quick: bool = False) -> list[Path]:
    from footsee.reporting.recognition import (comparison_table, database_features, rate_table, run_recognition,
                                               session_features, summary)
    from footsee.viz.fig6 import fig6
    from footsee.viz.timeline import timeline_figure

    db, sessions, what = recognition_data(quick)
    dbf, sf = database_features(db), session_features(sessions)
    rr = run_recognition(db, sessions, db_features=dbf, sess_features=sf)
    ev = rr.evaluation
    print(f"  recognition on the {what}: {ev.n_correct}/{ev.n} = {100 * ev.rate:.1f} % "
          f"({ev.false_alarms} false alarms)")
    comp = comparison_table(db, sessions, db_features=dbf, sess_features=sf)
    info = {"data": what, "database_seconds": db.duration, "database_actions": len(db.index()),
            "sessions": [s.name for s in sessions], "summary": summary(ev, rr.model.params),
            "by_session": ev.to_dict()["by_session"], "by_kind": ev.to_dict()["by_kind"],
            "params": rr.model.params.to_dict(), "activity_threshold": float(rr.model.recognition.quiet.threshold)}
    paths = [save_table(rate_table(ev), out / "recognition_rates.csv")]
    if not quick:  # the paper's protocol: the same database, four sessions by its own performer
        from footsee.synth.sessions import load_same_performer, same_performer_sessions

        same = load_same_performer()
        same_rr = run_recognition(db, same, model=rr.model)
        sev = same_rr.evaluation
        print(f"  the paper's protocol (same performer): {sev.n_correct}/{sev.n} = {100 * sev.rate:.1f} % "
              f"({sev.false_alarms} false alarms)")
        comp = pd.concat({"other performer": comp,
                          "same performer": comparison_table(db, same, db_features=dbf)}, names=["sessions"])
        info["same_performer"] = {"sessions": [s.name for s in same], "summary": summary(sev, rr.model.params),
                                  "by_session": sev.to_dict()["by_session"], "by_kind": sev.to_dict()["by_kind"]}
        # the paper's system, on the same sessions
        paper = _paper_system()
        pev = run_recognition(db, same, paper.recognition, fparams=paper.features,
                              normalization=paper.normalization).evaluation
        info["same_performer"]["paper_system"] = summary(pev, paper.recognition)
        # the same protocol on other seeds for the four sessions: how much the figure depends on them
        info["same_performer"]["other_seed_sets"] = {}
        for seeds in SAME_PERFORMER_OTHER_SEEDS:
            oev = run_recognition(db, same_performer_sessions(seeds=seeds), model=rr.model).evaluation
            info["same_performer"]["other_seed_sets"][f"{seeds[0]}-{seeds[-1]}"] = summary(oev, rr.model.params)
        print(f"  same performer, the paper's system: {100 * pev.rate:.1f} % "
              f"({pev.false_alarms} false alarms); other seed sets: "
              + ", ".join(f"{k} {100 * v['rate']:.1f} %" for k, v in info["same_performer"]["other_seed_sets"].items()))
        paths.append(save_table(rate_table(sev), out / "recognition_rates_same_performer.csv"))
    else:
        comp = pd.concat({what: comp}, names=["sessions"])
    paths += [save_table(comp.drop(columns=["seconds"]), out / "recognition_matchers.csv"),
              save_json(info, out / "recognition_summary.json")]
    run = rr.runs[0]
    t1 = min(45.0, len(run.activity) / run.take.pressure.spec.rate)
    paths.append(save_figure(timeline_figure(run, rr.model.recognition.quiet.threshold, 0.0, t1,
                                             rr.model.params.look_back,
                                             title=f"recognition timeline, {run.name}, first {t1:.0f} s ({what})"),
                             out / "recognition_timeline.png"))
    try:
        paths.append(save_figure(fig6(rr), out / "fig6_panel.png"))
    except ValueError as exc:
        print(f"  fig6: {exc}; skipping fig6_panel.png")
    paths += _recognition_views(rr, what, out)
    return paths


def _recognition_views(rr, what: str, out: Path) -> list[Path]:
    """Fig. 6's grid and the confusion matrices on the first test session."""
    from footsee.reporting.recognition import run_recognition
    from footsee.viz.confusion import confusion_figure
    from footsee.viz.fig6 import fig6_grid

    first = rr.runs[0]
    one = run_recognition(rr.model.database, [Database((first.take,), first.name)], model=rr.model)
    return [save_figure(fig6_grid(one, title=f"Fig. 6: twelve actions of {first.name} ({what}): input and matched "
                                              "pressure, avatar, user", dpi=80), out / "fig6_grid.png"),
            save_figure(confusion_figure(rr.evaluation, title=f"confusion over every test session ({what})"),
                        out / "confusion.png")]


def make_pad(out: Path) -> list[Path]:
    from footsee.reporting.sweeps import PAD_CONFIGS, pad_sweep
    from footsee.viz.sweeps import plot_pad_sweep
    from footsee.synth.sessions import small_example

    db, s = small_example(1, n_session_actions=16)
    df = pad_sweep(db, [s], PAD_CONFIGS, progress=lambda m: print("    " + m, flush=True))
    cols = ["pad", "pitch_mm", "pad_rate", "sensels", "window", "k", "l", "latency_s", "rate", "n", "correct",
            "false_alarms", "mean_decision_offset_s", "motion_rate", "features_ms_per_frame"]
    return [save_table(df[cols].set_index("pad"), out / "pad_comparison.csv"),
            save_figure(plot_pad_sweep(df, "a denser, faster pad (§8; small example data, 16 test actions)"),
                        out / "pad_comparison.png")]


def make_avatar(out: Path) -> list[Path]:
    from experiments.fig_avatar import avatar_png

    try:
        return [avatar_png(out / "avatar_3d.png")]
    except Exception as exc:  # VTK/EGL missing or no GL context
        print(f"  avatar: pyvista could not render offscreen ({type(exc).__name__}: {exc}); skipping avatar_3d.png")
        return []


def make_explorer(out: Path) -> list[Path]:
    """The interactive explorer's two figures (notebook 06) on the small example, at one scrub position."""
    from footsee.synth.sessions import small_example
    from footsee.viz.widgets import Explorer

    db, session = small_example(1)
    ex = Explorer(db, session)
    ex.set_params()
    seg = next(s for s in session.takes[0].actions if s.type == "step")
    ex.set_frame((seg.pad_start + seg.pad_end) // 2)
    return [save_figure(ex.figure_view(), out / "explorer_view.png"),
            save_figure(ex.figure_timeline(), out / "explorer_timeline.png")]


def make_latency(out: Path) -> list[Path]:
    """Accuracy against latency from the tidy tables in ``out`` (and the window sweep at l = 6)."""
    from footsee.viz.sweeps import RATE_LATENCY_COLUMNS, plot_rate_latency

    parts = []
    for csv in sorted(out.glob("*.csv")):
        df = pd.read_csv(csv)
        if set(RATE_LATENCY_COLUMNS) <= set(df.columns):
            parts.append(df[list(RATE_LATENCY_COLUMNS)])
        elif csv.name == "sweep_window.csv" and {"k", "l", "rate"} <= set(df.columns):
            parts.append(df[df["l"] == 6].assign(protocol="default benchmark, l = 6", matcher="hat")
                         [list(RATE_LATENCY_COLUMNS)])
    if not parts:
        print("  latency: no table with protocol, matcher, k, rate (nor sweep_window.csv) yet; skipping")
        return []
    table = pd.concat(parts, ignore_index=True)
    return [save_figure(plot_rate_latency(table, title="accuracy against latency (look-ahead k)"),
                        out / "rate_latency.png")]


def make_player(out: Path) -> list[Path]:
    """The player's composed view (notebook 09) at the middle of the small example's second action."""
    import matplotlib.pyplot as plt

    from footsee.synth.sessions import small_example
    from footsee.viz.player import Player

    db, session = small_example(1)
    player = Player(db, session)
    seg = session.takes[0].actions[1]
    img = player.snapshot((seg.pad_start + seg.pad_end) // 2)
    fig = plt.figure(figsize=(img.shape[1] / 100, img.shape[0] / 100), dpi=100)
    fig.figimage(img)
    return [save_figure(fig, out / "player_frame.png", dpi=100)]


def make_ablation(out: Path, quick: bool = False) -> list[Path]:
    """The ablation table on the default data (the small example has no same-performer sessions)."""
    if quick:
        print("  ablation: needs the default data; skipped with --quick")
        return []
    from experiments.recognition_ablation import ablation_table
    from footsee.synth.sessions import load_default, load_same_performer

    db, bench = load_default()
    df = ablation_table(db, {"same_performer": load_same_performer(), "default_benchmark": bench},
                        progress=lambda m: print("    " + m, flush=True))
    return [save_table(df, out / "recognition_ablation.csv")]


#: name -> function(out folder, quick) -> written paths
STEPS: dict[str, Callable[[Path, bool], list[Path]]] = {
    "fig3": lambda out, quick: make_fig3(out),
    "fig4": lambda out, quick: make_fig4(out),
    "fig5": lambda out, quick: make_fig5(out),
    "recognition": make_recognition,
    "pad": lambda out, quick: make_pad(out),
    "avatar": lambda out, quick: make_avatar(out),
    "explorer": lambda out, quick: make_explorer(out),
    "latency": lambda out, quick: make_latency(out),
    "player": lambda out, quick: make_player(out),
    "ablation": make_ablation,
}


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m experiments.make_figures", description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", default="", help=f"comma-separated subset of {','.join(STEPS)}")
    ap.add_argument("--quick", action="store_true", help="recognition figures on the small example data")
    ap.add_argument("--out", default=None, help="output folder (default figures/)")
    args = ap.parse_args(argv)
    names = [n.strip() for n in args.only.split(",") if n.strip()] or list(STEPS)
    unknown = [n for n in names if n not in STEPS]
    if unknown:
        ap.error(f"unknown step(s) {unknown}; choose from {list(STEPS)}")
    import matplotlib

    matplotlib.use("Agg")
    np.seterr(all="ignore")
    out = figures_dir(args.out)
    t_all = time.perf_counter()
    timings = {}
    for name in names:
        t0 = time.perf_counter()
        print(f"[{name}]", flush=True)
        for p in STEPS[name](out, args.quick):
            print(f"  wrote {describe(p)}", flush=True)
        timings[name] = time.perf_counter() - t0
        print(f"  {name}: {timings[name]:.1f} s", flush=True)
    print("timings: " + ", ".join(f"{k} {v:.0f} s" for k, v in timings.items())
          + f"; total {time.perf_counter() - t_all:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
