"""Front kicks, low / middle / high, with either leg (§4.1, §7).

Phases: the weight shifts onto the stance foot -- the designed COP
(:func:`~footsee.synth.behaviours.pendulum.pendulum_com`) first loads the
kicking foot (the APA of a leg raise, Rogers & Pai 1990), then goes under
the stance foot, and the COM settles over it (quasi-static: the single
stance is long); the kicking heel rises (roll about the ball), the foot
lifts; the knee chambers (hip flexes, knee bends), snaps out to the target
(knee nearly straight) and rechambers while the COP runs forward along the
stance foot and back; the foot comes down where it left (forefoot first)
and the weight returns to both feet. The constants are
:class:`~footsee.synth.behaviours.action_params.KickParams` (one
:class:`~footsee.synth.behaviours.action_params.KickHeight` per height).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ValidationError
from ...labels import class_key
from ..legik import planar_leg, planar_leg_angles
from ..subject import Subject
from .action_params import KICK, KickHeight
from .blocks import arms_to, guard_targets, keep_clear, sway
from .datatypes import RATE, Behaviour, Stance
from .geometry import SIDE_INDEX, SIDE_SIGN, SIDES, euler, foot_rotation, geometry
from .params import GRAVITY, REFERENCE_HEIGHT
from .pendulum import pendulum_com, pendulum_launch
from .solve import Plan, finish
from .stance import neutral_stance, new_plan
from .tracks import Clock, default_amplitude, default_speed, hermite_track, pulse

__all__ = ["kick"]


@dataclass(frozen=True)
class _KickTimes:
    """One kick's key times (s) and the sideways shift launched before the timeline was known."""

    t0: float
    d_shift: float
    t_heel: float
    t_pk: float
    t_s: float
    t_off: float
    d_lift: float
    t_ch: float
    t_x: float
    t_hold: float
    t_r: float
    t_land: float
    t_flat: float
    t_back: float
    total: float
    sup: np.ndarray  # (2,) where the COM goes over the stance foot (xz)
    x_launch: np.ndarray  # the launched sideways COM on the plan's grid
    x_keys: np.ndarray  # its COP keys (the APA solved)
    i_s: int  # the grid sample at or after t_s


def _shift_target(subject: Subject, st: Stance, spec: KickHeight, o: int) -> np.ndarray:
    """Where the COM goes over the stance foot ``o`` (xz): short of the sole's middle, as far ahead as at rest."""
    sc = geometry(subject.skeleton).H / REFERENCE_HEIGHT
    c0 = st.com[[0, 2]]
    sup = st.foot_centres[o][[0, 2]] - np.array([SIDE_SIGN[SIDES[o]] * spec.inward * sc, 0.0])
    sup[1] = c0[1]  # as far ahead of the ankle as in quiet standing
    return sup


def _timeline(subject: Subject, clk: Clock, spec: KickHeight, o: int) -> _KickTimes:
    """The kick's key times; the sideways weight shift is launched first (it depends on nothing later).

    The kicking foot does not leave before the COM is well inside the stance
    sole (quasi-static: the single stance is long).
    """
    t0 = clk.lead()
    d_shift = clk.d(spec.shift_duration)
    t_heel = t0 + KICK.heel_off_at * d_shift
    t_off = t0 + d_shift + clk.d(spec.lift_wait)
    st = neutral_stance(subject)
    sc = geometry(subject.skeleton).H / REFERENCE_HEIGHT
    c0 = st.com[[0, 2]]
    sup = _shift_target(subject, st, spec, o)
    h = float(st.com[1])
    t_pk, t_s = t0 + KICK.apa_peak_at * d_shift, t0 + d_shift
    t_loc = np.arange(int((t_s + KICK.launch_margin) * RATE)) / RATE  # the plan's grid (from 0), long enough
    x_loc, kx = pendulum_launch(t_loc, [t0, t_pk, t_s], [c0[0], c0[0], sup[0]], 1, t_s, h, sup[0])
    i_s = int(np.searchsorted(t_loc, t_s - 1e-9))
    gap = abs(sup[0] - x_loc[i_s])
    allowed = 0.5 * subject.skeleton.foot.width - KICK.inside_sole - spec.inward * sc  # from sup, inside the sole
    if gap > allowed > 0:  # the launched COM closes on sup as exp(-omega t)
        t_off = max(t_off, t_s + float(np.log(gap / allowed)) / np.sqrt(GRAVITY / h))
    d_lift = clk.d(KICK.lift_duration)
    t_ch = t_off + clk.d(spec.chamber_duration)
    t_x = t_ch + clk.d(spec.extension_duration)
    t_hold = t_x + clk.d(KICK.hold_duration)
    t_r = t_hold + clk.d(KICK.rechamber_duration)
    t_land = t_r + clk.d(KICK.descent_duration)
    t_flat = t_land + clk.d(KICK.flat_duration)
    t_back = t_flat + clk.d(KICK.return_duration)
    total = t_back + clk.lead()
    return _KickTimes(t0, d_shift, t_heel, t_pk, t_s, t_off, d_lift, t_ch, t_x, t_hold, t_r, t_land, t_flat,
                      t_back, total, sup, x_loc, kx, i_s)


