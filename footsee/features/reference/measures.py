"""Reference per-frame measures (§4.2), vectorized over frames: COP, areas, per-foot force and
COP, ankle estimates, Hu moments, COP velocity, and beyond the paper the load and COP-offset
recurrences. The numpy implementation the compiled kernel reproduces bit for bit.
"""

from __future__ import annotations

import numpy as np

from ...pressure import PadSpec
from ..moments import hu_from_raw, moments_pq, scale_hu, weighted_mean_level
from ..params import LEFT, RIGHT, FeatureParams, round_half_up

__all__ = ["measure", "velocity", "load_columns", "offset_columns"]


def measure(levels: np.ndarray, labels: np.ndarray, specks: np.ndarray, spec: PadSpec, params: FeatureParams) -> dict:
    """Everything but the COP velocity, for frames ``(T, R, C)``, their labels and specks."""
    T, R, C = levels.shape
    H, _ = params.box_cells(spec)
    lv = levels.astype(np.float64)
    rr = np.arange(R, dtype=np.float64)
    cc = np.arange(C, dtype=np.float64)
    feet = labels > 0
    w = np.where(feet, lv, 0.0)
    # overall COP (level-weighted centroid of both feet)
    m00 = w.sum(axis=(1, 2))
    cop_valid = m00 > 0
    ms = np.where(cop_valid, m00, 1.0)
    cop_r = np.where(cop_valid, (w.sum(axis=2) @ rr) / ms, np.nan)
    cop_c = np.where(cop_valid, (w.sum(axis=1) @ cc) / ms, np.nan)
    x, z = spec.cell_to_world(cop_r, cop_c)
    cop = np.stack([x, z], axis=-1)
    # per foot
    present = np.zeros((T, 2), dtype=bool)
    areas = np.zeros((T, 2))
    force = np.zeros((T, 2))
    newton_per_level = spec.kpa_per_level * 1000.0 * spec.sensel_area
    foot_cop = np.full((T, 2, 2), np.nan)
    ankle_cell = np.full((T, 2, 2), np.nan)
    ankle_valid = np.zeros((T, 2), dtype=bool)
    n_ank = int(params.ankle_rows)
    for k, lab in enumerate((LEFT, RIGHT)):
        mk = labels == lab
        cnt = mk.sum(axis=(1, 2))
        pk = cnt > 0
        present[:, k] = pk
        areas[:, k] = cnt * spec.sensel_area
        # spec.to_kpa summed over the foot, from exact integer sums: (sum of levels - count / 2) kPa/level
        lsum = np.where(mk, levels, 0).sum(axis=(1, 2), dtype=np.int64)
        force[:, k] = (lsum - 0.5 * cnt) * newton_per_level
        wk = np.where(mk, lv, 0.0)
        s = wk.sum(axis=(1, 2))
        ss = np.where(pk, s, 1.0)
        fr = np.where(pk, (wk.sum(axis=2) @ rr) / ss, np.nan)
        fc = np.where(pk, (wk.sum(axis=1) @ cc) / ss, np.nan)
        fx, fz = spec.cell_to_world(fr, fc)
        foot_cop[:, k, 0], foot_cop[:, k, 1] = fx, fz
        # ankle: rear-most rows (largest row indices) of a foot's body in full contact
        body = mk & ~specks  # no noise specks in the box behind the heel
        pb = body.any(axis=(1, 2))
        rows_on = body.any(axis=2)  # (T, R)
        first = np.argmax(rows_on, axis=1)
        last = R - 1 - np.argmax(rows_on[:, ::-1], axis=1)
        full = pb & ((last - first + 1) >= params.full_contact_fraction * H)
        ri = np.arange(R)
        rear_rows = (ri[None, :] > (last - n_ank)[:, None]) & (ri[None, :] <= last[:, None])
        rear = body & rear_rows[:, :, None]
        rn = rear.sum(axis=(1, 2)).astype(np.float64)
        rns = np.where(full, rn, 1.0)
        ar = round_half_up((rear.sum(axis=2) @ rr) / rns)
        ac = round_half_up((rear.sum(axis=1) @ cc) / rns)
        ankle_valid[:, k] = full
        ankle_cell[:, k, 0] = np.where(full, ar, np.nan)
        ankle_cell[:, k, 1] = np.where(full, ac, np.nan)
    ax, az = spec.cell_to_world(ankle_cell[..., 0], ankle_cell[..., 1])
    ankle = np.stack([ax, az], axis=-1)
    # Hu moments of both feet
    if params.hu_source == "contact":
        hu_raw = hu_from_raw(moments_pq(feet))
    else:
        M = moments_pq(w)
        if params.hu_source == "pressure":
            hu_raw = hu_from_raw(M)
        else:
            hu_raw = hu_from_raw(M, mean_level=weighted_mean_level(w, M[:, 0, 0]))
    hu = scale_hu(hu_raw[:, :6], params.hu_scaling, params.log_eps)
    return dict(cop=cop, cop_valid=cop_valid, present=present, areas=areas, foot_force=force, foot_cop=foot_cop,
                ankle=ankle, ankle_cell=ankle_cell, ankle_valid=ankle_valid, hu_raw=hu_raw, hu=hu)


