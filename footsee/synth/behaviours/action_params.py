"""The actions' constants -- kicks, punches, steps, weight transfers, quiet standing -- with units and sources.

The same kind of table as :mod:`footsee.synth.behaviours.params` (and the pad
simulator's :class:`~footsee.synth.pad_model.PadModelParams`): every field
carries its unit and source, listed by
:func:`~footsee.synth.behaviours.params.parameter_table`. Durations are
nominal (tempo 1, speed 1), before the per-repetition jitter of
:class:`~footsee.synth.behaviours.tracks.Clock`.
"""

from __future__ import annotations

from dataclasses import dataclass

from .params import param

__all__ = [
    "KickHeight",
    "KickParams",
    "PunchHeight",
    "PunchParams",
    "StepParams",
    "WeightTransferParams",
    "QuietParams",
    "KICK",
    "PUNCH",
    "STEP",
    "WEIGHT_TRANSFER",
    "QUIET_STANDING",
    "ACTION_GROUPS",
]

_KICK_SHIFT_SOURCE = (
    "a higher kick shifts faster and further (a longer single stance; the APA of a leg raise grows "
    "with its speed, Rogers & Pai, Exp. Brain Res. 81, 1990): the foot leaves ~0.6-0.7 s after the "
    "APA onset, a small step's ~0.5 s (design choice of the values)")


@dataclass(frozen=True)
class KickHeight:
    """One kick height: where the ankle goes, the leg's and trunk's angles, the weight shift before."""

    ankle_height: float = param(0.37, "H", "target ankle height above the floor (1.75 m subject: low "
                                           "0.26, middle 0.65, high 1.02 m; design choice: shin, "
                                           "belly and chest height)")
    chamber_knee_deg: float = param(92.0, "deg", "knee flexion in the chamber (design choice)")
    extension_knee_deg: float = param(13.0, "deg", "knee flexion at full extension: nearly straight, "
                                                   "sub-maximal (design choice)")
    pelvis_tilt_deg: float = param(8.0, "deg", "posterior pelvis tilt at the kick, x amplitude")
    trunk_lean_deg: float = param(4.0, "deg", "trunk lean back, split over spine and chest")
    pelvis_yaw_deg: float = param(6.0, "deg", "the kicking hip turns forward; the shoulders "
                                              "counter-rotate by half")
    guard: float = param(0.75, "-", "how far the fists come up to the guard (1 = full guard)")
    shift_duration: float = param(0.47, "s", "the weight shift, APA onset to the COP under the stance "
                                             "foot; " + _KICK_SHIFT_SOURCE)
    lift_wait: float = param(0.14, "s", "from there to lift-off (longer while the COM is not yet "
                                        "KickParams.inside_sole inside the stance sole)")
    inward: float = param(0.003, "m x H/1.75", "how far short of the stance sole's middle the COM "
                                               "stops, toward the other foot; " + _KICK_SHIFT_SOURCE)
    stance_cop: float = param(
        0.018, "m x H/1.75", "the COP's excursion along the stance foot while the leg is swung up "
        "(forward: the hip flexes and the trunk leans back, angular momentum the floor supplies "
        "ahead of the COM) and braked (back); x sqrt(amplitude). The pad simulator sees a point "
        "mass, so this is the COM's small back-and-forth on the stance foot (design choice of size)")
    chamber_duration: float = param(0.30, "s", "toe-off to the chamber (design choice)")
    extension_duration: float = param(0.19, "s", "chamber to full extension; knee extension peaks "
                                                 "stay below ~1000 deg/s at speed 1, sub-maximal "
                                                 "(maximal front kicks are faster: Vagner et al., "
                                                 "Sports 11(8) 141, 2023, review)")


