"""Which feet touch the floor and how the body's weight is shared between them; a motion's whole-body COM.

Used by the behaviours' solve (:func:`contacts_and_load`, from the solved sole
sites), and by the tests and the pad simulator on any motion
(:func:`foot_contacts`, :func:`center_of_mass`).
"""

from __future__ import annotations

import numpy as np

from ...motion import Motion
from ...skeleton import Skeleton
from ..anthropometry import center_of_mass as com_from_positions
from .datatypes import CONTACT_THRESHOLD, SOLE_SITES
from .geometry import SIDES

__all__ = ["center_of_mass", "foot_contacts", "contacts_and_load"]


def center_of_mass(motion: Motion) -> np.ndarray:
    """Whole-body COM ``(T, 3)`` of a motion: Winter's segment table (:mod:`footsee.synth.anthropometry`)."""
    return com_from_positions(motion.positions(), motion.skeleton)


def foot_contacts(motion: Motion, threshold: float = CONTACT_THRESHOLD) -> np.ndarray:
    """``(T, 2)`` bool: does any sole site of the left / right foot lie below ``threshold`` (m)?"""
    sites = motion.site_positions()
    sk = motion.skeleton
    out = np.zeros((motion.n_frames, 2), dtype=bool)
    for k, side in enumerate(SIDES):
        idx = [sk.site_index(n) for n in SOLE_SITES[side]]
        out[:, k] = np.min(sites[:, idx, 1], axis=1) < threshold
    return out


def contacts_and_load(sk: Skeleton, pos: np.ndarray, soles: np.ndarray, cop: np.ndarray | None = None):
    """Contacts and the load share from joint positions and sole sites ``(T, 2, 3, 3)``.

    The share is the lever rule of ``cop`` ``(T, 2)`` (xz) between the feet's contact points, or
    of the COM when ``cop`` is None (the static share).
    """
    com = com_from_positions(pos, sk)[:, [0, 2]] if cop is None else np.asarray(cop, dtype=float)
    T = pos.shape[0]
    contacts = np.zeros((T, 2), dtype=bool)
    points = np.zeros((T, 2, 2))
    capacity = np.zeros((T, 2))
    for k in (0, 1):
        xz = soles[:, k][:, :, [0, 2]]
        y = soles[:, k, :, 1]
        touching = y < CONTACT_THRESHOLD
        contacts[:, k] = touching.any(axis=1)
        # Contact point: the touching sites' mean, the sole's middle when flat.
        w = touching.astype(float) + 1e-9
        points[:, k] = np.einsum("ts,tsc->tc", w, xz) / w.sum(axis=1, keepdims=True)
        flat = touching.all(axis=1)
        points[flat, k] = 0.5 * (xz[flat, 0] + xz[flat, 2])
        # A foot about to leave the floor bears less and less: a smooth capacity of its lowest site's height.
        s = np.clip(1.0 - y.min(axis=1) / CONTACT_THRESHOLD, 0.0, 1.0)
        capacity[:, k] = s * s * (3.0 - 2.0 * s)
    d = points[:, 0] - points[:, 1]
    lam = np.sum((com - points[:, 1]) * d, axis=1) / np.maximum(np.sum(d * d, axis=1), 1e-12)
    lam = np.clip(lam, 0.0, 1.0)
    wl, wr = capacity[:, 0] * lam, capacity[:, 1] * (1.0 - lam)
    tot = wl + wr
    lam = np.where(tot > 1e-12, wl / np.maximum(tot, 1e-12), 0.5)
    return contacts, np.column_stack([lam, 1.0 - lam])

