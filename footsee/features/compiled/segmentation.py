"""Foot segmentation of one frame, compiled (§4.2; steps 2-6 of ``docs/features.md``).

:func:`box_rule` is the paper's rule -- the peak-pressure sensel and its
neighbourhood inside a foot-sized box is one foot, the peak of the rest the other
-- with the box placement and component membership of steps 3-4;
:func:`split_nearest` re-splits two feet by the nearer foot (step 6). Both work
on the sparse list of loaded sensels (:mod:`.components`) and write
``foot[k]`` (0 none, 1 the first foot found, 2 the second). They reproduce
:mod:`footsee.features.reference.segmentation` operation for operation.
"""

from __future__ import annotations

import numpy as np

from ..params import MAX_SEEDS, MAX_SPLIT_ITERATIONS
from ._jit import jit
from .components import component_sizes, label_components


@jit
def _place_box(pr, pc, R, C, H, W, win, nw, rows, cols, vals, G):
    """Step 3: the box ``(r0, r1, c0, c1)`` holding the seed ``(pr, pc)`` with the most available pressure.

    Boxes whose centre lies more than a quarter box width left or right of the
    seed are not candidates; ties go to the centre nearest the seed, then to the
    first box in row-major order. Candidate ``(i, j)`` has its top-left sensel
    at ``(pr - H + 1 + i, pc - W + 1 + j)``; each available sensel of the window
    ``win`` adds its level to the rectangle of candidates holding it, through the
    difference grid ``G`` (scratch, ``(H + 1) x (W + 1)``) and its prefix sums.
    """
    sw = W + 1
    for q in range((H + 1) * sw):
        G[q] = 0
    for x in range(nw):
        k = win[x]
        di, dj = rows[k] - pr, cols[k] - pc
        i0, i1, j0, j1 = max(di, 0), min(di + H, H), max(dj, 0), min(dj + W, W)
        v = vals[k]
        G[i0 * sw + j0] += v
        G[i0 * sw + j1] -= v
        G[i1 * sw + j0] -= v
        G[i1 * sw + j1] += v
    for i in range(H):  # prefix sums: along each row, then down the rows
        for j in range(i * sw + 1, i * sw + W):
            G[j] += G[j - 1]
    for i in range(sw, H * sw):
        G[i] += G[i - sw]
    best_mass, best_d2, bi, bj = -1, 0, 0, 0
    for i in range(H):
        dr = 2 * i - H + 1  # the box centre's offsets from the seed, doubled
        for j in range(W):
            dc = 2 * j - W + 1
            if 2 * abs(dc) <= W:
                mass, d2 = G[i * sw + j], dr * dr + dc * dc
                if mass > best_mass or (mass == best_mass and d2 < best_d2):
                    best_mass, best_d2, bi, bj = mass, d2, i, j
    r0, c0 = pr - H + 1 + bi, pc - W + 1 + bj
    return max(r0, 0), min(r0 + H, R), max(c0, 0), min(c0 + W, C)


@jit
def _grow_foot(n, rows, cols, vals, R, C, H, W, avail, acomp, acount, region, win, counts, G):
    """Steps 2-4: one foot region seeded at the highest available sensel (ties: row-major first).

    ``acomp`` / ``acount`` are the components of the available sensels and their
    sizes. The region -- the box's sensels of the seed's component and of every
    component at least half inside the box -- goes to ``region``; returns its
    size and whether it consists of whole components. Only the window of
    sensels some candidate box can hold (``win``) is looked at after the seed.
    """
    seed, best = -1, -1
    for k in range(n):
        if avail[k] and vals[k] > best:
            best, seed = vals[k], k
    pr, pc = rows[seed], cols[seed]
    nw = 0
    for k in range(n):
        di, dj = rows[k] - pr, cols[k] - pc
        if avail[k] and -H < di < H and -W < dj < W:
            win[nw] = k
            nw += 1
    r0, r1, c0, c1 = _place_box(pr, pc, R, C, H, W, win, nw, rows, cols, vals, G)
    for x in range(nw):
        counts[acomp[win[x]]] = 0
    for x in range(nw):
        k = win[x]
        if r0 <= rows[k] < r1 and c0 <= cols[k] < c1:
            counts[acomp[k]] += 1
    comp, size, whole = acomp[seed], 0, True
    for x in range(nw):
        k = win[x]
        i = acomp[k]
        if r0 <= rows[k] < r1 and c0 <= cols[k] < c1 and (2 * counts[i] >= acount[i] or i == comp):
            region[size] = k
            size += 1
            whole = whole and counts[i] == acount[i]
    return size, whole


