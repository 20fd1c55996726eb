"""Unit quaternions as plain numpy arrays, xyzw (scipy's order), batched.

Every function takes arrays whose last axis holds the components (``(..., 4)``
quaternions ``x, y, z, w``; ``(..., 3)`` vectors) and broadcasts over the
leading axes like any numpy ufunc. The conventions are those of
:class:`scipy.spatial.transform.Rotation`: ``mul(a, b)`` is
``Rotation.from_quat(a) * Rotation.from_quat(b)`` (apply ``b`` first, then
``a``), ``rotate(q, v)`` is ``Rotation.from_quat(q).apply(v)`` and
``from_rotvec`` / ``as_rotvec`` are the exponential and logarithm maps.

Why not ``Rotation`` itself: building Rotation objects costs tens of
microseconds a call whatever the batch size, and the online controller
(:mod:`footsee.controller`) composes a handful of poses per pad frame while
the AMC reader (:mod:`footsee.io.asf_amc`) composes whole takes at once;
plain numpy is several times faster at both sizes (a product of ``(5, 22)``
batches 43 us against 211 us through ``Rotation``, of ``(240, 31)`` batches
0.32 ms against 2.1 ms). The one slerp of the project (:func:`slerp`,
:func:`interpolate_frames`) lives here, and the one forward kinematics
(:func:`footsee.skeleton.fk_arrays`) builds on :func:`to_matrix`. Use
``Rotation`` where its other features (Euler angles, means) are wanted;
convert with ``Rotation.from_quat`` / ``.as_quat()``.

This is a core module (numpy only), so data types, io adapters and
algorithms may all use it.

>>> q = from_axis_angle([0.0, 1.0, 0.0], np.pi / 2)  # 90 degrees about +Y
>>> np.round(rotate(q, [0.0, 0.0, 1.0]), 12) + 0.0   # +Z turns to +X
array([1., 0., 0.])
>>> np.round(mul(q, inv(q)), 12) + 0.0
array([0., 0., 0., 1.])
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "IDENTITY",
    "mul",
    "inv",
    "rotate",
    "cross",
    "from_axis_angle",
    "from_rotvec",
    "as_rotvec",
    "from_matrix",
    "to_matrix",
    "sqrt",
    "slerp",
    "interpolate_frames",
]

#: The identity rotation, xyzw.
IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])
IDENTITY.setflags(write=False)

_CONJ = np.array([-1.0, -1.0, -1.0, 1.0])
_CONJ.setflags(write=False)


def mul(a, b) -> np.ndarray:
    """Hamilton product ``a b`` of xyzw quaternions: the rotation ``b`` followed by ``a``.

    Parameters
    ----------
    a, b
        ``(..., 4)`` quaternions; the leading axes broadcast against each other.

    Returns
    -------
    numpy.ndarray
        ``(..., 4)``, equal to ``(Rotation.from_quat(a) * Rotation.from_quat(b)).as_quat()``
        up to the sign of the whole quaternion (no normalization, no
        canonical sign is imposed).

    Examples
    --------
    Two quarter turns about ``Z`` make a half turn:

    >>> qz = from_axis_angle([0.0, 0.0, 1.0], np.pi / 2)
    >>> np.round(mul(qz, qz), 12) + 0.0
    array([0., 0., 1., 0.])
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    ax, ay, az, aw = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bx, by, bz, bw = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return np.stack([
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ], axis=-1)


def inv(q) -> np.ndarray:
    """Inverse of unit quaternions ``(..., 4)``: the conjugate (``x, y, z`` negated).

    For a quaternion that is not of unit norm this is the conjugate, not the
    inverse. Always returns a new array.
    """
    return np.asarray(q, dtype=float) * _CONJ


