"""Latency against accuracy: look-ahead k = 2, 4, 6, 8, 10, 16 for the paper's matcher and the learned stage.

Writes ``figures/learned_latency.csv`` (protocol, matcher, k, the output
latency (k + 2) / 12 s, rate, n, footwork, false alarms, the mean time of the
first decision after the labelled start) row by row as they are measured (rows of
the protocols and k not run this time are kept), and
``figures/learned_latency.png`` (rate against latency, one line per
protocol and matcher). :func:`footsee.learned.experiments.latency_curve`.

Run: ``python -m experiments.learned_latency [--protocols default,hdm05-cross] [--ks 2,4,6,8,10,16]``
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from footsee.learned.experiments import LOOK_AHEADS, latency_curve
from footsee.paths import PROJECT_ROOT


def plot(df: pd.DataFrame, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for (protocol, matcher), g in df.groupby(["protocol", "matcher"]):
        g = g.sort_values("latency_s")
        ax.plot(g["latency_s"], g["rate"], marker="o", ls="-" if matcher == "learned" else "--",
                label=f"{protocol}, {matcher}")
    ax.set_xlabel("output latency (k + 2) / 12 s")
    ax.set_ylabel("recognition rate (§7 count)")
    ax.set_ylim(0, 1)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _kept_rows(csv: Path, protocols, ks) -> list[dict]:
    """The rows already in ``csv`` that this run does not re-measure (another protocol or another k)."""
    if not csv.is_file():
        return []
    old = pd.read_csv(csv)
    redo = old["protocol"].astype(str).map(lambda v: any(v.startswith(p) for p in protocols)) \
        & old["look_ahead"].isin(ks)
    return old[~redo].to_dict("records")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--protocols", default="default,hdm05-cross")
    ap.add_argument("--ks", default=",".join(str(k) for k in LOOK_AHEADS))
    ap.add_argument("--out", default=str(PROJECT_ROOT / "figures"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    csv = out / "learned_latency.csv"
    protocols, ks = args.protocols.split(","), [int(k) for k in args.ks.split(",")]
    rows = _kept_rows(csv, protocols, ks)

    def on_row(r):
        rows.append(r)
        pd.DataFrame(rows).to_csv(csv, index=False, float_format="%.3f")
        print(r, flush=True)

    latency_curve(protocols, ks, on_row=on_row)
    df = pd.DataFrame(rows)
    plot(df, out / "learned_latency.png")
    print(f"wrote {csv} and {out / 'learned_latency.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
