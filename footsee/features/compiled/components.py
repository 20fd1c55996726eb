"""The loaded sensels of a frame as a sparse list, and their connected components (compiled).

A frame's loaded sensels (level >= ``contact_level``; about 150 of the paper
pad's 5,120 in a two-foot stance) are gathered once, in row-major order, into
``rows``, ``cols``, ``vals``; ``pos[r * C + c]`` holds ``k + 1`` for sensel
``k`` (0: not loaded). Everything after works on that list.
Components are those of :func:`scipy.ndimage.label` (4- or 8-neighbour),
numbered in raster order of their first sensel as it numbers them.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit, jit_inline


@jit
def gather(frame, level, pos, rows, cols, vals):
    """Fill the sparse list with the sensels of ``frame`` (R, C) at ``level`` or above; return their number.

    The frame is read eight sensels at a time where it can: a zero word holds no
    loaded sensel (levels are >= 1), and most of a pad is empty.
    """
    R, C = frame.shape
    N = R * C
    flat = frame.reshape(N)
    words = flat[:N - N % 8].view(np.uint64)
    n, q = 0, 0
    while q < N:
        if q % 8 == 0 and q + 8 <= N and words[q // 8] == 0:
            q += 8
            continue
        v = flat[q]
        if v >= level:
            r = q // C
            rows[n], cols[n], vals[n] = r, q - r * C, v
            n += 1
            pos[q] = n
        q += 1
    return n


@jit
def clear(n, rows, cols, C, pos):
    """Reset ``pos`` to all zeros after a frame (only the loaded entries were set)."""
    for k in range(n):
        pos[rows[k] * C + cols[k]] = 0


@jit_inline
def _find(parent, k):
    while parent[k] != k:
        parent[k] = parent[parent[k]]
        k = parent[k]
    return k


@jit
def label_components(n, rows, cols, pos, C, use, connectivity, ids, parent):
    """Components of the sensels ``k < n`` with ``use[k]``: ``ids[k]`` in 1..m (0 where not used).

    Union-find over the list with the left and upper neighbours (and the two
    upper diagonals under 8-connectivity). Returns ``m``.
    """
    for k in range(n):
        parent[k] = k
    for k in range(n):
        if not use[k]:
            continue
        r, c = rows[k], cols[k]
        q = r * C + c
        for d in range(4):
            if d == 0:
                if c == 0:
                    continue
                nb = q - 1
            elif d == 1:
                if r == 0:
                    continue
                nb = q - C
            elif d == 2:
                if connectivity != 2 or r == 0 or c == 0:
                    continue
                nb = q - C - 1
            else:
                if connectivity != 2 or r == 0 or c == C - 1:
                    continue
                nb = q - C + 1
            j = pos[nb] - 1
            if j >= 0 and use[j]:
                ra, rb = _find(parent, k), _find(parent, j)
                if ra < rb:
                    parent[rb] = ra
                elif rb < ra:
                    parent[ra] = rb
    root_id = np.zeros(n, dtype=np.int64)
    m = 0
    for k in range(n):
        if not use[k]:
            ids[k] = 0
            continue
        root = _find(parent, k)
        if root_id[root] == 0:
            m += 1
            root_id[root] = m
        ids[k] = root_id[root]
    return m


@jit
def component_sizes(n, ids, m):
    """Sensels per component id (index 0: the unused sensels)."""
    size = np.zeros(m + 1, dtype=np.int64)
    for k in range(n):
        size[ids[k]] += 1
    return size
