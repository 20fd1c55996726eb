"""Reference foot segmentation and left/right labelling (§4.2): the numpy implementation the
compiled kernel (:mod:`footsee.features.compiled`) reproduces bit for bit.

One frame at a time: connected components by :func:`scipy.ndimage.label`, the box
rule (steps 2-5 of ``docs/features.md``), the nearer-foot split (step 6) and the
left/right rules. Kept unchanged as the reference of the tests and benchmarks and as
the fallback where numba is missing.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from ...errors import ValidationError
from ...pressure import PadSpec
from ..params import LEFT, MAX_SEEDS, MAX_SPLIT_ITERATIONS, RIGHT, FeatureParams

__all__ = ["segment"]


_STRUCTURES = {k: ndimage.generate_binary_structure(2, k) for k in (1, 2)}


def _structure(connectivity: int) -> np.ndarray:
    return _STRUCTURES[connectivity]


def _grow_foot(levels: np.ndarray, avail: np.ndarray, lab: np.ndarray, n: int, box: tuple[int, int]):
    """One foot region seeded at the peak of ``levels`` over ``avail`` (steps 2-4 of the module rule).

    ``lab``/``n`` are the connected components of ``avail``. Returns the region
    and whether it consists of whole components (then ``lab`` minus the region
    still labels ``avail`` minus the region).
    """
    R, C = levels.shape
    H, W = box
    w = np.where(avail, levels, 0)
    pr, pc = divmod(int(np.argmax(w)), C)
    comp = lab[pr, pc]
    # every box holding the seed lies inside this window
    wr0, wr1 = max(pr - H + 1, 0), min(pr + H, R)
    wc0, wc1 = max(pc - W + 1, 0), min(pc + W, C)
    S = np.zeros((wr1 - wr0 + 1, wc1 - wc0 + 1), dtype=np.int64)
    S[1:, 1:] = w[wr0:wr1, wc0:wc1].astype(np.int64).cumsum(0).cumsum(1)
    r0 = np.arange(pr - H + 1, pr + 1)
    c0 = np.arange(pc - W + 1, pc + 1)
    ra, rb = np.maximum(r0, wr0) - wr0, np.minimum(r0 + H, wr1) - wr0
    ca, cb = np.maximum(c0, wc0) - wc0, np.minimum(c0 + W, wc1) - wc0
    mass = S[rb][:, cb] - S[ra][:, cb] - S[rb][:, ca] + S[ra][:, ca]
    # box centre vs seed in doubled units (integers); left-right at most a quarter box width
    dr2 = (2 * r0 + H - 1 - 2 * pr) ** 2
    dc = 2 * c0 + W - 1 - 2 * pc
    mass = np.where((2 * np.abs(dc) <= W)[None, :], mass, -1)
    # ties: the box whose centre is nearest the seed, then the first (front-most, left-most)
    d2 = dr2[:, None] + (dc ** 2)[None, :]
    d2 = np.where(mass == mass.max(), d2, 4 * (H * H + W * W) + 1)
    i, j = divmod(int(np.argmin(d2)), W)
    br0, br1, bc0, bc1 = ra[i] + wr0, rb[i] + wr0, ca[j] + wc0, cb[j] + wc0
    sub = lab[br0:br1, bc0:bc1]
    counts_in = np.bincount(sub.ravel(), minlength=n + 1)
    counts_all = np.bincount(lab.ravel(), minlength=n + 1)
    member = 2 * counts_in >= counts_all
    member[0] = False
    member[comp] = True
    region = np.zeros((R, C), dtype=bool)
    region[br0:br1, bc0:bc1] = member[sub]
    whole = bool(np.all(counts_in[member] == counts_all[member]))
    return region, whole


def _centroid(mask: np.ndarray) -> tuple[float, float]:
    r, c = np.nonzero(mask)
    return float(r.mean()), float(c.mean())


def _peak(levels: np.ndarray, mask: np.ndarray) -> tuple[int, int]:
    """The highest sensel of ``mask`` (ties: first in row-major order): the seed that grew it."""
    return divmod(int(np.argmax(np.where(mask, levels.astype(np.int32), -1))), levels.shape[1])


def _split_nearest(a: np.ndarray, b: np.ndarray, levels: np.ndarray, components: tuple[np.ndarray, int],
                   box: tuple[int, int], min_sensels: int) -> tuple[np.ndarray, np.ndarray]:
    """Re-split feet ``a`` and ``b`` by the nearer foot under the foot-shaped metric (step 6).

    Two-means over the loaded sensels of the components that ``a`` or ``b``
    touch (also those neither box took), with the distance
    ``((r - r_f) / H)**2 + ((c - c_f) / W)**2`` to each foot's geometric
    centroid ``(r_f, c_f)``. A component holding sensels of both feet is split
    sensel by sensel when it is too big for one foot box or its minority
    foot has a body elsewhere; a seed's component otherwise stays whole with
    its foot; any other component goes whole to the foot most of its sensels
    are nearer.
    """
    H, W = box
    lab, n = components  # of the loaded sensels
    touched = np.zeros(n + 1, dtype=bool)
    touched[lab[a | b]] = True
    touched[0] = False
    sa, sb = lab[_peak(levels, a)], lab[_peak(levels, b)]
    if sa != sb and np.count_nonzero(touched) == 2:
        # the usual case, feet apart: one component each, which the loop below would keep whole
        whole_a, whole_b = lab == sa, lab == sb
        if not np.any(whole_a & b) and not np.any(whole_b & a):
            return whole_a, whole_b
    r, c = np.nonzero(touched[lab])
    comp = lab[r, c]
    rf, cf = r.astype(np.float64), c.astype(np.float64)
    size = np.bincount(comp, minlength=n + 1)
    in_a, in_b = a[r, c], b[r, c]
    # A component a foot box could hold -- principal variances within those of
    # a uniform H x W box -- is one foot (e.g. a foot wider than the box, whose
    # edge the box cut off): it is not split.
    cs = np.maximum(size, 1)
    mr, mc = np.bincount(comp, rf, n + 1) / cs, np.bincount(comp, cf, n + 1) / cs
    vr = np.bincount(comp, rf * rf, n + 1) / cs - mr * mr
    vc = np.bincount(comp, cf * cf, n + 1) / cs - mc * mc
    vrc = np.bincount(comp, rf * cf, n + 1) / cs - mr * mc
    mean, dev = 0.5 * (vr + vc), np.sqrt(0.25 * (vr - vc) ** 2 + vrc * vrc)
    fits = (mean + dev <= H * H / 12.0) & (mean - dev <= W * W / 12.0)
    # A component holding sensels of both feet is split when it is too big for
    # one foot, or when the foot with fewer sensels in it has a body of its own
    # elsewhere (its toes or heel reach into the other foot's component); not
    # when that minority is all there is of a foot (the edge of a foot wider
    # than its box, which the second box took).
    na, nb = np.bincount(comp, in_a, n + 1), np.bincount(comp, in_b, n + 1)
    minority_elsewhere = np.where(na <= nb, np.count_nonzero(in_a) - na, np.count_nonzero(in_b) - nb)
    split = (na > 0) & (nb > 0) & (~fits | (minority_elsewhere >= min_sensels))
    owner = np.zeros(n + 1, dtype=np.int8)  # 0: goes whole to the nearer foot; 1 / 2: stays with A / B
    if sa != sb:
        owner[sa], owner[sb] = (0 if split[sa] else 1), (0 if split[sb] else 2)
    for _ in range(MAX_SPLIT_ITERATIONS):
        ra, ca = rf[in_a].mean(), cf[in_a].mean()
        rb, cb = rf[in_b].mean(), cf[in_b].mean()
        near_a = ((rf - ra) / H) ** 2 + ((cf - ca) / W) ** 2 <= ((rf - rb) / H) ** 2 + ((cf - cb) / W) ** 2
        whole_a = np.where(owner == 0, 2 * np.bincount(comp, near_a, n + 1) >= size, owner == 1)
        new = np.where(split[comp], near_a, whole_a[comp])
        k = int(np.count_nonzero(new))
        if k < min_sensels or new.size - k < min_sensels:
            break
        done = np.array_equal(new, in_a) and np.array_equal(~new, in_b)
        in_a, in_b = new, ~new
        if done:
            break
    fa, fb = np.zeros_like(a), np.zeros_like(b)
    fa[r[in_a], c[in_a]] = True
    fb[r[in_b], c[in_b]] = True
    return fa, fb


def _overlap(mask: np.ndarray, prev: np.ndarray | None, side: int) -> int:
    return 0 if prev is None else int(np.count_nonzero(mask & (prev == side)))


def segment(frame, spec: PadSpec, params: FeatureParams, last_pair, prev_labels):
    """The labels of one frame (:func:`footsee.features.segment_frame`), also returning the frame's *specks*: loaded sensels in components of
    fewer than ``min_foot_sensels`` sensels (left out of a foot's body for the ankle)."""
    levels = np.asarray(frame)
    if levels.shape != spec.shape:
        raise ValidationError(f"segment_frame: frame must have shape {spec.shape}, got {levels.shape}")
    prev = None
    if prev_labels is not None and params.left_right == "continuity":
        prev = np.asarray(prev_labels)
        if prev.shape != spec.shape:
            raise ValidationError(f"segment_frame: prev_labels must have shape {spec.shape}, got {prev.shape}")
    box = params.box_cells(spec)
    structure = _structure(params.connectivity)
    min_sensels = int(params.min_foot_sensels)
    loaded = levels >= params.contact_level
    specks = np.zeros(spec.shape, dtype=bool)
    avail = loaded
    feet: list[np.ndarray] = []
    lab = components = None
    for _ in range(MAX_SEEDS):
        if len(feet) == 2 or not avail.any():
            break
        if lab is None:
            lab, n = ndimage.label(avail, structure=structure)
            if components is None:  # the loaded sensels' components
                components = (lab, n)
                specks = (np.bincount(lab.ravel(), minlength=n + 1) < min_sensels)[lab] & loaded
        region, whole = _grow_foot(levels, avail, lab, n, box)
        if int(region.sum()) >= params.min_foot_sensels:
            feet.append(region)
        # removing whole components keeps the labels valid; a cut component must be relabelled
        lab = np.where(region, 0, lab) if whole else None
        avail = avail & ~region
    if len(feet) == 2 and params.segmentation == "nearest":
        feet = list(_split_nearest(feet[0], feet[1], levels, components, box, min_sensels))
    labels = np.zeros(spec.shape, dtype=np.int8)
    if len(feet) == 2:
        ca, cb = _centroid(feet[0]), _centroid(feet[1])
        if cb[1] < ca[1]:  # facing order: the smaller mean column is left
            feet = feet[::-1]
            ca, cb = cb, ca
        if prev is not None:
            # Feet that stay down keep their labels (a cross-over step lands
            # the swing foot beyond the stance foot) ...
            keep = _overlap(feet[0], prev, LEFT) + _overlap(feet[1], prev, RIGHT)
            cross = _overlap(feet[0], prev, RIGHT) + _overlap(feet[1], prev, LEFT)
            # ... unless both continue and stand too far apart to be crossed: the way back.
            apart = (cb[1] - ca[1]) * spec.pitch > params.max_cross_width
            continuing = bool(np.any(feet[0] & (prev > 0)) and np.any(feet[1] & (prev > 0)))
            if cross > keep and not (apart and continuing):
                feet = feet[::-1]
                ca, cb = cb, ca
        labels[feet[0]] = LEFT
        labels[feet[1]] = RIGHT
        last_pair = (ca, cb)
    elif len(feet) == 1:
        ol, orr = _overlap(feet[0], prev, LEFT), _overlap(feet[0], prev, RIGHT)
        if ol != orr:
            side = LEFT if ol > orr else RIGHT
        else:
            cr, cc = _centroid(feet[0])
            if last_pair is None:
                side = LEFT if cc < (spec.cols - 1) / 2.0 else RIGHT
            else:
                (lr, lc), (rr, rc) = last_pair[0], last_pair[1]
                dl = (cr - lr) ** 2 + (cc - lc) ** 2
                dr = (cr - rr) ** 2 + (cc - rc) ** 2
                side = LEFT if dl <= dr else RIGHT
        labels[feet[0]] = side
    return labels, last_pair, specks
