"""The per-frame feature kernel (§4.2), compiled with numba, and its one entry point :data:`run`.

:func:`frame` computes everything of one pad frame -- loaded sensels and
their components, the box rule and the nearer-foot split, left and right,
COP, areas, force, ankles, raw Hu moments, COP velocity, load and offset
columns -- from the frame, the previous frame's labels and the carried state
(:mod:`.layout`). :data:`run` loops it over a stack of frames; streaming calls it
with a stack of one, so batch and streaming are the same machine code. Only
the signed log of Hu 1..6 is left to numpy (:func:`footsee.features.scale_hu`),
whose ``log10`` the reference uses.
"""

from __future__ import annotations

import numpy as np

from ._jit import entry, jit, source_digest
from .components import clear, component_sizes, gather, label_components
from .extras import cop_offsets, cop_velocity, load_features
from .layout import (B_ANKLE_VALID, B_COP_VALID, B_PRESENT, F_FIT_H, F_FIT_W, F_LOG_EPS, I_BOX_H, I_BOX_W,
                     I_CONNECTIVITY, I_CONTACT, I_CONTINUITY, I_HU_SOURCE, I_LOAD, I_LOAD_FRAMES, I_MIN_SENSELS,
                     I_NEAREST, I_OFFSET, I_SIGNED_LOG, O_ANKLE, O_ANKLE_CELL, O_AREAS, O_COP, O_FOOT_COP, O_FORCE,
                     O_HU_RAW, O_HU_SIGN, O_TAIL, S_HAS_PREV_LABELS)
from .measures import ankles, cop_and_areas
from .moments import hu_from_raw, raw_moments, signed_log_parts
from .segmentation import box_rule, split_nearest
from .tracking import assign_sides

__all__ = ["run", "work_size"]


def work_size(R: int, C: int, H: int, W: int) -> int:
    """Bytes of the kernel's work buffer for frames of ``R x C`` sensels and an ``H x W`` box."""
    N = R * C
    return 8 * (8 * N + (H + 1) * (W + 1)) + 4 * N + 3 * N


@jit
def _carve(work, R, C, H, W):
    """The work arrays, as views of the byte buffer ``work`` (int64 first, then int32, then bytes)."""
    N = R * C
    g = (H + 1) * (W + 1)
    i64 = work[:8 * (8 * N + g)].view(np.int64)
    a = 8 * (8 * N + g)
    pos = work[a:a + 4 * N].view(np.int32)
    a += 4 * N
    avail, foot, speck = work[a:a + N].view(np.bool_), work[a + N:a + 2 * N].view(np.int8), work[a + 2 * N:a + 3 * N].view(np.bool_)
    return (pos, i64[0:N], i64[N:2 * N], i64[2 * N:3 * N], i64[3 * N:4 * N], i64[4 * N:5 * N], i64[5 * N:6 * N],
            avail, i64[6 * N:7 * N], foot, speck, i64[7 * N:8 * N], i64[8 * N:8 * N + g])


@jit
def segment(frame, prev, has_prev, ci, cf, state, work):
    """Feet of one frame: ``(n, foot)`` over the sparse list in ``work`` (foot 0 / LEFT / RIGHT) and the specks.

    The state's last pair is updated by a frame with two feet.
    """
    pos, rows, cols, vals, lab, acomp, parent, avail, region, foot, speck, win, G = work
    R, C = frame.shape
    H, W, min_sensels = ci[I_BOX_H], ci[I_BOX_W], ci[I_MIN_SENSELS]
    n = gather(frame, ci[I_CONTACT], pos, rows, cols, vals)
    for k in range(n):
        avail[k] = True
    m = label_components(n, rows, cols, pos, C, avail, ci[I_CONNECTIVITY], lab, parent)
    size = component_sizes(n, lab, m)
    for k in range(n):
        speck[k] = size[lab[k]] < min_sensels
    nfeet = box_rule(n, rows, cols, vals, pos, R, C, H, W, min_sensels, ci[I_CONNECTIVITY], lab, m, foot, avail,
                     acomp, region, parent, win, G)
    if nfeet == 2 and ci[I_NEAREST] != 0:
        split_nearest(n, rows, cols, vals, lab, m, foot, H, W, cf[F_FIT_H], cf[F_FIT_W], min_sensels)
    assign_sides(n, rows, cols, foot, nfeet, prev, has_prev and ci[I_CONTINUITY] != 0, cf, state)
    return n


