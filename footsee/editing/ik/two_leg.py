"""The one- and two-leg solves of the analytical stepping IK (§6.1 eqs. 3-5, appendix A).

The package docstring (:mod:`footsee.editing.ik`) explains the method; this
module holds the closed-form pieces: the hip rotation of one leg, the
quadratic in ``alpha`` of the two-leg split and its solve with halving.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ... import quat as _quat
from ...errors import ValidationError

__all__ = [
    "leg_hip_rotation",
    "alpha_quadratic",
    "alpha_roots",
    "select_alpha",
    "two_leg_residual",
    "TwoLegSolution",
    "solve_two_leg",
]

_UP = np.array([0.0, 1.0, 0.0])
_OTHER = {"left": "right", "right": "left"}


def _side(side: str) -> str:
    s = str(side).lower()
    if s in ("l", "left"):
        return "left"
    if s in ("r", "right"):
        return "right"
    raise ValueError(f"side must be 'left' or 'right', got {side!r}")


def _vec3(c, what: str = "c") -> np.ndarray:
    """A correction as a 3-vector; a 2-vector is read as planar (x, z)."""
    v = np.asarray(c, dtype=float).reshape(-1)
    if v.shape == (2,):
        v = np.array([v[0], 0.0, v[1]])
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValidationError(f"{what} must be a finite 3-vector (or planar (x, z)), got {c!r}")
    return v


# --------------------------------------------------------------------------- one leg
def leg_hip_rotation(a, e) -> Rotation:
    """The rotation taking the hip-ankle vector ``a`` onto the direction of ``e`` (eqs. 3-5).

    The axis is ``a x e / |a x e|`` and the angle the one between ``a`` and
    ``e`` (computed as ``atan2(|a x e|, a . e)``, which is accurate near 0 and
    pi, unlike ``arccos`` of the dot product). Parallel vectors give the
    identity; antiparallel ones a half turn about an axis perpendicular to
    ``a``. Applied in the world frame to the hip joint with the knee angle
    kept, it moves the ankle to ``hip + |a| e / |e|``: the target is reached
    only when ``|e| == |a|`` (a target at another distance would need the knee
    to change, which the paper avoids; :func:`solve_two_leg` chooses targets
    with ``|e| == |a|``).

    Parameters
    ----------
    a, e
        ``(..., 3)`` vectors (batched alike or broadcastable).

    Returns
    -------
    Rotation
        Of shape ``a.shape[:-1]`` (a single rotation for 3-vectors).

    Examples
    --------
    >>> q = leg_hip_rotation([0.0, -1.0, 0.0], [0.0, 0.0, 2.0])
    >>> np.round(q.apply([0.0, -1.0, 0.0]), 12) + 0.0
    array([0., 0., 1.])
    """
    a = np.asarray(a, dtype=float)
    e = np.asarray(e, dtype=float)
    a, e = np.broadcast_arrays(a, e)
    if a.shape[-1:] != (3,):
        raise ValidationError(f"leg_hip_rotation: vectors must end in 3, got {a.shape}")
    na = np.linalg.norm(a, axis=-1)
    ne = np.linalg.norm(e, axis=-1)
    if np.any(na == 0) or np.any(ne == 0):
        raise ValidationError("leg_hip_rotation: zero-length hip-ankle vector")
    au = a / na[..., None]
    eu = e / ne[..., None]
    cr = np.cross(au, eu)
    s = np.linalg.norm(cr, axis=-1)
    d = np.sum(au * eu, axis=-1)
    angle = np.arctan2(s, d)
    axis = np.zeros_like(cr)
    ok = s > 1e-15
    axis[ok] = cr[ok] / s[ok][..., None]
    # Antiparallel (or numerically so): any axis perpendicular to a works;
    # take a x (the basis vector least aligned with a).
    anti = (~ok) & (d < 0)
    if np.any(anti):
        aa = au[anti]
        basis = np.eye(3)[np.argmin(np.abs(aa), axis=-1)]
        perp = np.cross(aa, basis)
        axis[anti] = perp / np.linalg.norm(perp, axis=-1, keepdims=True)
        angle = np.where(anti, np.pi, angle)
    angle = np.where((~ok) & (d >= 0), 0.0, angle)
    # Eq. 5: q = (axis sin(theta/2), cos(theta/2)), scalar last.
    return Rotation.from_quat(_quat.from_axis_angle(axis, angle))


# --------------------------------------------------------------------------- two legs
def _dy_branch(a: np.ndarray, shift: np.ndarray):
    """Hip rise that keeps ``|a|`` after the ankle moves by ``shift`` (knee-down branch).

    The new hip-ankle vector is ``d = a + shift - dy y``; with ``|d| = |a|`` and
    the ankle below the hip, ``d_y = -sqrt(|a|^2 - |d_xz|^2)``. Returns
    ``(dy, d, reachable)``; ``reachable`` is ``|d_xz| <= |a|``.
    """
    L2 = float(a @ a)
    dxz = a + shift
    h2 = dxz[0] ** 2 + dxz[2] ** 2
    reach = h2 <= L2 * (1 + 1e-12)
    dyv = -np.sqrt(max(L2 - h2, 0.0))
    d = np.array([dxz[0], dyv, dxz[2]])
    dy = a[1] + shift[1] - dyv
    return dy, d, bool(reach)


def two_leg_residual(a_lead, a_stance, c, alpha: float) -> float:
    """The unsquared two-leg condition ``dy_lead(alpha) - dy_stance(alpha)`` (metres).

    Zero when the leading ankle shifted by ``alpha c`` and the stance ankle by
    ``(alpha - 1) c`` need the same hip rise (knee angles kept, ankles below
    the hips). ``nan`` where a leg cannot reach.
    """
    a_l = np.asarray(a_lead, dtype=float)
    a_s = np.asarray(a_stance, dtype=float)
    c = _vec3(c)
    dl, _, rl = _dy_branch(a_l, alpha * c)
    ds, _, rs = _dy_branch(a_s, (alpha - 1.0) * c)
    if not (rl and rs):
        return float("nan")
    return float(dl - ds)


def alpha_quadratic(a_lead, a_stance, c) -> tuple[np.ndarray, float, float, float]:
    """Coefficients of the alpha quadratic of appendix A.

    Derivation. Let ``a_L``, ``a_S`` be the leading and stance hip-ankle
    vectors, ``y`` the up vector, ``dy`` the common hip rise. With the knee
    angles kept each leg keeps its length::

        |a_L + alpha c - dy y|^2 = |a_L|^2                          (1)
        |a_S + (alpha - 1) c - dy y|^2 = |a_S|^2                    (2)

    i.e. ``2 alpha a_L.c + alpha^2 |c|^2 - 2 dy (a_Ly + alpha c_y) + dy^2 = 0``
    and the same with ``alpha - 1`` and ``a_S``. Subtracting (2) from (1)
    cancels both ``dy^2`` and ``alpha^2``, leaving a *linear* relation::

        dy = (k0 + k1 alpha) / D,   k1 = 2 (a_L.c - a_S.c + |c|^2),
                                    k0 = 2 a_S.c - |c|^2,
                                    D  = 2 (a_Ly - a_Sy + c_y).

    Substituting it into (1) and multiplying by ``D^2`` gives the quadratic
    ``A2 alpha^2 + A1 alpha + A0 = 0`` with::

        A2 = D^2 |c|^2 - 2 D k1 c_y + k1^2
        A1 = 2 D^2 a_L.c - 2 D (k0 c_y + k1 a_Ly) + 2 k0 k1
        A0 = k0^2 - 2 D k0 a_Ly

    When the hips and ankles are at matching heights (``D = 0``) it
    degenerates to ``(k1 alpha + k0)^2 = 0``: the linear solution
    ``alpha = -k0 / k1`` (0.5 for a symmetric stance and a straight shift).
    Squaring admits roots of the knee-up branch (ankle above the hip); they
    are rejected by :func:`alpha_roots` against the unsquared equation.

    Returns
    -------
    coeffs : ndarray
        ``[A2, A1, A0]``.
    k0, k1, D : float
        So that ``dy = (k0 + k1 alpha) / D`` where ``D != 0``.
    """
    aL = np.asarray(a_lead, dtype=float)
    aS = np.asarray(a_stance, dtype=float)
    c = _vec3(c)
    cc = float(c @ c)
    aLc = float(aL @ c)
    aSc = float(aS @ c)
    k1 = 2.0 * (aLc - aSc + cc)
    k0 = 2.0 * aSc - cc
    D = 2.0 * (aL[1] - aS[1] + c[1])
    A2 = D * D * cc - 2.0 * D * k1 * c[1] + k1 * k1
    A1 = 2.0 * D * D * aLc - 2.0 * D * (k0 * c[1] + k1 * aL[1]) + 2.0 * k0 * k1
    A0 = k0 * k0 - 2.0 * D * k0 * aL[1]
    return np.array([A2, A1, A0]), k0, k1, D


def alpha_roots(a_lead, a_stance, c, *, tol: float = 1e-9) -> np.ndarray:
    """All valid roots alpha of the two-leg problem, sorted (any range).

    The quadratic of :func:`alpha_quadratic` is solved, each real root (a
    complex pair with a negligible imaginary part counts as a double root)
    is polished with Newton steps on the unsquared residual
    :func:`two_leg_residual`, and kept only if both legs can reach
    (``|d_xz| <= |a|``) and the residual is below ``tol`` metres.
    """
    aL = np.asarray(a_lead, dtype=float)
    aS = np.asarray(a_stance, dtype=float)
    c = _vec3(c)
    if float(c @ c) == 0.0:
        return np.array([])
    coeffs, _, _, _ = alpha_quadratic(aL, aS, c)
    scale = np.max(np.abs(coeffs))
    if scale == 0:
        return np.array([])
    A2, A1, A0 = coeffs / scale
    cands: list[float] = []
    if abs(A2) < 1e-14:
        if abs(A1) > 1e-14:
            cands.append(-A0 / A1)
    else:
        disc = A1 * A1 - 4 * A2 * A0
        if disc < 0 and disc > -1e-10 * max(A1 * A1, 1e-300):
            disc = 0.0
        if disc >= 0:
            sq = np.sqrt(disc)
            # Numerically stable pair.
            qv = -0.5 * (A1 + np.copysign(sq, A1)) if A1 != 0 else -0.5 * sq
            if qv != 0:
                cands += [qv / A2, A0 / qv]
            else:
                cands.append(0.0)
    out: list[float] = []
    for r in cands:
        al = float(r)
        for _ in range(6):
            f = two_leg_residual(aL, aS, c, al)
            if not np.isfinite(f) or abs(f) < 1e-15:
                break
            h = 1e-7
            fp = two_leg_residual(aL, aS, c, al + h)
            fm = two_leg_residual(aL, aS, c, al - h)
            if not (np.isfinite(fp) and np.isfinite(fm)):
                break
            der = (fp - fm) / (2 * h)
            if der == 0:
                break
            step = f / der
            if abs(step) > 0.1:
                break
            al -= step
        f = two_leg_residual(aL, aS, c, al)
        if np.isfinite(f) and abs(f) <= tol and not any(abs(al - o) < 1e-7 for o in out):
            out.append(al)
    return np.array(sorted(out))


def select_alpha(roots) -> float | None:
    """The paper's rule: the root in ``[0, 1]`` nearest 0.5 (``None`` if none).

    On a tie (two roots equally far from 0.5) the smaller one is taken.

    >>> select_alpha([-0.3, 0.2, 0.9])
    0.2
    >>> select_alpha([1.2]) is None
    True
    """
    r = np.asarray(roots, dtype=float).reshape(-1)
    eps = 1e-12
    r = r[(r >= -eps) & (r <= 1 + eps)]
    if r.size == 0:
        return None
    r = np.clip(r, 0.0, 1.0)
    order = np.lexsort((r, np.abs(r - 0.5)))
    return float(r[order[0]])


@dataclass(frozen=True)
class TwoLegSolution:
    """Result of :func:`solve_two_leg`.

    Attributes
    ----------
    alpha
        Fraction of the applied correction taken by the leading ankle
        (relative to the pelvis); the stance ankle takes ``alpha - 1``.
    hip_dy
        Common vertical displacement of both hips (metres, up positive).
    d_lead, d_stance
        New hip-ankle vectors (``|d| == |a|``).
    q_lead, q_stance
        World-frame hip rotations taking ``a`` onto ``d`` (:func:`leg_hip_rotation`).
    applied_c
        The correction actually solved (``c`` halved ``halvings`` times).
    remainder_c
        ``c - applied_c``, to be carried into the next step.
    roots
        Valid alpha roots (any range) for ``applied_c``.
    requested_c
        The correction asked for.
    halvings
        How many times ``c`` was halved.
    """

    alpha: float
    hip_dy: float
    d_lead: np.ndarray
    d_stance: np.ndarray
    q_lead: Rotation
    q_stance: Rotation
    applied_c: np.ndarray
    remainder_c: np.ndarray
    roots: np.ndarray
    requested_c: np.ndarray
    halvings: int
    leading: str

    @property
    def reduced(self) -> bool:
        return self.halvings > 0


def solve_two_leg(hip_l, ankle_l, hip_r, ankle_r, leading: str, c, *, max_halvings: int = 12) -> TwoLegSolution:
    """Two-leg analytical IK (appendix A): move the leading ankle by ``c`` relative to the stance ankle.

    Parameters
    ----------
    hip_l, ankle_l, hip_r, ankle_r
        World positions (3-vectors) in the pose to correct (the touchdown pose).
    leading
        ``"left"`` or ``"right"``: the foot that moves.
    c
        Desired displacement of the leading ankle relative to the stance ankle
        (3-vector, or planar ``(x, z)``).
    max_halvings
        Recursion limit of the reduction: when no root lies in ``[0, 1]`` the
        correction is halved (recursively) until one does; after this many
        halvings nothing is applied.

    Returns
    -------
    TwoLegSolution
        In the solve frame the pelvis only rises by ``hip_dy``; the leading
        ankle moves by ``alpha * applied_c`` and the stance ankle by
        ``(alpha - 1) * applied_c``, so the leading ankle moves by
        ``applied_c`` relative to the stance ankle.
    """
    leading = _side(leading)
    c = _vec3(c)
    hips = {"left": np.asarray(hip_l, float), "right": np.asarray(hip_r, float)}
    ankles = {"left": np.asarray(ankle_l, float), "right": np.asarray(ankle_r, float)}
    stance = _OTHER[leading]
    aL = ankles[leading] - hips[leading]
    aS = ankles[stance] - hips[stance]
    applied = c.copy()
    halvings = 0
    while True:
        if float(applied @ applied) < 1e-24:
            alpha, roots = 0.5, np.array([])
            applied = np.zeros(3)
            break
        roots = alpha_roots(aL, aS, applied)
        alpha = select_alpha(roots)
        if alpha is not None:
            break
        if halvings >= max_halvings:
            alpha, roots = 0.5, np.array([])
            applied = np.zeros(3)
            break
        applied = applied / 2.0
        halvings += 1
    dl, d_lead, _ = _dy_branch(aL, alpha * applied)
    ds, d_stance, _ = _dy_branch(aS, (alpha - 1.0) * applied)
    dy = 0.5 * (dl + ds)
    return TwoLegSolution(
        alpha=float(alpha), hip_dy=float(dy), d_lead=d_lead, d_stance=d_stance,
        q_lead=leg_hip_rotation(aL, d_lead), q_stance=leg_hip_rotation(aS, d_stance),
        applied_c=applied, remainder_c=c - applied, roots=roots, requested_c=c,
        halvings=halvings, leading=leading,
    )
