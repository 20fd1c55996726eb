"""numba settings of the compiled kernel, and the digest that keeps numba's on-disk cache honest.

numba checks a cached entry point only against the source file it is defined
in, not against the functions it calls in other modules; the kernel's entry
points therefore carry :func:`source_digest` (a hash of every module the kernel
is compiled from) in their closure, which numba's cache key includes: a change
to any of them compiles afresh instead of loading stale machine code.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numba

__all__ = ["jit", "jit_inline", "entry", "source_digest"]

#: numpy's error model: float division by zero gives inf / nan as in numpy (every
#: division of the kernel is guarded as in the reference); no bounds checks.
_OPTIONS = dict(error_model="numpy", nogil=True)


def jit(fn):
    """Compile ``fn`` as a kernel function (compiled with its caller, never cached alone)."""
    return numba.njit(**_OPTIONS)(fn)


def jit_inline(fn):
    """:func:`jit`, inlined into its callers at numba's IR level (small helpers in hot loops)."""
    return numba.njit(inline="always", **_OPTIONS)(fn)


def entry(fn):
    """Compile ``fn`` as an entry point of the kernel, cached on disk (``cache=True``)."""
    return numba.njit(cache=True, **_OPTIONS)(fn)


def source_digest() -> int:
    """A 60-bit hash of the kernel's sources: this folder's modules and the parameter constants."""
    here = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for f in sorted(here.glob("*.py")) + [here.parent / "params.py"]:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    h.update(numba.__version__.encode())
    return int(h.hexdigest()[:15], 16)