def velocity(cop: np.ndarray, valid: np.ndarray, prev_cop, rate: float) -> np.ndarray:
    """Finite-difference COP velocity (m/s); 0 where a frame or its predecessor has no contact."""
    T = cop.shape[0]
    prev = np.full((T, 2), np.nan)
    pvalid = np.zeros(T, dtype=bool)
    if T > 1:
        prev[1:] = cop[:-1]
        pvalid[1:] = valid[:-1]
    if T and prev_cop is not None:
        prev[0] = prev_cop
        pvalid[0] = True
    ok = valid & pvalid
    return np.where(ok[:, None], (cop - np.where(ok[:, None], prev, 0.0)) * float(rate), 0.0)


def load_columns(force: np.ndarray, ref_total: float, ref_n: int, n_cal: int):
    """``[load_share_left, load_total]`` for frames ``(T, 2)`` of per-foot force, and the new reference sums.

    The reference is the running mean total force of the first ``n_cal``
    loaded frames (the current frame included, so the first loaded frame has
    ``load_total`` 1); sums run sequentially from the state's, so batch and
    streaming agree bitwise.
    """
    tot = force[:, 0] + force[:, 1]
    loaded = tot > 0
    share = np.where(loaded, force[:, 0] / np.where(loaded, tot, 1.0), 0.5)
    count = ref_n + np.cumsum(loaded)
    use = loaded & (count <= n_cal)
    cum = np.cumsum(np.concatenate([[float(ref_total)], np.where(use, tot, 0.0)]))[1:]
    n_used = np.minimum(count, n_cal)
    ref = np.where(n_used > 0, cum / np.maximum(n_used, 1), 0.0)
    load = np.where(ref > 0, tot / np.where(ref > 0, ref, 1.0), 0.0)
    new_total = float(cum[-1]) if len(tot) else float(ref_total)
    new_n = int(n_used[-1]) if len(tot) else int(ref_n)
    return np.stack([share, load], axis=1), new_total, new_n


def offset_columns(cop: np.ndarray, valid: np.ndarray, ref, held, alpha: float):
    """``[cop_offset_x, cop_offset_z]`` for frames of COP ``(T, 2)``, and the new reference and held COP.

    A loaded frame's offset is its COP minus the reference before it (the
    first loaded frame is its own reference), then the reference moves towards
    the COP by the fraction ``alpha`` (an exponential mean over loaded frames).
    A frame without contact gives the last loaded COP minus the reference as
    that frame left it (it moves on loaded frames only; 0 before any
    contact). One scalar recurrence serves both paths, so batch and
    streaming agree bitwise.
    """
    T = cop.shape[0]
    out = np.zeros((T, 2))
    rx, rz = (None, None) if ref is None else ref
    hx, hz = (None, None) if held is None else held
    for t in range(T):
        if valid[t]:
            hx, hz = float(cop[t, 0]), float(cop[t, 1])
            if rx is None:
                rx, rz = hx, hz
            out[t] = hx - rx, hz - rz
            rx, rz = rx + alpha * (hx - rx), rz + alpha * (hz - rz)
        elif hx is not None:
            out[t] = hx - rx, hz - rz
    return out, (None if rx is None else (rx, rz)), (None if hx is None else (hx, hz))
