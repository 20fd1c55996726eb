"""``footsee demo``: the main demo on the embedded default data."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "demo"
HELP = "run the main demo on the embedded default data"
DESCRIPTION = ("Build (or reuse) the default data, run the online controller over the test sessions,\n"
               "print the recognition table and write figures, an animation, the avatar's BVH,\n"
               "the decision logs and a JSON summary into one folder.")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=Path("out/demo"),
                        help="output folder, created if missing (default out/demo)")


def run(args: argparse.Namespace) -> int:
    from .args import output_dir

    out = output_dir(args.out, "--out")
    from ..demo import run_demo

    return run_demo(out)
