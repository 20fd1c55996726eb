"""The linear inverted pendulum: the COM path that a designed centre of pressure implies.

The horizontal COM ``x`` and COP ``p`` of a body of (nearly) constant COM
height ``h`` obey ``p = x - (h / g) x''`` -- the relation the pad simulator
renders (:func:`footsee.synth.pad_model.com_dynamics`; Winter 2009 §5; the
linear inverted pendulum, e.g. Kajita et al., *Biped walking pattern
generation by using preview control of zero-moment point*, ICRA 2003).
Steps and kicks key the COP and take the COM from here
(:func:`pendulum_com`: from rest to rest, two COP keys solved;
:func:`pendulum_launch`: launched from rest, aimed at a capture point).

A body at rest can only start moving by first moving its COP *away* from
the goal (the anticipatory postural adjustment, APA: Brenière & Do 1986;
Yiou et al. 2017) and can only stop by moving it *past* the goal. So two COP
keys are left open and solved: the size and direction of the APA follow
from where the COM has to go and when. Discretely (step ``dt``):
``x_n - (x_{n+1} - 2 x_n + x_{n-1}) h / (g dt^2) = p_n`` on the samples in
``[times[0], times[-1]]`` with ``x`` held at the end value after: a
tridiagonal system, linear in the free keys.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_banded

from ...errors import ValidationError
from .params import GRAVITY
from .tracks import hermite_track

__all__ = ["pendulum_com", "pendulum_launch"]


def pendulum_com(t: np.ndarray, times, cop, free, com_height: float, start=None, gravity: float = GRAVITY):
    """COM path of a linear inverted pendulum whose centre of pressure follows keyed positions, to rest.

    The COP is *designed* -- minimum-jerk keys (:func:`hermite_track`) --
    and the COM is the pendulum's response. Two keys, ``free = (i, j)``,
    are *solved* (per axis; the key value given is the base they are added
    to) so that the COM leaves ``cop[0]`` at rest at ``times[0]`` (or
    continues a motion, ``start``) and arrives at ``cop[-1]`` at rest at
    ``times[-1]`` (module docstring: the APA and the brake).

    Parameters
    ----------
    t
        ``(T,)`` uniformly spaced sample times.
    times
        ``(K,)`` increasing key times, ``K >= 3``.
    cop
        ``(K, D)`` COP keys (``D`` horizontal axes).
    free
        Two distinct key indices strictly between the first and the last.
    com_height
        ``h`` (m).
    start
        ``None`` (at rest at ``cop[0]``) or ``(2, D)``: the COM at the sample
        before ``times[0]`` and at ``times[0]``, a motion to continue (then
        ``com`` before ``times[0]`` is left to the caller and returned as NaN).

    Returns
    -------
    com : ``(T, D)``
        Equal to ``cop[0]`` up to ``times[0]`` (at rest) and to ``cop[-1]`` from ``times[-1]`` on.
    cop_track : ``(T, D)``
        The COP through the solved keys (what a force plate would show under the point-mass body).
    keys : ``(K, D)``
        The COP keys with the solved values.

    >>> t = np.arange(0, 3, 1 / 60)
    >>> com, p, keys = pendulum_com(t, [0.5, 0.8, 1.6, 2.0], [[0.0], [0.0], [0.1], [0.1]], (1, 2), 1.0)
    >>> bool(keys[1, 0] < 0 < 0.1 < keys[2, 0])  # away from the goal first, past it to stop
    True
    >>> round(float(com[0, 0]), 9), round(float(com[-1, 0]), 9)
    (0.0, 0.1)
    """
    t = np.asarray(t, dtype=float)
    times = np.asarray(times, dtype=float)
    keys = _checked_keys(times, cop, free, com_height)
    K, D = keys.shape
    i_a, i_b = (int(v) for v in free)
    x_in = np.tile(keys[0], (2, 1)) if start is None else np.asarray(start, dtype=float).reshape(2, D)
    dt = float(t[1] - t[0])
    s = int(np.searchsorted(t, times[0] - 1e-9))
    e = int(np.searchsorted(t, times[-1] + 1e-9)) - 1
    n = e - s + 1
    if n < 3:
        raise ValidationError("pendulum_com: the keys span fewer than three samples")
    lam = com_height / (gravity * dt * dt)
    ab = _pendulum_matrix(lam, n)
    ts = t[s:e + 1]
    x_phi = _free_key_responses(ab, ts, times, K, (i_a, i_b))
    A = np.array([[x_phi[0, 0], x_phi[0, 1]], [x_phi[-1, 0], x_phi[-1, 1]]])
    com = np.empty((t.size, D))
    track = np.empty((t.size, D))
    for d in range(D):
        v1 = keys[-1, d]
        base = hermite_track(ts, times, keys[:, d])
        rhs = base.copy()
        rhs[0] += lam * x_in[0, d]
        rhs[-1] += lam * v1
        xb = solve_banded((1, 1), ab, rhs)
        c = np.linalg.solve(A, np.array([x_in[1, d] - xb[0], v1 - xb[-1]]))
        keys[i_a, d] += c[0]
        keys[i_b, d] += c[1]
        com[:s, d] = keys[0, d] if start is None else np.nan
        com[s:e + 1, d] = xb + x_phi @ c
        com[e + 1:, d] = v1
        com[s, d], com[e, d] = x_in[1, d], v1  # the conditions hold to rounding; make them exact
        track[:, d] = hermite_track(t, times, keys[:, d])
    return com, track, keys


def _checked_keys(times: np.ndarray, cop, free, com_height: float) -> np.ndarray:
    """The COP keys as a ``(K, D)`` copy, after checking the keys, the free ones and the height."""
    keys = np.array(cop, dtype=float)
    if keys.ndim == 1:
        keys = keys[:, None]
    K = keys.shape[0]
    i_a, i_b = (int(v) for v in free)
    if K < 3 or times.size != K or not (0 < i_a < K - 1 and 0 < i_b < K - 1 and i_a != i_b):
        raise ValidationError(f"pendulum_com: need K >= 3 keys and two distinct inner free keys, got K={K}, "
                              f"free={tuple(free)}")
    if not (com_height > 0):
        raise ValidationError(f"pendulum_com: com_height must be positive, got {com_height!r}")
    return keys


def _pendulum_matrix(lam: float, n: int) -> np.ndarray:
    """Banded form of ``x_n - lam (x_{n+1} - 2 x_n + x_{n-1})`` on ``n`` samples (zero Dirichlet ends)."""
    ab = np.zeros((3, n))
    ab[0, 1:] = -lam
    ab[1, :] = 1.0 + 2.0 * lam
    ab[2, :-1] = -lam
    return ab


def _free_key_responses(ab: np.ndarray, ts: np.ndarray, times, K: int, free) -> np.ndarray:
    """``(n, 2)``: the COM's response to a unit value of each free COP key (zero ends)."""
    unit = np.zeros(K)
    phi = []
    for i in free:
        unit[:] = 0.0
        unit[i] = 1.0
        phi.append(hermite_track(ts, times, unit))
    return solve_banded((1, 1), ab, np.column_stack(phi))



