"""The avatar's ankles on the pad: world positions projected to sensels, to set beside the pressure
ankle estimates (§4.2, "Ankle from pressure"; the estimates themselves are part of the kernel's measures).
"""

from __future__ import annotations

import numpy as np

from ..errors import ValidationError
from ..pressure import PadSpec
from .params import round_half_up

__all__ = ["avatar_ankle_on_pad"]


def avatar_ankle_on_pad(ankle_world_xz, spec: PadSpec | None = None, rounded: bool = False):
    """Project avatar ankle positions onto the pad: world ``(x, z)`` -> ``(row, col)``.

    Parameters
    ----------
    ankle_world_xz
        ``(..., 2)`` world ``(x, z)`` or ``(..., 3)`` world ``(x, y, z)`` (y dropped).
    spec
        The pad (default: the paper's pad).
    rounded
        Round half up to sensel indices, as the pressure ankle estimate is.

    Returns
    -------
    (row, col)
        Arrays of the leading shape; continuous cell coordinates unless ``rounded``.
    """
    spec = spec or PadSpec()
    p = np.asarray(ankle_world_xz, dtype=float)
    if p.shape[-1] == 3:
        x, z = p[..., 0], p[..., 2]
    elif p.shape[-1] == 2:
        x, z = p[..., 0], p[..., 1]
    else:
        raise ValidationError(f"avatar_ankle_on_pad: last axis must be (x, z) or (x, y, z), got shape {p.shape}")
    row, col = spec.world_to_cell(x, z)
    if rounded:
        row, col = round_half_up(row), round_half_up(col)
    return row, col
