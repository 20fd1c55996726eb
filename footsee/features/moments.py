"""Hu's seven moment invariants of pad images, and their scaling for distances (§4.2; Hu 1962).

The moments follow skimage's ``moments_central -> moments_normalized ->
moments_hu`` chain, computed vectorized over frames from exact integer raw
moments re-centred on the integer sensel nearest the centroid
(``docs/features.md``, "Hu moments"): bitwise invariant to integer shifts and
accurate for near-symmetric images.
"""

from __future__ import annotations

import numpy as np

from ..errors import ValidationError
from .params import HU_SCALINGS, HU_SOURCES

__all__ = ["hu_moments", "scale_hu"]


def moments_pq(img: np.ndarray) -> np.ndarray:
    """Raw moments ``M[..., p, q] = sum img * r**p * c**q`` for p, q <= 3 (only p + q <= 3 are used).

    For integer-valued images these sums are exact in float64 whatever the
    summation order (all partial sums are integers below 2**53), so batch and
    streaming results agree bitwise.
    """
    img = np.asarray(img, dtype=np.float64)
    R, C = img.shape[-2:]
    rp = np.arange(R, dtype=np.float64)[:, None] ** np.arange(4)  # (R, 4)
    cp = np.arange(C, dtype=np.float64)[:, None] ** np.arange(4)  # (C, 4)
    return rp.T @ (img @ cp)  # (..., 4, 4)


def hu_from_raw(M: np.ndarray, mean_level=None) -> np.ndarray:
    """Hu moments 1..7 from raw moments ``M[..., p, q]``; 0 where ``M00 == 0``.

    ``mean_level`` (same leading shape) divides the image before
    normalisation (the ``"relative"`` source): ``nu_pq -> nu_pq * m**((p+q)/2)``.
    """
    N = M[..., 0, 0]
    valid = N > 0
    Ns = np.where(valid, N, 1.0)
    # integer re-centring: exact (float64 integers), consistent under shifts
    r0 = np.floor_divide(2.0 * M[..., 1, 0] + Ns, 2.0 * Ns)
    c0 = np.floor_divide(2.0 * M[..., 0, 1] + Ns, 2.0 * Ns)
    r0 = np.where(valid, r0, 0.0)
    c0 = np.where(valid, c0, 0.0)
    pr = [np.ones_like(r0), -r0, r0 * r0, -(r0 * r0 * r0)]
    pc = [np.ones_like(c0), -c0, c0 * c0, -(c0 * c0 * c0)]
    binom = ((1,), (1, 1), (1, 2, 1), (1, 3, 3, 1))
    m = {}
    for p in range(4):
        for q in range(4 - p):
            s = np.zeros_like(N)
            for i in range(p + 1):
                for j in range(q + 1):
                    s = s + (binom[p][i] * binom[q][j]) * M[..., i, j] * pr[p - i] * pc[q - j]
            m[p, q] = s
    # fractional shift; formulas written mirror-symmetrically in (row, col)
    a = m[1, 0] / Ns
    b = m[0, 1] / Ns
    mu20 = m[2, 0] - m[1, 0] * m[1, 0] / Ns
    mu02 = m[0, 2] - m[0, 1] * m[0, 1] / Ns
    mu11 = m[1, 1] - m[1, 0] * m[0, 1] / Ns
    mu30 = m[3, 0] - 3.0 * a * m[2, 0] + 2.0 * a * a * m[1, 0]
    mu03 = m[0, 3] - 3.0 * b * m[0, 2] + 2.0 * b * b * m[0, 1]
    mu21 = m[2, 1] - 2.0 * a * m[1, 1] - b * m[2, 0] + 2.0 * a * a * m[0, 1]
    mu12 = m[1, 2] - 2.0 * b * m[1, 1] - a * m[0, 2] + 2.0 * b * b * m[1, 0]
    n2 = Ns * Ns
    n3 = n2 * np.sqrt(Ns)
    n20, n02, n11 = mu20 / n2, mu02 / n2, mu11 / n2
    n30, n03, n21, n12 = mu30 / n3, mu03 / n3, mu21 / n3, mu12 / n3
    if mean_level is not None:
        ml = np.where(valid, np.asarray(mean_level, dtype=float), 1.0)
        ml3 = ml * np.sqrt(ml)
        n20, n02, n11 = n20 * ml, n02 * ml, n11 * ml
        n30, n03, n21, n12 = n30 * ml3, n03 * ml3, n21 * ml3, n12 * ml3
    A = n30 - 3.0 * n12
    B = 3.0 * n21 - n03
    S = n30 + n12
    T = n21 + n03
    S2, T2 = S * S, T * T
    d = n20 - n02
    hu = np.stack([
        n20 + n02,
        d * d + 4.0 * (n11 * n11),
        A * A + B * B,
        S2 + T2,
        A * S * (S2 - 3.0 * T2) + B * T * (3.0 * S2 - T2),
        d * (S2 - T2) + 4.0 * n11 * (S * T),
        B * S * (S2 - 3.0 * T2) - A * T * (3.0 * S2 - T2),
    ], axis=-1)
    return np.where(valid[..., None], hu, 0.0)


