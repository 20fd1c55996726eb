"""The plantar pressure model: body forces, the support polygon, the load split and its spread.

Stages 2 and 4 of :func:`footsee.synth.pad_model.simulate_pad`: the vertical
force and the inverted-pendulum centre of pressure from the COM
(:func:`com_dynamics`); the COP clipped to the support polygon
(:func:`clip_to_hull`), split between the feet (:func:`load_split`), each
foot's share weighed against its support (:func:`shrink_dynamic`) and spread
over its sole by two plates on an elastic bed (:func:`spread_two_segments`,
:func:`tilt_to_cop`).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ValidationError
from .foot_model import FootModel
from .pad_params import PadModelParams
from .pad_placement import lowpass

__all__ = ["com_dynamics", "clip_to_hull", "load_split", "tilt_to_cop", "shrink_dynamic", "spread_two_segments"]


def com_dynamics(com: np.ndarray, rate: float, mass: float, params: PadModelParams | None = None):
    """Vertical ground reaction force and the inverted-pendulum COP from a COM path.

    The COM (pad world, floor at y = 0) is low-passed (:func:`lowpass`,
    ``params.com_cutoff_hz``) and differentiated twice (central differences).
    Then (e.g. Winter 2009 §5; Hof, Gazendam & Sinke 2005 J Biomech 38:1)::

        F = m (g + ÿ_c)            floored at 0
        p = x_c + d,  d = -h ẍ_c / (g + ÿ_c)   h = y_c (height above the floor)

    for x in (x, z), with the dynamic term ``d`` smoothly limited to
    ``L = h tan(params.cop_inclination_limit_deg)`` (``L tanh(|d| / L)``; see
    that parameter). Where ``g + ÿ_c <= 0`` (free fall) the COP is the COM's
    ground projection.

    Returns
    -------
    force : (T,) N
    cop : (T, 2) pad-world (x, z), metres
    com_filtered : (T, 3)
    """
    params = params or PadModelParams()
    c = np.asarray(com, dtype=float)
    if c.ndim != 2 or c.shape[1] != 3:
        raise ValidationError(f"com_dynamics: com must be (T, 3), got {c.shape}")
    cf = lowpass(c, rate, params.com_cutoff_hz, params.com_filter_order)
    if c.shape[0] >= 3:
        acc = np.gradient(np.gradient(cf, 1.0 / rate, axis=0, edge_order=2), 1.0 / rate, axis=0, edge_order=2)
    else:
        acc = np.zeros_like(cf)
    g = params.gravity
    denom = g + acc[:, 1]
    force = np.maximum(mass * denom, 0.0)
    safe = np.where(denom > 1e-6, denom, 1.0)
    h = np.maximum(cf[:, 1], 0.0)
    d = -(h / safe)[:, None] * acc[:, [0, 2]]
    if params.cop_inclination_limit_deg < 90.0:
        lim = np.maximum(h, 1e-6)[:, None] * math.tan(math.radians(params.cop_inclination_limit_deg))
        nd = np.linalg.norm(d, axis=1, keepdims=True)
        d = np.where(nd > 0, d * (lim * np.tanh(nd / lim)) / np.where(nd > 0, nd, 1.0), 0.0)
    cop = cf[:, [0, 2]] + d
    cop = np.where((denom > 1e-6)[:, None], cop, cf[:, [0, 2]])
    return force, cop, cf



def clip_to_hull(points: np.ndarray, vertices: np.ndarray, active: np.ndarray) -> np.ndarray:
    """The nearest point of the convex hull of the active vertices, per row.

    Parameters
    ----------
    points
        ``(N, 2)`` points to clip.
    vertices
        ``(N, K, 2)`` candidate vertices (any order).
    active
        ``(N, K)`` bool: which vertices span the hull. Rows with none are
        returned unchanged.

    A point is outside the hull iff some line through it and an active vertex
    has every active vertex on one side; then the nearest point lies on the
    segment between two active vertices, found among all pairs.

    >>> sq = np.array([[[0, 0], [1, 0], [1, 1], [0, 1]]], float)
    >>> clip_to_hull(np.array([[2.0, 0.5]]), sq, np.ones((1, 4), bool))
    array([[1. , 0.5]])
    >>> clip_to_hull(np.array([[0.3, 0.4]]), sq, np.ones((1, 4), bool))
    array([[0.3, 0.4]])
    """
    p = np.asarray(points, dtype=float)
    V = np.asarray(vertices, dtype=float)
    A = np.asarray(active, dtype=bool)
    d = V - p[:, None, :]  # (N, K, 2)
    n = np.stack([-d[..., 1], d[..., 0]], axis=-1)
    cross = np.einsum("nki,nji->nkj", n, d)  # n_k . d_j
    scale = np.maximum(np.abs(cross).max(axis=(1, 2), keepdims=True), 1e-300)
    eps = 1e-9 * scale
    Aj = A[:, None, :]
    nonneg = np.all((cross >= -eps) | ~Aj, axis=-1)
    nonpos = np.all((cross <= eps) | ~Aj, axis=-1)
    outside = np.any((nonneg | nonpos) & A, axis=-1)
    a = V[:, :, None, :]
    b = V[:, None, :, :]
    ab = b - a
    L2 = np.sum(ab * ab, axis=-1)
    t = np.sum((p[:, None, None, :] - a) * ab, axis=-1) / np.where(L2 > 0, L2, 1.0)
    t = np.clip(np.where(L2 > 0, t, 0.0), 0.0, 1.0)
    q = a + t[..., None] * ab
    dist = np.sum((q - p[:, None, None, :]) ** 2, axis=-1)
    pair_ok = A[:, :, None] & A[:, None, :]
    dist = np.where(pair_ok, dist, np.inf)
    K = V.shape[1]
    flat = dist.reshape(dist.shape[0], K * K).argmin(axis=1)
    qbest = q.reshape(q.shape[0], K * K, 2)[np.arange(q.shape[0]), flat]
    has = A.any(axis=1)
    return np.where((outside & has)[:, None], qbest, p)


def load_split(cop: np.ndarray, centres: np.ndarray, strength: np.ndarray) -> np.ndarray:
    """Share of the load on each foot, ``(N, 2)`` (left, right), summing to 1.

    ``centres`` ``(N, 2, 2)`` are the feet's points of support for the lever
    arms (the simulator passes the point of each foot's support nearest to
    the COP, so a COP on the leading heel puts the load on the leading foot).
    ``lam`` is the COP's position on the segment from the right foot's point
    (0) to the left one's (1), clipped to [0, 1]; each foot's
    geometric share is weighted by its contact strength (max contact weight
    of its sole) so that a foot barely touching carries little:
    ``left = lam s_l / (lam s_l + (1 - lam) s_r)``. With one foot in
    contact it carries everything; with none, the shares are 0.

    >>> c = np.array([[[0.1, 0.0], [-0.1, 0.0]]])
    >>> load_split(np.array([[0.05, 0.02]]), c, np.array([[1.0, 1.0]])).round(3)
    array([[0.75, 0.25]])
    """
    p = np.asarray(cop, dtype=float)
    c = np.asarray(centres, dtype=float)
    s = np.asarray(strength, dtype=float)
    dv = c[:, 0] - c[:, 1]
    L2 = np.sum(dv * dv, axis=-1)
    lam = np.sum((p - c[:, 1]) * dv, axis=-1) / np.where(L2 > 1e-12, L2, 1.0)
    lam = np.where(L2 > 1e-12, np.clip(lam, 0.0, 1.0), 0.5)
    wl = lam * s[:, 0]
    wr = (1.0 - lam) * s[:, 1]
    tot = wl + wr
    # A foot with zero geometric share but the only one in contact still carries all.
    only_l = (s[:, 0] > 0) & (s[:, 1] <= 0)
    only_r = (s[:, 1] > 0) & (s[:, 0] <= 0)
    left = np.where(tot > 1e-12, wl / np.where(tot > 1e-12, tot, 1.0), 0.5)
    left = np.where(only_l, 1.0, np.where(only_r, 0.0, left))
    none = (s[:, 0] <= 0) & (s[:, 1] <= 0)
    out = np.stack([left, 1.0 - left], axis=-1)
    return np.where(none[:, None], 0.0, out)


def tilt_to_cop(weights: np.ndarray, xz: np.ndarray, target: np.ndarray, iterations: int = 12):
    """Spread a foot's load so that its centre of pressure is ``target``.

    The foot is a rigid plate on an elastic (Winkler) foundation: the sole's
    soft tissue is a bed of springs of stiffness ``w_i`` (plantar shape x
    contact), the bones press it down by a plane, so the pressure is linear in
    position where positive and zero where the plane lifts off::

        q_i = w_i max(0, a + b . (x_i - mu))      (mu: centroid of w)

    with ``(a, b)`` such that ``sum q = 1`` and the centroid of ``q`` is
    ``target``. Without lift-off the answer is one linear solve; with lift-off
    the equations are linear on each active set, so a semi-smooth Newton
    iteration (re-solve on the new active set) converges in a few steps. It
    is vectorised over rows. Unlike an exponential tilt, the linear profile
    keeps peak pressures moderate (a few times the mean) unless the COP is
    pushed to the very edge of the support. A target outside the support's
    hull is approached as far as the iterations get.

    Parameters
    ----------
    weights
        ``(M, P)`` non-negative stiffness weights.
    xz
        ``(M, P, 2)`` sample positions (m).
    target
        ``(M, 2)`` wanted centroids.

    Returns
    -------
    fractions : (M, P)
        Load fractions, summing to 1 per row (0 where the row's weights are all 0).
    centroid : (M, 2)
        The centroid reached.
    """
    w = np.asarray(weights, dtype=float)
    X = np.asarray(xz, dtype=float)
    tgt = np.asarray(target, dtype=float)
    W = w.sum(axis=1)
    ok = W > 0
    w = w / np.where(ok, W, 1.0)[:, None]
    mu = np.matmul(w[:, None, :], X)[:, 0]
    x = X[..., 0] - mu[:, 0:1]
    z = X[..., 1] - mu[:, 1:2]
    rhs = np.column_stack([np.ones(w.shape[0]), tgt - mu])  # (M, 3): sum 1, first moments

    def system(act):
        wa = np.where(act, w, 0.0)
        s0, sx, sz = wa.sum(1), (wa * x).sum(1), (wa * z).sum(1)
        sxx, szz, sxz = (wa * x * x).sum(1), (wa * z * z).sum(1), (wa * x * z).sum(1)
        A = np.stack([np.stack([s0, sx, sz], -1), np.stack([sx, sxx, sxz], -1),
                      np.stack([sz, sxz, szz], -1)], -2)
        reg = 1e-12 * (1.0 + sxx + szz)
        return A + reg[:, None, None] * np.eye(3)

    act = w > 0
    theta = np.linalg.solve(system(act), rhs[..., None])[..., 0]
    for _ in range(int(iterations)):
        lin = theta[:, 0:1] + theta[:, 1:2] * x + theta[:, 2:3] * z
        new = (lin > 0) & (w > 0)
        empty = ~new.any(axis=1)
        if not np.any(new != act):
            break
        new = np.where(empty[:, None], act, new)
        act = new
        theta = np.linalg.solve(system(act), rhs[..., None])[..., 0]
    g = w * np.clip(theta[:, 0:1] + theta[:, 1:2] * x + theta[:, 2:3] * z, 0.0, None)
    S = g.sum(axis=1, keepdims=True)
    q = np.where(S > 0, g / np.where(S > 0, S, 1.0), 0.0)
    cen = np.matmul(q[:, None, :], X)[:, 0]
    cen = np.where(ok[:, None], cen, tgt)
    q = np.where(ok[:, None], q, 0.0)
    return q, cen



def shrink_dynamic(d, centres, w, xz, params):
    """Each foot's share of the pendulum's dynamic COP term, weighed by reliability.

    The dynamic term ``d = p - x_c`` ``(N, 2)`` has an error ``e = e0 + k |d|``
    (``params.cop_error_static``, ``params.cop_error_dynamic``); the foot's
    support spreads the COP with covariance ``S`` (of the contact-weighted
    plantar shape). The Gaussian posterior keeps ``S (S + e^2 I)^-1 d``: in
    quiet standing (|d| of mm) nearly all of it along the foot; in fast
    dynamics (walking, |d| of decimetres from mocap) little, and least across
    the narrow foot. Returns ``(N, 2, 2)``, per foot.
    """
    W = w.sum(axis=-1)
    Ws = np.where(W > 0, W, 1.0)
    dx = xz[..., 0] - centres[..., 0:1]
    dz = xz[..., 1] - centres[..., 1:2]
    sxx = (w * dx * dx).sum(-1) / Ws
    szz = (w * dz * dz).sum(-1) / Ws
    sxz = (w * dx * dz).sum(-1) / Ws
    e2 = ((params.cop_error_static + params.cop_error_dynamic * np.linalg.norm(d, axis=-1)) ** 2)[:, None]
    a, b, c = sxx + e2, sxz, szz + e2
    det = np.where(a * c - b * b > 1e-30, a * c - b * b, 1e-30)
    rx = np.broadcast_to(d[:, None, 0], sxx.shape)
    rz = np.broadcast_to(d[:, None, 1], sxx.shape)
    yx = (c * rx - b * rz) / det
    yz = (a * rz - b * rx) / det
    out = np.stack([sxx * yx + sxz * yz, sxz * yx + szz * yz], axis=-1)
    return np.where((W > 0)[..., None], out, d[:, None, :])


def spread_two_segments(foot: FootModel, params: PadModelParams, w, c, xz, target):
    """Each foot's load over its sole: a rearfoot and a forefoot plate (see :func:`simulate_pad`).

    The foot bends at the midtarsal joints, so its two segments (heel and
    midfoot; metatarsal heads and toes) share the load by the lever rule --
    the foot's COP between the segments' contact centroids (weighted by their
    contact strength, like the two feet) -- and each spreads its share over
    its own elastic bed (:func:`tilt_to_cop`) towards its share of the COP
    (its centroid shifted by the COP's offset, clipped to its shrunk hull).

    Returns load fractions ``(N, 2, P)`` (summing to 1 per loaded foot) and
    the COP reached ``(N, 2, 2)``.
    """
    N = w.shape[0]
    seg = foot.segment
    idx = [np.flatnonzero(seg == k) for k in (0, 1)]
    wk = [w[..., i] for i in idx]
    xk = [xz[:, :, i] for i in idx]
    Ws = np.stack([a.sum(axis=-1) for a in wk], axis=-1)  # (N, 2, 2seg)
    cs = np.stack([np.matmul(a[:, :, None, :], x)[:, :, 0] for a, x in zip(wk, xk)], axis=2)
    cs = cs / np.where(Ws > 0, Ws, 1.0)[..., None]
    cs = np.where((Ws > 0)[..., None], cs, xz.mean(axis=2)[:, :, None, :])
    strength = np.stack([c[..., i].max(-1) for i in idx], axis=-1)
    # lever rule between the segments: index 0 of load_split is "left" -> forefoot
    sh = load_split(target.reshape(N * 2, 2), cs[:, :, ::-1].reshape(N * 2, 2, 2),
                    strength[..., ::-1].reshape(N * 2, 2)).reshape(N, 2, 2)[..., ::-1]  # (rear, front)
    q = np.einsum("nfk,nfki->nfi", sh, cs)
    tseg = cs + (target - q)[:, :, None, :]
    fracs, cens = [], []
    for k, hv in enumerate(foot.segment_hulls):
        hverts = xz[:, :, hv]
        dv = hverts - cs[:, :, k, None, :]
        dn = np.linalg.norm(dv, axis=-1, keepdims=True)
        hverts = cs[:, :, k, None, :] + dv * np.clip(1.0 - params.support_margin / np.where(dn > 0, dn, 1.0),
                                                      0.0, None)
        hact = c[:, :, hv] >= params.support_contact
        if k == 1:  # toes only when the metatarsal heads are up (see the support polygon)
            toe_v = foot.part[hv] == 3
            hact = hact & ~(toe_v & (hact & ~toe_v).any(axis=-1, keepdims=True))
        K = hv.size
        tk = clip_to_hull(tseg[:, :, k].reshape(N * 2, 2), hverts.reshape(N * 2, K, 2), hact.reshape(N * 2, K))
        fk, ck = tilt_to_cop(wk[k].reshape(N * 2, -1), xk[k].reshape(N * 2, -1, 2), tk, params.tilt_iterations)
        fracs.append(fk.reshape(N, 2, -1))
        cens.append(ck.reshape(N, 2, 2))
    frac = np.empty_like(w)
    frac[..., idx[0]] = sh[..., 0:1] * fracs[0]
    frac[..., idx[1]] = sh[..., 1:2] * fracs[1]
    cen = sh[..., 0:1] * cens[0] + sh[..., 1:2] * cens[1]
    # a foot with no load anywhere keeps its target as its (unused) COP
    tot = sh.sum(axis=-1, keepdims=True)
    cen = np.where(tot > 0, cen / np.where(tot > 0, tot, 1.0), target)
    return frac, cen
