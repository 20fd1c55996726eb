"""COP, contact areas, per-foot force and COP, and ankle estimates of one labelled frame, compiled (§4.2).

Sums over a foot's sensels are exact integers; each float result is then the
same operation as in :func:`footsee.features.reference.measures.measure`, on the
same doubles (world coordinates as :meth:`~footsee.pressure.PadSpec.cell_to_world`
computes them).
"""

from __future__ import annotations

import math

import numpy as np

from ..params import LEFT, RIGHT
from ._jit import jit
from .layout import (F_FULL_ROWS, F_HALF_COLS, F_HALF_ROWS, F_NEWTON, F_PITCH, F_SENSEL_AREA, F_X0, F_Z0,
                     I_ANKLE_ROWS)


@jit
def to_world(row, col, cf):
    """World ``(x, z)`` of cell ``(row, col)``, as ``PadSpec.cell_to_world``."""
    return cf[F_X0] + (cf[F_HALF_COLS] - col) * cf[F_PITCH], cf[F_Z0] + (cf[F_HALF_ROWS] - row) * cf[F_PITCH]


@jit
def cop_and_areas(n, rows, cols, vals, foot, cf, cop, present, foot_cop, areas, force):
    """Overall and per-foot COP (world; NaN without contact), areas (m^2) and force (N) into the
    frame's rows of the output arrays. Returns whether the frame has contact."""
    cnt, lsum, sr, sc = np.zeros(3, dtype=np.int64), np.zeros(3, dtype=np.int64), np.zeros(3, dtype=np.int64), \
        np.zeros(3, dtype=np.int64)
    for k in range(n):
        f = foot[k]
        if f != 0:
            v = vals[k]
            cnt[f] += 1
            lsum[f] += v
            sr[f] += v * rows[k]
            sc[f] += v * cols[k]
    m00, mr, mc = lsum[LEFT] + lsum[RIGHT], sr[LEFT] + sr[RIGHT], sc[LEFT] + sc[RIGHT]
    for i, f in enumerate((LEFT, RIGHT)):
        present[i] = cnt[f] > 0
        areas[i] = cnt[f] * cf[F_SENSEL_AREA]
        force[i] = (float(lsum[f]) - 0.5 * float(cnt[f])) * cf[F_NEWTON]
        if cnt[f] > 0:
            s = float(lsum[f])
            foot_cop[i, 0], foot_cop[i, 1] = to_world(float(sr[f]) / s, float(sc[f]) / s, cf)
        else:
            foot_cop[i, 0], foot_cop[i, 1] = to_world(np.nan, np.nan, cf)
    valid = m00 > 0
    if valid:
        cop[0], cop[1] = to_world(float(mr) / float(m00), float(mc) / float(m00), cf)
    else:
        cop[0], cop[1] = to_world(np.nan, np.nan, cf)
    return valid


@jit
def ankles(n, rows, cols, foot, speck, ci, cf, ankle, ankle_cell, ankle_valid):
    """Ankle estimates: the rounded centroid of the rear-most ``ankle_rows`` rows of each foot's
    body (its sensels without specks), for a foot in full contact (rows spanned >= F_FULL_ROWS)."""
    n_rows = ci[I_ANKLE_ROWS]
    for i, f in enumerate((LEFT, RIGHT)):
        first, last = -1, -1
        for k in range(n):
            if foot[k] == f and not speck[k]:
                r = rows[k]
                if first < 0 or r < first:
                    first = r
                if r > last:
                    last = r
        full = first >= 0 and (last - first + 1) >= cf[F_FULL_ROWS]
        ankle_valid[i] = full
        if full:
            rn, srr, scc = 0, 0, 0
            for k in range(n):
                if foot[k] == f and not speck[k] and last - n_rows < rows[k] <= last:
                    rn += 1
                    srr += rows[k]
                    scc += cols[k]
            ar = math.floor(float(srr) / float(rn) + 0.5)
            ac = math.floor(float(scc) / float(rn) + 0.5)
        else:
            ar, ac = np.nan, np.nan
        ankle_cell[i, 0], ankle_cell[i, 1] = ar, ac
        ankle[i, 0], ankle[i, 1] = to_world(ar, ac, cf)
