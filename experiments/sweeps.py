"""Parameter sweeps on the default data: rate against latency and the threshold, a denser, faster pad.

``python -m experiments.sweeps [--quick] [--only window|pad] [--out DIR]`` writes
``figures/sweep_window.csv``, ``sweep_threshold.csv``, ``sweep_pad.csv`` and the
PNGs ``sweep_latency.png``, ``sweep_pad.png``. The sweeps are
:mod:`footsee.reporting.sweeps`, the plots :mod:`footsee.viz.sweeps`; ``--quick``
runs a reduced grid on the small example data.
"""

from __future__ import annotations

import argparse
import time
from typing import Sequence

from footsee.reporting.sweeps import (FULL_GRID, QUICK_GRID, pad_sweep, sweep_features, threshold_sweep,
                                      window_sweep)
from footsee.viz.sweeps import plot_pad_sweep, plot_window_sweep

__all__ = ["main"]


def main(argv: Sequence[str] | None = None) -> int:
    from experiments.fig_common import describe, figures_dir, recognition_data, save_figure, save_table

    ap = argparse.ArgumentParser(prog="python -m experiments.sweeps", description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="reduced grid on the small example data")
    ap.add_argument("--only", choices=("window", "pad"), help="run one family only")
    ap.add_argument("--out", default=None, help="output folder (default figures/)")
    args = ap.parse_args(argv)
    out = figures_dir(args.out)
    grid = QUICK_GRID if args.quick else FULL_GRID
    t_all = time.perf_counter()
    db, sessions, what = recognition_data(args.quick)
    n_actions = sum(len(t.actions) for s in sessions for t in s.takes)
    print(f"data: {what}: database {db.duration:.0f} s, {len(db.index())} actions; "
          f"{len(sessions)} sessions, {n_actions} actions", flush=True)
    written = []

    def progress(m):
        print("  " + m, flush=True)

    if args.only in (None, "window"):
        t0 = time.perf_counter()
        dbf, sf = sweep_features(db, sessions)
        print(f"features: {time.perf_counter() - t0:.1f} s", flush=True)
        win = window_sweep(db, sessions, grid["k"], grid["l"], db_features=dbf, sess_features=sf, progress=progress)
        th = threshold_sweep(db, sessions, grid["threshold"], db_features=dbf, sess_features=sf, progress=progress)
        written += [save_table(win, out / "sweep_window.csv"), save_table(th, out / "sweep_threshold.csv"),
                    save_figure(plot_window_sweep(win, th, f"recognition against latency ({what})"),
                                out / "sweep_latency.png")]
    if args.only in (None, "pad"):
        pad = pad_sweep(db, sessions, progress=progress)
        written += [save_table(pad, out / "sweep_pad.csv"),
                    save_figure(plot_pad_sweep(pad, f"a denser, faster pad (§8; {what})"), out / "sweep_pad.png")]
    for p in written:
        print("wrote", describe(p))
    print(f"total {time.perf_counter() - t_all:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
