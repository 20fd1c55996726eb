"""The sole sites: the three points per foot where a foot meets the floor.

Every skeleton the workbench animates carries, as sites fixed to its feet
(:class:`footsee.skeleton.Skeleton`), a heel, a ball (the metatarsal heads)
and a toe tip per side, named ``heel_l``, ``ball_l``, ``toetip_l`` and
``heel_r``, ``ball_r``, ``toetip_r``. The pad simulator samples the sole
between them (§4.1: the pad under the feet); foot-contact detection and
editing (§6) watch them. This module names them once.

>>> sole_site_names("left")
('heel_l', 'ball_l', 'toetip_l')
"""

from __future__ import annotations

import numpy as np

from .errors import ValidationError

__all__ = ["SOLE_SITES", "SIDES", "SIDE_SUFFIX", "sole_site_names", "sole_site_table"]

#: Site names of the sole, per side: heel, ball (metatarsal heads), toe tip.
SOLE_SITES = ("heel", "ball", "toetip")
#: The sides, in the order of every per-foot axis (left first).
SIDES = ("left", "right")
#: Suffix of a side's site and joint names.
SIDE_SUFFIX = {"left": "_l", "right": "_r"}


def sole_site_names(side: str) -> tuple[str, str, str]:
    """The sole sites' names of one side (heel, ball, toe tip)."""
    if side not in SIDE_SUFFIX:
        raise ValidationError(f"sole_site_names: side must be 'left' or 'right', got {side!r}")
    return tuple(n + SIDE_SUFFIX[side] for n in SOLE_SITES)


def sole_site_table(skeleton, what: str = "skeleton") -> np.ndarray:
    """``(2, 3)`` indices into ``skeleton.sites``: side (left, right) x (heel, ball, toe tip).

    ``what`` names the caller in the error raised when a site is missing.
    """
    try:
        return np.array([[skeleton.site_index(n) for n in sole_site_names(s)] for s in SIDES])
    except KeyError as e:
        raise ValidationError(
            f"{what}: skeleton {skeleton.name!r} lacks a sole site ({e}); it needs "
            "heel_l/r, ball_l/r and toetip_l/r"
        ) from None