@dataclass(frozen=True)
class KickParams:
    """A front kick (:func:`footsee.synth.behaviours.kicks.kick`)."""

    low: KickHeight = param(KickHeight(0.15, 60.0, 14.0, 3.0, 2.0, 3.0, 0.45, 0.50, 0.14, 0.006, 0.008,
                                       0.22, 0.16), "-", "the low kick (KickHeight)")
    middle: KickHeight = param(KickHeight(), "-", "the middle kick (KickHeight)")
    high: KickHeight = param(KickHeight(0.58, 108.0, 12.0, 16.0, 6.0, 9.0, 1.0, 0.44, 0.14, 0.0, 0.028,
                                        0.30, 0.19), "-", "the high kick (KickHeight)")
    heel_off_at: float = param(0.65, "of shift", "the kicking heel starts to rise (design choice)")
    apa_peak_at: float = param(0.55, "of shift", "the APA's COP key, solved (design choice of when)")
    inside_sole: float = param(0.012, "m", "the foot leaves only once the COM is this far inside the "
                                           "stance sole's edge (quasi-static single stance; design choice)")
    launch_margin: float = param(2.0, "s", "the launched COM is integrated this far past the shift")
    lift_duration: float = param(0.14, "s", "toe-off to the hover point (design choice)")
    hold_duration: float = param(0.07, "s", "held at full extension (design choice)")
    rechamber_duration: float = param(0.22, "s", "extension to rechamber (design choice)")
    descent_duration: float = param(0.30, "s", "rechamber to forefoot contact (design choice)")
    flat_duration: float = param(0.10, "s", "forefoot contact to foot flat")
    return_duration: float = param(0.90, "s", "foot flat to the weight back on both feet")
    return_brake_at: float = param(0.6, "of return", "the solved COP key that stops the COM in the middle")
    chamber_push_at: float = param(0.5, "of lift", "toe-off to chamber: the forward COP key's place")
    stance_dip: float = param(0.008, "m x H/1.75", "the pelvis comes down with the weight shift "
                                                   "(stance knee bends a little; design choice)")
    kick_dip: float = param(0.012, "m", "... and further with the kick, x ankle_height / high's "
                                        "(design choice)")
    stance_hip_drop_deg: float = param(2.0, "deg", "pelvis roll: the stance-side hip drops a touch")
    counter_rotation: float = param(0.5, "-", "shoulders counter-rotate by this share of the pelvis yaw")
    arms_up_at: float = param(0.3, "of shift", "the fists start up to the guard (design choice)")
    arm_back: float = param(0.03, "H", "the kicking side's fist further back, x arm_swing x guard")
    arms_down_after: float = param(0.15, "s", "the arms are back at neutral this long after the end")
    lift_height: float = param(0.055, "m x H/1.75", "the lifted foot's hover point above its ankle "
                                                    "at rest ...")
    lift_height_offset: float = param(0.03, "m", "... plus this (design choice)")
    lift_forward: float = param(0.03, "m", "... and this far forward")
    lift_pitch_deg: float = param(15.0, "deg", "foot pitch (toes down) at the hover point")
    heel_rise_deg: float = param(18.0, "deg", "heel rise about the ball before toe-off")
    land_pitch_deg: float = param(6.0, "deg", "heel up at forefoot contact")
    rise_at: float = param(0.3, "of lift", "the forefoot's vertical rise ends here")
    descent_at: float = param(0.35, "of descent", "the vertical descent starts this share before contact")
    hover: float = param(0.015, "m", "height of the rise and descent keys (vertical: no sliding)")
    descent_speed: float = param(0.6, "x rise", "vertical speed at the descent key over the rise's")
    ankle_height_range: tuple[float, float] = param((0.12, 0.64), "H", "target ankle heights are "
                                                    "clipped to this (x sqrt(amplitude) before)")
    chamber_below_extension_deg: float = param(4.0, "deg", "chamber hip flexion below the extension's")
    chamber_hip_max_deg: float = param(100.0, "deg", "the chamber's hip flexion is raised until the "
                                                     "ankle is above the lift point, at most to this")
    chamber_hip_step_deg: float = param(2.0, "deg", "... in steps of this")
    foot_chamber_deg: float = param(10.0, "deg", "foot plantar flexion in the chamber ...")
    foot_chamber_per_height_deg: float = param(20.0, "deg", "... plus this x min(height / middle's, 1)")
    foot_extension_deg: float = param(20.0, "deg", "foot plantar flexion at extension ...")
    foot_extension_per_height_deg: float = param(15.0, "deg", "... plus this x min(height / middle's, 1)")
    toe_bend_deg: float = param(25.0, "deg", "toes pulled back (dorsiflexed) in the air: striking with "
                                             "the ball of the foot")

    def height(self, name: str) -> KickHeight:
        """The :class:`KickHeight` of ``low``, ``middle`` or ``high``."""
        return getattr(self, name)