@jit
def box_rule(n, rows, cols, vals, pos, R, C, H, W, min_sensels, connectivity, lab, m, foot, avail, acomp,
             region, parent, win, G):
    """Steps 2-5: up to two feet from at most MAX_SEEDS seeds; ``foot[k]`` 1 or 2 (0: neither). Returns the number of feet.

    ``lab`` / ``m`` are the loaded sensels' components. A region smaller than
    ``min_sensels`` is noise: dropped, and the next seed is tried. Removing a
    region of whole components keeps the components of what is left; a cut
    component makes them be found again.
    """
    for k in range(n):
        foot[k] = 0
        avail[k] = True
        acomp[k] = lab[k]
    acount = component_sizes(n, acomp, m)
    counts = np.zeros(n + 1, dtype=np.int64)
    fresh, nfeet, left = True, 0, n
    for _ in range(MAX_SEEDS):
        if nfeet == 2 or left == 0:
            break
        if not fresh:
            ma = label_components(n, rows, cols, pos, C, avail, connectivity, acomp, parent)
            acount = component_sizes(n, acomp, ma)
            fresh = True
        size, whole = _grow_foot(n, rows, cols, vals, R, C, H, W, avail, acomp, acount, region, win, counts, G)
        if size >= min_sensels:
            nfeet += 1
        for x in range(size):
            k = region[x]
            avail[k] = False
            acount[acomp[k]] -= 1
            acomp[k] = 0
            if size >= min_sensels:
                foot[k] = nfeet
        left -= size
        fresh = whole
    return nfeet


@jit
def _peak_component(n, vals, foot, side, lab):
    """The component of the highest sensel of foot ``side`` (ties: row-major first): its seed's."""
    best, at = -1, -1
    for k in range(n):
        if foot[k] == side and vals[k] > best:
            best, at = vals[k], k
    return lab[at]


@jit
def _apart(n, lab, foot, sa, sb, m):
    """The usual case: the feet lie in two components, neither reaching into the other's: keep both whole."""
    touched = np.zeros(m + 1, dtype=np.bool_)
    for k in range(n):
        if foot[k] > 0:
            touched[lab[k]] = True
    count = 0
    for i in range(1, m + 1):
        count += touched[i]
    if sa == sb or count != 2:
        return False
    for k in range(n):
        if (lab[k] == sa and foot[k] == 2) or (lab[k] == sb and foot[k] == 1):
            return False
    for k in range(n):
        foot[k] = 1 if lab[k] == sa else (2 if lab[k] == sb else 0)
    return True


@jit
def _split_rules(nt, rf, cf, comp, in_a, in_b, m, fit_h, fit_w, min_sensels):
    """Per component: its size, whether it is split sensel by sensel (too big for one foot, or
    its minority foot has a body elsewhere), from the principal variances of its sensels."""
    size = np.zeros(m + 1, dtype=np.int64)
    sums = np.zeros((5, m + 1), dtype=np.int64)  # per component: r, c, r*r, c*c, r*c
    na, nb = np.zeros(m + 1, dtype=np.int64), np.zeros(m + 1, dtype=np.int64)
    ta, tb = 0, 0
    for j in range(nt):
        i, r, c = comp[j], np.int64(rf[j]), np.int64(cf[j])
        size[i] += 1
        sums[0, i] += r
        sums[1, i] += c
        sums[2, i] += r * r
        sums[3, i] += c * c
        sums[4, i] += r * c
        na[i] += in_a[j]
        nb[i] += in_b[j]
        ta += in_a[j]
        tb += in_b[j]
    split = np.zeros(m + 1, dtype=np.bool_)
    for i in range(1, m + 1):
        cs = float(max(size[i], 1))
        mr, mc = float(sums[0, i]) / cs, float(sums[1, i]) / cs
        vr = float(sums[2, i]) / cs - mr * mr
        vc = float(sums[3, i]) / cs - mc * mc
        vrc = float(sums[4, i]) / cs - mr * mc
        d = vr - vc
        mean, dev = 0.5 * (vr + vc), np.sqrt(0.25 * (d * d) + vrc * vrc)
        fits = (mean + dev <= fit_h) and (mean - dev <= fit_w)
        minority = ta - na[i] if na[i] <= nb[i] else tb - nb[i]
        split[i] = na[i] > 0 and nb[i] > 0 and ((not fits) or minority >= min_sensels)
    return size, split


