"""The behaviours' shared constants, each with its unit and source (:func:`parameter_table`).

Every number the procedural behaviours use is a field of a frozen dataclass
here (the solve, the neutral stance, the clock, sway, a foot's swing, the
guard) or in :mod:`footsee.synth.behaviours.action_params` (kicks, punches,
steps, weight transfers, quiet standing), with its unit and where it comes
from. A number with no source in the literature says so: it is a design
choice, with the reason.

Lengths marked ``x H/1.75`` are given for the reference body of
:data:`REFERENCE_HEIGHT` and scale with the performer's height ``H``;
``H`` alone means a fraction of the height. Angles are tabled in degrees
(``_deg``, as the sources quote them) and converted where they are used.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, is_dataclass

__all__ = [
    "REFERENCE_HEIGHT",
    "GRAVITY",
    "param",
    "SolveParams",
    "StanceParams",
    "ClockParams",
    "SwayParams",
    "SwingParams",
    "GuardParams",
    "SOLVE",
    "STANCE",
    "CLOCK",
    "SWAY",
    "SWING",
    "GUARD",
    "parameter_table",
]

#: Body height (m) the ``x H/1.75`` lengths are given for: the default
#: database performer's (:data:`footsee.synth.subject.DATABASE_SUBJECT`).
REFERENCE_HEIGHT = 1.75

#: Standard gravity (m/s^2), the pendulum's ``g`` (as the pad simulator's).
GRAVITY = 9.81


def param(default, unit: str, source: str):
    """A dataclass field carrying its unit and source in the field's metadata."""
    return field(default=default, metadata={"unit": unit, "source": source})


@dataclass(frozen=True)
class SolveParams:
    """The analytic solve of a plan (:func:`footsee.synth.behaviours.solve.realize`)."""

    com_iterations: int = param(
        3, "-", "fixed-point passes moving the pelvis until the whole-body COM follows the planned "
        "COM; measured: tracking error < 0.2 mm after 3 (design choice)")
    stance_min_knee_flexion_deg: float = param(
        3.0, "deg", "a planted knee never straightens beyond this: a straight knee is the two-bone "
        "solve's singular pose, where the knee's angular velocity would jump (design choice)")
    elbow_max_flexion_deg: float = param(
        160.0, "deg", "solver guard on the elbow (anatomical range ~150 deg, AAOS); the repertoire "
        "stays below 136 deg (measured), so it never binds")
    knee_max_flexion_deg: float = param(
        150.0, "deg", "solver guard on the knee (anatomical range ~135-150 deg); the repertoire stays "
        "below 108 deg (measured), so it never binds")
    pelvis_drop_margin: float = param(
        1e-3, "m", "the pelvis comes down this much further than a planted leg's reach needs, so the "
        "knee keeps its minimum bend after smoothing (design choice)")
    pelvis_drop_frames: int = param(
        9, "frames", "the pelvis correction starts and ends over ~0.15 s at 60 Hz: a running maximum "
        "of this half-width, then a Gaussian of a third of it (design choice: no kink in the hips)")


@dataclass(frozen=True)
class StanceParams:
    """The neutral stance (:func:`footsee.synth.behaviours.stance.neutral_stance`)."""

    com_ahead_of_ankle: float = param(
        0.027, "H", "the quiet-stance COM (and COP) 0.027 H = 4.7 cm in front of the ankle joints: "
        "Winter 1995, Human balance and posture control, Gait & Posture 3: 4-5 cm")
    pelvis_guess_behind_com: float = param(
        0.02, "m", "the pelvis' starting point behind the COM for the stance's fixed-point solve "
        "(design choice: near the answer, so 8 passes converge)")
    iterations: int = param(8, "-", "passes of the stance solve (pelvis height for the knee bend, "
                                     "pelvis xz for the COM; design choice)")
    shoulder_flexion_deg: float = param(
        3.0, "deg", "neutral shoulder flexion: the hanging arm a little forward of the trunk "
        "(design choice, within relaxed-standing postures)")


@dataclass(frozen=True)
class ClockParams:
    """Phase durations and the draws of speed and amplitude (:class:`~footsee.synth.behaviours.tracks.Clock`)."""

    lead: tuple[float, float] = param(
        (0.25, 0.5), "s", "neutral stance before the onset and after the end of each behaviour, "
        "uniform: a behaviour starts and ends at rest (design choice; sessions add quiet standing)")
    jitter_clip: float = param(
        2.5, "SD", "per-phase duration jitter N(1, variability) truncated at this many SD, so no "
        "phase collapses (design choice)")
    speed_valid: tuple[float, float] = param((0.1, 3.0), "x", "accepted speed factors")
    speed_default: tuple[float, float] = param(
        (0.9, 1.1), "x", "default speed factor, uniform: repetitions at about the nominal tempo "
        "(design choice)")
    amplitude_valid: tuple[float, float] = param((0.2, 2.0), "x", "accepted amplitude factors")
    amplitude_clip: float = param(
        2.0, "SD", "per-repetition amplitude jitter N(1, variability) truncated at this many SD "
        "(design choice)")