@dataclass(frozen=True)
class PunchHeight:
    """One punch height: the fist's elevation, the trunk lean, the body's shift and twist."""

    wrist_elevation_deg: float = param(-4.0, "deg", "punch direction above the horizontal, chest frame "
                                                    "(belly, chest, face; design choice)")
    trunk_lean_deg: float = param(3.0, "deg", "trunk forward lean")
    pelvis_drop: float = param(0.006, "H", "the knees bend: pelvis drop")
    com_forward: float = param(0.010, "H", "COM shift forward, x amplitude")
    pelvis_yaw_deg: float = param(10.0, "deg", "pelvis twist, punching shoulder forward, x amplitude")
    chest_yaw_deg: float = param(11.0, "deg", "chest twist on top, x amplitude")


@dataclass(frozen=True)
class PunchParams:
    """A straight punch (:func:`footsee.synth.behaviours.punches.punch`).

    Low punches bend the knees and lean; middle and high differ by the arm
    alone (the paper's middle/high confusion, §7).
    """

    low: PunchHeight = param(PunchHeight(-22.0, 12.0, 0.020, 0.016, 10.0, 10.0), "-", "the low punch")
    middle: PunchHeight = param(PunchHeight(), "-", "the middle punch")
    high: PunchHeight = param(PunchHeight(12.0, 1.5, 0.005, 0.009, 9.0, 12.0), "-", "the high punch")
    guard_duration: float = param(0.40, "s", "fists up to the guard (design choice)")
    set_duration: float = param(0.15, "s", "guard held before the punch")
    extend_duration: float = param(0.22, "s", "the arm extends (design choice)")
    hold_duration: float = param(0.10, "s", "held extended, x hold_scale")
    retract_duration: float = param(0.25, "s", "back to the guard")
    pause_duration: float = param(0.12, "s", "guard held after")
    down_duration: float = param(0.45, "s", "arms back down to neutral")
    aim_inward_deg: float = param(12.0, "deg", "the punch aims this far toward the midline")
    reach: float = param(0.93, "of arm", "shoulder-to-wrist distance at full extension: the elbow "
                                         "~30 deg short of straight, x min(amplitude, 1)")
    other_fist_back: float = param(0.02, "H", "the other fist pulls back a little")
    twist_residue: float = param(0.35, "-", "share of the twist left halfway between retract and pause")
    com_lateral: float = param(0.008, "H", "COM shift toward the other foot, x amplitude")


