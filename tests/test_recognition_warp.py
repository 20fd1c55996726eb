"""The warp fit's costs (footsee.recognition.monitor._warp_costs) against interpolating every candidate."""

from __future__ import annotations

import numpy as np

from footsee.recognition.monitor import _warp_costs, _warp_grid
from footsee.recognition.takes import interp_rows


def _by_interpolation(x, user, inv, p, deltas, rates, o):
    """The definition: every candidate alignment interpolated, eq. 1 summed over the window."""
    q = p + deltas[:, None, None] + rates[None, :, None] * o[None, None, :]
    diff = interp_rows(x, q) - user
    return np.einsum("abud,abud,d->ab", diff, diff, inv) / o.size


def test_warp_costs_equal_the_interpolated_definition():
    rng = np.random.default_rng(0)
    x = np.cumsum(rng.normal(size=(300, 14)), axis=0) * 0.1
    inv = rng.uniform(0.1, 3.0, size=14)
    for offsets in (2.0, 6.0):
        rates, deltas = _warp_grid(0.5, 2.0, 29, offsets, 0.5)
        for _ in range(60):
            p = float(rng.uniform(-10, 310))          # alignments near and past both ends are clamped
            U = int(rng.integers(5, 28))
            o = np.arange(U) - int(rng.integers(0, U))
            user = interp_rows(x, p + rng.uniform(0.6, 1.6) * o) + rng.normal(scale=0.05, size=(U, 14))
            want = _by_interpolation(x, user, inv, p, deltas, rates, o)
            got = _warp_costs(x, user, inv, p, deltas, rates, o)
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-14)
            assert np.argmin(got) == np.argmin(want)
    # a window wholly past the take's end: every candidate costs the same, as by interpolation
    o = np.arange(10)
    got = _warp_costs(x, x[-1:].repeat(10, axis=0), inv, 400.0, deltas, rates, o)
    assert np.all(got == 0.0)
