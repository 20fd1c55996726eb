"""``footsee sweep``: a grid of recognizer and pad settings over a protocol's folds, on Dask.

::

    footsee sweep [--protocol default|same-performer | --db DB --folds S1 S2 ...]
                  [--look-back L,..] [--look-ahead K,..] [--threshold T|default,..] [--matcher hat,dtw,frame]
                  [--pad PITCH_MM@HZ,..] [--tempo R:R|none;..] --out TABLE.csv|.parquet
                  [--cache DIR] [--workers N | --scheduler ADDRESS | --serial]

See :mod:`footsee.sweep` for the cells, the cache and what each task reads.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .args import LIMITS, UsageError, int_in

NAME = "sweep"
HELP = "run a grid of recognizer and pad settings over a protocol's folds (Dask)"
DESCRIPTION = """\
Run every combination of the given settings over the folds of a protocol (one fold per session
file) and write a tidy table, one row per setting and fold (CSV, or parquet where pyarrow is
installed). --protocol default: the default database and the other performer's four sessions;
same-performer: the database performer's four sessions (the paper's protocol); or --db and
--folds for any files. Lists are comma-separated: --look-ahead 6,10,14 --matcher hat,dtw
--threshold default,50 --pad 12.7@12,6.35@24 (pitch in mm @ rate in Hz) --tempo '0.8:1.25;none'
(semicolon-separated sets of rates). Each cell is cached under --cache by the hash of its setting,
fold and data, so an interrupted sweep resumes. Cells run on a local Dask cluster of --workers
processes (127.0.0.1), on an existing cluster (--scheduler tcp://HOST:PORT; the workers must see
the same files) or in this process (--serial); the numbers are the same."""


def _list(convert, what: str):
    def parse(text: str):
        out = []
        for part in str(text).split(","):
            try:
                out.append(convert(part.strip()))
            except (ValueError, TypeError, argparse.ArgumentTypeError) as exc:
                raise argparse.ArgumentTypeError(f"{what}: {exc}") from None
        if not out:
            raise argparse.ArgumentTypeError(f"{what}: empty list")
        return out

    return parse


def _threshold(text: str):
    if text == "default":
        return None
    lo, hi, _ = LIMITS["threshold"]
    v = float(text)
    if not lo <= v <= hi:
        raise ValueError(f"{text!r} is outside {lo:g}..{hi:g} (or 'default')")
    return v


def _pad(text: str):
    pitch, _, rate = text.partition("@")
    p, r = float(pitch), float(rate or 12)
    if not (1.0 <= p <= 50.0 and 1.0 <= r <= 120.0):
        raise ValueError(f"{text!r}: pitch 1..50 mm and rate 1..120 Hz")
    return (p, r)


def _tempo(text: str):
    sets = []
    for part in str(text).split(";"):
        part = part.strip()
        if part in ("none", ""):
            sets.append(())
            continue
        rates = tuple(float(r) for r in part.split(":"))
        lo, hi, _ = LIMITS["tempo_variants"]
        if not all(lo <= r <= hi for r in rates):
            raise argparse.ArgumentTypeError(f"--tempo: rates must lie in {lo:g}..{hi:g}, got {part!r}")
        sets.append(rates)
    return sets


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--protocol", choices=("default", "same-performer"), default=None,
                        help="the default data's protocol (default: default)")
    parser.add_argument("--db", type=Path, default=None, help="database file (with --folds)")
    parser.add_argument("--folds", type=Path, nargs="+", default=None, help="session files, one fold each")
    parser.add_argument("--look-back", type=_list(int_in("look_back"), "--look-back"), default=[6])
    parser.add_argument("--look-ahead", type=_list(int_in("look_ahead"), "--look-ahead"), default=[10])
    parser.add_argument("--threshold", type=_list(_threshold, "--threshold"), default=[None])
    parser.add_argument("--matcher", type=_list(_matcher, "--matcher"), default=["hat"])
    parser.add_argument("--pad", type=_list(_pad, "--pad"), default=[(12.7, 12.0)])
    parser.add_argument("--tempo", type=_tempo, default=[(0.8, 1.25)])
    parser.add_argument("--out", type=Path, required=True, help="the table to write (.csv or .parquet)")
    parser.add_argument("--cache", type=Path, default=Path("out/sweep-cache"),
                        help="folder of cached cells (default out/sweep-cache)")
    parser.add_argument("--workers", type=int_in("workers"), default=2, help="local Dask workers, 1..64 (default 2)")
    parser.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")
    parser.add_argument("--serial", action="store_true", help="run the cells in this process")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def _matcher(text: str) -> str:
    if text not in ("hat", "dtw", "frame"):
        raise ValueError(f"{text!r} is not one of hat, dtw, frame")
    return text


def protocol_of(args: argparse.Namespace):
    """The :class:`~footsee.sweep.Protocol` the options name (files checked)."""
    from ..sweep import Protocol
    from .args import input_file

    if args.db is not None or args.folds is not None:
        if args.protocol is not None or args.db is None or not args.folds:
            raise UsageError("give --protocol, or --db with --folds")
        db = input_file(args.db, "database")
        return Protocol("files", str(db), tuple(str(input_file(f, "fold")) for f in args.folds))
    from ..synth.sessions import ensure_default

    paths = ensure_default(progress=False)
    prefix = "same_performer_" if args.protocol == "same-performer" else "session_"
    folds = tuple(str(paths[k]) for k in sorted(paths) if k.startswith(prefix))
    return Protocol(args.protocol or "default", str(paths["db"]), folds)


def _write(table, out: Path) -> None:
    from ..io.atomic import write_bytes

    if out.suffix.lower() == ".parquet":
        try:
            import io

            buf = io.BytesIO()
            table.to_parquet(buf, index=False)
        except ImportError:
            raise UsageError("--out: writing parquet needs pyarrow (pip install pyarrow), or give a .csv") from None
        write_bytes(out, buf.getvalue())
    else:
        write_bytes(out, table.to_csv(index=False, float_format="%.6g").encode())


def run(args: argparse.Namespace) -> int:
    from .args import output_dir, output_file

    out = output_file(args.out, "--out")
    if args.serial and args.scheduler:
        raise UsageError("give --serial or --scheduler, not both")
    cache = output_dir(args.cache, "--cache")
    protocol = protocol_of(args)
    from ..sweep import make_grid, run_sweep

    grid = make_grid(look_back=args.look_back, look_ahead=args.look_ahead, threshold=args.threshold,
                     matcher=args.matcher, pitch_mm=sorted({p for p, _ in args.pad}),
                     pad_rate=sorted({r for _, r in args.pad}), tempo_variants=args.tempo)
    pads = set(args.pad)
    grid = [s for s in grid if (s.pitch_mm, s.pad_rate) in pads]
    scheduler = "serial" if args.serial else (args.scheduler or "local")
    print(f"{len(grid)} settings x {len(protocol.folds)} folds ({protocol.name}) on {scheduler}")
    table = run_sweep(protocol, grid, cache=cache, scheduler=scheduler, workers=args.workers,
                      progress=not args.no_progress)
    _write(table, out)
    summary = table.groupby([c for c in ("look_back", "look_ahead", "threshold", "matcher", "pitch_mm", "pad_rate",
                                         "tempo_variants")], dropna=False)[["correct", "n", "false_alarms"]].sum()
    summary["rate"] = summary["correct"] / summary["n"]
    print(summary.to_string())
    print(f"table: {out} ({len(table)} rows)")
    return 0
