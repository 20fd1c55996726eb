"""The full demo (``make demo`` / ``footsee demo``).

Builds (or reuses) the default database and the four test sessions, runs the
online controller over the sessions (pad frames in at 12 Hz, avatar frames out
at 60 Hz with the fixed latency), prints the recognition table of §7 (the
test sessions are by another performer), then the rate under the paper's own
protocol (four sessions by the database's performer, recognizer alone), and
writes into one output folder: figures (pressure with labelled feet and a
colour bar, joint angles per step type, the Fig. 6 panel with its verdict and
its grid, the confusion matrices, the recognition timeline, the 3D avatar),
the session player's MP4 of an excerpt opening on a correctly recognized
action (1280 x 720, labels burned in), the avatar's motion as BVH, the
decision logs, and a JSON summary.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np

from .database import Database

__all__ = ["run_demo"]


def _log(msg: str) -> None:
    print(msg, flush=True)


def run_demo(out: str | Path = "out/demo", data: str | Path | None = None, sessions: int | None = None,
             excerpt_seconds: float = 12.0) -> int:
    os.environ.setdefault("MPLBACKEND", "Agg")
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import matplotlib

    matplotlib.use("Agg")
    from tqdm.auto import tqdm

    from . import controller as ctl
    from .database import load_database
    from .evaluation import evaluate
    from .pipeline import evaluate_sessions, model_from_database
    from .synth.sessions import ensure_default

    t_start = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    timings: dict[str, float] = {}

    t = time.perf_counter()
    _log("1/5 default database and sessions (built once, then cached under data/default)")
    paths = ensure_default(data)
    db = load_database(paths["db"])
    names = [k for k in sorted(paths) if k.startswith("session_")]
    if sessions is not None:
        names = names[:sessions]
    sess = [load_database(paths[k]) for k in names]
    timings["data"] = time.perf_counter() - t
    _log(f"    database: {len(db)} takes, {db.duration / 60:.1f} min, {sum(db.counts().values())} actions; "
         f"sessions of another performer: {len(sess)}, {sum(s.duration for s in sess) / 60:.1f} min, "
         f"{sum(len(s.takes[0].actions) for s in sess)} actions")

    t = time.perf_counter()
    _log("2/5 recognition model from the database")
    model = model_from_database(db)
    timings["model"] = time.perf_counter() - t

    t = time.perf_counter()
    _log("3/5 the online controller over the test sessions (12 Hz in, 60 Hz out)")
    runs = []
    cparams = ctl.ControllerParams()
    for s in tqdm(sess, desc="sessions", unit="session"):
        take = s.takes[0]
        run = ctl.run(db, model, take.pressure.frames, cparams)
        runs.append((s.name, run, take))
    timings["controller"] = time.perf_counter() - t
    ev = evaluate([(name, _events(run), take.segments) for name, run, take in runs], params=model.params)

    import pandas as pd

    _log("\nRecognition rate (§7): an action counts when the first decision carries the right type, side and extent")
    with pd.option_context("display.width", 200, "display.max_rows", 100):
        _log(ev.by_class().to_string())
        _log("")
        _log(ev.by_kind().to_string())
        _log("")
        _log(ev.by_session().to_string())
    _log(f"\noverall: {ev.rate:.3f} ({ev.n_correct}/{ev.n}); false alarms in quiet standing: {ev.false_alarms}")
    _log("error kinds: " + ", ".join(f"{k}: {v}" for k, v in ev.errors().items()))
    t = time.perf_counter()
    same_names = [k for k in sorted(paths) if k.startswith("same_performer_")]
    if sessions is not None:
        same_names = same_names[:sessions]
    same_sess = [load_database(paths[k]) for k in same_names]
    same_ev = evaluate_sessions(model, same_sess)
    timings["same_performer"] = time.perf_counter() - t
    _log(f"the paper's protocol (§7: {len(same_names)} sessions by the database's own performer, recognizer): "
         f"{same_ev.rate:.3f} ({same_ev.n_correct}/{same_ev.n}); false alarms: {same_ev.false_alarms}")

    t = time.perf_counter()
    _log("\n4/5 figures")
    written = []
    figs = _figures(out, db, model, runs, ev)
    written += figs
    timings["figures"] = time.perf_counter() - t

    t = time.perf_counter()
    _log("5/5 animation of a session excerpt, avatar BVH, decision logs")
    name, run, take = runs[0]
    written += _animation(out, db, run, take, excerpt_seconds)
    from .io.bvh import write_bvh

    for name, run, take in runs:
        p = out / f"avatar_{name}.bvh"
        write_bvh(run.motion(), p)
        written.append(p)
        p = out / f"decisions_{name}.csv"
        run.decision_table().to_csv(p, index=False)
        written.append(p)
    timings["animation_and_logs"] = time.perf_counter() - t

    lat = {name: _latency(run) for name, run, _ in runs}
    summary = {
        "recognition": ev.to_dict(),
        "recognition_same_performer": same_ev.to_dict(),
        "database": {"takes": len(db), "minutes": db.duration / 60, "actions": db.counts()},
        "sessions": {s.name: {"minutes": s.duration / 60, "actions": len(s.takes[0].actions)} for s in sess},
        "same_performer_sessions": {s.name: {"minutes": s.duration / 60, "actions": len(s.takes[0].actions)}
                                    for s in same_sess},
        "latency": lat,
        "controller_gaps": {name: len(run.gaps) for name, run, _ in runs},
        "timings_s": timings,
        "files": [str(p.relative_to(out)) for p in written],
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=_jsonable))
    total = time.perf_counter() - t_start
    _log(f"\nwrote {len(written) + 1} files to {out}/ in {total:.1f} s:")
    for p in written + [out / "summary.json"]:
        _log(f"  {p.relative_to(out)}")
    return 0


def _events(run) -> list:
    return [d.event for d in run.decisions]


def _latency(run) -> dict:
    """Measured delay from the start of the pad frame a 60 Hz frame shows to its emission."""
    d = np.array([f.emit_time - f.pad_frame / run.pad_rate for f in run.session_frames()])
    return {"min_s": float(d.min()), "max_s": float(d.max()), "pad_frames": float(np.round(d.max() * run.pad_rate, 6)),
            "expected_s": (run.look_ahead + 2) / run.pad_rate}


def _jsonable(x):
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.floating,)):
        return float(x)
    if isinstance(x, np.ndarray):
        return x.tolist()
    return str(x)


def _save(fig, path: Path, dpi: int = 90) -> Path:
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def _figures(out: Path, db, model, runs, ev) -> list[Path]:
    """The paper's figures on the demo's data, drawn by the same :mod:`footsee.viz` functions as ``make figures``."""
    from .features import extract_features
    from .recognition import activity_score
    from .reporting.recognition import run_recognition
    from .viz.confusion import confusion_figure
    from .viz.curves import plot_activity_timeline
    from .viz.fig4 import database_occurrences, fig4
    from .viz.fig6 import fig6, fig6_grid
    from .viz.panels import pressure_beside_pose

    written = []
    name, run, take = runs[0]
    fs = extract_features(take.pressure)
    # Fig. 3: pressure (colour bar in levels and kPa) with labelled feet beside the pose, mid-step
    step_seg = next((s for s in take.actions if s.type == "step"), take.actions[0])
    i = (step_seg.pad_start + step_seg.pad_end) // 2
    pos = take.motion.positions()
    fig = pressure_beside_pose(take.pressure.frames[i], take.motion.skeleton, pos[5 * i], take.pressure.spec,
                               labels=fs.labels[i], title=f"{name}, pad frame {i} ({step_seg.label})")
    written.append(_save(fig, out / "fig3_pressure_and_pose.png"))
    # Fig. 4: hip, knee and ankle angles of both legs per step type, from the database's steps
    written.append(_save(fig4(database_occurrences(db, types=("step",)),
                              title="Fig. 4: the default database's steps"), out / "fig4_step_joint_angles.png", 80))
    # recognition timeline
    act = activity_score(model.vectors(fs), model.recognition.quiet)
    fig = plot_activity_timeline(act, model.recognition.threshold, take.segments, _events(run),
                                 look_back=model.params.look_back, title=f"recognition timeline, {name}")
    fig.tight_layout()
    written.append(_save(fig, out / "timeline_session_1.png", 80))
    # Fig. 6 at a correctly recognized moment (its verdict in the caption), Fig. 6's grid, the confusion
    rr = run_recognition(db, [Database((take,), name)], model=model)
    try:
        written.append(_save(fig6(rr), out / "fig6_panel.png", 80))
        written.append(_save(fig6_grid(rr, dpi=80), out / "fig6_grid.png", 80))
    except ValueError as exc:
        print(f"    Fig. 6 skipped: {exc}")
    written.append(_save(confusion_figure(ev, title="confusion over the test sessions (the controller's decisions)"),
                         out / "confusion.png", 80))
    # 3D avatar (pyvista, offscreen)
    try:
        from .viz.avatar import render_avatar

        p = out / "avatar_3d.png"
        render_avatar(take.motion.skeleton, pos[5 * i], take.pressure.spec, path=p, window_size=(480, 480),
                      pressure_frame=take.pressure.frames[i], axes=True,
                      title=f"{name}, pad frame {i} ({step_seg.label})")
        written.append(p)
    except Exception as exc:  # VTK without a renderer: say so, keep going
        print(f"    3D avatar skipped: {exc}")
    return written


def _animation(out: Path, db, run, take, seconds: float) -> list[Path]:
    """The player's MP4 (1280 x 720, labels burned in) of an excerpt opening on a correctly recognized action."""
    from .viz.controller_log import session_log
    from .viz.player import Player

    player = Player(db, Database((take,), take.name), log=session_log(run), scene="auto")
    spans = [(s.pad_start, s.pad_end) for s in take.actions]
    ok = [a for a, b in spans if player.view((a + b) // 2).verdict == "right"]
    start = max((ok[0] if ok else spans[0][0]) - 12, 0)
    n = int(seconds * take.pressure.spec.rate)
    p = player.export_mp4(out / "session_excerpt.mp4", start, min(start + n, player.n_frames))
    player.close()
    return [p]
