"""A corner plot of posterior samples (matplotlib only)."""

from __future__ import annotations

import numpy as np

from .parameters import PARAMETER_NAMES

__all__ = ["corner_plot"]


def corner_plot(samples, names=PARAMETER_NAMES, truths=None, truth_label: str = "simulator default",
                bins: int = 24, smooth: float = 1.0, fig=None):
    """A corner plot with matplotlib: 1-D histograms on the diagonal, 2-D density contours below.

    ``truths`` (``(n_params,)``, e.g. the defaults) are drawn as lines and
    points. The 2-D histograms (``bins`` per axis) are smoothed by a Gaussian
    of ``smooth`` bins; their contours enclose about 39 % and 86 % of the
    samples (the 1 and 2 σ regions of a 2-D Gaussian). Returns the figure.
    """
    import matplotlib.pyplot as plt
    from scipy.ndimage import gaussian_filter

    x = np.asarray(samples, dtype=float)
    n = x.shape[1]
    if fig is None:
        fig = plt.figure(figsize=(1.9 * n + 0.6, 1.9 * n + 0.6))
    axes = fig.subplots(n, n, squeeze=False)
    lo_all, hi_all = x.min(axis=0), x.max(axis=0)
    if truths is not None:
        lo_all = np.minimum(lo_all, truths)
        hi_all = np.maximum(hi_all, truths)
    pad = 0.03 * np.where(hi_all > lo_all, hi_all - lo_all, 1.0)
    span = np.column_stack([lo_all - pad, hi_all + pad])
    for i in range(n):
        for j in range(n):
            ax = axes[i, j]
            if j > i:
                ax.set_visible(False)
                continue
            if i == j:
                ax.hist(x[:, j], bins=bins, histtype="stepfilled", color="0.75", edgecolor="0.2")
                lo, md, hi = np.percentile(x[:, j], [16, 50, 84])
                for v, ls in ((lo, ":"), (md, "-"), (hi, ":")):
                    ax.axvline(v, color="0.2", ls=ls, lw=1)
                ax.set_yticks([])
                ax.set_title(f"{names[j]}\n{md:.3g} (+{hi - md:.2g} / -{md - lo:.2g})", fontsize=8)
            else:
                H, xe, ye = np.histogram2d(x[:, j], x[:, i], bins=bins)
                Hs = gaussian_filter(H.T, smooth)  # a light smoothing: contours of a density, not of noise
                flat = np.sort(Hs.ravel())[::-1]
                cum = np.cumsum(flat) / flat.sum()
                levels = sorted({float(flat[min(np.searchsorted(cum, q), flat.size - 1)]) for q in (0.86, 0.39)})
                xc, yc = 0.5 * (xe[1:] + xe[:-1]), 0.5 * (ye[1:] + ye[:-1])
                ax.plot(x[::max(1, x.shape[0] // 2000), j], x[::max(1, x.shape[0] // 2000), i], ".",
                        ms=1.0, color="0.6", alpha=0.5, rasterized=True)
                if len(levels) >= 1 and flat[0] > 0:
                    ax.contour(xc, yc, Hs, levels=levels + [flat[0] + 1], colors="0.1", linewidths=0.8)
            if truths is not None:
                ax.axvline(truths[j], color="tab:red", lw=1)
                if i != j:
                    ax.axhline(truths[i], color="tab:red", lw=1)
                    ax.plot(truths[j], truths[i], "s", color="tab:red", ms=3)
            if i == n - 1:
                ax.set_xlabel(names[j], fontsize=9)
            else:
                ax.set_xticklabels([])
            if j == 0 and i != 0:
                ax.set_ylabel(names[i], fontsize=9)
            elif j != 0:
                ax.set_yticklabels([])
            ax.tick_params(labelsize=8)
            ax.locator_params(nbins=4)
            for t in ax.get_xticklabels():
                t.set_rotation(40)
                t.set_horizontalalignment("right")
            ax.set_xlim(span[j])
            if i != j:
                ax.set_ylim(span[i])
    if truths is not None:
        axes[0, 0].plot([], [], color="tab:red", label=truth_label)
        axes[0, 0].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.05, 1.0), frameon=False)
    fig.subplots_adjust(wspace=0.08, hspace=0.08, bottom=0.12, left=0.1)
    return fig
