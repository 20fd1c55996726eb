"""numba code of :mod:`footsee.controller.kernel` (imported on first use: importing it imports numba)."""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["pose_kernel"]


@numba.njit(inline="always")
def _rotate(q, v0, v1, v2):
    """``q v q^-1`` as ``v + w t + u x t`` with ``t = 2 u x v`` (:func:`footsee.quat.rotate`)."""
    x, y, z, w = q[0], q[1], q[2], q[3]
    t0 = 2.0 * (y * v2 - z * v1)
    t1 = 2.0 * (z * v0 - x * v2)
    t2 = 2.0 * (x * v1 - y * v0)
    return (v0 + w * t0 + (y * t2 - z * t1), v1 + w * t1 + (z * t0 - x * t2), v2 + w * t2 + (x * t1 - y * t0))


@numba.njit(inline="always")
def _slerp(a, b, f):
    """:func:`footsee.quat.slerp` of two quaternions, renormalized."""
    d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
    sign = -1.0 if d < 0.0 else 1.0
    th = np.arccos(min(d * sign, 1.0))
    s = np.sin(th)
    if s >= 1e-9:
        ka = np.sin((1.0 - f) * th) / s
        kb = np.sin(f * th) / s * sign
    else:
        ka = 1.0 - f
        kb = f * sign
    o0 = ka * a[0] + kb * b[0]
    o1 = ka * a[1] + kb * b[1]
    o2 = ka * a[2] + kb * b[2]
    o3 = ka * a[3] + kb * b[3]
    n = np.sqrt(o0 * o0 + o1 * o1 + o2 * o2 + o3 * o3)
    return o0 / n, o1 / n, o2 / n, o3 / n


@numba.njit(inline="always")
def _displace(v0, v1, v2, o0, o1, o2, o3):
    """``exp(v) o``: the rotation vector's quaternion (:func:`footsee.quat.from_rotvec`) times ``o``."""
    ang = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    k = 0.5 if ang == 0.0 else np.sin(0.5 * ang) / ang
    dx, dy, dz, dw = v0 * k, v1 * k, v2 * k, np.cos(0.5 * ang)
    return (dw * o0 + dx * o3 + dy * o2 - dz * o1, dw * o1 - dx * o2 + dy * o3 + dz * o0,
            dw * o2 + dx * o1 - dy * o0 + dz * o3, dw * o3 - dx * o0 - dy * o1 - dz * o2)


@numba.njit(cache=True, error_model="numpy", nogil=True)
def pose_kernel(quats, us, rv, w, disp, chain, offs, root, q_out, ank_out):  # pragma: no cover - compiled
    """Fill ``q_out`` ``(r, J, 4)`` and ``ank_out`` ``(r, K, 3)`` (see :func:`footsee.controller.kernel.pose_numpy`)."""
    T, J = quats.shape[0], quats.shape[1]
    L = chain.shape[1]
    for n in range(us.shape[0]):
        u = min(max(us[n], 0.0), T - 1.0)
        i0 = min(int(np.floor(u)), max(T - 2, 0))
        i1 = min(i0 + 1, T - 1)
        f = u - i0
        for j in range(J):
            o0, o1, o2, o3 = _slerp(quats[i0, j], quats[i1, j], f)
            if disp:
                o0, o1, o2, o3 = _displace(w[n] * rv[j, 0], w[n] * rv[j, 1], w[n] * rv[j, 2], o0, o1, o2, o3)
            q_out[n, j, 0] = o0
            q_out[n, j, 1] = o1
            q_out[n, j, 2] = o2
            q_out[n, j, 3] = o3
        for c in range(chain.shape[0]):
            v0, v1, v2 = offs[c, L - 1, 0], offs[c, L - 1, 1], offs[c, L - 1, 2]
            for lv in range(L - 2, 0, -1):
                r0, r1, r2 = _rotate(q_out[n, chain[c, lv]], v0, v1, v2)
                v0, v1, v2 = offs[c, lv, 0] + r0, offs[c, lv, 1] + r1, offs[c, lv, 2] + r2
            if L > 1:
                v0, v1, v2 = _rotate(q_out[n, chain[c, 0]], v0, v1, v2)
            else:
                v0, v1, v2 = 0.0, 0.0, 0.0
            ank_out[n, c, 0] = root[n, 0] + v0
            ank_out[n, c, 1] = root[n, 1] + v1
            ank_out[n, c, 2] = root[n, 2] + v2