def _com(plan: Plan, spec: KickHeight, tm: _KickTimes, o: int, amp: float) -> np.ndarray:
    """The COM from the designed COP; returns the APA's COP keys (xz).

    Sideways the APA loads the kicking foot just enough that the COM's
    extrapolated position (the capture point, Hof et al. 2005) is over the
    support point when the COP arrives there (:func:`pendulum_launch`). From
    the rechamber on the COP pushes from the stance foot's outer side (solved)
    and after landing passes the middle (solved) to stop the COM there.
    Antero-posteriorly the COP runs forward along the stance foot while the
    leg is accelerated up into the chamber (solved, with the APA) and behind
    as the leg is braked; the COM is at rest over the foot when the leg
    rechambers and stays so.
    """
    st, t = plan.stance, plan.t
    sc = plan.geo.H / REFERENCE_HEIGHT
    c0 = st.com[[0, 2]]
    sup = tm.sup
    h = float(st.com[1])
    u = np.array([np.sin(st.yaws[o]), np.cos(st.yaws[o])])
    f = spec.stance_cop * sc * np.sqrt(amp)
    x = np.full(t.size, np.nan)
    n = min(t.size, tm.x_launch.size)
    x[:n] = tm.x_launch[:n]  # the same grid: launched above
    i = tm.i_s
    t_b2 = tm.t_flat + KICK.return_brake_at * (tm.t_back - tm.t_flat)
    xs, _, _ = pendulum_com(t, [tm.t_s, tm.t_ch, tm.t_x, tm.t_r, tm.t_land, t_b2, tm.t_back],
                            [[sup[0]]] * 5 + [[c0[0]]] * 2, (3, 5), h, start=x[i - 1:i + 1, None])
    x[i:] = xs[i:, 0]
    t_up = tm.t_off + KICK.chamber_push_at * (tm.t_ch - tm.t_off)
    z, _, kz = pendulum_com(t, [tm.t0, tm.t_pk, tm.t_s, tm.t_off, t_up, tm.t_x, tm.t_r],
                            [[c0[1]], [c0[1]], [sup[1]], [sup[1]], [sup[1] + f * u[1]], [sup[1] - f * u[1]],
                             [sup[1]]], (1, 4), h)
    plan.com += np.column_stack([x, z[:, 0]]) - c0
    return np.column_stack([tm.x_keys, kz[:3, 0]])


