"""Sweep plots: recognition rate against latency, the activity threshold, a denser or faster pad (§5, §7, §8).

* :func:`plot_rate_latency` -- accuracy against latency from any tidy table
  with one row per ``(protocol, matcher, k)`` and its ``rate``: the look-ahead
  ``k`` sets the system's fixed latency ``(k + 2) / pad rate`` (§5: one
  current, ``k`` look-ahead and one buffer frame; the paper's ``k = 10`` at
  12 Hz is 1 s). One line per protocol and matcher.
* :func:`plot_window_sweep` -- the window sweep of
  :func:`footsee.reporting.sweeps.window_sweep` (one line per look-back
  ``l``) and the threshold sweep beside it.
* :func:`plot_pad_sweep` -- :func:`footsee.reporting.sweeps.pad_sweep`: rate
  and feature cost per pad.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["RATE_LATENCY_COLUMNS", "rate_latency_table", "plot_rate_latency", "plot_window_sweep",
           "plot_pad_sweep"]

#: Columns :func:`plot_rate_latency` needs (``latency_s`` is derived from ``k`` when absent).
RATE_LATENCY_COLUMNS = ("protocol", "matcher", "k", "rate")

#: The paper's look-ahead (§5) and the latency it gives at 12 Hz.
PAPER_K = 10


def rate_latency_table(table, pad_rate: float = 12.0) -> pd.DataFrame:
    """The tidy table checked and completed: one row per (protocol, matcher, k), ``latency_s`` added.

    ``table``: a DataFrame (or records) with the columns of
    :data:`RATE_LATENCY_COLUMNS` (``rate`` in 0..1); a ``latency_s`` column is
    kept, else computed as ``(k + 2) / pad_rate``. Repeated rows of one
    (protocol, matcher, k) -- folds -- are averaged, with their count in ``n_rows``.

    >>> t = rate_latency_table([{"protocol": "p", "matcher": "hat", "k": 10, "rate": 0.8}])
    >>> t[["k", "latency_s", "rate"]].values.tolist()
    [[10.0, 1.0, 0.8]]
    """
    df = pd.DataFrame(table).copy()
    missing = [c for c in RATE_LATENCY_COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"rate_latency_table: the table lacks the column(s) {missing}; "
                         f"it needs {list(RATE_LATENCY_COLUMNS)}")
    if df.empty:
        raise ValueError("rate_latency_table: the table has no rows")
    rate = pd.to_numeric(df["rate"], errors="coerce")
    if rate.isna().any() or (rate < 0).any() or (rate > 1).any():
        raise ValueError("rate_latency_table: 'rate' must be numbers in [0, 1] (a fraction, not a percentage)")
    df["rate"] = rate
    df["k"] = pd.to_numeric(df["k"], errors="raise").astype(float)
    if "latency_s" not in df.columns:
        df["latency_s"] = (df["k"] + 2.0) / float(pad_rate)
    keys = ["protocol", "matcher", "k"]
    out = (df.groupby(keys, sort=True)
             .agg(rate=("rate", "mean"), latency_s=("latency_s", "mean"), n_rows=("rate", "size"))
             .reset_index())
    return out


def plot_rate_latency(table, pad_rate: float = 12.0, ax=None, title: str | None = None, figsize=(6.4, 4.0),
                      dpi: int = 100):
    """Recognition rate against latency: one line per (protocol, matcher), a marker per look-ahead ``k``.

    ``table`` as for :func:`rate_latency_table`. The paper's operating point,
    ``k = 10`` (1 s at 12 Hz), is marked by a dotted vertical line. Each line
    carries ``gid="rate-latency:<protocol>/<matcher>"`` and its data are the
    table's latencies (s) and rates in percent. Returns the figure.
    """
    import matplotlib.pyplot as plt

    df = rate_latency_table(table, pad_rate)
    if ax is None:
        fig, ax = plt.subplots(figsize=figsize, dpi=dpi)
    else:
        fig = ax.figure
    markers = {m: mk for m, mk in zip(sorted(df["matcher"].unique()), "osD^vP*X")}
    protocols = sorted(df["protocol"].unique())
    for pi, proto in enumerate(protocols):
        for matcher, g in df[df["protocol"] == proto].groupby("matcher"):
            g = g.sort_values("latency_s")
            ax.plot(g["latency_s"], 100 * g["rate"], marker=markers[matcher], ms=4, color=f"C{pi % 10}",
                    ls="-" if matcher == sorted(markers)[0] else "--", lw=1.2,
                    label=f"{proto}, {matcher}", gid=f"rate-latency:{proto}/{matcher}")
    paper_latency = (PAPER_K + 2) / float(pad_rate)
    ax.axvline(paper_latency, color="0.5", ls=":", lw=0.9,
               label=f"paper: k = {PAPER_K} ({paper_latency:.2f} s)", gid="paper-k")
    ks = df.drop_duplicates("k").sort_values("k")
    sec = ax.secondary_xaxis("top", functions=(lambda s: s * pad_rate - 2.0, lambda k: (k + 2.0) / pad_rate))
    sec.set_xlabel("look-ahead k (pad frames)", fontsize=8)
    sec.tick_params(labelsize=7)
    ax.set_xlabel(f"latency (k + 2) / {pad_rate:g} Hz  (s)", fontsize=8)
    ax.set_ylabel("recognition rate (%)", fontsize=8)
    ax.set_ylim(0, 100)
    ax.set_xlim(max(float(ks["latency_s"].min()) - 0.1, 0.0), float(ks["latency_s"].max()) + 0.1)
    ax.tick_params(labelsize=7)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7, loc="lower right", framealpha=0.9)
    ax.set_title(title or "accuracy against latency", fontsize=9)
    fig.tight_layout()
    return fig


def plot_window_sweep(window: pd.DataFrame, thresholds: pd.DataFrame | None = None, title: str | None = None):
    """Rate against latency (one line per look-back l) and, if given, rate and false alarms against the threshold.

    ``window``: rows of :func:`footsee.reporting.sweeps.window_sweep` (``k``,
    ``l``, ``latency_s``, ``rate``); ``thresholds``: rows of
    :func:`footsee.reporting.sweeps.threshold_sweep`, the default threshold
    (the quiet model's chi-square quantile) marked by a star.
    """
    import matplotlib.pyplot as plt

    n = 2 if thresholds is not None and len(thresholds) else 1
    fig, axes = plt.subplots(1, n, figsize=(5.4 * n, 3.9), dpi=100, squeeze=False)
    ax = axes[0, 0]
    for l, g in window.groupby("l"):
        g = g.sort_values("latency_s")
        ax.plot(g["latency_s"], 100 * g["rate"], marker="o", ms=3, label=f"look-back l = {l}")
    rate = round(float(window["k"].iloc[0] + 2) / float(window["latency_s"].iloc[0]), 2)  # the pad rate (Hz)
    sec = ax.secondary_xaxis("top", functions=(lambda s: s * rate - 2.0, lambda k: (k + 2.0) / rate))
    sec.set_xlabel("look-ahead k (pad frames)", fontsize=8)
    sec.tick_params(labelsize=7)
    ax.axvline((PAPER_K + 2) / rate, color="0.6", ls=":", lw=0.8, label=f"paper: k = {PAPER_K}")
    ax.set_xlabel(f"latency (k + 2) / {rate:g} Hz  (s)", fontsize=8)
    ax.set_ylabel("recognition rate (%)", fontsize=8)
    ax.set_title("rate against latency, per look-back l", fontsize=9)
    ax.legend(fontsize=6, ncol=2, loc="lower right")
    ax.grid(True, lw=0.3)
    if n == 2:
        ax = axes[0, 1]
        t = thresholds.sort_values("threshold")
        h1 = ax.semilogx(t["threshold"], 100 * t["rate"], marker="o", ms=3, color="C0", label="rate")
        d = t[t["default"]]
        h2 = ax.semilogx(d["threshold"], 100 * d["rate"], marker="*", ms=10, color="C0", ls="none",
                         label="default threshold (chi-square quantile)")
        ax.set_xlabel("activity threshold on $s_i$ (squared Mahalanobis units)", fontsize=8)
        ax.set_ylabel("recognition rate (%)", fontsize=8, color="C0")
        ax2 = ax.twinx()
        h3 = ax2.semilogx(t["threshold"], t["false_alarms"], marker="s", ms=3, color="C3", label="false alarms")
        ax2.set_ylabel("false alarms (count)", fontsize=8, color="C3")
        k, l = int(t["k"].iloc[0]), int(t["l"].iloc[0])
        ax.set_title(f"activity threshold (k = {k}, l = {l})", fontsize=9)
        ax.grid(True, lw=0.3)
        ax2.tick_params(labelsize=7)
        ax.legend(handles=h1 + h2 + h3, fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3,
                  frameon=False)
    for a in axes.ravel():
        a.tick_params(labelsize=7)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def plot_pad_sweep(df: pd.DataFrame, title: str | None = None):
    """Rate and latency per pad configuration (bars), and the feature cost per second of input.

    ``df``: rows of :func:`footsee.reporting.sweeps.pad_sweep`. Blue bars keep
    the recognizer's frame counts (``window="frames"``: a faster pad shortens
    the latency), orange ones scale them with the pad rate (``"time"``: the
    same latency).
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.0), dpi=100)
    labels = [f"{r.pad}\n{r.window}: k={r.k}, {r.latency_s:.2f} s" for r in df.itertuples()]
    x = np.arange(len(df))
    axes[0].bar(x, 100 * df["rate"], color=["C0" if w == "frames" else "C1" for w in df["window"]])
    axes[0].set_xticks(x)
    axes[0].set_xticklabels(labels, fontsize=6, rotation=30, ha="right")
    axes[0].set_ylabel("recognition rate (%)", fontsize=8)
    axes[0].set_title("recognition per pad", fontsize=9)
    axes[0].legend(handles=[Patch(color="C0", label="same frame counts (k, l)"),
                            Patch(color="C1", label="same durations (k, l scaled with the rate)")],
                   fontsize=6, loc="lower right")
    cost = df.drop_duplicates("pad")
    axes[1].bar(np.arange(len(cost)), cost["features_ms_per_frame"] * cost["pad_rate"], color="C2")
    axes[1].set_xticks(np.arange(len(cost)))
    axes[1].set_xticklabels(cost["pad"], fontsize=7, rotation=20, ha="right")
    axes[1].set_ylabel("feature extraction (ms per second of input)", fontsize=8)
    axes[1].set_title("cost of the features (this machine, one core)", fontsize=9)
    for a in axes:
        a.tick_params(labelsize=7)
        a.grid(True, axis="y", lw=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig
