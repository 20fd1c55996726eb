"""The pad simulator's per-instant stages, compiled: contact, support, load split, spread, sensels.

:func:`render_instants` runs stages 3-5 of :func:`footsee.synth.pad_model.simulate_pad`
for a batch of instants -- the sole's samples and their soft contact
(:mod:`~footsee.synth.foot_model`), the support polygon, the load split
between the feet and its spread over each foot's two plates
(:mod:`~footsee.synth.plantar_load`), and the area integration onto the
sensels (:func:`~footsee.synth.pad_sensor.render_forces`) -- one instant and
one foot at a time in numba-compiled loops, without the ``(N, 2, P)``
temporaries of the numpy stages. The formulas are those stages', term for
term; only the order of the sums over a sole's samples (sequential here,
pairwise or BLAS in numpy) and the 3 x 3 solve differ, so forces agree with
the numpy path to about 1e-15 relative and centres of pressure to about
1e-12 m, and the ``uint8`` frames are identical wherever no sensel sits on a
level boundary to that precision (``tests/test_pad_kernel.py``: identical on
the whole default data; ``docs/decisions.md``, "Pad simulator speed"). The
loops are plain IEEE arithmetic (no fast-math): a map over the samples,
which the compiler vectorizes, then the sums in sample order.

The sensels come out sparse: per pad frame, the loaded cells in row-major
order with each foot's summed force, the order in which the sensor's noise is
drawn (:func:`~footsee.synth.pad_sensor.readout_sparse`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import ValidationError
from .foot_model import sole_weights

__all__ = ["render_instants", "foot_arrays"]


def foot_arrays(foot) -> tuple:
    """The :class:`~footsee.synth.foot_model.FootModel` as the kernel's arrays.

    ``(site_weights (3, P), u (P,), base (P,), part (P,), n_rear, hull, (rear hull, front hull))``:
    the samples are ordered along the foot, so the rearfoot plate's are the first ``n_rear``.
    """
    def ints(a):
        return np.ascontiguousarray(a, dtype=np.int64)

    seg = np.asarray(foot.segment)
    n_rear = int(np.count_nonzero(seg == 0))
    if not (np.all(seg[:n_rear] == 0) and np.all(seg[n_rear:] == 1)):
        raise ValidationError("pad_kernel: the foot's samples must be ordered rearfoot first (foot_model's order)")
    return (np.ascontiguousarray(sole_weights(foot).T), np.ascontiguousarray(foot.u, dtype=float),
            np.ascontiguousarray(foot.base, dtype=float), ints(foot.part), n_rear, ints(foot.hull),
            (ints(foot.segment_hulls[0]), ints(foot.segment_hulls[1])))


@njit(cache=True)
def _ramp(x, full, zero):
    """1 at ``x <= full``, 0 at ``x >= zero``, smoothstep between (``foot_model._smooth_ramp``)."""
    t = (x - full) / (zero - full)
    t = min(max(t, 0.0), 1.0)
    return 1.0 - t * t * (3.0 - 2.0 * t)


@njit(cache=True)
def _clip_to_hull(px, pz, vx, vz, act, dx, dz, cr):
    """The nearest point of the hull of the active vertices to ``(px, pz)`` (``plantar_load.clip_to_hull``).

    ``dx``, ``dz`` are scratch of the vertices' length, ``cr`` a square one at least as large.
    """
    K = vx.size
    for k in range(K):
        dx[k] = vx[k] - px
        dz[k] = vz[k] - pz
    scale = 0.0
    for k in range(K):
        for j in range(K):
            cr[k, j] = (-dz[k]) * dx[j] + dx[k] * dz[j]
            scale = max(scale, abs(cr[k, j]))
    eps = 1e-9 * max(scale, 1e-300)
    outside = False
    for k in range(K):
        if not act[k]:
            continue
        nonneg = True
        nonpos = True
        for j in range(K):
            if act[j]:
                nonneg = nonneg and cr[k, j] >= -eps
                nonpos = nonpos and cr[k, j] <= eps
        if nonneg or nonpos:
            outside = True
            break
    if not outside:  # inside, or no active vertex
        return px, pz
    best = np.inf
    qx, qz = px, pz
    for a in range(K):
        if not act[a]:
            continue
        for b in range(K):
            if not act[b]:
                continue
            abx = vx[b] - vx[a]
            abz = vz[b] - vz[a]
            L2 = abx * abx + abz * abz
            t = 0.0
            if L2 > 0:
                t = ((px - vx[a]) * abx + (pz - vz[a]) * abz) / L2
                t = min(max(t, 0.0), 1.0)
            cx = vx[a] + t * abx
            cz = vz[a] + t * abz
            d = (cx - px) ** 2 + (cz - pz) ** 2
            if d < best:
                best = d
                qx, qz = cx, cz
    return qx, qz


@njit(cache=True)
def _load_split(px, pz, c0x, c0z, c1x, c1z, s0, s1):
    """The shares ``(first, second)`` of the load (``plantar_load.load_split``)."""
    if s0 <= 0 and s1 <= 0:
        return 0.0, 0.0
    dvx = c0x - c1x
    dvz = c0z - c1z
    L2 = dvx * dvx + dvz * dvz
    lam = 0.5
    if L2 > 1e-12:
        lam = ((px - c1x) * dvx + (pz - c1z) * dvz) / L2
        lam = min(max(lam, 0.0), 1.0)
    wl = lam * s0
    wr = (1.0 - lam) * s1
    tot = wl + wr
    left = wl / tot if tot > 1e-12 else 0.5
    if s0 > 0 and s1 <= 0:
        left = 1.0
    elif s1 > 0 and s0 <= 0:
        left = 0.0
    return left, 1.0 - left


@njit(cache=True)
def _solve3(M):
    """Solve the augmented 3 x 4 system ``M`` (overwritten) by Gaussian elimination, partial pivoting."""
    for k in range(3):
        p = k
        for i in range(k + 1, 3):
            if abs(M[i, k]) > abs(M[p, k]):
                p = i
        if p != k:
            for j in range(4):
                M[k, j], M[p, j] = M[p, j], M[k, j]
        for i in range(k + 1, 3):
            f = M[i, k] / M[k, k]
            for j in range(k, 4):
                M[i, j] -= f * M[k, j]
    t2 = M[2, 3] / M[2, 2]
    t1 = (M[1, 3] - M[1, 2] * t2) / M[1, 1]
    t0 = (M[0, 3] - M[0, 1] * t1 - M[0, 2] * t2) / M[0, 0]
    return t0, t1, t2


@njit(cache=True)
def _plane(s0, sx, sz, sxx, szz, sxz, r1, r2, M):
    """The plane ``(a, bx, bz)`` of :func:`_tilt` from the active samples' moments (``M``: 3 x 4 scratch)."""
    reg = 1e-12 * (1.0 + sxx + szz)
    M[0, 0], M[0, 1], M[0, 2], M[0, 3] = s0 + reg, sx, sz, 1.0
    M[1, 0], M[1, 1], M[1, 2], M[1, 3] = sx, sxx + reg, sxz, r1
    M[2, 0], M[2, 1], M[2, 2], M[2, 3] = sz, sxz, szz + reg, r2
    return _solve3(M)


@njit(cache=True)
def _active_set(wn, x, z, act, t0, t1, t2, first):
    """The active samples into ``act`` -- loaded and, after the ``first`` step, where the plane
    ``t0 + t1 x + t2 z`` is positive -- and in the same pass whether the set changed and its moments."""
    changed = False
    s0 = sx = sz = sxx = szz = sxz = 0.0
    for i in range(wn.size):
        on = wn[i] > 0 and (first or t0 + t1 * x[i] + t2 * z[i] > 0)
        changed = changed or (on != act[i])
        act[i] = on
        if on:
            wa = wn[i]
            s0 += wa
            sx += wa * x[i]
            sz += wa * z[i]
            sxx += wa * x[i] * x[i]
            szz += wa * z[i] * z[i]
            sxz += wa * x[i] * z[i]
    return changed, s0, sx, sz, sxx, szz, sxz


@njit(cache=True)
def _tilt(w, X, Z, tx, tz, iterations, frac, wn, x, z, act, M):
    """One plate's load spread towards ``(tx, tz)`` (``plantar_load.tilt_to_cop``).

    Writes the load fractions into ``frac`` and returns the centroid reached;
    ``wn, x, z, act`` are scratch of the samples' length, ``M`` 3 x 4. Each
    active-set step is one pass: the new set and its moments together.
    """
    n = w.size
    W = 0.0
    for i in range(n):
        W += w[i]
    if not W > 0:
        frac[:] = 0.0
        return tx, tz
    for i in range(n):
        wn[i] = w[i] / W
    mux = muz = 0.0
    for i in range(n):
        mux += wn[i] * X[i]
        muz += wn[i] * Z[i]
    for i in range(n):
        x[i] = X[i] - mux
        z[i] = Z[i] - muz
    t0, t1, t2 = 1.0, 0.0, 0.0  # the plane's start: every loaded sample active
    for it in range(iterations + 1):
        changed, s0, sx, sz, sxx, szz, sxz = _active_set(wn, x, z, act, t0, t1, t2, it == 0)
        if it > 0 and (not changed or s0 == 0.0):  # converged, or no sample left on: the plane stays
            break
        t0, t1, t2 = _plane(s0, sx, sz, sxx, szz, sxz, tx - mux, tz - muz, M)
    S = 0.0
    for i in range(n):
        frac[i] = wn[i] * max(t0 + t1 * x[i] + t2 * z[i], 0.0)
        S += frac[i]
    cx = cz = 0.0
    for i in range(n):
        frac[i] = frac[i] / S if S > 0 else 0.0
        cx += frac[i] * X[i]
        cz += frac[i] * Z[i]
    return cx, cz


@njit(cache=True)
def _sole(S, A, V, fa, side, prm, region_w, x, z, c, w, mom):
    """One foot's sole samples at one instant: positions ``x, z``, contact ``c``, weights ``w``.

    Also fills ``mom`` with the sums the later stages need: ``[W, W x, W z,
    sum x, sum z, max c]`` of the whole sole (``mom[0:6]``), ``W, W x, W z`` and
    ``max c`` of the rear and the front plate (``mom[6:9], mom[11]`` and
    ``mom[12:15], mom[17]``), and the contact of the heel and metatarsal-head
    regions (``c . region_w``, ``mom[18:20]``).
    """
    sw, u, base, n_rear = fa[0], fa[1], fa[2], fa[4]
    full_h, zero_h, full_v, zero_v = prm[0], prm[1], prm[2], prm[3]
    hx, hy, hz = S[0, 0], S[0, 1], S[0, 2]
    ax, ay, az = S[1, 0] - hx, S[1, 1] - hy, S[1, 2] - hz  # heel -> ball
    kx, ky, kz = A[0] - hx, A[1] - hy, A[2] - hz  # heel -> ankle
    lx, ly, lz = ky * az - kz * ay, kz * ax - kx * az, kx * ay - ky * ax  # (A - H) x (B - H)
    nrm = math.sqrt(lx * lx + ly * ly + lz * lz)
    fx, fz = az, -ax  # (0, 1, 0) x (B - H)
    fbn = math.sqrt(fx * fx + fz * fz)
    fbn = fbn if fbn > 1e-12 else 1.0
    if nrm > 1e-9:
        lx, ly, lz = lx / nrm, ly / nrm, lz / nrm
    else:
        lx, ly, lz = fx / fbn, 0.0 / fbn, fz / fbn
    sign = -1.0 if side == 0 else 1.0  # medial: -left for the left foot, +left for the right
    mx, my, mz = lx * sign, ly * sign, lz * sign
    s0, s1, s2 = sw[0], sw[1], sw[2]
    for p in range(s0.size):  # a pure map: the compiler can vectorize it
        a, b, d = s0[p], s1[p], s2[p]
        y = a * S[0, 1] + b * S[1, 1] + d * S[2, 1] + u[p] * my
        x[p] = a * S[0, 0] + b * S[1, 0] + d * S[2, 0] + u[p] * mx
        z[p] = a * S[0, 2] + b * S[1, 2] + d * S[2, 2] + u[p] * mz
        vx = a * V[0, 0] + b * V[1, 0] + d * V[2, 0]
        vy = a * V[0, 1] + b * V[1, 1] + d * V[2, 1]
        vz = a * V[0, 2] + b * V[1, 2] + d * V[2, 2]
        c[p] = _ramp(y, full_h, zero_h) * _ramp(math.sqrt(vx * vx + vy * vy + vz * vz), full_v, zero_v)
        w[p] = base[p] * c[p]
    _sums(x, z, c, w, 0, n_rear, mom, 6)
    _sums(x, z, c, w, n_rear, s0.size, mom, 12)
    W = Wx = Wz = sx = sz = cm = r0 = r1 = 0.0
    for p in range(s0.size):
        W += w[p]
        Wx += w[p] * x[p]
        Wz += w[p] * z[p]
        sx += x[p]
        sz += z[p]
        cm = max(cm, c[p])
        r0 += c[p] * region_w[0, p]
        r1 += c[p] * region_w[1, p]
    mom[0], mom[1], mom[2], mom[3], mom[4], mom[5] = W, Wx, Wz, sx, sz, cm
    mom[18], mom[19] = r0, r1


@njit(cache=True)
def _sums(x, z, c, w, a, b, mom, k):
    """``W, W x, W z`` and ``max c`` of the samples ``a .. b-1`` into ``mom[k:k+3], mom[k+5]``."""
    W = Wx = Wz = cm = 0.0
    for p in range(a, b):
        W += w[p]
        Wx += w[p] * x[p]
        Wz += w[p] * z[p]
        cm = max(cm, c[p])
    mom[k], mom[k + 1], mom[k + 2], mom[k + 5] = W, Wx, Wz, cm


@njit(cache=True)
def _centroid(mom, k, P):
    """The weighted centroid from the sums ``mom[k:k+5]`` of :func:`_sole` (the plain mean of all ``P``
    samples when they carry nothing)."""
    if mom[k] > 0:
        return mom[k + 1] / mom[k], mom[k + 2] / mom[k]
    return mom[3] / P, mom[4] / P


@njit(cache=True)
def _support(x, z, c, cx, cz, hull, part, prm, toes_rule, vx, vz, act):
    """A support polygon into ``vx, vz, act``: hull vertices shrunk towards ``(cx, cz)``, which are down."""
    margin, contact = prm[4], prm[5]
    rest = False
    for k in range(hull.size):
        i = hull[k]
        dx, dz = x[i] - cx, z[i] - cz
        dn = math.sqrt(dx * dx + dz * dz)
        s = max(1.0 - margin / (dn if dn > 0 else 1.0), 0.0)
        vx[k] = cx + dx * s
        vz[k] = cz + dz * s
        act[k] = c[i] >= contact
        rest = rest or (act[k] and part[i] != 3)
    if toes_rule and rest:  # the toes extend the support only when nothing else is down
        for k in range(hull.size):
            if part[hull[k]] == 3:
                act[k] = False


@njit(cache=True)
def _shrink_dynamic(dx_, dz_, w, x, z, cx, cz, prm):
    """The foot's share of the dynamic COP term, weighed against its support spread (``shrink_dynamic``)."""
    e0, k = prm[6], prm[7]
    W = sxx = szz = sxz = 0.0
    for i in range(w.size):
        W += w[i]
    if not W > 0:
        return dx_, dz_
    for i in range(w.size):
        ex, ez = x[i] - cx, z[i] - cz
        sxx += w[i] * ex * ex
        szz += w[i] * ez * ez
        sxz += w[i] * ex * ez
    sxx, szz, sxz = sxx / W, szz / W, sxz / W
    e2 = (e0 + k * math.sqrt(dx_ * dx_ + dz_ * dz_)) ** 2
    a, b, cc = sxx + e2, sxz, szz + e2
    det = a * cc - b * b
    det = det if det > 1e-30 else 1e-30
    yx = (cc * dx_ - b * dz_) / det
    yz = (a * dz_ - b * dx_) / det
    return sxx * yx + sxz * yz, sxz * yx + szz * yz


@njit(cache=True)
def _spread_two(w, x, z, c, mom, tx, tz, fa, prm, frac, sc):
    """One foot's load over its rearfoot and forefoot plates (``plantar_load.spread_two_segments``).

    Writes the samples' load fractions into ``frac``; returns the COP reached.
    """
    part, n_rear, seg_hulls = fa[3], fa[4], fa[6]
    dx, dz, vx, vz, act, wn, xs, zs, acts, M, cr = sc
    P = w.size
    bounds = ((0, n_rear), (n_rear, P))
    cx, cz, st = np.empty(2), np.empty(2), np.empty(2)
    for k in range(2):
        cx[k], cz[k] = _centroid(mom, 6 + 6 * k, P)
        st[k] = mom[6 + 6 * k + 5]
    # lever rule between the plates, the forefoot first as in the numpy stage
    s_front, s_rear = _load_split(tx, tz, cx[1], cz[1], cx[0], cz[0], st[1], st[0])
    sh = (s_rear, s_front)
    qx = sh[0] * cx[0] + sh[1] * cx[1]
    qz = sh[0] * cz[0] + sh[1] * cz[1]
    cenx = cenz = 0.0
    for k in range(2):
        a, b = bounds[k]
        hv = seg_hulls[k]
        K = hv.size
        _support(x, z, c, cx[k], cz[k], hv, part, prm, k == 1, vx[:K], vz[:K], act[:K])
        gx, gz = _clip_to_hull(cx[k] + (tx - qx), cz[k] + (tz - qz), vx[:K], vz[:K], act[:K], dx[:K], dz[:K], cr)
        n = b - a
        ckx, ckz = _tilt(w[a:b], x[a:b], z[a:b], gx, gz, int(prm[8]), frac[a:b], wn[:n], xs[:n], zs[:n],
                         acts[:n], M)
        for i in range(a, b):
            frac[i] *= sh[k]
        cenx += sh[k] * ckx
        cenz += sh[k] * ckz
    tot = sh[0] + sh[1]
    if tot > 0:
        return cenx / tot, cenz / tot
    return tx, tz


@njit(cache=True)
def _instant(S, A, V, F, px, pz, comx, comz, fa, prm, region_w, x, z, c, w, mom, frac, sc, out_share, out_cop):
    """Contact, support, load split and spread of both feet at one instant.

    Fills the samples' positions ``x, z``, contact ``c``, weights ``w`` and load
    fractions ``frac`` (all ``(2, P)``), the sums ``mom`` (2, 20) of :func:`_sole`,
    the feet's shares ``out_share`` (2,) and COPs ``out_cop`` (2, 2); returns the
    vertical force (N).
    """
    part, hull = fa[3], fa[5]
    dx, dz, vx, vz, act, cr = sc[0], sc[1], sc[2], sc[3], sc[4], sc[10]
    P = fa[0].shape[1]
    K = hull.size
    st = np.empty(2)
    cen = np.empty((2, 2))
    for f in range(2):
        _sole(S[f], A[f], V[f], fa, f, prm, region_w, x[f], z[f], c[f], w[f], mom[f])
        st[f] = mom[f, 5]
        cen[f, 0], cen[f, 1] = _centroid(mom[f], 0, P)
    Fi = F * max(st[0], st[1])
    for f in range(2):
        _support(x[f], z[f], c[f], cen[f, 0], cen[f, 1], hull, part, prm, True,
                 vx[f * K:(f + 1) * K], vz[f * K:(f + 1) * K], act[f * K:(f + 1) * K])
    pcx, pcz = _clip_to_hull(px, pz, vx[:2 * K], vz[:2 * K], act[:2 * K], dx[:2 * K], dz[:2 * K], cr)
    near = cen.copy()  # lever arms: each foot's support point nearest the COP
    for f in range(2):
        a, b = f * K, (f + 1) * K
        if act[a:b].any():
            near[f, 0], near[f, 1] = _clip_to_hull(pcx, pcz, vx[a:b], vz[a:b], act[a:b], dx[:K], dz[:K], cr)
    s0, s1 = _load_split(pcx, pcz, near[0, 0], near[0, 1], near[1, 0], near[1, 1], st[0], st[1])
    out_share[0], out_share[1] = s0, s1
    qx = s0 * cen[0, 0] + s1 * cen[1, 0]
    qz = s0 * cen[0, 1] + s1 * cen[1, 1]
    for f in range(2):
        a, b = f * K, (f + 1) * K
        ddx, ddz = _shrink_dynamic(pcx - comx, pcz - comz, w[f], x[f], z[f], cen[f, 0], cen[f, 1], prm)
        tx, tz = _clip_to_hull(cen[f, 0] + (comx - qx) + ddx, cen[f, 1] + (comz - qz) + ddz, vx[a:b], vz[a:b],
                               act[a:b], dx[:K], dz[:K], cr)
        out_cop[f, 0], out_cop[f, 1] = _spread_two(w[f], x[f], z[f], c[f], mom[f], tx, tz, fa, prm, frac[f], sc)
    return Fi


@njit(cache=True)
def _emit(acc, box, cols, frame, out_frame, out_cell, out_g, m):
    """Append the loaded cells of the bounding ``box`` (r0, r1, c0, c1) in row-major order; clear them."""
    for r in range(box[0], box[1] + 1):
        for cc in range(box[2], box[3] + 1):
            cell = r * cols + cc
            if acc[0, cell] != 0.0 or acc[1, cell] != 0.0:
                out_frame[m] = frame
                out_cell[m] = cell
                out_g[m, 0] = acc[0, cell]
                out_g[m, 1] = acc[1, cell]
                m += 1
                acc[0, cell] = 0.0
                acc[1, cell] = 0.0
    return m


@njit(cache=True)
def _render(x, z, frac, Fi, share, grid, acc, box, rc):
    """Area integration: add the instant's sample forces into the sensels they fall in (``render_forces``).

    ``rc`` is ``(2, P)`` int scratch: each sample's sensel row and column (row -1: off the pad).
    """
    rows, cols, x0, z0, pitch = grid
    for f in range(2):
        for p in range(x.shape[1]):  # a map (vectorizable): the sensel of every sample
            ri = np.floor((rows - 1) / 2.0 - (z[f, p] - z0) / pitch + 0.5)
            ci = np.floor((cols - 1) / 2.0 - (x[f, p] - x0) / pitch + 0.5)
            on = (ri >= 0) & (ri < rows) & (ci >= 0) & (ci < cols)
            rc[0, p] = int(ri) if on else -1
            rc[1, p] = int(ci) if on else 0
        ff = Fi * share[f]
        for p in range(x.shape[1]):
            force = ff * frac[f, p]
            ri, ci = rc[0, p], rc[1, p]
            if force != 0 and ri >= 0:
                acc[f, ri * cols + ci] += force
                box[0], box[1] = min(box[0], ri), max(box[1], ri)
                box[2], box[3] = min(box[2], ci), max(box[3], ci)


@njit(cache=True)
def render_instants(S, A, V, F, P, C, n_sub, fa, prm, grid, region_w,
                    out_F, out_share, out_cop, out_region, out_frame, out_cell, out_g):
    """Stages 3-5 for the instants ``n = 0 .. N-1`` (``n_sub`` consecutive instants per pad frame).

    Parameters
    ----------
    S, A, V
        ``(N, 2, 3, 3)`` sole sites, ``(N, 2, 3)`` ankles, ``(N, 2, 3, 3)`` site velocities (pad world).
    F, P, C
        ``(N,)`` pendulum force (N), ``(N, 2)`` pendulum COP, ``(N, 2)`` COM (x, z).
    fa
        The foot (:func:`foot_arrays`).
    prm
        ``(contact_full_height, contact_zero_height, contact_full_speed, contact_zero_speed,
        support_margin, support_contact, cop_error_static, cop_error_dynamic, tilt_iterations)`` (floats).
    grid
        ``(rows, cols, x0, z0, pitch)`` of the pad.
    region_w
        ``(2, P)`` base weights of the heel and metatarsal-head parts (the base where the sample's
        part is the region's, else 0); the contact of a region is ``c . region_w / sum(region_w)``.

    Fills ``out_F`` ``(N,)``, ``out_share`` ``(N, 2)``, ``out_cop`` ``(N, 2, 2)``, ``out_region``
    ``(N, 2, 2)`` (per foot: heel, forefoot contact) and the sparse sensels ``out_frame``,
    ``out_cell`` ``(M,)``, ``out_g`` ``(M, 2)`` (per foot, summed over the frame's instants);
    returns ``M``.
    """
    rows, cols = grid[0], grid[1]
    N = F.size
    Pn = fa[0].shape[1]
    K = fa[5].size
    x, z, c, w, frac = np.empty((2, Pn)), np.empty((2, Pn)), np.empty((2, Pn)), np.empty((2, Pn)), np.empty((2, Pn))
    sc = (np.empty(2 * K), np.empty(2 * K), np.empty(2 * K), np.empty(2 * K), np.empty(2 * K, np.bool_),
          np.empty(Pn), np.empty(Pn), np.empty(Pn), np.empty(Pn, np.bool_), np.empty((3, 4)),
          np.empty((2 * K, 2 * K)))
    acc = np.zeros((2, rows * cols))
    region_sum = np.array([region_w[0].sum(), region_w[1].sum()])
    box = np.array([rows, -1, cols, -1])
    m = 0
    mom = np.empty((2, 20))
    rc = np.empty((2, Pn), np.int64)
    for n in range(N):
        out_F[n] = _instant(S[n], A[n], V[n], F[n], P[n, 0], P[n, 1], C[n, 0], C[n, 1], fa, prm, region_w,
                            x, z, c, w, mom, frac, sc, out_share[n], out_cop[n])
        for f in range(2):
            for k in range(2):
                out_region[n, f, k] = mom[f, 18 + k] / region_sum[k]
        _render(x, z, frac, out_F[n], out_share[n], grid, acc, box, rc)
        if n % n_sub == n_sub - 1:
            m = _emit(acc, box, cols, n // n_sub, out_frame, out_cell, out_g, m)
            box[0], box[1], box[2], box[3] = rows, -1, cols, -1
    return m