@dataclass(frozen=True)
class StepParams:
    """A step and back (:func:`footsee.synth.behaviours.steps.step`).

    Phase times from the APA onset (gait initiation from quiet standing: the
    APA lasts until swing heel-off, ~0.3-0.5 s; toe-off ~0.15-0.2 s later;
    the swing ~0.3-0.45 s): Brenière & Do, J. Biomech. 19, 1986, and J. Mot.
    Behav. 23, 1991; Crenna & Frigo, J. Physiol. 437, 1991; Jian, Winter,
    Ishac & Gilchrist, Gait & Posture 1, 1993; Caderby et al., J. Biomech.
    47, 2014; review: Yiou et al., World J. Orthop. 8(11), 2017. A 0.15-0.25 m
    step lands 0.84-0.88 s after the onset.
    """

    heel_off: float = param(0.30, "s", "APA onset to swing heel-off (the APA's end)")
    toe_off: float = param(0.50, "s", "APA onset to toe-off")
    swing: float = param(0.34, "s", "the swing of a 0.15 m step ...")
    swing_per_metre: float = param(0.4, "s/m", "... plus this per metre beyond swing_reference")
    swing_reference: float = param(0.15, "m", "the step length swing is given for")
    swing_cross: float = param(0.06, "s", "... plus this for a cross-over (design choice)")
    brake: float = param(0.20, "s", "landing to the COP beyond the final COM (stopping it)")
    settle: float = param(0.65, "s", "landing to the COM at rest over the new stance (a single step, "
                                     "not gait) ...")
    settle_per_metre: float = param(1.0, "s/m", "... plus this per metre the COM travels sideways "
                                                "beyond settle_free (a wide side step)")
    settle_free: float = param(0.05, "m", "sideways COM travel with no extra settling")
    flat_duration: float = param(0.10, "s", "contact to foot flat")
    return_swing_shorter: float = param(0.02, "s", "the swing back is this much shorter (design choice)")
    stance_roll_forward: tuple[float, float] = param(
        (0.0, 0.045), "m x H/1.75", "the COP on the stance foot at toe-off and at landing, along its "
        "heel-to-toe axis from the quiet COP's place: forward it runs from mid-foot to the forefoot "
        "while the body falls forward over it (Jian et al. 1993)")
    stance_roll_backward: tuple[float, float] = param((0.0, -0.035), "m x H/1.75", "backward the reverse")
    stance_roll_side: tuple[float, float] = param((0.0, 0.0), "m x H/1.75", "sideways it stays")
    stance_medial: float = param(0.012, "m x H/1.75", "... medial of the sole's middle: under the first "
                                                      "metatarsal and the medial heel, where the "
                                                      "single-support COP of a step runs (Jian et al. 1993)")
    distance_forward: tuple[float, float] = param((0.15, 0.25), "m x H/1.75", "default step length "
                                                  "forward, uniform, x sqrt(amplitude x side factor)")
    distance_backward: tuple[float, float] = param((0.14, 0.22), "m x H/1.75", "... backward")
    distance_side: tuple[float, float] = param((0.14, 0.24), "m x H/1.75", "... open sideways")
    distance_max: float = param(0.25, "m", "forward and backward steps at most this long")
    distance_valid: tuple[float, float] = param((0.02, 0.6), "m", "accepted step lengths")
    pad_margin: float = param(0.02, "m", "the foot lands at least this far inside the pad's edges")
    cross_clearance: float = param(1.15, "foot widths", "a cross-over foot lands this far beyond the "
                                                        "stance foot ...")
    cross_clearance_offset: float = param(0.01, "m", "... plus this, clear of it")
    cross_ahead: float = param(0.10, "m x H/1.75", "... and this far in front of it")
    cross_yaw: float = param(0.5, "of toe-out", "the crossed foot's yaw on landing")
    travel_threshold: float = param(0.05, "m", "a step travelling further than this forward "
                                               "(backward) is a forward (backward) step")
    landing_forward: tuple[str, float] = param(("heel", 12.0), "deg", "forward: heel strike, toes up")
    landing_backward: tuple[str, float] = param(("ball", 12.0), "deg", "backward: forefoot first, heel up")
    landing_side: tuple[str, float] = param(("ball", 5.0), "deg", "sideways: forefoot first, nearly flat")
    return_forward: tuple[str, float] = param(("ball", 10.0), "deg", "back from a forward step")
    return_backward: tuple[str, float] = param(("heel", 8.0), "deg", "back from a backward step")
    return_side: tuple[str, float] = param(("ball", 5.0), "deg", "back from a side step")
    clearance: float = param(0.045, "m x H/1.75", "swing-foot clearance ...")
    clearance_spread: float = param(0.02, "m x H/1.75", "... plus up to this, uniform (1-2 cm at "
                                                        "mid-swing in gait, Winter 1992; higher over "
                                                        "a standing start; design choice)")
    clearance_cross: float = param(0.03, "m", "... plus this for a cross-over (over the other foot)")
    hold: tuple[float, float] = param((0.15, 0.6), "s", "default hold on the displaced stance, "
                                                        "uniform, x hold_scale")
    new_foot_share: tuple[float, float] = param((0.55, 0.75), "-", "share of the weight on the new "
                                                                  "foot when settled, uniform")
    cross_slow: float = param(1.3, "x", "the crossed foot is unloaded this much slower (at least)")
    push_off_deg: float = param(14.0, "deg", "heel rise of a forward step's push-off, from the end of "
                                             "the APA (Jian et al. 1993)")
    flat_lift_deg: float = param(8.0, "deg", "heel rise of a foot lifted nearly flat (backward, sideways)")
    flat_lift_lead: float = param(0.15, "s", "... starting this long before toe-off")
    single_dip: float = param(0.006, "m x H/1.75", "the pelvis dips in single support")
    apart_dip: float = param(0.004, "m", "... and on the displaced stance")
    landing_knee_deg: float = param(12.0, "deg", "the landing knee is still bent at contact (~12 deg, "
                                                 "Winter 2009 gait data): the pelvis comes down so "
                                                 "that it meets the floor so")
    pelvis_roll_deg: float = param(2.5, "deg", "pelvis drops on the swing side in single support")
    chest_roll_deg: float = param(2.0, "deg", "the chest rolls back against it")
    pelvis_yaw_deg: float = param(6.0, "deg", "the leading hip turns with a forward step, per "
                                              "yaw_reference of travel")
    chest_yaw_deg: float = param(3.0, "deg", "the chest turns back against it, likewise")
    yaw_reference: float = param(0.25, "m", "the travel pelvis_yaw_deg and chest_yaw_deg are given for")
    cross_yaw_deg: float = param(6.0, "deg", "extra pelvis yaw of a cross-over")
    pelvis_pitch_deg: float = param(2.0, "deg", "pelvis pitch with the direction of travel")
    arm_reference: float = param(0.2, "m", "travel of a full arm swing")
    arm_forward_deg: float = param(12.0, "deg", "the opposite arm swings forward with a forward step")
    arm_back_deg: float = param(7.0, "deg", "the leading side's arm swings back")
    arm_abduction_deg: float = param(8.0, "deg", "both arms abduct a little for balance, x arm_swing")
    elbow_deg: float = param(10.0, "deg", "elbows bend a little, x arm_swing")
    arm_settled: float = param(0.5, "-", "share of the arm carriage kept on the displaced stance")

    def distance_range(self, direction: str) -> tuple[float, float]:
        """The default step length range of a direction (before scaling)."""
        return {"forward": self.distance_forward, "backward": self.distance_backward}.get(direction,
                                                                                        self.distance_side)

    def stance_roll(self, kind: str) -> tuple[float, float]:
        """COP along the stance foot at toe-off and landing for a ``forward``, ``backward`` or ``side`` step."""
        return getattr(self, f"stance_roll_{kind}")