def cross(a, b) -> np.ndarray:
    """Cross product over the last axis of ``(..., 3)`` arrays (broadcasting).

    The same as :func:`numpy.cross` for 3-vectors, without its per-call overhead.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def rotate(q, v) -> np.ndarray:
    """Rotate vectors ``v`` ``(..., 3)`` by unit quaternions ``q`` ``(..., 4)`` (broadcasting).

    Computes ``q v q^-1`` as ``v + w t + u x t`` with ``t = 2 u x v``
    (``u`` the vector part, ``w`` the scalar part of ``q``), which equals
    ``Rotation.from_quat(q).apply(v)`` for unit ``q``.
    """
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    u = q[..., :3]
    w = q[..., 3:4]
    t = 2.0 * cross(u, v)
    return v + w * t + cross(u, t)


def from_axis_angle(axis, angle) -> np.ndarray:
    """Quaternions of rotations by ``angle`` (radians) about unit axes ``axis``.

    ``axis`` is ``(3,)`` (one axis for all angles) or ``(..., 3)``
    broadcasting against ``angle`` ``(...)``. Returns ``(..., 4)``:
    ``(sin(angle/2) axis, cos(angle/2))``. The axis is used as given (it must
    have unit length).
    """
    a = 0.5 * np.asarray(angle, dtype=float)
    return np.concatenate([np.sin(a)[..., None] * np.asarray(axis, dtype=float), np.cos(a)[..., None]], axis=-1)


def from_rotvec(rv) -> np.ndarray:
    """Exponential map: rotation vectors ``(..., 3)`` (axis times angle, radians) to unit quaternions ``(..., 4)``.

    Equal to ``Rotation.from_rotvec(rv).as_quat()`` up to the quaternion's
    sign (here ``w = cos(angle/2)``, negative for angles above pi); exact for
    the zero vector.
    """
    rv = np.asarray(rv, dtype=float)
    th = np.linalg.norm(rv, axis=-1, keepdims=True)
    return np.concatenate([rv * (0.5 * np.sinc(th / (2.0 * np.pi))), np.cos(0.5 * th)], axis=-1)


def as_rotvec(q) -> np.ndarray:
    """Logarithm map: unit quaternions ``(..., 4)`` to rotation vectors ``(..., 3)`` of the shortest rotation.

    ``q`` and ``-q`` give the same result, with angle in ``[0, pi]``; equal to
    ``Rotation.from_quat(q).as_rotvec()``.
    """
    q = np.asarray(q, dtype=float)
    q = np.where(q[..., 3:4] < 0, -q, q)
    v = q[..., :3]
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    th = 2.0 * np.arctan2(n, q[..., 3:4])
    scale = np.where(n > 1e-12, th / np.where(n > 1e-12, n, 1.0), 2.0 / np.maximum(q[..., 3:4], 1e-300))
    return v * scale


def sqrt(q) -> np.ndarray:
    """The half rotation of unit quaternions (same axis, half the shortest angle), ``(..., 4)``.

    ``mul(sqrt(q), sqrt(q))`` is ``q`` or ``-q`` (the same rotation); the
    result has ``w >= 0``.
    """
    q = np.asarray(q, dtype=float)
    q = np.where(q[..., 3:4] < 0, -q, q)
    h = q.copy()
    h[..., 3] += 1.0
    return h / np.linalg.norm(h, axis=-1, keepdims=True)


def from_matrix(m) -> np.ndarray:
    """Unit quaternions (xyzw, ``w >= 0``) of rotation matrices ``(..., 3, 3)`` (Shepperd's method).

    For each matrix the largest of ``w, x, y, z`` is computed from the
    diagonal and the others from off-diagonal sums and differences, which
    keeps the result accurate for every rotation (S. W. Shepperd,
    *Quaternion from rotation matrix*, J. Guidance and Control 1(3), 1978).
    Equal to ``Rotation.from_matrix(m).as_quat()`` up to sign for proper
    rotation matrices.
    """
    m = np.asarray(m, dtype=float)
    tr = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    diag = np.stack([m[..., 0, 0], m[..., 1, 1], m[..., 2, 2], tr], axis=-1)
    k = np.argmax(diag, axis=-1)
    s = np.sqrt(np.maximum(1.0 + tr, 1e-12)) * 2.0
    qw = np.stack([(m[..., 2, 1] - m[..., 1, 2]) / s, (m[..., 0, 2] - m[..., 2, 0]) / s,
                   (m[..., 1, 0] - m[..., 0, 1]) / s, 0.25 * s], axis=-1)
    sx = np.sqrt(np.maximum(1.0 + m[..., 0, 0] - m[..., 1, 1] - m[..., 2, 2], 1e-12)) * 2.0
    qx = np.stack([0.25 * sx, (m[..., 0, 1] + m[..., 1, 0]) / sx, (m[..., 0, 2] + m[..., 2, 0]) / sx,
                   (m[..., 2, 1] - m[..., 1, 2]) / sx], axis=-1)
    sy = np.sqrt(np.maximum(1.0 + m[..., 1, 1] - m[..., 0, 0] - m[..., 2, 2], 1e-12)) * 2.0
    qy = np.stack([(m[..., 0, 1] + m[..., 1, 0]) / sy, 0.25 * sy, (m[..., 1, 2] + m[..., 2, 1]) / sy,
                   (m[..., 0, 2] - m[..., 2, 0]) / sy], axis=-1)
    sz = np.sqrt(np.maximum(1.0 + m[..., 2, 2] - m[..., 0, 0] - m[..., 1, 1], 1e-12)) * 2.0
    qz = np.stack([(m[..., 0, 2] + m[..., 2, 0]) / sz, (m[..., 1, 2] + m[..., 2, 1]) / sz, 0.25 * sz,
                   (m[..., 1, 0] - m[..., 0, 1]) / sz], axis=-1)
    q = np.where((k == 3)[..., None], qw, np.where((k == 0)[..., None], qx, np.where((k == 1)[..., None], qy, qz)))
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., 3:4] < 0, -q, q)


def _matrix_coefficients() -> np.ndarray:
    """``(16, 9)``: each rotation-matrix entry as a combination of the products ``q_i q_j`` (i, j in x, y, z, w)."""
    c = np.zeros((4, 4, 9))
    x, y, z, w = range(4)
    terms = {
        0: [(x, x, 1), (y, y, -1), (z, z, -1), (w, w, 1)], 1: [(x, y, 2), (z, w, -2)], 2: [(x, z, 2), (y, w, 2)],
        3: [(x, y, 2), (z, w, 2)], 4: [(x, x, -1), (y, y, 1), (z, z, -1), (w, w, 1)], 5: [(y, z, 2), (x, w, -2)],
        6: [(x, z, 2), (y, w, -2)], 7: [(y, z, 2), (x, w, 2)], 8: [(x, x, -1), (y, y, -1), (z, z, 1), (w, w, 1)],
    }
    for entry, products in terms.items():
        for i, j, k in products:
            c[i, j, entry] = k
    c = c.reshape(16, 9)
    c.setflags(write=False)
    return c


_MATRIX = _matrix_coefficients()


def to_matrix(q) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` of unit quaternions ``(..., 4)``.

    ``to_matrix(q) @ v`` equals ``rotate(q, v)``; equal to
    ``Rotation.from_quat(q).as_matrix()`` for unit ``q``. Every entry is a
    quadratic form of ``q`` (e.g. ``R_00 = x^2 - y^2 - z^2 + w^2``), so the
    matrices are one outer product and one matrix product away: a few numpy
    calls whatever the batch (a ``q`` of norm ``s`` gives ``s^2 R``).

    >>> np.round(to_matrix(from_axis_angle([0.0, 0.0, 1.0], np.pi / 2)), 12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    q = np.asarray(q, dtype=float)
    lead = q.shape[:-1]
    qq = q[..., :, None] * q[..., None, :]
    return (qq.reshape(lead + (16,)) @ _MATRIX).reshape(lead + (3, 3))


#: Below this ``sin(theta)`` (half the angle between two quaternions) :func:`slerp` blends linearly.
_SLERP_LINEAR = 1e-9


def slerp(q0, q1, w) -> np.ndarray:
    """Spherical linear interpolation from ``q0`` (``w = 0``) to ``q1`` (``w = 1``), along the shortest arc.

    The project's one slerp: ``q0 exp(w log(q0^-1 q1))`` computed in the
    closed form ``(sin((1-w) t) q0 + sin(w t) q1) / sin t`` (``t`` half the
    angle between them, ``q1`` negated first where ``q0 . q1 < 0``), which
    is equal to the exponential form and about three times cheaper in numpy
    calls. Where ``sin t`` is below ``1e-9`` the two are blended linearly
    (the closed form's limit). The result is renormalized.

    Parameters
    ----------
    q0, q1
        ``(..., 4)`` unit quaternions.
    w
        Weights broadcasting against ``q0.shape[:-1]`` (scalars, ``(N, 1)``
        per frame, ...); values outside ``[0, 1]`` extrapolate.

    Examples
    --------
    Halfway from the identity to a quarter turn about ``Y`` is an eighth turn:

    >>> q = slerp(IDENTITY, from_axis_angle([0.0, 1.0, 0.0], np.pi / 2), 0.5)
    >>> np.allclose(q, from_axis_angle([0.0, 1.0, 0.0], np.pi / 4))
    True
    """
    q0 = np.asarray(q0, dtype=float)
    q1 = np.asarray(q1, dtype=float)
    w = np.asarray(w, dtype=float)
    d = np.einsum("...i,...i->...", q0, q1)
    sign = np.where(d < 0.0, -1.0, 1.0)
    t = np.arccos(np.minimum(d * sign, 1.0))
    s = np.sin(t)
    if np.all(s >= _SLERP_LINEAR):
        inv = 1.0 / s
        a = np.sin((1.0 - w) * t) * inv
        b = np.sin(w * t) * (inv * sign)
    else:
        lin = s < _SLERP_LINEAR
        inv = 1.0 / np.where(lin, 1.0, s)
        a = np.where(lin, 1.0 - w, np.sin((1.0 - w) * t) * inv)
        b = np.where(lin, w, np.sin(w * t) * inv) * sign
    out = a[..., None] * q0 + b[..., None] * q1
    return out / np.sqrt(np.einsum("...i,...i->...", out, out))[..., None]


def interpolate_frames(quats, u) -> np.ndarray:
    """Per-joint slerp of ``(T, J, 4)`` frames at fractional frame positions ``u`` ``(N,)`` -> ``(N, J, 4)``.

    Position ``u`` lies between frames ``floor(u)`` and ``floor(u) + 1``
    (clamped to ``[0, T - 1]``; the last frame is reached with weight 1 from
    frame ``T - 2``), slerped with :func:`slerp`. Integer positions return
    their frame (renormalized).

    >>> frames = np.stack([IDENTITY, from_axis_angle([1.0, 0.0, 0.0], 0.2)])[:, None]
    >>> np.allclose(interpolate_frames(frames, [0.5])[0, 0], from_axis_angle([1.0, 0.0, 0.0], 0.1))
    True
    """
    q = np.asarray(quats, dtype=float)
    T = q.shape[0]
    u = np.clip(np.asarray(u, dtype=float), 0.0, T - 1)
    i0 = np.minimum(np.floor(u).astype(int), max(T - 2, 0))
    i1 = np.minimum(i0 + 1, T - 1)
    w = (u - i0).reshape(u.shape + (1,) * (q.ndim - 2))
    return slerp(q[i0], q[i1], w)
