"""How a pad recording uses the sensor's 8-bit range: peaks, saturation, the typical level.

A pressure pad is set up for an activity as a real pad set-up does: its full
scale (:attr:`~footsee.pressure.PadSpec.saturation_kpa`) is chosen so that the
activity's peak pressures sit near the top of the range while few sensels
saturate. :class:`RangeTarget` states such a target, :func:`range_use`
measures a recording against it, and :func:`full_scale_for` gives the full
scale that puts given peaks at a given fraction of the range.

The paper's pad (§4.1: 0.5 in sensels, one byte each, 1..255 levels) is
calibrated to :data:`PAPER_RANGE_TARGET`: the footwork actions' peaks (each
action's highest sensel; the median over all the set-up's recordings,
:func:`pooled_range_use`) at 70-90 % of full scale, fewer than 1 % of the
loaded sensels at the top level (``docs/decisions.md``, "Pad range").

>>> import numpy as np
>>> from footsee.pressure import PAPER_PAD, PressureSequence
>>> frames = np.zeros((4, 64, 80), np.uint8)
>>> frames[:, 10, 10] = [20, 200, 255, 40]
>>> frames[:, 11, 10] = 10
>>> use = range_use(PressureSequence.from_array(frames, PAPER_PAD), spans=[(0, 2), (2, 4)])
>>> round(use.peak_fraction, 4), use.saturated_fraction, use.n_peaks  # median(200, 255) / 255
(0.8922, 0.125, 2)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

from .errors import ValidationError
from .pressure import PressureSequence

__all__ = ["RangeTarget", "RangeUse", "PAPER_RANGE_TARGET", "range_use", "pooled_range_use", "span_peaks",
           "full_scale_for"]


@dataclass(frozen=True)
class RangeTarget:
    """A calibration target: peaks at ``peak_low``..``peak_high`` of full scale, at most
    ``max_saturated`` of the loaded sensels at the top level (fractions)."""

    peak_low: float = 0.70
    peak_high: float = 0.90
    max_saturated: float = 0.01

    def __post_init__(self) -> None:
        if not (0 < self.peak_low <= self.peak_high <= 1 and 0 <= self.max_saturated <= 1):
            raise ValidationError(
                f"RangeTarget: need 0 < peak_low <= peak_high <= 1 and 0 <= max_saturated <= 1, got {self}")


#: The paper's pad calibration target (``docs/decisions.md``, "Pad range").
PAPER_RANGE_TARGET = RangeTarget()


@dataclass(frozen=True)
class RangeUse:
    """How one recording uses the range.

    ``peak_fraction``: median over the spans of each span's highest level, over
    the top level (a saturated peak counts as 1); ``saturated_fraction``:
    loaded sensels at the top level over all loaded sensels; ``median_level``:
    the median level of the loaded sensels; ``n_peaks`` spans measured,
    ``n_loaded`` loaded sensel readings.
    """

    peak_fraction: float
    saturated_fraction: float
    median_level: float
    n_peaks: int
    n_loaded: int

    def meets(self, target: RangeTarget = PAPER_RANGE_TARGET) -> bool:
        """True when the peaks lie in the target's band and few enough sensels saturate."""
        return bool(target.peak_low <= self.peak_fraction <= target.peak_high
                    and self.saturated_fraction <= target.max_saturated)


def span_peaks(frames: np.ndarray, spans: Iterable[tuple[int, int]]) -> np.ndarray:
    """The highest value of ``frames`` ``(T, rows, cols)`` within each frame span ``[a, b)``.

    Empty spans (after clipping to ``T``) are skipped.

    >>> span_peaks(np.arange(8.0).reshape(4, 1, 2), [(0, 2), (3, 9), (4, 4)])
    array([3., 7.])
    """
    f = np.asarray(frames)
    per_frame = f.reshape(f.shape[0], -1).max(axis=1) if f.shape[0] else np.zeros(0, f.dtype)
    out = [per_frame[max(a, 0):min(b, f.shape[0])].max() for a, b in spans if min(b, f.shape[0]) > max(a, 0)]
    return np.asarray(out, dtype=float)


def range_use(seq: PressureSequence, spans: Sequence[tuple[int, int]] | None = None) -> RangeUse:
    """Measure how a recording uses its pad's range.

    Parameters
    ----------
    seq
        The pad's frames (levels) and spec.
    spans
        Pad-frame spans ``[a, b)`` whose peaks count (e.g. the footwork
        actions' segments); ``None``: every loaded frame is its own span.
    """
    return pooled_range_use([(seq, spans)])


def pooled_range_use(recordings: Iterable[tuple[PressureSequence, Sequence[tuple[int, int]] | None]]) -> RangeUse:
    """:func:`range_use` of several recordings of one pad set-up, their peaks and loaded sensels pooled.

    A set-up is calibrated once for its performers: the target speaks of all
    their footwork (a lighter performer's peaks sit lower in the range).
    """
    peaks, loaded, top = [], [], None
    for seq, spans in recordings:
        f = seq.frames
        if top is not None and int(seq.spec.levels) != top:
            raise ValidationError(f"pooled_range_use: pad {seq.spec.name!r} has {seq.spec.levels} levels, "
                                  f"the others {top}")
        top = int(seq.spec.levels)
        loaded.append(f[f > 0])
        if spans is None:
            spans = [(i, i + 1) for i in range(f.shape[0]) if f[i].any()]
        peaks.append(span_peaks(f, spans))
    if top is None:
        raise ValidationError("pooled_range_use: no recording given")
    loaded, peaks = np.concatenate(loaded), np.concatenate(peaks)
    if loaded.size == 0:
        raise ValidationError("range_use: the recording has no loaded sensel")
    if peaks.size == 0:
        raise ValidationError("range_use: no span holds a frame of the recording")
    return RangeUse(
        peak_fraction=float(np.median(peaks) / top),
        saturated_fraction=float(np.mean(loaded >= top)),
        median_level=float(np.median(loaded)),
        n_peaks=int(peaks.size),
        n_loaded=int(loaded.size),
    )


def full_scale_for(peaks_kpa, fraction: float = 0.8) -> float:
    """The full scale (kPa) that puts the median of ``peaks_kpa`` at ``fraction`` of the range.

    >>> full_scale_for([300.0, 320.0, 340.0])
    400.0
    """
    p = np.asarray(peaks_kpa, dtype=float)
    if p.size == 0 or not np.all(np.isfinite(p)) or np.any(p <= 0):
        raise ValidationError("full_scale_for: peaks must be a non-empty set of positive, finite pressures (kPa)")
    if not (0 < fraction <= 1):
        raise ValidationError(f"full_scale_for: fraction must be in (0, 1], got {fraction!r}")
    return float(np.median(p) / fraction)
