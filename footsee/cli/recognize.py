"""``footsee recognize``: an offline run of the online loop over a pad recording.

::

    footsee recognize --db DB.fsdb RECORDING --out avatar.bvh [--log decisions.csv]

``RECORDING`` is a footsee pad file (``*.npz``, :func:`footsee.io.padfile.load_pad_recording`)
or a database file (``*.fsdb``) whose first take is the recording; such a take
carries its labelled segments, and the command then prints the recognition
rate, counted as ``footsee evaluate`` counts it (:func:`footsee.evaluation.score_session`),
and adds the truth beside every decision of the log. The recognition model is
built from the database's own pad features with the per-user normalization
(:func:`footsee.pipeline.model_from_database`; ``--raw-features``: the paper's
raw features, :func:`footsee.controller.model_from_database`); the controller
(:func:`footsee.controller.run`) drives the avatar frame by frame with the
paper's fixed latency, and the avatar's 60 Hz motion is written as BVH (opens
in Blender) and the decision log as CSV.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .args import int_in

__all__ = ["NAME", "add_arguments", "run", "load_recording", "decision_log"]

NAME = "recognize"
HELP = "drive the avatar from a pad recording (offline online loop)"
DESCRIPTION = """\
Run the online controller over a pad recording: pad frames in at the pad rate, the avatar's
motion out at 60 Hz with the paper's fixed latency, written as BVH; optionally the decision
log as CSV. A recording saved as a database file (.fsdb, its first take) carries labels:
the command then prints the recognition rate as 'footsee evaluate' counts it, and the log
gets the truth beside each decision. --look-ahead is 0..60 pad frames (default 10)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("recording", type=Path,
                        help="pad recording (.npz footsee pad file, or .fsdb: its first take, with labels)")
    parser.add_argument("--db", type=Path, required=True, help="the motion database (.fsdb)")
    parser.add_argument("--out", type=Path, required=True, help="avatar motion to write (.bvh; the folder must exist)")
    parser.add_argument("--log", type=Path, default=None, help="decision log to write (.csv; the folder must exist)")
    parser.add_argument("--look-ahead", type=int_in("look_ahead"), default=None,
                        help="recognizer look-ahead k in pad frames, 0..60 (default 10)")
    parser.add_argument("--no-ik", action="store_true", help="switch the pressure-driven IK off")
    parser.add_argument("--no-contacts", action="store_true", help="switch foot-contact keeping off")
    parser.add_argument("--raw-features", action="store_true",
                        help="recognize on the paper's raw features (no per-user normalization)")


def load_recording(path: Path):
    """``(pressure, segments)`` of ``path``: a pad file (.npz, no segments) or a database file's first take.

    Raises :class:`~footsee.cli.args.UsageError` naming the recording for a
    missing, empty or malformed file.
    """
    from ..database import load_database
    from ..errors import FormatError
    from ..io.padfile import load_pad_recording
    from .args import UsageError, input_file, named_input_error

    path = input_file(path, "recording")
    try:
        if path.suffix.lower() == ".fsdb":
            db = load_database(path)
            if len(db) == 0:
                raise UsageError(f"recording {path}: the file holds no takes")
            take = db.takes[0]
            return take.pressure, take.segments
        return load_pad_recording(path), ()
    except FormatError as exc:
        raise named_input_error("recording", exc) from None


def decision_log(run, segments, look_back: int):
    """The controller's decision table with the truth columns of :func:`footsee.evaluation.decision_truth`."""
    import pandas as pd

    from ..evaluation import decision_truth

    table = run.decision_table()
    if not segments:
        return table
    truth = pd.DataFrame(decision_truth([d.event for d in run.decisions], segments, look_back),
                         columns=["truth", "truth_start", "truth_end", "counted", "correct"], index=table.index)
    return pd.concat([table, truth], axis=1)


def _check_paths(args: argparse.Namespace) -> None:
    from .args import distinct_paths, input_file, output_file

    input_file(args.db, "database")
    input_file(args.recording, "recording")
    output_file(args.out, "--out")
    if args.log is not None:
        output_file(args.log, "--log")
    distinct_paths({"--out": args.out, "--log": args.log}, {"--db": args.db, "the recording": args.recording})


def _report(run, motion, seq, out: Path, segments, look_back: int) -> None:
    from ..evaluation import score_session

    print(f"{len(seq)} pad frames -> {motion.n_frames} avatar frames at {motion.rate:g} Hz "
          f"(latency {(run.look_ahead + 2) / run.pad_rate:.3f} s): {out}")
    decisions = [d for d in run.decisions if d.event.kind in ("start", "switch")]
    print(f"{len(decisions)} decisions (start or switch), {len(run.gaps)} bad or missing pad frames, "
          f"{len(run.step_fixes)} step landings corrected")
    if segments:
        score = score_session([d.event for d in run.decisions], segments, look_back=look_back)
        rate = "n/a" if score.rate is None else f"{score.rate:.3f}"
        print(f"recognition rate {rate} ({score.n_correct}/{score.n} labelled actions, counted as "
              f"'footsee evaluate' counts), {len(score.false_alarms)} false alarms")


def run(args: argparse.Namespace) -> int:
    _check_paths(args)
    from .. import controller as C
    from ..io.bvh import write_bvh
    from ..recognition import RecognitionParams
    from .evaluate import load_input_database

    db = load_input_database(args.db, "database")
    seq, segments = load_recording(args.recording)
    rparams = RecognitionParams() if args.look_ahead is None else RecognitionParams().with_(look_ahead=args.look_ahead)
    if args.raw_features:
        model = C.model_from_database(db, rparams)
    else:
        from ..pipeline import model_from_database

        model = model_from_database(db, rparams)
    if db.spec is not None and seq.spec.shape != db.spec.shape:
        print(f"warning: the recording's pad is {seq.spec.shape}, the database's {db.spec.shape}; "
              "every frame will be logged as a gap")
    params = C.ControllerParams(ik=not args.no_ik, contacts=not args.no_contacts)
    run_ = C.run(db, model, seq, params)
    motion = run_.motion(name=Path(args.out).stem)
    out = write_bvh(motion, args.out)
    _report(run_, motion, seq, out, segments, rparams.look_back)
    if args.log is not None:
        from ..io.atomic import write_text

        write_text(args.log, decision_log(run_, segments, rparams.look_back).to_csv(index=False,
                                                                                    float_format="%.6g"))
        print(f"decision log: {args.log}")
    return 0