def _posture(plan: Plan, subject: Subject, spec: KickHeight, tm: _KickTimes, k: int, amp: float) -> None:
    """Pelvis and trunk (stance knee bends a little, pelvis tilts back, kicking hip forward), arms to a guard."""
    t, H, st = plan.t, plan.geo.H, plan.stance
    sg = SIDE_SIGN[SIDES[k]]
    pyaw = spec.pelvis_yaw_deg
    env = hermite_track(t, [tm.t_off, tm.t_x, tm.t_hold, tm.t_flat], [0.0, 1.0, 1.0, 0.0])
    env_shift = hermite_track(t, [tm.t0, tm.t0 + tm.d_shift, tm.t_flat, tm.t_back], [0.0, 1.0, 1.0, 0.0])
    plan.dy += (-KICK.stance_dip * H / REFERENCE_HEIGHT * env_shift
                - KICK.kick_dip * (spec.ankle_height / KICK.high.ankle_height) * env)
    plan.pelvis[:, 0] += -sg * np.radians(pyaw) * env
    plan.pelvis[:, 1] += -np.radians(spec.pelvis_tilt_deg) * amp * env
    plan.pelvis[:, 2] += sg * np.radians(KICK.stance_hip_drop_deg) * env_shift  # stance-side hip drops a touch
    plan.spine[:, 1] += -0.5 * np.radians(spec.trunk_lean_deg) * env
    plan.chest[:, 1] += -0.5 * np.radians(spec.trunk_lean_deg) * env
    plan.chest[:, 0] += sg * KICK.counter_rotation * np.radians(pyaw) * env  # shoulders counter-rotate
    # arms: guard, the kicking side's arm a little back.
    neutral = (st.wrists, st.hinges)
    gt = guard_targets(plan)
    arm = st.wrists + spec.guard * (gt - st.wrists)
    arm[k, 2] -= KICK.arm_back * H * subject.arm_swing * spec.guard
    arms_to(plan, [tm.t0 + KICK.arms_up_at * tm.d_shift, tm.t_off, tm.t_flat, tm.t_back + KICK.arms_down_after],
            [neutral, (arm, st.hinges), (arm, st.hinges), neutral])


def _lift_point(plan: Plan, k: int) -> np.ndarray:
    """The kicking ankle's hover point, above and a little ahead of where it rests."""
    H = plan.geo.H
    return plan.stance.ankles[k].copy() + np.array(
        [0.0, KICK.lift_height * H / REFERENCE_HEIGHT + KICK.lift_height_offset, KICK.lift_forward])


def _ground_foot(plan: Plan, tm: _KickTimes, k: int, ts: np.ndarray):
    """The kicking foot's ground part: heel-off, toe-off, lift to the hover point, and later the landing.

    The forefoot leaves and meets the floor vertically (hover keys), so it
    does not slide. Returns ankle, pitch, yaw and toe tracks over ``ts``.
    """
    g = plan.geo
    a_home = plan.stance.ankles[k].copy()
    y_home = float(plan.stance.yaws[k])
    lift_pt = _lift_point(plan, k)
    p_lift = np.radians(KICK.lift_pitch_deg)
    heel_rise = np.radians(KICK.heel_rise_deg)
    ball0 = a_home + foot_rotation(np.array([y_home]), np.zeros(1)).apply(g.mtp)[0]
    land_pitch = np.radians(KICK.land_pitch_deg)
    ball_rel = g.mtp
    t_rise = tm.t_off + KICK.rise_at * tm.d_lift
    t_pre = tm.t_land - KICK.descent_at * (tm.t_land - tm.t_r)
    hover = np.array([0.0, KICK.hover, 0.0])
    v_hover = np.array([0.0, KICK.hover / (KICK.rise_at * tm.d_lift), 0.0])
    times = [tm.t_heel, tm.t_off, t_rise, tm.t_off + tm.d_lift, tm.t_r, t_pre, tm.t_land, tm.t_flat]
    P = [ball0, ball0, ball0 + hover, lift_pt, lift_pt, ball0 + hover, ball0, ball0]
    V = [np.zeros(3), np.zeros(3), v_hover, np.zeros(3), np.zeros(3), -KICK.descent_speed * v_hover, np.zeros(3),
         np.zeros(3)]
    OFF = [ball_rel, ball_rel, ball_rel, np.zeros(3), np.zeros(3), ball_rel, ball_rel, ball_rel]
    PITCH = [0.0, heel_rise, heel_rise, p_lift, p_lift, land_pitch, land_pitch, 0.0]
    TOE = [0.0, -heel_rise, -heel_rise, 0.0, 0.0, -land_pitch, -land_pitch, 0.0]
    pitch_g = hermite_track(ts, times, PITCH)
    yaw_g = np.full(ts.size, y_home)
    ank_g = hermite_track(ts, times, np.array(P), np.array(V)) - foot_rotation(yaw_g, pitch_g).apply(
        hermite_track(ts, times, np.array(OFF)))
    toe_g = hermite_track(ts, times, TOE)
    return ank_g, pitch_g, yaw_g, toe_g, (t_rise, t_pre)


