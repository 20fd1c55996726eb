"""Where the performer stands on the pad for a session of a real take, and whether a stance is on the pad.

The floor and the facing are :func:`~footsee.synth.pad_model.estimate_placement`'s
(from the first 0.5 s: the quiet stance); the pad is centred on the extent of
all the session's footprints as far as the first stance stays on the pad --
the HDM05 takes travel up to 1.2 m (hops, sneaking steps, kicks that step
forward), more than the pad's 0.81 m depth.
"""

from __future__ import annotations

import numpy as np

from ...errors import ValidationError
from ...motion import Motion
from ...pressure import PAPER_PAD, PadSpec
from ...skeleton import site_positions
from ..pad_model import PadPlacement, estimate_placement
from .leg_ik import SIDES
from .standing import sole_index

__all__ = ["session_placement", "on_pad"]


def on_pad(points_xz: np.ndarray, spec: PadSpec) -> bool:
    """Do all the points (pad-placed world xz) lie on the pad's sensels?"""
    r, c = spec.world_to_cell(points_xz[..., 0], points_xz[..., 1])
    return bool(np.all((r >= -0.5) & (r <= spec.rows - 0.5) & (c >= -0.5) & (c <= spec.cols - 0.5)))


def session_placement(motion: Motion, spec: PadSpec = PAPER_PAD, how: str = "extent",
                      contact_height: float = 0.02, start_seconds: float = 0.5,
                      margin: float = 0.0127) -> PadPlacement:
    """Where the performer stands on the pad for a session.

    ``"start"``: :func:`~footsee.synth.pad_model.estimate_placement` (floor,
    facing of the first 0.5 s, the first stance's feet on the pad centre).
    ``"extent"`` (default): the same floor and facing; the pad is centred on
    the extent of every footprint of the session (sole sites within
    ``contact_height`` of the floor, in the facing-aligned frame) as far as
    the first stance (the first ``start_seconds``) stays on the pad with
    ``margin`` to spare -- a performer who knows the action places themself
    so that its steps stay on the pad as far as they can. The features do not
    depend on where the feet are (COP velocity, areas and Hu moments are
    translation invariant), only on whether they are on the pad.
    """
    base = estimate_placement(motion, spec)
    if how == "start":
        return base
    if how != "extent":
        raise ValidationError(f"session_placement: how must be 'start' or 'extent', got {how!r}")
    sk = motion.skeleton
    idx = [i for s_ in SIDES for i in sole_index(sk)[s_]]
    allp = site_positions(sk, *motion.fk())[:, idx]  # (T, 6, 3)
    c, s_ = np.cos(-base.yaw), np.sin(-base.yaw)

    def facing(p):
        return c * p[..., 0] + s_ * p[..., 2], -s_ * p[..., 0] + c * p[..., 2]

    n0 = max(1, min(motion.n_frames, int(round(start_seconds * motion.rate))))
    x0, z0 = facing(allp[:n0].reshape(-1, 3))
    pts = allp.reshape(-1, 3)
    pts = pts[pts[:, 1] <= base.floor + contact_height]
    if pts.shape[0] == 0:
        return base
    x, z = facing(pts)
    half_x, half_z = 0.5 * spec.width - margin, 0.5 * spec.depth - margin
    mids = []
    for v, v0, half in ((x, x0, half_x), (z, z0, half_z)):
        mid = 0.5 * (v.min() + v.max())
        lo, hi = v0.max() - half, v0.min() + half
        mids.append(float(np.clip(mid, lo, hi)) if lo <= hi else 0.5 * float(v0.min() + v0.max()))
    mid_x, mid_z = mids
    # back to the motion world (inverse of the turn by -yaw)
    ox = c * mid_x - s_ * mid_z
    oz = s_ * mid_x + c * mid_z
    return PadPlacement(base.yaw, (float(ox), float(oz)), base.floor, base.pad_centre)
