"""The settings of a real-take composition, and what a composition is."""

from __future__ import annotations

from dataclasses import dataclass

from ...errors import ValidationError
from ...labels import Segment
from ...motion import Motion
from ..pad_model import PadPlacement
from .takes import RealTake

__all__ = ["CompositionParams", "RealComposition"]


@dataclass(frozen=True)
class CompositionParams:
    """Settings of :func:`~footsee.synth.real_sessions.compose.compose_real`.

    ``quiet_before`` / ``quiet_after``: ranges (s) the quiet durations are drawn
    from (uniform); ``blend``: blend length (s); ``sway_ap`` / ``sway_ml``: COM
    sway RMS (m); ``sway_frequency``: its corner frequency (Hz); ``sway_taper``
    (s); ``activity_speed`` (m/s) and ``activity_margin`` (s) of
    :func:`~footsee.synth.real_sessions.activity.active_range`; ``standing_fraction``: a take ends standing when its
    last pelvis height is at least this fraction of the first; ``placement``:
    ``"extent"`` or ``"start"`` (:func:`~footsee.synth.real_sessions.placement.session_placement`).
    """

    quiet_before: tuple[float, float] = (2.0, 3.0)
    quiet_after: tuple[float, float] = (2.0, 3.0)
    blend: float = 0.4
    sway_ap: float = 0.005
    sway_ml: float = 0.003
    sway_frequency: float = 0.4
    sway_taper: float = 0.8
    activity_speed: float = 0.15
    activity_margin: float = 0.1
    standing_fraction: float = 0.5
    placement: str = "extent"

    def __post_init__(self) -> None:
        for nm in ("quiet_before", "quiet_after"):
            lo, hi = getattr(self, nm)
            if not (0.0 <= lo <= hi):
                raise ValidationError(f"CompositionParams: {nm} must be a range 0 <= lo <= hi, got {(lo, hi)}")
        if self.quiet_before[0] < 1.0:
            raise ValidationError("CompositionParams: quiet_before must be at least 1 s (the quiet model and "
                                  "the onset window's look-back need quiet standing before the action)")
        if not (self.blend > 0):
            raise ValidationError(f"CompositionParams: blend must be > 0 s, got {self.blend}")
        if self.placement not in ("extent", "start"):
            raise ValidationError(f"CompositionParams: placement must be 'extent' or 'start', got {self.placement!r}")
        if self.sway_ap < 0 or self.sway_ml < 0 or not (self.sway_frequency > 0):
            raise ValidationError("CompositionParams: sway RMS must be >= 0 and its frequency > 0")


@dataclass(frozen=True, eq=False)
class RealComposition:
    """A composed session: the motion, its segments (tiling it) and where the take sits in it."""

    motion: Motion
    segments: tuple[Segment, ...]
    take_start: int
    take_end: int
    quiet_durations: tuple[float, float]
    label: str
    take: RealTake
    placement: PadPlacement | None = None
    trailing_quiet: bool = True
