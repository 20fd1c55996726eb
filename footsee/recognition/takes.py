"""A database take as the recognizer sees it: pad-rate features and labelled segments (§5)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ValidationError
from ..labels import Segment

__all__ = ["LabelledFeatures", "interp_rows"]


@dataclass(frozen=True, eq=False)
class LabelledFeatures:
    """One database take in the pad clock: features and labelled segments.

    ``features``: (T, D) pad-rate feature vectors (the paper: D = 10,
    ``[cop_vx, cop_vz, area_left, area_right, hu1..hu6]``; the workbench's
    default adds ``load_share_left, load_total`` and ``cop_offset_x,
    cop_offset_z``: D = 14, :mod:`footsee.features`). ``segments``: the
    take's labelled :class:`~footsee.labels.Segment` s; only ``pad_start`` /
    ``pad_end`` are used (``pad_end`` beyond ``T`` is clipped to ``T``).
    """

    take_id: str
    features: np.ndarray
    segments: tuple[Segment, ...] = ()

    def __post_init__(self) -> None:
        x = np.asarray(self.features, dtype=float)
        if x.ndim != 2 or x.shape[0] == 0 or x.shape[1] == 0:
            raise ValidationError(f"take {self.take_id!r}: features must be (T, D) with T, D > 0, got shape {x.shape}")
        bad = ~np.isfinite(x)
        if bad.any():
            r, c = np.argwhere(bad)[0]
            raise ValidationError(f"take {self.take_id!r}: feature [{r}, {c}] is {x[r, c]} (NaN/inf not allowed)")
        segs = tuple(self.segments)
        for s in segs:
            if not isinstance(s, Segment):
                raise ValidationError(f"take {self.take_id!r}: segments must be Segment, got {type(s).__name__}")
            if s.pad_start >= x.shape[0]:
                raise ValidationError(
                    f"take {self.take_id!r}: segment {s.label} starts at pad frame {s.pad_start}, take has {x.shape[0]}")
        x.setflags(write=False)
        object.__setattr__(self, "features", x)
        object.__setattr__(self, "segments", segs)

    @property
    def n_frames(self) -> int:
        return self.features.shape[0]

    def pad_range(self, seg: Segment) -> tuple[int, int]:
        """``[pad_start, pad_end)`` clipped to the take."""
        return seg.pad_start, min(seg.pad_end, self.n_frames)


def interp_rows(x: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Rows of ``x`` at fractional indices ``q`` (linear, clamped to the take).

    >>> interp_rows(np.array([[0.0], [2.0]]), np.array([0.25, 5.0])).tolist()
    [[0.5], [2.0]]
    """
    q = np.clip(q, 0.0, x.shape[0] - 1.0)
    q0 = np.floor(q).astype(int)
    q1 = np.minimum(q0 + 1, x.shape[0] - 1)
    f = (q - q0)[..., None]
    return x[q0] * (1.0 - f) + x[q1] * f