def _kicking_hip(plan: Plan, spec: KickHeight, tm: _KickTimes, k: int, amp: float) -> np.ndarray:
    """Nominal kicking hip: the pelvis over the stance foot, tilted, lowered (the air part is relative to it)."""
    st, g, H = plan.stance, plan.geo, plan.geo.H
    sg = SIDE_SIGN[SIDES[k]]
    pel_nom = st.pelvis.copy()
    pel_nom[[0, 2]] += tm.sup - st.com[[0, 2]]
    pel_nom[1] += -KICK.stance_dip * H / REFERENCE_HEIGHT - KICK.kick_dip * (spec.ankle_height /
                                                                            KICK.high.ankle_height)
    Rn = euler([-sg * np.radians(spec.pelvis_yaw_deg), -np.radians(spec.pelvis_tilt_deg) * amp,
                sg * np.radians(KICK.stance_hip_drop_deg)])
    return pel_nom + Rn.apply(g.hip_off[k])


def _leg_keys(plan: Plan, subject: Subject, spec: KickHeight, hip_nom: np.ndarray, lift_pt: np.ndarray, amp):
    """Hip and knee flexion and foot pitch at the lift point, the chamber and the extension.

    Kick heights scale with the square root of the amplitude, so the three
    heights stay apart. The chamber keeps the ankle at least as high as the
    lift point (a small performer's low kick would otherwise chamber the toes
    into the floor).
    """
    g, H = plan.geo, plan.geo.H
    lo, hi = KICK.ankle_height_range
    target_y = float(np.clip(spec.ankle_height * H * np.sqrt(amp), lo * H, hi * H))
    kx = np.radians(spec.extension_knee_deg)
    A = np.hypot(g.l1 + g.l2 * np.cos(kx), g.l2 * np.sin(kx))
    delta = np.arctan2(g.l2 * np.sin(kx), g.l1 + g.l2 * np.cos(kx))
    phi_x = delta + np.arccos(np.clip((hip_nom[1] - target_y) / A, -1.0, 1.0))
    kap_c = np.radians(spec.chamber_knee_deg) * subject.kick_chamber
    phi_c = phi_x - np.radians(KICK.chamber_below_extension_deg)
    rel_lift = lift_pt - hip_nom
    phi_l, kap_l = planar_leg_angles(rel_lift[1], rel_lift[2], g.l1, g.l2)
    while (hip_nom[1] + planar_leg(phi_c, kap_c, g.l1, g.l2)[1] < lift_pt[1]
           and phi_c < np.radians(KICK.chamber_hip_max_deg)):
        phi_c += np.radians(KICK.chamber_hip_step_deg)
    pf_lift = np.radians(KICK.lift_pitch_deg) - (kap_l - phi_l)
    hf = min(spec.ankle_height / KICK.middle.ankle_height, 1.0)
    pf_c = np.radians(KICK.foot_chamber_deg + KICK.foot_chamber_per_height_deg * hf)
    pf_x = np.radians(KICK.foot_extension_deg + KICK.foot_extension_per_height_deg * hf)
    return (phi_l, phi_c, phi_x), (kap_l, kap_c, kx), (pf_lift, pf_c, pf_x), rel_lift