def pendulum_launch(t: np.ndarray, times, cop, apa: int, at: float, com_height: float, capture: float,
                     gravity: float = GRAVITY) -> tuple[np.ndarray, np.ndarray]:
    """One axis of a pendulum launched from rest by its APA, aimed: the COP key ``apa`` is solved.

    Integrates ``x_{n+1} = 2 x_n - x_{n-1} + (x_n - p_n) g dt^2 / h`` forward
    (causal: only the COP so far matters) from rest at ``cop[0]`` at
    ``times[0]`` to the first sample at or after ``times[-1]``, the COP
    through the keys, with key ``apa`` set so that at time ``at`` the
    extrapolated COM ``x + x' / omega`` (the capture point, Hof et al. 2005)
    is ``capture``: a COP held there from then on brings the COM to rest over
    it. Returns the COM over ``t`` (held at rest before ``times[0]``, NaN
    after) and the keys.
    """
    t = np.asarray(t, dtype=float)
    times = np.asarray(times, dtype=float)
    keys = np.array(cop, dtype=float).ravel()
    dt = float(t[1] - t[0])
    s = int(np.searchsorted(t, times[0] - 1e-9))
    e = min(int(np.searchsorted(t, times[-1] - 1e-9)), t.size - 1)  # the first sample at or after the last key
    j = int(np.clip(np.searchsorted(t, at - 1e-9), s + 1, e - 1))
    k = dt * dt * gravity / com_height
    tau = np.sqrt(com_height / gravity) / (2.0 * dt)  # x + x'/omega = x_j + tau (x_{j+1} - x_{j-1})

    def run(vals):
        p = hermite_track(t[s:e + 1], times, vals)
        x = np.empty(e - s + 1)
        x[0] = vals[0]
        prev = vals[0]
        for n in range(e - s):
            nxt = 2.0 * x[n] - prev + (x[n] - p[n]) * k
            prev = x[n]
            x[n + 1] = nxt
        return x

    x0 = run(keys)
    unit = np.zeros_like(keys)
    unit[apa] = 1.0
    x1 = run(keys + unit) - x0
    js = j - s

    def xi(x):
        return x[js] + tau * (x[js + 1] - x[js - 1])

    c = (capture - xi(x0)) / xi(x1)
    keys[apa] += c
    com = np.full(t.size, np.nan)
    com[:s] = keys[0]
    com[s:e + 1] = x0 + c * x1
    return com, keys

