"""The full demo (``make demo`` / ``footsee demo``).

Builds (or reuses) the default database and the four test sessions, runs the
online controller over the sessions (pad frames in at 12 Hz, avatar frames out
at 60 Hz with the fixed latency), prints the recognition table of §7 (the
test sessions are by another performer), then the rate under the paper's own
protocol (four sessions by the database's performer, recognizer alone), and
writes into one output folder: figures (pressure with labelled feet, joint
angles per step type, the Fig. 6 panel, the recognition timeline, the 3D
avatar), an animation of a session excerpt (GIF and MP4, at most 20 s), the
avatar's motion as BVH, the decision logs, and a JSON summary.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np

__all__ = ["run_demo"]


def _log(msg: str) -> None:
    print(msg, flush=True)


def run_demo(out: str | Path = "out/demo", data: str | Path | None = None, sessions: int | None = None,
             excerpt_seconds: float = 12.0) -> int:
    os.environ.setdefault("MPLBACKEND", "Agg")
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from tqdm.auto import tqdm

    from . import controller as ctl
    from .database import load_database
    from .evaluation import evaluate
    from .pipeline import evaluate_sessions, model_from_database, take_features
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
    written += _animation(out, run, take, model, excerpt_seconds)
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


def _figures(out: Path, db, model, runs, ev) -> list[Path]:
    import matplotlib.pyplot as plt

    from .angles import leg_angles  # noqa: F401  (used by plot_step_angles)
    from .features import extract_features
    from .recognition import activity_score
    from .synth.behaviours import generate
    from .synth.subject import DATABASE_SUBJECT
    from .viz.curves import plot_activity_timeline, plot_step_angles
    from .viz.panels import fig6_panel, pressure_beside_pose

    written = []
    name, run, take = runs[0]
    fs = extract_features(take.pressure)
    # Fig. 3: pressure with labelled feet beside the pose, at a frame in the middle of a step
    step_seg = next((s for s in take.actions if s.type == "step"), take.actions[0])
    i = (step_seg.pad_start + step_seg.pad_end) // 2
    pos = take.motion.positions()
    f = fs.frame(i) if hasattr(fs, "frame") else None
    fig = pressure_beside_pose(take.pressure.frames[i], take.motion.skeleton, pos[5 * i], take.pressure.spec,
                               labels=fs.labels[i], title=f"{name}, pad frame {i} ({step_seg.label})")
    p = out / "fig3_pressure_and_pose.png"
    fig.savefig(p, dpi=90)
    plt.close(fig)
    written.append(p)
    del f
    # Fig. 4: joint angles per step type (procedural steps of the database subject)
    rng = np.random.default_rng(4)
    by_label = {}
    for lab in ("step/left/forward", "step/left/backward", "step/left/left", "step/left/right"):
        by_label[lab] = []
        for _ in range(3):
            b = generate(lab, DATABASE_SUBJECT, rng)
            by_label[lab].append(b.motion[b.onset:b.end])
    fig = plot_step_angles(by_label, side="leading")
    p = out / "fig4_step_joint_angles.png"
    fig.savefig(p, dpi=80)
    plt.close(fig)
    written.append(p)
    # recognition timeline
    X = model.vectors(fs)
    act = activity_score(X, model.recognition.quiet)
    fig = plot_activity_timeline(act, model.recognition.threshold, take.segments, _events(run),
                                 look_back=model.params.look_back)
    p = out / "timeline_session_1.png"
    fig.savefig(p, dpi=80)
    plt.close(fig)
    written.append(p)
    # Fig. 6 panel: input pressure, best-matching database pressure, avatar, user delayed by the latency
    dec = next((e for e in _events(run) if e.kind == "start"), None)
    if dec is not None:
        j = dec.frame + 4
        dbt = db[dec.take_id]
        jj = int(round(dec.take_frame)) + 4
        jj = min(jj, len(dbt.pressure) - 1)
        avatar = run.motion().positions()
        k = min(5 * j, len(avatar) - 1)
        fig = fig6_panel(take.pressure.frames[j], dbt.pressure.frames[jj], take.motion.skeleton, avatar[k],
                         take.motion.skeleton, pos[min(5 * j, len(pos) - 1)], take.pressure.spec,
                         labels=fs.labels[j], title=f"{name}: {dec.label} recognized at pad frame {dec.frame}")
        p = out / "fig6_panel.png"
        fig.savefig(p, dpi=80)
        plt.close(fig)
        written.append(p)
    # 3D avatar (pyvista, offscreen)
    try:
        from .viz.avatar import render_avatar

        p = out / "avatar_3d.png"
        render_avatar(take.motion.skeleton, pos[5 * i], take.pressure.spec, path=p, window_size=(420, 420),
                      pressure_frame=take.pressure.frames[i])
        written.append(p)
    except Exception as exc:  # VTK without a renderer: say so, keep going
        print(f"    3D avatar skipped: {exc}")
    return written


def _animation(out: Path, run, take, model, seconds: float) -> list[Path]:
    from .features import extract_features
    from .viz.animation import animate_session

    seg = take.actions[0]
    start = max(seg.pad_start - 12, 0)
    n = int(seconds * 12)
    frames = take.pressure.frames[start:start + n]
    pos = run.motion().positions()[5 * start:5 * (start + n)]
    labels = extract_features(take.pressure[start:start + n]).labels
    written = []
    for ext in (".gif", ".mp4"):
        p = out / f"session_excerpt{ext}"
        animate_session(frames, take.motion.skeleton, pos, take.pressure.spec, p, fps=12,
                        max_seconds=20.0, labels=labels)
        written.append(p)
    return written
