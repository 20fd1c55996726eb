"""Hu moments 1..7 of one frame's feet, compiled (§4.2; Hu 1962).

Raw moments ``M[p, q] = sum v r**p c**q`` (p + q <= 3) are exact integer sums;
:func:`hu_from_raw` then repeats :func:`footsee.features.moments.hu_from_raw`'s
float operations one by one, in the same order, so the results are the same
doubles.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit
from .layout import HU_CONTACT, HU_RELATIVE


@jit
def raw_moments(n, rows, cols, vals, foot, source):
    """``M`` (4, 4) float64 of the feet's image (``source``: relative / pressure levels, or contact 1),
    and ``sum v**2`` (for the relative image's mean level)."""
    M = np.zeros((4, 4), dtype=np.int64)
    sq = 0
    for k in range(n):
        if foot[k] == 0:
            continue
        v = np.int64(1) if source == HU_CONTACT else np.int64(vals[k])
        r, c = np.int64(rows[k]), np.int64(cols[k])
        sq += v * v
        vr = v
        for p in range(4):
            vc = vr
            for q in range(4 - p):
                M[p, q] += vc
                vc *= c
            vr *= r
    out = np.zeros((4, 4))
    for p in range(4):
        for q in range(4 - p):
            out[p, q] = float(M[p, q])
    return out, float(sq)


@jit
def _floor_divide(a, b):
    """numpy's float ``floor_divide`` (``npy_divmod``), for ``b != 0``."""
    mod = np.fmod(a, b)
    div = (a - mod) / b
    if mod != 0.0:
        if (b < 0.0) != (mod < 0.0):
            div -= 1.0
    if div != 0.0:
        floordiv = math.floor(div)
        if div - floordiv > 0.5:
            floordiv += 1.0
    else:
        floordiv = math.copysign(0.0, a / b)
    return floordiv


_BINOM = ((1, 0, 0, 0), (1, 1, 0, 0), (1, 2, 1, 0), (1, 3, 3, 1))


@jit
def _recentred(M, r0, c0):
    """Raw moments about the integer sensel ``(r0, c0)`` (exact for integer images)."""
    pr = (1.0, -r0, r0 * r0, -(r0 * r0 * r0))
    pc = (1.0, -c0, c0 * c0, -(c0 * c0 * c0))
    m = np.zeros((4, 4))
    for p in range(4):
        for q in range(4 - p):
            s = 0.0
            for i in range(p + 1):
                for j in range(q + 1):
                    s = s + float(_BINOM[p][i] * _BINOM[q][j]) * M[i, j] * pr[p - i] * pc[q - j]
            m[p, q] = s
    return m


@jit
def hu_from_raw(M, sq, source, out):
    """Hu 1..7 into ``out`` (7,) from raw moments; 0 where ``M[0, 0] == 0``."""
    N = M[0, 0]
    if not N > 0:
        for i in range(7):
            out[i] = 0.0
        return
    r0 = _floor_divide(2.0 * M[1, 0] + N, 2.0 * N)
    c0 = _floor_divide(2.0 * M[0, 1] + N, 2.0 * N)
    m = _recentred(M, r0, c0)
    a, b = m[1, 0] / N, m[0, 1] / N
    mu20 = m[2, 0] - m[1, 0] * m[1, 0] / N
    mu02 = m[0, 2] - m[0, 1] * m[0, 1] / N
    mu11 = m[1, 1] - m[1, 0] * m[0, 1] / N
    mu30 = m[3, 0] - 3.0 * a * m[2, 0] + 2.0 * a * a * m[1, 0]
    mu03 = m[0, 3] - 3.0 * b * m[0, 2] + 2.0 * b * b * m[0, 1]
    mu21 = m[2, 1] - 2.0 * a * m[1, 1] - b * m[2, 0] + 2.0 * a * a * m[0, 1]
    mu12 = m[1, 2] - 2.0 * b * m[1, 1] - a * m[0, 2] + 2.0 * b * b * m[1, 0]
    n2 = N * N
    n3 = n2 * np.sqrt(N)
    n20, n02, n11 = mu20 / n2, mu02 / n2, mu11 / n2
    n30, n03, n21, n12 = mu30 / n3, mu03 / n3, mu21 / n3, mu12 / n3
    if source == HU_RELATIVE:
        ml = sq / N
        ml3 = ml * np.sqrt(ml)
        n20, n02, n11 = n20 * ml, n02 * ml, n11 * ml
        n30, n03, n21, n12 = n30 * ml3, n03 * ml3, n21 * ml3, n12 * ml3
    A = n30 - 3.0 * n12
    B = 3.0 * n21 - n03
    S = n30 + n12
    T = n21 + n03
    S2, T2 = S * S, T * T
    d = n20 - n02
    out[0] = n20 + n02
    out[1] = d * d + 4.0 * (n11 * n11)
    out[2] = A * A + B * B
    out[3] = S2 + T2
    out[4] = A * S * (S2 - 3.0 * T2) + B * T * (3.0 * S2 - T2)
    out[5] = d * (S2 - T2) + 4.0 * n11 * (S * T)
    out[6] = B * S * (S2 - 3.0 * T2) - A * T * (3.0 * S2 - T2)


@jit
def signed_log_parts(hu, eps, sign, x):
    """The signed log ``sign(h) * log10(1 + |h| / eps)`` of Hu 1..6 but its ``log10``: ``sign`` as
    ``numpy.sign`` gives it (+0.0 for either zero) and ``x = 1 + |h| / eps``, the same operations as
    :func:`footsee.features.scale_hu`, whose numpy ``log10`` is then applied to ``x``."""
    for i in range(6):
        h = hu[i]
        sign[i] = 1.0 if h > 0 else (-1.0 if h < 0 else (0.0 if h == 0 else h))
        x[i] = 1.0 + abs(h) / eps
