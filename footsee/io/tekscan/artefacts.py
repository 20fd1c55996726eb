"""Single-column line artefacts of the shared right-foot F-Scan recording: detecting and zeroing them."""

from __future__ import annotations

import numpy as np

from ...errors import ValidationError
from ...pressure import PressureField

__all__ = ["line_artefact_mask", "zero_line_artefacts"]


def _long_runs(b: np.ndarray, min_run: int, axis: int) -> np.ndarray:
    """True where ``b`` is inside a run of at least ``min_run`` Trues along ``axis``."""
    b = np.moveaxis(b, axis, -1)
    n = b.shape[-1]
    if min_run <= 1:
        return np.moveaxis(b.copy(), -1, axis)
    if n < min_run:
        return np.moveaxis(np.zeros_like(b), -1, axis)
    cs = np.concatenate([np.zeros(b.shape[:-1] + (1,), dtype=int), np.cumsum(b, axis=-1)], axis=-1)
    win = (cs[..., min_run:] - cs[..., :-min_run]) == min_run  # window starting at s is all True
    # position r is covered by a full window starting at s in [r - min_run + 1, r]
    wc = np.concatenate([np.zeros(win.shape[:-1] + (1,), dtype=int), np.cumsum(win, axis=-1)], axis=-1)
    r = np.arange(n)
    hi = np.minimum(r, win.shape[-1] - 1) + 1
    lo = np.maximum(r - min_run + 1, 0)
    covered = (wc[..., hi] - wc[..., lo]) > 0
    return np.moveaxis(covered & b, -1, axis)


def line_artefact_mask(field, min_run: int = 4, max_neighbour_fraction: float = 0.0) -> np.ndarray:
    """Sensels that belong to single-column line artefacts.

    Detection rule (per frame): a sensel is *line-like* when it is loaded
    (> 0) and both its left and right neighbours in the same row are at most
    ``max_neighbour_fraction`` times its value (NaN and the grid edge count as
    0; with the default 0.0 both neighbours must be unloaded). A line
    artefact is a vertical run of at least ``min_run`` consecutive line-like
    sensels in one column. A real foot does not load a one-sensel-wide strip
    over four or more rows (5.08 mm F-Scan sensels: >= 20 mm), so on the clean
    left recording of the shared data this rule flags nothing, while on the
    right recording it flags the stripes in every step.

    Parameters
    ----------
    field
        A :class:`~footsee.pressure.PressureField` or a ``(T, rows, cols)`` /
        ``(rows, cols)`` array.
    min_run
        Shortest vertical run (rows) that counts as a line.
    max_neighbour_fraction
        Largest neighbour/value ratio of a line-like sensel, in ``[0, 1)``.
        Raising it (e.g. 0.5) also catches stripes superimposed on real load,
        at the risk of flagging sharp real ridges.

    Returns
    -------
    numpy.ndarray
        Boolean mask of the values' shape.
    """
    v = field.values if isinstance(field, PressureField) else np.asarray(field, dtype=float)
    squeeze = v.ndim == 2
    if squeeze:
        v = v[None]
    if v.ndim != 3:
        raise ValidationError(f"line_artefact_mask: expected (T, rows, cols) values, got shape {v.shape}")
    if not (0.0 <= max_neighbour_fraction < 1.0):
        raise ValidationError(f"line_artefact_mask: max_neighbour_fraction must be in [0, 1), got {max_neighbour_fraction}")
    if int(min_run) < 1:
        raise ValidationError(f"line_artefact_mask: min_run must be >= 1, got {min_run}")
    w = np.nan_to_num(v, nan=0.0)
    p = np.pad(w, ((0, 0), (0, 0), (1, 1)))
    nb = np.maximum(p[:, :, :-2], p[:, :, 2:])
    like = (w > 0) & (nb <= max_neighbour_fraction * w)
    mask = _long_runs(like, int(min_run), axis=1)
    return mask[0] if squeeze else mask


def zero_line_artefacts(field: PressureField, min_run: int = 4, max_neighbour_fraction: float = 0.0) -> PressureField:
    """A copy of ``field`` with its single-column line artefacts set to 0.

    Meant for the shared right-foot F-Scan recording (``FrasP01R.asf``), whose
    every step carries one-sensel-wide vertical stripes; see
    :func:`line_artefact_mask` for the detection rule and parameters. NaN
    (outside the insole) stays NaN. ``meta`` records how many sensels were
    zeroed (``line_artefacts_zeroed``).
    """
    from dataclasses import replace

    mask = line_artefact_mask(field, min_run, max_neighbour_fraction)
    v = np.array(field.values, dtype=float)
    v[mask] = 0.0
    meta = dict(field.meta)
    meta["line_artefacts_zeroed"] = int(mask.sum())
    return replace(field, values=v, timestamps=field.timestamps.copy(), meta=meta)