@dataclass(frozen=True)
class SwayParams:
    """Quiet-standing sway on the COM (:func:`footsee.synth.behaviours.blocks.sway`)."""

    filter_order: int = param(
        2, "-", "Butterworth low-pass order, run forward and backward; the cut-off is the subject's "
        "sway_frequency (power below ~1 Hz, Prieto et al. 1996, IEEE TBME 43)")
    filter_padding: float = param(4.0, "s", "noise drawn beyond both ends so the filter's edges "
                                            "do not show (design choice)")
    take_factor: tuple[float, float] = param(
        (0.85, 1.15), "x", "per-take factor on the subject's sway RMS, uniform: trial-to-trial "
        "variation of a few mm of sway (Prieto et al. 1996; design choice of its size)")
    taper: float = param(0.8, "s", "the sway fades in and out over this at a behaviour's ends, so "
                                   "behaviours concatenate at rest (design choice)")


@dataclass(frozen=True)
class SwingParams:
    """One swing of a foot (:func:`footsee.synth.behaviours.blocks.swing`) and keeping it clear."""

    rise_at: float = param(0.18, "of swing", "the lifted foot's vertical rise ends here (design "
                                             "choice: it leaves the floor without sliding)")
    apex_at: float = param(0.5, "of swing", "the apex of the swing, mid-swing (foot clearance "
                                            "peaks near mid-swing, Winter 1992)")
    descent_at: float = param(0.82, "of swing", "the vertical descent to contact begins here "
                                                "(design choice: mirror of the rise)")
    hover_fraction: float = param(0.35, "of clearance", "height of the rise and descent keys")
    hover_max: float = param(0.02, "m", "... at most this (design choice)")
    apex_speed: float = param(1.5, "x mean", "horizontal speed at the apex over the mean speed: a "
                                             "minimum-jerk path peaks at 1.875 x (design choice, less)")
    rise_speed: float = param(1.2, "x mean", "vertical speed at the rise and descent keys over the "
                                             "mean speed of the rise (design choice)")
    apex_pitch: float = param(0.3, "-", "foot pitch at the apex: this fraction of the mean of the "
                                        "heel-rise and landing pitches (design choice)")
    roll_through: float = param(
        0.8, "-", "the foot keeps rolling through contact at this fraction of the mean roll rate, so "
        "the ankle's descent and the knee do not stop dead at contact (design choice)")
    clear_margin: float = param(
        0.025, "m", "an airborne sole is kept at least this high (swing-foot clearance 1-2 cm at "
        "mid-swing, Winter 1992, Can. J. Sport Sci. 17; design choice: a little more)")
    clear_weight: float = param(0.05, "-", "frames at most this airborne are left alone")
    clear_weight_floor: float = param(0.3, "-", "the lift is divided by max(airborne weight, this)")
    clear_frames: int = param(6, "frames", "smoothing half-width of the lift (design choice)")
    clear_passes: int = param(2, "-", "passes of the lift (partly airborne frames need two)")


@dataclass(frozen=True)
class GuardParams:
    """A fists-up guard (:func:`footsee.synth.behaviours.blocks.guard_targets`), chest frame."""

    lateral: float = param(0.07, "H", "each fist this far to its side of the midline (design choice)")
    height: float = param(0.02, "H", "fist height above the chest joint at guard_height 0 ...")
    height_per_guard: float = param(0.05, "H", "... plus this per unit of the subject's "
                                               "guard_height (in front of the lower face at 1)")
    forward: float = param(0.16, "H", "fists this far in front of the chest (design choice)")


SOLVE = SolveParams()
STANCE = StanceParams()
CLOCK = ClockParams()
SWAY = SwayParams()
SWING = SwingParams()
GUARD = GuardParams()


def parameter_table(groups: dict | None = None) -> list[dict]:
    """Rows ``{group, name, value, unit, source}`` of every constant.

    ``groups`` maps a group's name to its parameters (default: every group of
    this module and of :mod:`~footsee.synth.behaviours.action_params`; a
    field holding a group of its own, such as a kick height, is listed as
    that group).

    >>> rows = parameter_table({"stance": STANCE})
    >>> rows[0]["group"], rows[0]["name"], rows[0]["value"], rows[0]["unit"]
    ('stance', 'com_ahead_of_ankle', 0.027, 'H')
    """
    if groups is None:
        from .action_params import ACTION_GROUPS

        groups = {"solve": SOLVE, "stance": STANCE, "clock": CLOCK, "sway": SWAY, "swing": SWING, "guard": GUARD,
                  **ACTION_GROUPS}
    rows = []
    for name, g in groups.items():
        for f in fields(g):
            v = getattr(g, f.name)
            if is_dataclass(v):
                continue
            rows.append({"group": name, "name": f.name, "value": v, "unit": f.metadata.get("unit", ""),
                         "source": f.metadata.get("source", "")})
    return rows
