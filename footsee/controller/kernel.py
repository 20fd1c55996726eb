"""The numeric core of one pad frame's output: slerp of the clip, the transition displacement, the ankles.

For the ``r`` output frames of a pad frame (:mod:`.render`, §6): every joint
of the clip slerped at the frame's fractional position
(:func:`footsee.quat.interpolate_frames`), the decaying transition
displacement applied (``exp(w rv) q``, displacement mapping), and the two
ankles by FK of the legs from each leaf up (:func:`footsee.skeleton.fk_arrays`).

Two backends give the same frames: :func:`pose_numpy`, the reference, and
:func:`pose_compiled`, the same formulas per joint in plain numba loops (a
vector rotated by its quaternion instead of a matrix), equal to it to 1e-15.
The compiled one is the default where numba imports; the environment
variable ``FOOTSEE_CONTROLLER_BACKEND=numpy`` (or ``backend="numpy"`` to
:func:`footsee.controller.initial_state`) keeps numba out.
"""

from __future__ import annotations

import functools
import os

import numpy as np

from .. import quat as _quat
from ..errors import ValidationError
from ..skeleton import _chain_plan, fk_arrays

__all__ = ["BACKENDS", "available_backends", "default_backend", "resolve", "pose_numpy", "pose_compiled", "pose"]

BACKENDS = ("numba", "numpy")
_ENV = "FOOTSEE_CONTROLLER_BACKEND"
_NO_RV = np.zeros((1, 3))


def pose_numpy(skeleton, ankles: tuple, quats: np.ndarray, us: np.ndarray, rv: np.ndarray | None,
               w: np.ndarray, root: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Poses ``(r, J, 4)`` of a clip ``quats (T, J, 4)`` at positions ``us (r,)`` and the ankles ``(r, K, 3)``.

    ``rv (J, 3)`` is the transition displacement (rotation vectors), applied
    with weight ``w[n]`` to frame ``n`` (None: no displacement); ``root (r, 3)``
    the roots the ankles hang from.
    """
    q = _quat.interpolate_frames(quats, us)
    if rv is not None:
        q = _quat.mul(_quat.from_rotvec(w[:, None, None] * rv[None]), q)
    return q, fk_arrays(skeleton, q, root, ankles)


@functools.cache
def _kernel():
    """The compiled kernel (None where numba does not import); numba is imported on first use only."""
    try:
        from . import _compiled
    except ImportError:  # pragma: no cover - numba is declared; this is the fallback without it
        return None
    return _compiled.pose_kernel


def available_backends() -> tuple[str, ...]:
    """``("numba", "numpy")``, or ``("numpy",)`` where numba does not import."""
    return BACKENDS if _kernel() is not None else ("numpy",)


def default_backend() -> str:
    """``$FOOTSEE_CONTROLLER_BACKEND`` if set to ``numpy``, else ``"numba"`` where numba imports."""
    if os.environ.get(_ENV, "").strip().lower() == "numpy":
        return "numpy"
    return available_backends()[0]


def resolve(backend: str | None) -> str:
    """``backend`` checked (None: :func:`default_backend`).

    >>> resolve("numpy")
    'numpy'
    """
    if backend is None:
        return default_backend()
    if backend not in BACKENDS:
        raise ValidationError(f"controller backend {backend!r}: expected one of {', '.join(BACKENDS)}")
    if backend not in available_backends():
        raise ValidationError(f"controller backend {backend!r}: numba does not import here")
    return backend


def pose_compiled(skeleton, ankles: tuple, quats: np.ndarray, us: np.ndarray, rv: np.ndarray | None,
                  w: np.ndarray, root: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`pose_numpy` by the compiled kernel."""
    chain, offs = _chain_plan(skeleton, tuple(ankles))
    r, J = us.shape[0], quats.shape[1]
    q = np.empty((r, J, 4))
    ank = np.empty((r, len(ankles), 3))
    disp = rv is not None
    _kernel()(np.ascontiguousarray(quats, dtype=float), np.ascontiguousarray(us, dtype=float),
              np.ascontiguousarray(rv, dtype=float) if disp else _NO_RV, np.ascontiguousarray(w, dtype=float),
              disp, chain, offs, np.ascontiguousarray(root, dtype=float), q, ank)
    return q, ank


def pose(skeleton, ankles: tuple, quats, us, rv, w, root, backend: str = "numpy"):
    """:func:`pose_compiled` (``backend="numba"``) or :func:`pose_numpy` (``"numpy"``)."""
    if backend == "numba":
        return pose_compiled(skeleton, ankles, quats, us, rv, w, root)
    return pose_numpy(skeleton, ankles, quats, us, rv, w, root)
