"""``footsee build-db``: build the default database and its test sessions."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

NAME = "build-db"
HELP = "build the default database and test sessions"
DESCRIPTION = ("Build the embedded default data (fixed seeds): the database, four test sessions of\n"
               "another performer and four of the database's own performer, cached in a folder.\n"
               "Databases from real mocap are built by 'footsee evaluate --mocap DIR' or in Python\n"
               "(footsee.synth).")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--default", action="store_true", help="the embedded default data (fixed seeds)")
    parser.add_argument("--out", type=Path, default=None,
                        help="output folder, created if missing (default data/default)")
    parser.add_argument("--rebuild", action="store_true", help="rebuild even if a cached build exists")


def run(args: argparse.Namespace) -> int:
    from ..paths import data_dir
    from .args import UsageError, output_dir

    if not args.default:
        raise UsageError("only --default is available here; build databases from mocap with "
                         "'footsee evaluate --mocap DIR' or footsee.synth in Python")
    out = output_dir(args.out if args.out is not None else data_dir() / "default", "--out")
    from ..synth.sessions import ensure_default

    t = time.perf_counter()
    paths = ensure_default(out, rebuild=args.rebuild)
    for name, p in paths.items():
        print(f"{name}: {p}")
    print(f"({time.perf_counter() - t:.1f} s)")
    return 0
