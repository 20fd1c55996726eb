"""Left and right, compiled (§4.2; "Left/right" in ``docs/features.md``).

Two feet: facing order (the smaller mean column is left), or under
``"continuity"`` the labelling that overlaps more of the previous frame's same
labels, unless both continue and stand more than ``max_cross_width`` apart (the
way back from a wrong labelling). One foot: the label it overlaps more, else the
nearer foot of the last pair (``state[S_PAIR:]``), else the half of the pad it is
on. Reproduces :func:`footsee.features.reference.segmentation.segment`'s rules.
"""

from __future__ import annotations

from ..params import LEFT, RIGHT
from ._jit import jit
from .layout import F_HALF_COLS, F_MAX_CROSS, F_PITCH, F_TWO, S_HAS_PAIR, S_PAIR


@jit
def _centroid(n, rows, cols, foot, side):
    """Geometric centroid (mean row, mean col) of the sensels of foot ``side``."""
    sr, sc, k = 0, 0, 0
    for j in range(n):
        if foot[j] == side:
            sr += rows[j]
            sc += cols[j]
            k += 1
    return float(sr) / k, float(sc) / k


@jit
def _overlaps(n, rows, cols, foot, side, prev):
    """Sensels of foot ``side`` that were left / right / any foot in ``prev`` (R, C)."""
    ol, orr, on = 0, 0, 0
    for j in range(n):
        if foot[j] == side:
            p = prev[rows[j], cols[j]]
            ol += p == LEFT
            orr += p == RIGHT
            on += p > 0
    return ol, orr, on


@jit
def _two_feet(n, rows, cols, foot, prev, has_prev, cf, state):
    """Label feet 1 and 2 (``foot`` rewritten to LEFT / RIGHT) and remember their centroids."""
    ra, ca = _centroid(n, rows, cols, foot, 1)
    rb, cb = _centroid(n, rows, cols, foot, 2)
    first = 1
    if cb < ca:  # facing order: the smaller mean column is left
        first = 2
        ra, ca, rb, cb = rb, cb, ra, ca
    if has_prev:
        l0, r0, on0 = _overlaps(n, rows, cols, foot, first, prev)
        l1, r1, on1 = _overlaps(n, rows, cols, foot, 3 - first, prev)
        keep, cross = l0 + r1, r0 + l1
        apart = (cb - ca) * cf[F_PITCH] > cf[F_MAX_CROSS]
        continuing = on0 > 0 and on1 > 0
        if cross > keep and not (apart and continuing):
            first = 3 - first
            ra, ca, rb, cb = rb, cb, ra, ca
    for j in range(n):
        if foot[j] > 0:
            foot[j] = LEFT if foot[j] == first else RIGHT
    state[S_PAIR], state[S_PAIR + 1], state[S_PAIR + 2], state[S_PAIR + 3] = ra, ca, rb, cb
    state[S_HAS_PAIR] = 1.0


@jit
def _one_foot(n, rows, cols, foot, prev, has_prev, cf, state):
    """Label foot 1 (``foot`` rewritten to its side)."""
    ol, orr = 0, 0
    if has_prev:
        ol, orr, _ = _overlaps(n, rows, cols, foot, 1, prev)
    if ol != orr:
        side = LEFT if ol > orr else RIGHT
    else:
        cr, cc = _centroid(n, rows, cols, foot, 1)
        if state[S_HAS_PAIR] == 0.0:
            side = LEFT if cc < cf[F_HALF_COLS] else RIGHT
        else:
            two = cf[F_TWO]
            lr, lc, rr, rc = state[S_PAIR], state[S_PAIR + 1], state[S_PAIR + 2], state[S_PAIR + 3]
            dl = (cr - lr) ** two + (cc - lc) ** two
            dr = (cr - rr) ** two + (cc - rc) ** two
            side = LEFT if dl <= dr else RIGHT
    for j in range(n):
        if foot[j] > 0:
            foot[j] = side


@jit
def assign_sides(n, rows, cols, foot, nfeet, prev, has_prev, cf, state):
    """Rewrite ``foot`` (1 / 2: first / second foot) to LEFT / RIGHT; update the last pair in ``state``."""
    if nfeet == 2:
        _two_feet(n, rows, cols, foot, prev, has_prev, cf, state)
    elif nfeet == 1:
        _one_foot(n, rows, cols, foot, prev, has_prev, cf, state)
