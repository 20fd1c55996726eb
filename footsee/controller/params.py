"""Settings of the online loop: :class:`ControllerParams` and the :class:`AssociationRule`."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..editing.blend import ease_function
from ..errors import ValidationError
from ..faults import FaultParams
from ..features import FeatureParams
from ..labels import parse_class
from ..motion import Motion
from ..normalization import NormalizationParams
from ..recognition import RecognitionParams

__all__ = ["AssociationRule", "ControllerParams"]


@dataclass(frozen=True, eq=False)
class AssociationRule:
    """Play ``motion`` instead of the database's when a decision carries ``label``.

    The paper's example: a recognized *marching in place* drives a *walking*
    avatar. ``loop``: play it again (with a smooth transition) until the
    recognizer ends the action; otherwise the avatar goes idle when the motion
    ends. ``follow_warp``: apply the recognizer's timewarp rate to it.
    """

    label: str
    motion: Motion
    loop: bool = True
    follow_warp: bool = True

    def __post_init__(self) -> None:
        parse_class(self.label)
        if not isinstance(self.motion, Motion):
            raise ValidationError(f"AssociationRule {self.label}: motion must be a Motion, "
                                  f"got {type(self.motion).__name__}")


@dataclass(frozen=True, eq=False)
class ControllerParams:
    """Settings of the online loop (defaults follow the paper where it gives a value).

    Parameters
    ----------
    recognition
        Runtime recognition settings (default: the model's own). The
        look-ahead ``k`` (``look_ahead``) sets the latency.
    features
        Feature settings; must be those the model was built with (default:
        the model's when it carries them, e.g. a
        :class:`footsee.pipeline.FootSeeModel`, else :class:`FeatureParams`).
    normalization
        Per-user feature normalization between the feature stage and the
        recognizer (:mod:`footsee.normalization`); default: the model's when
        it carries one, else none (the paper's raw features).
    transition_time
        Seconds of a displacement-mapped transition (0.25 s = 15 frames at
        60 Hz); 0 makes hard cuts.
    ease
        ``"smoothstep"`` or ``"cosine"``: decay profile of the displacement.
    contacts
        Keep foot contact through transitions (§6.2).
    contact_reset_time
        Seconds over which the contact Delta returns to zero once the contact
        that carried it breaks.
    contact_height, contact_speed
        :func:`footsee.editing.contact.detect_contacts` thresholds for the
        database motions' contacts (metres, m/s).
    ik
        Correct step landings and re-centre while idle from the pressure
        ankles (§6.1). Off for the with/without measurement.
    ik_threshold
        Drift (metres) above which a correction is made: 2 sensels = 25 mm.
    ik_types
        Action types whose landings are corrected.
    ik_max
        Largest landing correction (metres); a larger one is scaled down
        (a pressure ankle far off is more likely an estimation error).
    recentre
        Re-centre the avatar on the user's feet while idle (with ``ik``).
    recentre_time
        Time constant (s) of the idle re-centring.
    pad_offset
        ``(dx, dz)``: avatar world = pad world + offset, for both feet. None
        calibrates a per-foot offset at the first pad frame where both feet
        are in full contact (the pressure "ankle" is the heel region).
    idle_take, idle_segment
        The quiet segment looped while idle (take name, index into that take's
        segments); default the longest quiet segment of the database.
    realign_jump
        A realignment (warp / research) of more motion frames than this is a
        transition; a smaller one is absorbed over ``realign_frames`` frames.
    post_roll
        Seconds of the database take played past an action's segment while the
        recognizer has not yet ended it.
    rules
        Association rules (:class:`AssociationRule`), at most one per label.
    bad_frame
        ``"repeat"``: a fault frame is replaced by the last good one;
        ``"quiet"``: the recognizer gets the quiet-standing mean instead (as
        if the user stood still), the feature state is not advanced.
    faults
        The sensor-fault rules (:class:`footsee.faults.FaultParams`): dead
        pads, saturated floods and stuck sensels are faults. None checks the
        frames' structure only (missing, shape, dtype, non-finite, range), as
        the first controller did.
    max_root_speed
        The avatar's root never moves faster than this (m/s) from one 60 Hz
        frame to the next, whatever the input: the last stage of the output
        clamps each frame's step and catches up at this speed. None: no limit.
    max_hole
        A timestamp hole longer than this (s) is a clock fault (logged; the
        frame is taken as the next one), not missing frames: a clock jump must
        not make the controller emit hours of frames.
    """

    recognition: RecognitionParams | None = None
    features: FeatureParams | None = None
    normalization: NormalizationParams | None = None
    transition_time: float = 0.25
    ease: str = "smoothstep"
    contacts: bool = True
    contact_reset_time: float = 0.5
    contact_height: float = 0.025
    contact_speed: float = 0.3
    ik: bool = True
    ik_threshold: float = 0.025
    ik_types: tuple[str, ...] = ("step",)
    ik_max: float = 0.3
    recentre: bool = True
    recentre_time: float = 0.5
    pad_offset: tuple[float, float] | None = None
    idle_take: str | None = None
    idle_segment: int | None = None
    realign_jump: float = 15.0
    realign_frames: int = 10
    post_roll: float = 2.0
    rules: tuple[AssociationRule, ...] = ()
    bad_frame: str = "repeat"
    faults: FaultParams | None = FaultParams()
    max_root_speed: float | None = 3.0
    max_hole: float = 60.0

    def __post_init__(self) -> None:
        def need(cond: bool, msg: str) -> None:
            if not cond:
                raise ValidationError(f"ControllerParams: {msg}")

        need(self.transition_time >= 0, f"transition_time must be >= 0, got {self.transition_time}")
        ease_function(self.ease)
        need(self.contact_reset_time >= 0, "contact_reset_time must be >= 0")
        need(self.ik_threshold >= 0, "ik_threshold must be >= 0")
        need(self.ik_max > 0, "ik_max must be > 0")
        need(self.recentre_time > 0, "recentre_time must be > 0")
        need(self.realign_jump >= 0 and self.realign_frames >= 1, "realign_jump >= 0 and realign_frames >= 1")
        need(self.post_roll >= 0, "post_roll must be >= 0")
        need(self.bad_frame in ("repeat", "quiet"), f"bad_frame must be 'repeat' or 'quiet', got {self.bad_frame!r}")
        need(self.faults is None or isinstance(self.faults, FaultParams),
             f"faults must be FaultParams or None, got {type(self.faults).__name__}")
        need(self.max_root_speed is None or (np.isfinite(self.max_root_speed) and self.max_root_speed > 0),
             f"max_root_speed must be a positive speed (m/s) or None, got {self.max_root_speed!r}")
        need(np.isfinite(self.max_hole) and self.max_hole > 0, f"max_hole must be a positive time (s), got {self.max_hole!r}")
        if self.pad_offset is not None:
            off = np.asarray(self.pad_offset, dtype=float)
            need(off.shape == (2,) and np.all(np.isfinite(off)), f"pad_offset must be (dx, dz), got {self.pad_offset!r}")
        rules = tuple(self.rules)
        for r in rules:
            need(isinstance(r, AssociationRule), f"rules must be AssociationRule, got {type(r).__name__}")
        labels = [r.label for r in rules]
        need(len(set(labels)) == len(labels), f"two association rules for one label: {labels}")
        object.__setattr__(self, "rules", rules)
        object.__setattr__(self, "ik_types", tuple(self.ik_types))

    def with_(self, **changes) -> "ControllerParams":
        return replace(self, **changes)