@dataclass(frozen=True)
class WeightTransferParams:
    """A weight transfer (:func:`footsee.synth.behaviours.weight_transfers.weight_transfer`)."""

    speed: tuple[float, float] = param((0.4, 1.3), "x", "default speed, log-uniform: slow transfers "
                                                       "too (the paper misses slow downward ones, §7)")
    side: tuple[float, float] = param((0.55, 0.9), "of the way", "COM shift toward a foot's centre, "
                                                                 "uniform (hip load/unload strategy)")
    forward: tuple[float, float] = param((0.045, 0.075), "m", "COM shift forward (ankle strategy: the "
                                                              "body tilts about the ankles; the limits "
                                                              "of stability reach further forward than back)")
    backward: tuple[float, float] = param((0.04, 0.055), "m", "COM shift backward")
    down: tuple[float, float] = param((0.08, 0.20), "m x H/1.75", "squat-like pelvis drop")
    amplitude_clip: tuple[float, float] = param((0.9, 1.1), "x", "the amplitude factor clipped to this")
    side_max: float = param(0.95, "of the way", "a sideways shift stops short of the foot's centre")
    amount_valid: tuple[float, float] = param((0.005, 0.4), "m", "accepted shifts")
    hold: tuple[float, float] = param((0.4, 2.0), "s", "default hold, uniform, x hold_scale")
    cop_margin: float = param(0.025, "m", "the implied COP stays this far inside the soles")
    min_jerk_cop: float = param(5.77, "-", "peak acceleration of a minimum-jerk shift by a in T: "
                                           "10/sqrt(3) a / T^2 = 5.77 a / T^2")
    room_min: float = param(0.01, "m", "the room left for the COP is taken as at least this")
    shift_duration: float = param(0.8, "s", "there and back each, horizontal shifts (design choice)")
    down_duration: float = param(1.0, "s", "there and back each, going down (design choice)")
    side_hip_roll_deg: float = param(1.5, "deg", "the loaded hip rises a touch")
    side_chest_roll_deg: float = param(2.5, "deg", "the chest rolls back against it")
    side_dip: float = param(0.004, "m", "the pelvis dips a little")
    arm_forward_deg: float = param(8.0, "deg", "arms flex forward with a forward shift, x arm_swing")
    arm_backward_deg: float = param(15.0, "deg", "... with a backward one (reaching forward to "
                                                 "counterbalance)")
    elbow_deg: float = param(10.0, "deg", "elbows bend, forward and backward shifts")
    down_reference: float = param(0.2, "m x H/1.75", "the squat depth the following are given for")
    down_pelvis_deg: float = param(22.0, "deg", "hip flexion (pelvis pitch) of the squat")
    down_spine_deg: float = param(4.0, "deg", "spine lean forward")
    down_chest_deg: float = param(3.0, "deg", "chest lean forward")
    down_com_forward: float = param(0.01, "m", "COM forward over the feet")
    down_arm_deg: float = param(40.0, "deg", "arms reach forward, x arm_swing")
    down_elbow_deg: float = param(20.0, "deg", "elbows bend")

    def amount_range(self, direction: str) -> tuple[float, float]:
        """The default shift range of a direction (``left`` and ``right`` share :attr:`side`)."""
        return getattr(self, "side" if direction in ("left", "right") else direction)


@dataclass(frozen=True)
class QuietParams:
    """Quiet standing (:func:`footsee.synth.behaviours.quiet.quiet_standing`)."""

    duration: tuple[float, float] = param((2.0, 6.0), "s", "default duration, uniform (design choice)")
    duration_valid: tuple[float, float] = param((0.1, 600.0), "s", "accepted durations")


KICK = KickParams()
PUNCH = PunchParams()
STEP = StepParams()
WEIGHT_TRANSFER = WeightTransferParams()
QUIET_STANDING = QuietParams()

#: The action groups :func:`~footsee.synth.behaviours.params.parameter_table` lists, by name.
ACTION_GROUPS = {"kick.low": KICK.low, "kick.middle": KICK.middle, "kick.high": KICK.high, "kick": KICK,
                 "punch.low": PUNCH.low, "punch.middle": PUNCH.middle, "punch.high": PUNCH.high, "punch": PUNCH,
                 "step": STEP, "weight_transfer": WEIGHT_TRANSFER, "quiet": QUIET_STANDING}
