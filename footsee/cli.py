"""Command line: ``footsee demo | data | build-db | evaluate | recognize | bench | sweep``.

Run ``footsee <command> --help`` for each command's options.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from .paths import shared_data_dir

__all__ = ["main", "build_parser"]


def _cmd_data(args: argparse.Namespace) -> int:
    """Summarize the shared real data found."""
    root = shared_data_dir()
    print(f"shared real data: {root}")
    if not root.exists():
        print("  not found (set FOOTSEE_SHARED_DATA to the folder holding mocap/ and pressure/)")
        return 0
    rows = [
        ("HDM05 ASF skeletons", "mocap/hdm05", "*.asf"),
        ("HDM05 AMC takes", "mocap/hdm05", "*.amc"),
        ("Bandai-Namco BVH takes", "mocap/bandai", "*.bvh"),
        ("Tekscan F-Scan recordings", "pressure/footpress_fscan", "*.asf"),
        ("MUN104 templates", "pressure/mun104_template", "*.csv"),
    ]
    for label, sub, pat in rows:
        n = len(list((root / sub).glob(pat))) if (root / sub).exists() else 0
        print(f"  {label:28s} {n:4d}  ({sub})")
    hdm = root / "mocap" / "hdm05"
    if hdm.exists():
        actors = sorted({p.name.split("_")[1] for p in hdm.glob("HDM_*_*.amc")})
        print(f"  HDM05 performers: {', '.join(actors)}")
    return 0


def _cmd_build_db(args: argparse.Namespace) -> int:
    from .synth.sessions import ensure_default

    if not args.default:
        print("build-db: only --default is available here; build databases from mocap with "
              "`footsee evaluate --mocap DIR` or footsee.synth in Python", file=sys.stderr)
        return 2
    t = time.perf_counter()
    paths = ensure_default(args.out, rebuild=args.rebuild)
    for name, p in paths.items():
        print(f"{name}: {p}")
    print(f"({time.perf_counter() - t:.1f} s)")
    return 0


def _print_evaluation(ev) -> None:
    import pandas as pd

    with pd.option_context("display.width", 200, "display.max_columns", 60, "display.max_rows", 200):
        print(ev.by_class().to_string())
        print()
        print(ev.by_kind().to_string())
    print(f"\nrecognition rate: {ev.rate:.3f} ({ev.n_correct}/{ev.n} actions); false alarms: {ev.false_alarms}")
    errs = ev.errors()
    if errs:
        print("errors by kind: " + ", ".join(f"{k}: {v}" for k, v in errs.items()))


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from .cli_evaluate import recognizer_overrides, run_mocap_evaluation, wants_mocap
    from .database import load_database
    from .pipeline import evaluate_sessions, model_from_database
    from .recognition import RecognitionParams

    if wants_mocap(args):
        return run_mocap_evaluation(args)
    if not args.db or not args.sessions:
        print("evaluate: give --db DB --sessions S1 [S2 ...], or --mocap DIR --protocol same-subject, "
              "or --train-mocap DIR --test-mocap DIR", file=sys.stderr)
        return 2
    rp = RecognitionParams().with_(**recognizer_overrides(args))
    db = load_database(args.db)
    sessions = [load_database(s) for s in args.sessions]
    model = model_from_database(db, rp, matcher=args.matcher)
    ev = evaluate_sessions(model, sessions)
    _print_evaluation(ev)
    if args.json:
        out = ev.to_dict()
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(out, indent=2))
        print(f"wrote {args.json}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="footsee", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)

    d = sub.add_parser("data", help="summarize the shared real data found")
    d.set_defaults(func=_cmd_data)

    b = sub.add_parser("build-db", help="build the default database and test sessions")
    b.add_argument("--default", action="store_true", help="the embedded default data (fixed seeds)")
    b.add_argument("--out", type=Path, default=None, help="output folder (default data/default)")
    b.add_argument("--rebuild", action="store_true", help="rebuild even if a cached build exists")
    b.set_defaults(func=_cmd_build_db)

    e = sub.add_parser("evaluate", help="recognition rate of sessions against a database (§7)")
    e.add_argument("--db", type=Path, help="database file (.fsdb)")
    e.add_argument("--sessions", type=Path, nargs="+", help="session files (.fsdb)")
    e.add_argument("--json", type=Path, help="write the results as JSON")
    e.add_argument("--look-back", type=int, default=6, help="l (default 6)")
    e.add_argument("--look-ahead", type=int, default=10, help="k (default 10)")
    e.add_argument("--threshold", type=float, default=None,
                   help="activity threshold (default: the chi-square 0.999 quantile, one dof per feature: "
                        "36.12 for the 14 default features)")
    e.add_argument("--matcher", default=None, help="hat (default), dtw or frame")
    from .cli_evaluate import TEMPO_VARIANTS_HELP, add_mocap_arguments

    e.add_argument("--tempo-variants", type=float, nargs="*", default=None, metavar="RATE", help=TEMPO_VARIANTS_HELP)

    add_mocap_arguments(e)
    e.set_defaults(func=_cmd_evaluate)

    from .cli_recognize import add_parser as _add_recognize

    _add_recognize(sub)

    demo = sub.add_parser("demo", help="run the main demo on the embedded default data")
    demo.add_argument("--out", type=Path, default=Path("out/demo"), help="output folder")
    demo.set_defaults(func=_cmd_demo)
    return p


def _cmd_demo(args: argparse.Namespace) -> int:
    from .demo import run_demo

    return run_demo(args.out)


def main(argv: list[str] | None = None) -> int:
    from .errors import FootSeeError

    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except FootSeeError as exc:  # bad input: one clear line, no traceback
        print(f"footsee {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
