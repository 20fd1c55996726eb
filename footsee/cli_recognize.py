"""``footsee recognize``: an offline run of the online loop over a pad recording.

::

    footsee recognize --db DB.fsdb RECORDING --out avatar.bvh [--log decisions.csv]

``RECORDING`` is a footsee pad file (``*.npz``, :func:`footsee.io.padfile.load_pad_recording`)
or a database (``*.fsdb``) whose first take's pressure is used. The recognition
model is built from the database's own pad features with the per-user
normalization (:func:`footsee.pipeline.model_from_database`; ``--raw-features``:
the paper's raw features, :func:`footsee.controller.model_from_database`); the controller
(:func:`footsee.controller.run`) drives the avatar frame by frame with the
paper's fixed latency, and the avatar's 60 Hz motion is written as BVH (opens
in Blender) and the decision log as CSV.
"""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["add_parser", "cmd_recognize", "load_recording"]


def load_recording(path: Path):
    """The pad frames of ``path``: a footsee pad file (.npz) or a database (.fsdb, first take)."""
    from .database import Database
    from .errors import FormatError
    from .io.padfile import load_pad_recording

    path = Path(path)
    if path.suffix.lower() == ".fsdb":
        db = Database.load(path)
        if len(db) == 0:
            raise FormatError(path, None, "the database holds no takes")
        return db.takes[0].pressure
    return load_pad_recording(path)


def cmd_recognize(args: argparse.Namespace) -> int:
    from . import controller as C
    from .database import Database
    from .io.bvh import write_bvh
    from .recognition import RecognitionParams

    db = Database.load(args.db)
    rparams = RecognitionParams() if args.look_ahead is None else RecognitionParams().with_(look_ahead=args.look_ahead)
    if args.raw_features:
        model = C.model_from_database(db, rparams)
    else:
        from .pipeline import model_from_database

        model = model_from_database(db, rparams)
    seq = load_recording(args.recording)
    if db.spec is not None and seq.spec.shape != db.spec.shape:
        print(f"warning: the recording's pad is {seq.spec.shape}, the database's {db.spec.shape}; "
              "every frame will be logged as a gap")
    params = C.ControllerParams(ik=not args.no_ik, contacts=not args.no_contacts)
    run = C.run(db, model, seq, params)
    motion = run.motion(name=Path(args.out).stem)
    out = write_bvh(motion, args.out)
    print(f"{len(seq)} pad frames -> {motion.n_frames} avatar frames at {motion.rate:g} Hz "
          f"(latency {(run.look_ahead + 2) / run.pad_rate:.3f} s): {out}")
    decisions = [d for d in run.decisions if d.event.kind in ("start", "switch")]
    print(f"{len(decisions)} actions recognized, {len(run.gaps)} bad or missing pad frames, "
          f"{len(run.step_fixes)} step landings corrected")
    if args.log is not None:
        log = Path(args.log)
        log.parent.mkdir(parents=True, exist_ok=True)
        run.decision_table().to_csv(log, index=False)
        print(f"decision log: {log}")
    return 0


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``recognize`` on an ``argparse`` sub-parsers object."""
    p = subparsers.add_parser("recognize", help="drive the avatar from a pad recording (offline online loop)",
                              description=__doc__.splitlines()[0])
    p.add_argument("recording", type=Path, help="pad recording (.npz footsee pad file) or database (.fsdb)")
    p.add_argument("--db", type=Path, required=True, help="the motion database (.fsdb)")
    p.add_argument("--out", type=Path, required=True, help="avatar motion to write (.bvh)")
    p.add_argument("--log", type=Path, default=None, help="decision log to write (.csv)")
    p.add_argument("--look-ahead", type=int, default=None, help="recognizer look-ahead k (default 10)")
    p.add_argument("--no-ik", action="store_true", help="switch the pressure-driven IK off")
    p.add_argument("--no-contacts", action="store_true", help="switch foot-contact keeping off")
    p.add_argument("--raw-features", action="store_true",
                   help="recognize on the paper's raw features (no per-user normalization)")
    p.set_defaults(func=cmd_recognize)
    return p