def weighted_mean_level(img: np.ndarray, total: np.ndarray) -> np.ndarray:
    """Pressure-weighted mean level ``sum(v**2) / sum(v)`` (exact sums for integer levels)."""
    sq = (img * img).sum(axis=(-2, -1))
    return sq / np.where(total > 0, total, 1.0)


def hu_moments(images, source: str = "pressure") -> np.ndarray:
    """Hu's seven moment invariants of images, vectorized over leading axes.

    Equals ``skimage.measure.moments_hu(moments_normalized(moments_central(img, order=3), 3))``
    on the chosen image (tested to 1e-9 relative), with the first array axis
    as skimage's first coordinate.

    Parameters
    ----------
    images
        ``(..., rows, cols)`` non-negative values (pad levels, masked to the feet).
    source
        ``"pressure"``: the values as they are; ``"contact"``: ``values > 0``;
        ``"relative"``: the values divided by their pressure-weighted mean
        ``sum(v**2) / sum(v)`` (the image then sums to the effective area
        ``sum(v)**2 / sum(v**2)``).

    Returns
    -------
    ndarray ``(..., 7)``; all zeros for an all-zero image.

    Examples
    --------
    A 4 x 2 block: ``nu20 = 10 / 8**2``, ``nu02 = 2 / 8**2``, so Hu 1 = 12/64 and
    Hu 2 = (8/64)**2:

    >>> img = np.zeros((8, 8)); img[2:6, 3:5] = 1.0
    >>> hu_moments(img)[:2].tolist()
    [0.1875, 0.015625]
    """
    if source not in HU_SOURCES:
        raise ValidationError(f"hu_moments: source must be one of {HU_SOURCES}, got {source!r}")
    img = np.asarray(images, dtype=np.float64)
    if img.ndim < 2:
        raise ValidationError(f"hu_moments: images must be at least 2-D (rows, cols), got shape {img.shape}")
    if source == "contact":
        return hu_from_raw(moments_pq(img > 0))
    M = moments_pq(img)
    if source == "pressure":
        return hu_from_raw(M)
    return hu_from_raw(M, mean_level=weighted_mean_level(img, M[..., 0, 0]))


def scale_hu(hu, scaling: str = "signed-log", eps: float = 1e-4) -> np.ndarray:
    """Scale Hu moments for distances: ``sign(h) * log10(1 + |h| / eps)`` or ``"raw"``.

    The signed log is continuous and odd through 0, ~linear below ``eps`` and
    logarithmic above; 0 maps to 0.
    """
    h = np.asarray(hu, dtype=np.float64)
    if scaling == "raw":
        return h.copy()
    if scaling != "signed-log":
        raise ValidationError(f"scale_hu: scaling must be one of {HU_SCALINGS}, got {scaling!r}")
    return np.sign(h) * np.log10(1.0 + np.abs(h) / eps)