def _air_leg(plan: Plan, subject: Subject, spec: KickHeight, tm: _KickTimes, k: int, amp: float, ts: np.ndarray):
    """The air part, hip-relative, from hip and knee angles: chamber, extension, rechamber.

    Returns ankle, pitch, yaw and toe tracks over ``ts`` and the ankle's target height (m).
    """
    g = plan.geo
    hip_nom = _kicking_hip(plan, spec, tm, k, amp)
    plan.hip_nom[k] = hip_nom
    (phi_l, phi_c, phi_x), (kap_l, kap_c, kx), (pf_lift, pf_c, pf_x), rel_lift = _leg_keys(
        plan, subject, spec, hip_nom, _lift_point(plan, k), amp)
    y_home = float(plan.stance.yaws[k])
    akeys = [tm.t_off, tm.t_ch, tm.t_x, tm.t_hold, tm.t_r, tm.t_land]
    PHI = [phi_l, phi_c, phi_x, phi_x, phi_c, phi_l]
    KAP = [kap_l, kap_c, kx, kx, kap_c, kap_l]
    PF = [pf_lift, pf_c, pf_x, pf_x, pf_c, pf_lift]
    XOFF = [rel_lift[0], 0.0, 0.0, 0.0, 0.0, rel_lift[0]]
    phi = hermite_track(ts, akeys, PHI)
    kap = hermite_track(ts, akeys, KAP)
    rel = planar_leg(phi, kap, g.l1, g.l2)
    rel[:, 0] = hermite_track(ts, akeys, XOFF)
    ank_a = hip_nom + rel
    pitch_a = kap - phi + hermite_track(ts, akeys, PF)
    toe = -np.radians(KICK.toe_bend_deg)
    toe_a = hermite_track(ts, akeys, [0.0, toe, toe, toe, toe, 0.0])
    yaw_a = hermite_track(ts, akeys, [y_home, 0.0, 0.0, 0.0, 0.0, y_home])
    rel_x = planar_leg(phi_x, kx, g.l1, g.l2)
    return ank_a, pitch_a, yaw_a, toe_a, float(hip_nom[1] + rel_x[1])


def kick(subject: Subject, rng: np.random.Generator, side: str, height: str, speed: float | None = None,
         amplitude: float | None = None) -> Behaviour:
    """A front kick with the ``side`` leg to a ``height`` (``low``, ``middle``, ``high``), module docstring.

    The higher the kick, the faster and further the weight shift (larger
    APA, earlier lift-off, COM nearer the stance sole's middle) and the
    larger the stance-foot COP excursion, so the height shows in the
    footwork before the leg is up. The pelvis tilts back and the trunk leans
    back with kick height, the kicking hip turns forward; fists come up to a
    guard. A low kick's onset (weight shift, heel-off, a low forward lift)
    stays close to a small step's, the confusion the paper reports (§7).

    Target ankle heights above the floor: low 0.15 H, middle 0.37 H, high
    0.58 H (1.75 m subject: 0.26, 0.65, 1.02 m) times the square root of the
    amplitude; knee extension peaks stay below ~1000 deg/s at nominal speed
    (sub-maximal kicking; maximal front kicks reach higher, Vagner et al.,
    Sports 11(8) 141, 2023, review).
    """
    if side not in SIDES or height not in ("low", "middle", "high"):
        raise ValidationError(f"kick: side must be left/right and height low/middle/high, got {side!r}, {height!r}")
    speed = default_speed(rng, subject, speed)
    amp = default_amplitude(rng, subject, amplitude, side)
    clk = Clock(subject, rng, speed)
    spec = KICK.height(height)
    k = SIDE_INDEX[side]
    o = 1 - k
    tm = _timeline(subject, clk, spec, o)
    plan = new_plan(subject, tm.total)
    t = plan.t
    sway(plan, rng)
    keys = _com(plan, spec, tm, o, amp)
    _posture(plan, subject, spec, tm, k, amp)
    sel = t >= tm.t_heel
    ts = t[sel]
    ank_g, pitch_g, yaw_g, toe_g, (t_rise, t_pre) = _ground_foot(plan, tm, k, ts)
    ank_a, pitch_a, yaw_a, toe_a, target_height = _air_leg(plan, subject, spec, tm, k, amp, ts)
    b = pulse(ts, t_rise, tm.t_off + tm.d_lift, tm.t_r, t_pre)
    plan.ankle[sel, k] = (1 - b)[:, None] * ank_g + b[:, None] * ank_a
    plan.pitch[sel, k] = (1 - b) * pitch_g + b * pitch_a
    plan.toe[sel, k] = (1 - b) * toe_g + b * toe_a
    plan.yaw[sel, k] = (1 - b) * yaw_g + b * yaw_a
    plan.follow[sel, k] = b
    keep_clear(plan, k, sel, b)
    apa = keys[1] - plan.stance.com[[0, 2]]
    meta = {"speed": speed, "amplitude": amp, "target_ankle_height": target_height,
            "hold": tm.t_hold - tm.t_x, "duration": tm.t_back - tm.t0, "apa_x": float(apa[0]),
            "apa_z": float(apa[1])}
    return finish(plan, class_key("kick", side, height), tm.t0, tm.t_back, meta)
