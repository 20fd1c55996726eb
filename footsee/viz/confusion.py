"""The confusion matrix of a recognition evaluation (§7), by class, by action type or by kind.

Rows are the true classes of the test actions, columns what the first
decision attributed to each said (:func:`footsee.evaluation.confusion_matrix`),
plus ``missed`` for actions without any decision. ``by="type"`` groups class
keys by their type (``kick``, ``step``, ...: a right type with a wrong side
or extent lands on the diagonal), ``by="kind"`` by their kind
(:func:`footsee.labels.kind_of`: footwork, upper-body, ...). Each cell shows
its count; colours are the row's share (so classes with few actions read as
clearly as common ones).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..evaluation import MISSED, confusion_matrix
from ..labels import kind_of, parse_class

__all__ = ["GROUPINGS", "confusion_table", "plot_confusion", "confusion_figure"]

GROUPINGS = ("class", "type", "kind")


def _group(label: str, by: str) -> str:
    if label == MISSED or by == "class":
        return label
    if by == "type":
        return parse_class(label)[0]
    try:
        return kind_of(label)
    except Exception:  # a class key the registry does not know (real-data labels)
        return "unknown"


def confusion_table(evaluation_or_outcomes, by: str = "class") -> pd.DataFrame:
    """Counts, rows the true group, columns the predicted group and ``missed`` (last).

    ``evaluation_or_outcomes``: an :class:`footsee.evaluation.Evaluation` or its outcomes.
    """
    if by not in GROUPINGS:
        raise ValueError(f"confusion_table: by must be one of {GROUPINGS}, got {by!r}")
    outs = list(getattr(evaluation_or_outcomes, "outcomes", evaluation_or_outcomes))
    if not outs:
        raise ValueError("confusion_table: no outcomes")
    cm = confusion_matrix(outs)
    if by == "class":
        return cm
    g = cm.T.groupby(lambda c: _group(c, by)).sum().T.groupby(lambda r: _group(r, by)).sum()
    cols = [c for c in g.columns if c != MISSED] + [MISSED]
    rows = list(g.index)
    cols = sorted(set(cols[:-1]) | set(rows)) + [MISSED]
    g = g.reindex(index=rows, columns=cols, fill_value=0)
    g.index.name, g.columns.name = "true", "predicted"
    return g


def plot_confusion(evaluation_or_outcomes, by: str = "class", ax=None, title: str | None = None,
                   cmap: str = "Blues", figsize=(6.0, 5.0), dpi: int = 100):
    """Draw :func:`confusion_table` on ``ax`` (a new figure by default); returns the figure.

    The image's values are each row's shares (``ax.images[0].get_array()``);
    every cell is annotated with its count (``gid="count:<true>|<predicted>"``).
    """
    import matplotlib.pyplot as plt

    t = confusion_table(evaluation_or_outcomes, by)
    counts = t.to_numpy(dtype=float)
    share = counts / np.maximum(counts.sum(axis=1, keepdims=True), 1.0)
    if ax is None:
        fig, ax = plt.subplots(figsize=figsize, dpi=dpi)
    else:
        fig = ax.figure
    im = ax.imshow(share, cmap=cmap, vmin=0.0, vmax=1.0, aspect="auto")
    fs = 7 if len(t.columns) <= 12 else 5
    for r, tr in enumerate(t.index):
        for c, pr in enumerate(t.columns):
            n = int(counts[r, c])
            if n:
                ax.text(c, r, str(n), ha="center", va="center", fontsize=fs,
                        color="white" if share[r, c] > 0.6 else "black", gid=f"count:{tr}|{pr}")
    ax.set_xticks(range(len(t.columns)))
    ax.set_xticklabels(t.columns, rotation=60, ha="right", fontsize=fs)
    ax.set_yticks(range(len(t.index)))
    ax.set_yticklabels(t.index, fontsize=fs)
    ax.set_xlabel(f"predicted {by} (first decision; 'missed': none)", fontsize=8)
    ax.set_ylabel(f"true {by}", fontsize=8)
    n = int(counts.sum())
    right = int(sum(counts[r, list(t.columns).index(tr)] for r, tr in enumerate(t.index) if tr in t.columns))
    ax.set_title(title or f"confusion by {by}: {right}/{n} on the diagonal", fontsize=9)
    cb = fig.colorbar(im, ax=ax, fraction=0.046, pad=0.03)
    cb.set_label("share of the true row's actions", fontsize=7)
    cb.ax.tick_params(labelsize=6)
    return fig


def confusion_figure(evaluation_or_outcomes, groupings=("class", "kind"), title: str | None = None, dpi: int = 100):
    """The confusion matrices side by side (default by class and by kind); returns the figure."""
    import matplotlib.pyplot as plt

    widths = [max(len(confusion_table(evaluation_or_outcomes, g).columns), 7) for g in groupings]
    fig, axes = plt.subplots(1, len(groupings), figsize=(sum(0.42 * w + 2.2 for w in widths), 6.0), dpi=dpi,
                             gridspec_kw={"width_ratios": widths}, squeeze=False)
    for ax, g in zip(axes[0], groupings):
        plot_confusion(evaluation_or_outcomes, g, ax=ax)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig
