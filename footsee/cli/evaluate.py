"""``footsee evaluate``: the recognition rate of test sessions against a database (§7).

Two sources of sessions: saved files (``--db DB --sessions S1 S2 ...``), or
real mocap put on the simulated pad (``--mocap DIR`` or ``--train-mocap DIR
--test-mocap DIR``, :mod:`footsee.cli.evaluate_mocap`). The rate is counted as
the paper counts it (:mod:`footsee.evaluation`).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .args import float_in, int_in

NAME = "evaluate"
HELP = "recognition rate of sessions against a database (§7)"
DESCRIPTION = """\
Recognize every take of the test sessions with a model built from the database and count
the recognition rate as the paper does (motion type, side and extent must all match).

  footsee evaluate --db DB.fsdb --sessions S1.fsdb [S2.fsdb ...] [--json OUT]
  footsee evaluate --mocap DIR --protocol same-subject [--labels RULES] [--json OUT]
  footsee evaluate --train-mocap DIR --test-mocap DIR [--json OUT]

Numeric options are checked: look-back and look-ahead 0..60 pad frames, threshold
1e-06..1e+06, label neighbours 1..100, tempo variants 0.25..4."""

TEMPO_VARIANTS_HELP = ("database takes also as performed RATE times as fast (default 0.8 1.25; the option "
                       "alone: the recorded takes only, as the paper)")


def add_recognizer_arguments(parser: argparse.ArgumentParser) -> None:
    """The recognizer settings every evaluation takes (bounded: :data:`footsee.cli.args.LIMITS`)."""
    parser.add_argument("--look-back", type=int_in("look_back"), default=None, help="l in pad frames (default 6)")
    parser.add_argument("--look-ahead", type=int_in("look_ahead"), default=None, help="k in pad frames (default 10)")
    parser.add_argument("--threshold", type=float_in("threshold"), default=None,
                        help="activity threshold (default: the chi-square 0.999 quantile, one degree of freedom "
                             "per feature: 36.12 for the 14 default features)")
    parser.add_argument("--matcher", default=None, help="hat (default), dtw or frame")
    parser.add_argument("--tempo-variants", type=float_in("tempo_variants"), nargs="*", default=None,
                        metavar="RATE", help=TEMPO_VARIANTS_HELP)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from .evaluate_mocap import add_mocap_arguments

    parser.add_argument("--db", type=Path, help="database file (.fsdb)")
    parser.add_argument("--sessions", type=Path, nargs="+", help="session files (.fsdb)")
    parser.add_argument("--json", type=Path, help="write the results as JSON (the folder must exist)")
    add_recognizer_arguments(parser)
    add_mocap_arguments(parser)


def print_evaluation(ev) -> None:
    """The per-class and per-kind tables and the overall rate, rounded."""
    import pandas as pd

    with pd.option_context("display.width", 200, "display.max_columns", 60, "display.max_rows", 200,
                           "display.precision", 3):
        print(ev.by_class().to_string())
        print()
        print(ev.by_kind().to_string())
    rate = "n/a" if ev.rate is None else f"{ev.rate:.3f}"
    print(f"\nrecognition rate: {rate} ({ev.n_correct}/{ev.n} actions); false alarms: {ev.false_alarms}")
    errs = ev.errors()
    if any(errs.values()):
        print("errors by kind: " + ", ".join(f"{k}: {v}" for k, v in errs.items()))


def write_json(path: Path, data: dict) -> None:
    """Write ``data`` as indented JSON, atomically."""
    from ..io.atomic import write_text

    write_text(path, json.dumps(data, indent=2) + "\n")
    print(f"wrote {path}")


def load_input_database(path: Path, role: str):
    """A checked input database; a malformed file is reported as the ``role`` it plays."""
    from ..database import load_database
    from ..errors import FormatError
    from .args import input_file, named_input_error

    input_file(path, role)
    try:
        return load_database(path)
    except FormatError as exc:
        raise named_input_error(role, exc) from None


def run(args: argparse.Namespace) -> int:
    from .args import UsageError, distinct_paths, output_file
    from .evaluate_mocap import recognizer_overrides, run_mocap_evaluation, wants_mocap

    if wants_mocap(args):
        return run_mocap_evaluation(args)
    if not args.db or not args.sessions:
        raise UsageError("give --db DB --sessions S1 [S2 ...], or --mocap DIR --protocol same-subject, "
                         "or --train-mocap DIR --test-mocap DIR")
    if args.json is not None:
        output_file(args.json, "--json")
        distinct_paths({"--json": args.json}, {"--db": args.db, **{f"session {s}": s for s in args.sessions}})
    from ..pipeline import evaluate_sessions, model_from_database
    from ..recognition import RecognitionParams

    rp = RecognitionParams().with_(**recognizer_overrides(args))
    db = load_input_database(args.db, "database")
    sessions = [load_input_database(s, "session") for s in args.sessions]
    model = model_from_database(db, rp, matcher=args.matcher)
    ev = evaluate_sessions(model, sessions)
    print_evaluation(ev)
    if args.json is not None:
        write_json(args.json, ev.to_dict())
    return 0