@jit
def _mean_where(x, mask, nt):
    s, k = 0.0, 0
    for j in range(nt):
        if mask[j]:
            s += x[j]
            k += 1
    return s / k


@jit
def split_nearest(n, rows, cols, vals, lab, m, foot, H, W, fit_h, fit_w, min_sensels):
    """Step 6: re-split feet 1 and 2 by the nearer foot, ``((r - r_f) / H)**2 + ((c - c_f) / W)**2``.

    Two-means over the loaded sensels of the components either foot touches; a
    component holding both feet is split sensel by sensel where
    :func:`_split_rules` says so, a seed's component otherwise stays whole with
    its foot, any other goes whole to the foot most of its sensels are nearer.
    Rewrites ``foot`` (sensels of untouched components get 0).
    """
    sa, sb = _peak_component(n, vals, foot, 1, lab), _peak_component(n, vals, foot, 2, lab)
    if _apart(n, lab, foot, sa, sb, m):
        return
    touched = np.zeros(m + 1, dtype=np.bool_)
    for k in range(n):
        if foot[k] > 0:
            touched[lab[k]] = True
    idx = np.empty(n, dtype=np.int64)
    nt = 0
    for k in range(n):
        if touched[lab[k]]:
            idx[nt] = k
            nt += 1
    rf, cf = np.empty(nt), np.empty(nt)
    comp = np.empty(nt, dtype=np.int64)
    in_a, in_b = np.empty(nt, dtype=np.bool_), np.empty(nt, dtype=np.bool_)
    for j in range(nt):
        k = idx[j]
        rf[j], cf[j], comp[j] = rows[k], cols[k], lab[k]
        in_a[j], in_b[j] = foot[k] == 1, foot[k] == 2
    size, split = _split_rules(nt, rf, cf, comp, in_a, in_b, m, fit_h, fit_w, min_sensels)
    owner = np.zeros(m + 1, dtype=np.int8)  # 0: goes whole to the nearer foot; 1 / 2: stays with foot 1 / 2
    if sa != sb:
        owner[sa] = 0 if split[sa] else 1
        owner[sb] = 0 if split[sb] else 2
    near = np.empty(nt, dtype=np.bool_)
    new = np.empty(nt, dtype=np.bool_)
    votes = np.empty(m + 1, dtype=np.int64)
    for _ in range(MAX_SPLIT_ITERATIONS):
        ra, ca = _mean_where(rf, in_a, nt), _mean_where(cf, in_a, nt)
        rb, cb = _mean_where(rf, in_b, nt), _mean_where(cf, in_b, nt)
        votes[:] = 0
        for j in range(nt):
            ua, va = (rf[j] - ra) / H, (cf[j] - ca) / W
            ub, vb = (rf[j] - rb) / H, (cf[j] - cb) / W
            near[j] = ua * ua + va * va <= ub * ub + vb * vb
            votes[comp[j]] += near[j]
        k = 0
        for j in range(nt):
            i = comp[j]
            whole_a = (2 * votes[i] >= size[i]) if owner[i] == 0 else owner[i] == 1
            new[j] = near[j] if split[i] else whole_a
            k += new[j]
        if k < min_sensels or nt - k < min_sensels:
            break
        done = True
        for j in range(nt):
            if new[j] != in_a[j] or new[j] == in_b[j]:
                done = False
            in_a[j], in_b[j] = new[j], not new[j]
        if done:
            break
    for k in range(n):
        foot[k] = 0
    for j in range(nt):
        foot[idx[j]] = 1 if in_a[j] else (2 if in_b[j] else 0)