@jit
def frame(levels, prev, ci, cf, state, work, labels, f, b):
    """All features of one frame: ``labels`` (R, C) and the float and bool rows ``f``, ``b`` (:mod:`.layout`;
    for the signed log, the vector's columns 4..9 hold its argument, ``log10`` left to numpy); ``state``
    moves on to the next frame."""
    pos, rows, cols, vals, lab, acomp, parent, avail, region, foot, speck, win, G = work
    n = segment(levels, prev, state[S_HAS_PREV_LABELS] != 0.0, ci, cf, state, work)
    any_foot = False
    for k in range(n):
        if foot[k] != 0:
            labels[rows[k], cols[k]] = foot[k]
            any_foot = True
    nf = f.size - O_TAIL
    t = f[nf:]
    valid = cop_and_areas(n, rows, cols, vals, foot, cf, t[O_COP:O_COP + 2], b[B_PRESENT:B_PRESENT + 2],
                          t[O_FOOT_COP:O_FOOT_COP + 4].reshape((2, 2)), t[O_AREAS:O_AREAS + 2], t[O_FORCE:O_FORCE + 2])
    b[B_COP_VALID] = valid
    ankles(n, rows, cols, foot, speck, ci, cf, t[O_ANKLE:O_ANKLE + 4].reshape((2, 2)),
           t[O_ANKLE_CELL:O_ANKLE_CELL + 4].reshape((2, 2)), b[B_ANKLE_VALID:B_ANKLE_VALID + 2])
    M, sq = raw_moments(n, rows, cols, vals, foot, ci[I_HU_SOURCE])
    hu = t[O_HU_RAW:O_HU_RAW + 7]
    hu_from_raw(M, sq, ci[I_HU_SOURCE], hu)
    if ci[I_SIGNED_LOG] != 0:
        signed_log_parts(hu, cf[F_LOG_EPS], t[O_HU_SIGN:O_HU_SIGN + 6], f[4:10])
    else:
        f[4:10] = hu[:6]
    cop = t[O_COP:O_COP + 2]
    cop_velocity(cop, valid, cf, state, f[0:2])
    f[2], f[3] = t[O_AREAS], t[O_AREAS + 1]
    col = 10
    if ci[I_LOAD] != 0:
        load_features(t[O_FORCE:O_FORCE + 2], ci[I_LOAD_FRAMES], state, f[col:col + 2])
        col += 2
    if ci[I_OFFSET] != 0:
        cop_offsets(cop, valid, cf, state, f[col:col + 2])
    clear(n, rows, cols, levels.shape[1], pos)
    state[S_HAS_PREV_LABELS] = 1.0 if any_foot and ci[I_CONTINUITY] != 0 else 0.0


def _entry_point(digest):
    @entry
    def run(levels, ci, cf, state, work, labels, f, b):
        if digest < 0:  # never: it puts the sources' digest into numba's cache key (see ._jit)
            return
        T, R, C = levels.shape
        parts = _carve(work, R, C, ci[I_BOX_H], ci[I_BOX_W])
        parts[0][:] = 0  # pos: no sensel gathered yet
        for t in range(T):
            frame(levels[t], labels[t], ci, cf, state, parts, labels[t + 1], f[t], b[t])
    return run


#: ``run(levels, ci, cf, state, work, labels, f, b)``: the features of ``levels`` (T, R, C) uint8 into
#: ``labels[1:]`` (zeroed; ``labels[0]`` holds the previous frame's labels) (T + 1, R, C) int8 and the rows
#: of ``f`` (T, n_features + O_TAIL) float64 and ``b`` (T, B_WIDTH) bool (:mod:`.layout`), from the
#: settings ``ci`` / ``cf``, the state array (updated in place) and a work buffer of :func:`work_size` bytes.
run = _entry_point(source_digest())
