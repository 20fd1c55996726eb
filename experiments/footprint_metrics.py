"""Unit-free footprint and stance metrics of plantar pressure: the pad validation's measures.

Footprint shape (length / width, regions along the foot's long axis, Hu
moments of the contact image, the Cavanagh-Rodgers arch index and the
Chippaux-Smirak index) and the stance's time course (duration, the COP's path,
the force curve); each metric's definition and its sources are in
:mod:`experiments.validate_pad`, which compares them between real recordings
and the simulated pad.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CONTACT_FRACTION", "HEEL_END", "MIDFOOT_END", "ARCH_SUBSAMPLE", "TOE_VALLEY_DEPTH", "arch_indices",
           "footprint_metrics", "along_profile", "profile_correlation", "hu_binary", "stance_metrics"]

#: Contact: a sensel whose pressure exceeds this fraction of the stance's peak
#: pressure (unit-free; also above F-Scan's own noise threshold of ~18 kPa).
CONTACT_FRACTION = 0.05
#: Regions along the foot's long axis, as fractions of foot length from the heel.
HEEL_END, MIDFOOT_END = 0.30, 0.60




def _foot_axes(mask: np.ndarray, pitch: tuple[float, float]):
    """Centroid, unit major/minor axes (metres, (row, col) components) of a binary footprint."""
    r, c = np.nonzero(mask)
    pts = np.column_stack([r * pitch[0], c * pitch[1]])
    mu = pts.mean(axis=0)
    cov = np.cov((pts - mu).T)
    evals, evecs = np.linalg.eigh(cov)
    major = evecs[:, 1]
    minor = evecs[:, 0]
    return pts, mu, major, minor


#: Sub-sensel sampling of :func:`arch_indices`: each contact sensel is split
#: into ``ARCH_SUBSAMPLE x ARCH_SUBSAMPLE`` points, so the areas cut by the
#: thirds' lines (perpendicular to a foot axis that need not follow the grid)
#: and the along-axis width profile do not alias to whole sensels.
ARCH_SUBSAMPLE = 4
#: Noise floor of the toe rule of :func:`arch_indices`: a valley of the
#: along-axis width profile shallower than this fraction of the
#: metatarsal-head row's width is sampling noise, not the toe sulcus.
TOE_VALLEY_DEPTH = 0.05


def arch_indices(mask: np.ndarray, pitch: tuple[float, float], centre, axis, lines: bool = False) -> dict:
    """Cavanagh-Rodgers arch index and Chippaux-Smirak index of a binary footprint.

    Parameters
    ----------
    mask : (rows, cols) bool
        The footprint (contact image), toes included.
    pitch : (row, col) sensel pitch in metres.
    centre, axis : (2,) arrays in metres, (row, col) components
        A point on the foot's long axis and its unit direction, pointing from
        the heel to the toes (:func:`footprint_metrics` passes the principal
        axis of the footprint, oriented).
    lines : bool
        Also return ``"_lines"``: the along-axis positions (metres from
        ``centre``) of the heel tangent, the two thirds' lines, the front
        tangent and the toe line (NaN when no toes were cut), for plotting.

    Returns
    -------
    dict
        ``arch_index`` (AI), ``chippaux_smirak`` (CSI), ``toes_found``
        (bool), ``toe_fraction`` (the toes' share of the footprint's area) and
        ``length_no_toes`` (metres).

    Notes
    -----
    *Foot axis.* Cavanagh & Rodgers draw it from the centre of the heel to
    the tip of the second toe; here it is the given axis (the footprint's
    principal axis), and every line below is perpendicular to it.

    *Toes* (Cavanagh & Rodgers cut them off the print by hand). Automatic
    rule: along the axis, in bins one sensel long from the back of the heel,
    the contact width profile ``w`` (contact area of the bin / its length)
    is computed. The *metatarsal-head row* ``m`` is the widest bin of the
    front half of the footprint (the ball is the widest part of a foot).
    The *toe line* is the back edge of the deepest valley of ``w`` in front
    of ``m``: of the bin ``v > m`` maximising ``min(w[m], max(w[v+1:])) -
    w[v]`` (the narrowing between the ball and the widest toe contact in
    front of it; an empty band is a valley of width 0; the most posterior of
    equally deep bins). Contact from the toe line on is the toes (the
    narrowest band, the toes' base, included). When no valley
    is deeper than :data:`TOE_VALLEY_DEPTH` of ``w[m]`` (the width only
    tapers to the tip) nothing is cut and ``toes_found`` is False.

    *Arch index* (Cavanagh & Rodgers 1987, J Biomech 20:547): the footprint
    without toes, from the line tangent to the back of the heel to the line
    tangent to the front of the forefoot, is divided into equal thirds
    (C heel, B midfoot, A forefoot); ``AI = B / (A + B + C)`` with areas of
    contact.

    *Chippaux-Smirak index* (e.g. Forriol & Pascual 1990, Foot Ankle 11:101):
    the least contact width across the midfoot third over the greatest
    across the forefoot third, each over the one-sensel bins lying wholly in
    that third (0 when the print is interrupted at the arch).

    Both indices are ratios of areas or widths measured along and across the
    axis, so they do not depend on the foot's size, and scaling the image
    along or across an axis-aligned foot (another sensel pitch) leaves them
    unchanged up to sampling.
    """
    mask = np.asarray(mask, dtype=bool)
    if mask.ndim != 2 or not mask.any():
        raise ValueError(f"arch_indices: need a non-empty 2-D footprint, got shape {mask.shape} "
                         f"with {int(mask.sum())} contact sensels")
    n = ARCH_SUBSAMPLE
    pr, pc = float(pitch[0]), float(pitch[1])
    off = (np.arange(n) + 0.5) / n - 0.5
    r, c = np.nonzero(mask)
    rr = np.broadcast_to((r[:, None, None] + off[None, :, None]) * pr, (r.size, n, n))
    cc = np.broadcast_to((c[:, None, None] + off[None, None, :]) * pc, (r.size, n, n))
    pts = np.column_stack([rr.ravel(), cc.ravel()])
    centre = np.asarray(centre, dtype=float)
    a = (pts - centre) @ np.asarray(axis, dtype=float)
    area = pr * pc / n ** 2  # of one sub-sample point
    h = max(pr, pc)  # bin length along the axis: one (the longer) sensel side
    half = 0.5 * h / n  # half a sub-sample's extent along the axis
    rear = a.min() - half
    s = a - rear  # from the tangent to the back of the heel
    nb = int(np.ceil((s.max() + half) / h - 1e-9))
    k = np.minimum((s / h).astype(int), nb - 1)
    w = np.bincount(k, minlength=nb) * area / h
    bin_mid = (np.arange(nb) + 0.5) * h
    front = np.nonzero(bin_mid >= 0.5 * nb * h)[0]
    mth = int(front[np.argmax(w[front])])
    cut = np.inf
    if mth < nb - 2:
        ahead = np.maximum.accumulate(w[::-1])[::-1]  # ahead[i] = max(w[i:])
        v = np.arange(mth + 1, nb - 1)
        depth = np.minimum(w[mth], ahead[v + 1]) - w[v]
        j = int(np.argmax(depth))
        if depth[j] >= TOE_VALLEY_DEPTH * w[mth]:
            cut = v[j] * h  # the valley's back edge: the sulcus band goes with the toes
    keep = s < cut
    sk = s[keep]
    length = sk.max() + half  # to the tangent to the front of the forefoot
    third = np.minimum((3.0 * sk / length).astype(int), 2)
    counts = np.bincount(third, minlength=3)
    wk = np.bincount(k[keep], minlength=nb) * area / h
    lo, hi = np.arange(nb) * h, (np.arange(nb) + 1) * h
    eps = 1e-9 * h
    mid = (lo >= length / 3 - eps) & (hi <= 2 * length / 3 + eps)
    fore = (lo >= 2 * length / 3 - eps) & (hi <= length + eps)
    csi = wk[mid].min() / wk[fore].max() if mid.any() and fore.any() and wk[fore].max() > 0 else np.nan
    out = {
        "arch_index": float(counts[1] / counts.sum()),
        "chippaux_smirak": float(csi),
        "toes_found": bool(np.isfinite(cut)),
        "toe_fraction": float(1.0 - keep.mean()),
        "length_no_toes": float(length),
    }
    if lines:
        out["_lines"] = rear + np.array([0.0, length / 3, 2 * length / 3, length, cut if np.isfinite(cut) else np.nan])
    return out


def footprint_metrics(peak: np.ndarray, pitch: tuple[float, float], heel_hint=None) -> dict:
    """Unit-free metrics of a peak-pressure (max over stance) footprint.

    ``peak`` ``(rows, cols)``; ``heel_hint`` a (row, col) point nearer the heel
    (default: the end with the lower row number is the toes, as in the
    project's convention).

    Returns ``length``, ``width`` (m, extents along/across the principal
    axis), ``area_ratio`` (contact area / (length x width)), the regional
    peaks ``heel_peak``, ``midfoot_peak``, ``forefoot_peak`` relative to the
    overall peak, ``midfoot_heel_ratio``, ``rank_ok`` (heel and forefoot
    peaks both above the midfoot's), ``hu1_peak``/``hu2_peak`` (Hu moments of
    the binary footprint), plus the axis for :func:`stance_metrics`.
    """
    p = np.nan_to_num(np.asarray(peak, dtype=float))
    mask = p > CONTACT_FRACTION * p.max()
    pts, mu, major, minor = _foot_axes(mask, pitch)
    along = (pts - mu) @ major
    if heel_hint is None:
        heel_hint = np.array([pts[:, 0].max(), mu[1]])  # highest row = back of the foot
    hint = np.asarray(heel_hint, dtype=float) - mu
    if hint @ major > 0:  # make "along" increase from the heel to the toes
        major = -major
        along = -along
    across = (pts - mu) @ minor
    a0, a1 = along.min() - 0.5 * pitch[0], along.max() + 0.5 * pitch[0]
    length = a1 - a0
    width = across.max() - across.min() + pitch[1]
    xi = (along - a0) / length
    vals = p[mask]
    regions = {
        "heel": xi < HEEL_END,
        "midfoot": (xi >= HEEL_END) & (xi < MIDFOOT_END),
        "forefoot": xi >= MIDFOOT_END,
    }
    pk = {k: float(vals[m].max()) if m.any() else 0.0 for k, m in regions.items()}
    top = float(vals.max())
    hu = hu_binary(mask)
    arch = arch_indices(mask, pitch, mu, major)
    return {
        "length": float(length),
        "width": float(width),
        "area_ratio": float(mask.sum() * pitch[0] * pitch[1] / (length * width)),
        "heel_peak": pk["heel"] / top,
        "midfoot_peak": pk["midfoot"] / top,
        "forefoot_peak": pk["forefoot"] / top,
        "midfoot_heel_ratio": pk["midfoot"] / pk["heel"] if pk["heel"] > 0 else np.nan,
        "rank_ok": float(pk["heel"] > pk["midfoot"] and pk["forefoot"] > pk["midfoot"]),
        "hu1_peak": float(hu[0]),
        "hu2_peak": float(hu[1]),
        **arch,
        "_axis": (mu, major, minor, a0, length),
    }


def along_profile(peak: np.ndarray, pitch: tuple[float, float], bins: int = 40) -> np.ndarray:
    """Peak-normalised profile along the foot: max pressure per length bin, heel (0) to toe (1)."""
    p = np.nan_to_num(np.asarray(peak, dtype=float))
    fm = footprint_metrics(p, pitch)
    mu, major, _, a0, length = fm["_axis"]
    r, c = np.indices(p.shape)
    pts = np.column_stack([r.ravel() * pitch[0], c.ravel() * pitch[1]])
    xi = ((pts - mu) @ major - a0) / length
    k = np.clip((xi * bins).astype(int), -1, bins)
    v = p.ravel()
    prof = np.zeros(bins)
    for b in range(bins):
        sel = k == b
        prof[b] = v[sel].max() if sel.any() else 0.0
    return prof / max(prof.max(), 1e-12)


def profile_correlation(peak: np.ndarray, pitch, reference: np.ndarray, ref_pitch) -> float:
    """Pearson r of two footprints' along-foot peak profiles (unit- and length-free)."""
    a = along_profile(peak, pitch)
    b = along_profile(reference, ref_pitch)
    return float(np.corrcoef(a, b)[0, 1])


def hu_binary(mask: np.ndarray) -> np.ndarray:
    """Hu moments 1..7 of a binary image (square pixels; scale and rotation invariant)."""
    from skimage.measure import moments_central, moments_hu, moments_normalized
    img = mask.astype(float)
    return moments_hu(moments_normalized(moments_central(img, order=3), order=3))


def stance_metrics(values: np.ndarray, pitch: tuple[float, float], rate: float) -> dict:
    """Unit-free metrics of one stance phase of one foot.

    ``values`` ``(T, rows, cols)`` pressure in any unit (NaN = outside the
    sensor), the stance's loaded frames only. Returns
    :func:`footprint_metrics` of the peak image plus

    * ``stance_s``: duration (frames / rate);
    * ``cop_start``, ``cop_end``: COP along the foot (fraction of length from
      the heel) in the first and last frame;
    * ``cop_mid_time``: share of stance when the COP first passes mid-foot (0.5);
    * force curve ``F(t)`` (sum of pressure): ``peak1_time``, ``valley_time``,
      ``peak2_time`` (% of stance; peaks are the maxima of the first and
      second half, the valley the minimum between them) and
      ``valley_peak_ratio`` (valley / mean of the two peaks);
    * ``hu1``, ``hu2``: Hu moments of the binary contact image at mid-stance.
    """
    v = np.nan_to_num(np.asarray(values, dtype=float))
    T = v.shape[0]
    peak = v.max(axis=0)
    F = v.sum(axis=(1, 2))
    # heel hint: the COP of the first loaded frames (initial contact is at the heel)
    rr, cc = np.indices(peak.shape)
    w0 = v[: max(1, T // 10)].sum(axis=0)
    hint = np.array([(w0 * rr).sum() / w0.sum() * pitch[0], (w0 * cc).sum() / w0.sum() * pitch[1]])
    fm = footprint_metrics(peak, pitch, heel_hint=hint)
    mu, major, minor, a0, length = fm.pop("_axis")
    cr = (v * rr).sum(axis=(1, 2)) / np.where(F > 0, F, 1.0) * pitch[0]
    ccol = (v * cc).sum(axis=(1, 2)) / np.where(F > 0, F, 1.0) * pitch[1]
    xi = ((np.column_stack([cr, ccol]) - mu) @ major - a0) / length
    t = (np.arange(T) + 0.5) / T  # frame centres as a share of stance
    passed = np.nonzero(xi >= 0.5)[0]
    half = T // 2
    i1 = int(np.argmax(F[:half]))
    i2 = half + int(np.argmax(F[half:]))
    iv = i1 + int(np.argmin(F[i1:i2 + 1]))
    mid = v[T // 2]
    hu = hu_binary(mid > CONTACT_FRACTION * peak.max())
    fm.update({
        "stance_s": T / rate,
        "cop_start": float(xi[0]),
        "cop_end": float(xi[-1]),
        "cop_mid_time": float(t[passed[0]]) if passed.size else np.nan,
        "peak1_time": float(100 * t[i1]),
        "valley_time": float(100 * t[iv]),
        "peak2_time": float(100 * t[i2]),
        "valley_peak_ratio": float(F[iv] / (0.5 * (F[i1] + F[i2]))),
        "hu1": float(hu[0]),
        "hu2": float(hu[1]),
    })
    return fm
