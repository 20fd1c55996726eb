"""``footsee bench``: the speed and scale figures, each beside its reference path, printed and as JSON.

::

    footsee bench [--json OUT] [--quick] [--memory-minutes M] [--no-sweep]

Runs :func:`footsee.bench.report.run_benchmarks` on the default data (built on
first use) and prints one line per figure; ``--json`` also writes the report
(keys in :mod:`footsee.bench.report`).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .args import float_in

NAME = "bench"
HELP = "measure the speed and scale figures (features, controller, recognizer, pad simulator, memory)"
DESCRIPTION = """\
Measure the workbench's speed and scale on the default data, each figure beside its naive
reference in the same run (the features' numpy reference, the pad simulator's numpy engine,
the first controller where its frozen copy is importable), with the ratios: features batch and
streaming frames/s, the controller's and the recognizer's ms per pad frame (the database 1x,
10x and 100x), pad simulator frames/s, the peak memory of 'footsee recognize' on a long
recording (a child process) and the sweep's speed-up from 1 to 2 workers. Times are CPU time;
on a shared machine read the ratios. --quick: short data, databases 1x and 10x, no memory run."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", type=Path, default=None, help="write the report as JSON here")
    parser.add_argument("--quick", action="store_true", help="short data, databases 1x and 10x, no memory run")
    parser.add_argument("--memory-minutes", type=float_in("minutes"), default=None,
                        help="length of the recording of the memory figure, 0..600 minutes (0: skip; default 10)")
    parser.add_argument("--seconds", type=float_in("seconds"), default=None,
                        help="pad time through the controller and the recognizer, 1..3600 s (default 60)")
    parser.add_argument("--no-sweep", action="store_true", help="skip the sweep's 1-to-2-worker figure")


def _settings(args: argparse.Namespace):
    from ..bench.report import BenchSettings

    s = BenchSettings()
    if args.quick:
        s = BenchSettings(feature_frames=300, controller_seconds=15.0, recognizer_seconds=15.0, factors=(1, 10),
                          pad_seconds=10.0, memory_minutes=0.0, sweep=False, repeat=1)
    changes = {}
    if args.memory_minutes is not None:
        changes["memory_minutes"] = float(args.memory_minutes)
    if args.seconds is not None:
        changes["controller_seconds"] = changes["recognizer_seconds"] = float(args.seconds)
    if args.no_sweep:
        changes["sweep"] = False
    return BenchSettings(**{**s.__dict__, **changes})


def run(args: argparse.Namespace) -> int:
    from .args import output_file

    if args.json is not None:
        output_file(args.json, "--json")
    from ..bench.report import run_benchmarks, summary_lines

    report = run_benchmarks(_settings(args), progress=lambda name: print(f"... {name}", file=sys.stderr, flush=True))
    for line in summary_lines(report):
        print(line)
    if args.json is not None:
        from ..io.atomic import write_text

        write_text(args.json, json.dumps(report, indent=2))
        print(f"report: {args.json}")
    return 0
