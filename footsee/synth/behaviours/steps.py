"""Steps forward, backward, left and right with either leading foot, then back to stance (§4.1, §7).

Step initiation as measured on force plates (Brenière & Do 1986, 1991;
Crenna & Frigo 1991; Jian et al. 1993; Lyon & Day 1997; reviews: Yiou et
al. 2012, 2017). The designed COP
(:func:`~footsee.synth.behaviours.pendulum.pendulum_com`) first moves toward
the swing foot -- loading it, which propels the COM toward the stance foot
-- and, antero-posteriorly, *opposite* to the step (backward for a forward
step, forward for a backward one; not at all for an open side step): that
is what starts the COM moving the right way before toe-off. Around swing
heel-off (0.3 s at tempo 1) the COP crosses to the stance foot, the swing
foot leaves at ~0.5 s (heel first with a push-off forward, nearly flat
backward and sideways), the COM, propelled toward the stance foot, falls
back toward the swing side while the foot is in the air (an open side step
falls toward the step, and the wider the step the smaller the sideways APA,
Lyon & Day 1997; a cross-over step carries the body over the stance foot
instead), the COP rolls along the stance foot in the direction of travel,
and the foot lands ~0.85 s after the first COP change (heel first forward,
forefoot first backward and sideways). The landing foot takes the load, the
COP passes beyond the final COM to stop it with 0.55-0.75 of the weight on
the new foot; the pose is held; then the same back to stance. The step's
single support is therefore dynamic, not quasi-static: the COM lies between
the feet, and the extrapolated COM (Hof et al. 2005) is inside the new base
of support when the foot lands. The constants are
:class:`~footsee.synth.behaviours.action_params.StepParams`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ValidationError
from ...labels import class_key
from ...pressure import PAPER_PAD
from ..legik import hip_drop_for_reach, reach_for_flexion
from ..subject import Subject
from .action_params import STEP
from .blocks import arms_to, sway, swing
from .datatypes import Behaviour, Stance
from .geometry import SIDE_INDEX, SIDE_SIGN, SIDES, Geometry, foot_rotation, geometry, sole_middle
from .params import REFERENCE_HEIGHT
from .pendulum import pendulum_com
from .solve import Plan, finish
from .stance import carriage, neutral_stance, new_plan
from .tracks import Clock, default_speed, pulse

__all__ = ["step"]

_BACK_KIND = {"forward": "backward", "backward": "forward", "side": "side"}


@dataclass(frozen=True)
class _Target:
    """Where the step goes: the leading ankle's new place and yaw, the step length, the weight's target."""

    a1: np.ndarray
    y1: float
    distance: float
    cross: bool
    kind: str  # forward, backward or side (by the travel)
    S: np.ndarray  # the stance sole's middle (xz)
    mid: np.ndarray  # the COM on the displaced stance (xz)
    settle: float  # nominal settling (s)
    slow: float  # the return's unloading is this much slower


@dataclass(frozen=True)
class _StepTimes:
    t0: float
    t_ho: float
    t_off: float
    t_land: float
    t_flat: float
    t_b: float
    t_w: float
    t_hold: float
    t_ho2: float
    t_off2: float
    t_land2: float
    t_flat2: float
    t_b2: float
    t_end: float
    total: float


def _landing_place(st: Stance, g: Geometry, k: int, side: str, direction: str, distance: float):
    """The leading ankle's new place and yaw and the step length, kept on the pad (cross-overs in front)."""
    o = 1 - k
    sg = SIDE_SIGN[side]
    H = g.H
    half_w, half_d = 0.5 * PAPER_PAD.width - STEP.pad_margin, 0.5 * PAPER_PAD.depth - STEP.pad_margin
    a_home = st.ankles[k].copy()
    y_home = float(st.yaws[k])
    foot_pts = foot_rotation(np.array([y_home] * 2), np.zeros(2)).apply(np.stack([g.heel, g.toetip]))
    cross = direction in ("left", "right") and direction != side
    a1 = a_home.copy()
    y1 = y_home
    if direction == "forward":
        distance = min(distance, STEP.distance_max, half_d - (a_home[2] + foot_pts[1, 2]))
        a1[2] += distance
    elif direction == "backward":
        distance = min(distance, STEP.distance_max, half_d + (a_home[2] + foot_pts[0, 2]))
        a1[2] -= distance
    elif not cross:
        distance = min(distance, half_w - abs(a_home[0]) - 0.5 * g.sk.foot.width)
        a1[0] += sg * distance
    else:
        # Cross-over in front: the foot lands beyond the stance foot, clear of it.
        a_o = st.ankles[o]
        a1[0] = a_o[0] - sg * (STEP.cross_clearance * g.sk.foot.width + STEP.cross_clearance_offset)
        a1[2] = a_o[2] + STEP.cross_ahead * H / REFERENCE_HEIGHT
        y1 = STEP.cross_yaw * y_home
        distance = float(abs(a1[0] - a_home[0]))
    return a1, y1, distance, cross


def _travel_kind(fwd_travel: float) -> str:
    """``forward``, ``backward`` or ``side``, by how far the leading foot travels along the facing."""
    if fwd_travel > STEP.travel_threshold:
        return "forward"
    return "backward" if fwd_travel < -STEP.travel_threshold else "side"


def _target(st: Stance, g: Geometry, k: int, a1: np.ndarray, y1: float, cross: bool, lam: float):
    """Where the weight goes: ``lam`` of it onto the new foot, the COM keeping its place relative to the
    feet of quiet standing (ahead of the soles' middles, lateral bias); the settling and the return's pace."""
    o = 1 - k
    c0 = st.com[[0, 2]]
    a_home, y_home = st.ankles[k], float(st.yaws[k])
    S, N, home = sole_middle(g, st.ankles[o], st.yaws[o]), sole_middle(g, a1, y1), sole_middle(g, a_home, y_home)
    offset = c0 - 0.5 * (S + home)
    mid = (1 - lam) * S + lam * N + offset
    settle = STEP.settle + STEP.settle_per_metre * max(abs(mid[0] - c0[0]) - STEP.settle_free, 0.0)
    # Back from a wide stance the weight has further to go onto the stance foot before the foot can
    # leave: the pendulum's time for a shift grows with the square root of its length.
    slow = float(np.sqrt(max(np.linalg.norm(mid - S) / max(np.linalg.norm(c0 - S), 1e-3), 1.0)))
    if cross:  # and the crossed foot is unloaded from beyond the stance foot
        slow = max(slow, STEP.cross_slow)
    return S, mid, settle, slow


def _timeline(clk: Clock, tg: _Target, hold: float) -> _StepTimes:
    """Key times (tempo 1, speed 1: the gait-initiation timing of :class:`StepParams`)."""
    t0 = clk.lead()
    t_ho = t0 + clk.d(STEP.heel_off)
    t_off = t_ho + clk.d(STEP.toe_off - STEP.heel_off)
    d_sw = (STEP.swing + STEP.swing_per_metre * max(tg.distance - STEP.swing_reference, 0.0)
            + (STEP.swing_cross if tg.cross else 0.0))
    t_land = t_off + clk.d(d_sw)
    t_flat = t_land + clk.d(STEP.flat_duration)
    t_b = t_land + clk.d(STEP.brake)
    t_w = t_land + clk.d(tg.settle)
    t_hold = t_w + hold
    t_ho2 = t_hold + clk.d(STEP.heel_off * tg.slow)
    t_off2 = t_ho2 + clk.d((STEP.toe_off - STEP.heel_off) * tg.slow)
    t_land2 = t_off2 + clk.d(d_sw - STEP.return_swing_shorter)
    t_flat2 = t_land2 + clk.d(STEP.flat_duration)
    t_b2 = t_land2 + clk.d(STEP.brake)
    t_end = t_land2 + clk.d(tg.settle)
    total = t_end + clk.lead()
    return _StepTimes(t0, t_ho, t_off, t_land, t_flat, t_b, t_w, t_hold, t_ho2, t_off2, t_land2, t_flat2, t_b2,
                      t_end, total)


def _com(plan: Plan, tg: _Target, tm: _StepTimes, k: int) -> np.ndarray:
    """The COM from the designed COP: APA, transfer to the stance foot, roll along it, the landing foot
    takes the load; the same back. Returns the outward COP keys (the APA is key 1)."""
    st, t = plan.stance, plan.t
    o = 1 - k
    c0 = st.com[[0, 2]]
    sc = plan.geo.H / REFERENCE_HEIGHT
    u = np.array([np.sin(st.yaws[o]), np.cos(st.yaws[o])])  # the stance foot's heel-to-toe axis (xz)
    # Stance-foot COP: medial of the sole's middle by stance_medial, along the foot from the
    # quiet-standing COP's place on it by stance_roll.
    S, mid = tg.S, tg.mid
    base = S + (c0[1] - S[1]) / u[1] * u + SIDE_SIGN[SIDES[k]] * STEP.stance_medial * sc * np.array([1.0, 0.0])
    r1, r2 = STEP.stance_roll(tg.kind)
    q1, q2 = STEP.stance_roll(_BACK_KIND[tg.kind])
    h = float(st.com[1])

    def segment(times, keys):
        """COM (T, 2) and COP keys of one weight transfer by a step, from rest to rest (APA, braking solved)."""
        com, _, solved = pendulum_com(t, times, np.asarray(keys, dtype=float), (1, 4), h)
        return com, solved

    # Keys: onset, APA (swing heel-off), toe-off, landing, the landing foot takes the load, settled.
    com_a, keys_a = segment([tm.t0, tm.t_ho, tm.t_off, tm.t_land, tm.t_b, tm.t_w],
                            [c0, c0, base + r1 * sc * u, base + r2 * sc * u, mid, mid])
    com_b, _ = segment([tm.t_hold, tm.t_ho2, tm.t_off2, tm.t_land2, tm.t_b2, tm.t_end],
                       [mid, mid, base + q1 * sc * u, base + q2 * sc * u, c0, c0])
    plan.com += (com_a - c0) + (com_b - mid)
    return keys_a


def _feet(plan: Plan, clk: Clock, tg: _Target, tm: _StepTimes, side: str, clearance: float) -> None:
    """The two swings: out, and back home. A forward step pushes off (the heel rises from the end of the
    APA, Jian et al. 1993); backward and sideways the unloaded foot is lifted nearly flat."""
    k = SIDE_INDEX[side]
    a_home, y_home = plan.stance.ankles[k].copy(), float(plan.stance.yaws[k])
    back_kind = _BACK_KIND[tg.kind]
    landing, land_deg = getattr(STEP, f"landing_{tg.kind}")
    back_landing, back_deg = getattr(STEP, f"return_{tg.kind}")

    def heel(kd, ho, off):
        if kd == "forward":
            return ho, np.radians(STEP.push_off_deg)
        return max(ho, off - clk.d(STEP.flat_lift_lead)), np.radians(STEP.flat_lift_deg)
    t_heel, rise = heel(tg.kind if not tg.cross else "side", tm.t_ho, tm.t_off)
    t_heel2, rise2 = heel(back_kind if not tg.cross else "side", tm.t_ho2, tm.t_off2)
    swing(plan, side, t_heel, tm.t_off, tm.t_land, tm.t_flat, tg.a1, tg.y1, clearance, rise, landing,
          np.radians(land_deg))
    swing(plan, side, t_heel2, tm.t_off2, tm.t_land2, tm.t_flat2, a_home, y_home, clearance, rise2, back_landing,
          np.radians(back_deg))


def _posture(plan: Plan, tm: _StepTimes, k: int, disp: np.ndarray, cross: bool) -> None:
    """Pelvis and trunk: the stance side dips in single support, the leading hip turns with a forward step.

    The displaced stance is wider or longer: the pelvis comes down so that
    the landing leg meets the floor with the knee still bent (~12 deg at
    contact, Winter 2009 gait data), not straight -- a straight-knee landing
    would snap the knee's angular velocity to zero.
    """
    t, g, st, H = plan.t, plan.geo, plan.stance, plan.geo.H
    sg = SIDE_SIGN[SIDES[k]]
    c0 = st.com[[0, 2]]
    single1 = pulse(t, tm.t0, tm.t_off, tm.t_flat, tm.t_w)
    single2 = pulse(t, tm.t_hold, tm.t_off2, tm.t_flat2, tm.t_end)
    single = single1 + single2
    out = pulse(t, tm.t_off, tm.t_flat, tm.t_hold, tm.t_flat2)
    plan.dy += -STEP.single_dip * H / REFERENCE_HEIGHT * single - STEP.apart_dip * out
    est = st.pelvis + np.column_stack([plan.com[:, 0] - c0[0], plan.dy, plan.com[:, 1] - c0[1]])
    i_l, i_r = plan.frame(tm.t_land), plan.frame(tm.t_off2)
    need = hip_drop_for_reach(est[i_l:i_r + 1] + g.hip_off[k], plan.ankle[i_l:i_r + 1, k],
                              reach_for_flexion(g.l1, g.l2, np.radians(STEP.landing_knee_deg)))
    plan.dy += -float(need.max(initial=0.0)) * pulse(t, tm.t_off, tm.t_land, tm.t_off2, tm.t_land2)
    plan.pelvis[:, 2] += -sg * np.radians(STEP.pelvis_roll_deg) * single  # pelvis drops on the swing side
    plan.chest[:, 2] += sg * np.radians(STEP.chest_roll_deg) * single
    plan.pelvis[:, 0] += -sg * np.radians(STEP.pelvis_yaw_deg) * (disp[2] / STEP.yaw_reference) * out
    plan.chest[:, 0] += sg * np.radians(STEP.chest_yaw_deg) * (disp[2] / STEP.yaw_reference) * out
    plan.pelvis[:, 0] += (-np.radians(STEP.cross_yaw_deg) * sg if cross else 0.0) * out
    plan.pelvis[:, 1] += np.radians(STEP.pelvis_pitch_deg) * np.sign(disp[2]) * out


def _arms(plan: Plan, tm: _StepTimes, k: int, disp: np.ndarray) -> None:
    """Arms abduct a little for balance, the opposite arm swings forward with a forward step."""
    st = plan.stance
    o = 1 - k
    sw = plan.subject.arm_swing
    fz = float(np.clip(disp[2] / STEP.arm_reference, -1.0, 1.0))
    flex = np.zeros(2)
    flex[o] = np.radians(STEP.arm_forward_deg) * sw * fz
    flex[k] = -np.radians(STEP.arm_back_deg) * sw * fz
    abd = np.radians(np.array([STEP.arm_abduction_deg] * 2)) * sw
    elb = np.radians(np.array([STEP.elbow_deg] * 2)) * sw
    a = STEP.arm_settled
    swung = carriage(plan, abd, flex, elb)
    half = carriage(plan, a * abd, a * flex, a * elb)
    neutral = (st.wrists, st.hinges)
    arms_to(plan, [tm.t0, tm.t_off, tm.t_w, tm.t_hold, tm.t_land2, tm.t_end],
            [neutral, swung, half, half, swung, neutral])


def _draw_distance(rng: np.random.Generator, subject: Subject, side: str, direction: str, distance) -> float:
    """``distance`` checked, or drawn from the direction's range (x sqrt(amplitude x side factor) x H/1.75)."""
    if distance is None:
        lo, hi = STEP.distance_range(direction)
        H = geometry(subject.skeleton).H
        scale = np.sqrt(subject.amplitude * subject.side_scale(side))
        distance = float(rng.uniform(lo, hi)) * scale * H / REFERENCE_HEIGHT
    distance = float(distance)
    lo_ok, hi_ok = STEP.distance_valid
    if not (lo_ok <= distance <= hi_ok):
        raise ValidationError(f"step: distance must be in [{lo_ok:g}, {hi_ok:g}] m, got {distance!r}")
    return distance


def step(subject: Subject, rng: np.random.Generator, side: str, direction: str, distance: float | None = None,
         speed: float | None = None, hold: float | None = None) -> Behaviour:
    """A step with the ``side`` foot leading in ``direction``, then back to stance (module docstring).

    Directions: ``forward``/``backward`` along the facing direction;
    ``left``/``right`` sideways. A sideways step toward the leading foot's
    own side is an open step; toward the other side (``step/right/left``) it
    is a cross-over step in front of the stance foot.

    Parameters
    ----------
    distance
        Ankle displacement (m). Default: uniform in [0.15, 0.25] m forward,
        [0.14, 0.22] m backward, [0.14, 0.24] m open sideways (times
        ``sqrt(amplitude x side factor) x H / 1.75``); clamped to 0.25 m forward/backward and to keep
        the foot on the pad (0.81 m front to back, 1.016 m wide, less 2 cm).
    hold
        Seconds on the displaced stance (default 0.15-0.6 s x ``hold_scale``).
    """
    dirs = ("forward", "backward", "left", "right")
    if side not in SIDES or direction not in dirs:
        raise ValidationError(f"step: side must be left/right and direction one of {dirs}, got {side!r}, {direction!r}")
    speed = default_speed(rng, subject, speed)
    clk = Clock(subject, rng, speed)
    k = SIDE_INDEX[side]
    st = neutral_stance(subject)
    g = geometry(subject.skeleton)
    distance = _draw_distance(rng, subject, side, direction, distance)
    a1, y1, distance, cross = _landing_place(st, g, k, side, direction, distance)
    disp = a1 - st.ankles[k]
    clearance = ((STEP.clearance + STEP.clearance_spread * rng.random()) * g.H / REFERENCE_HEIGHT
                 + (STEP.clearance_cross if cross else 0.0))
    if hold is None:
        hold = float(rng.uniform(*STEP.hold)) * subject.hold_scale
    hold = float(hold)
    lam = float(rng.uniform(*STEP.new_foot_share))
    S, mid, settle, slow = _target(st, g, k, a1, y1, cross, lam)
    tg = _Target(a1, y1, distance, cross, _travel_kind(disp[2]), S, mid, settle, slow)
    tm = _timeline(clk, tg, hold)
    plan = new_plan(subject, tm.total)
    sway(plan, rng)
    keys_a = _com(plan, tg, tm, k)
    _feet(plan, clk, tg, tm, side, clearance)
    _posture(plan, tm, k, disp, cross)
    _arms(plan, tm, k, disp)
    apa = keys_a[1] - st.com[[0, 2]]
    meta = {"speed": speed, "distance": distance, "hold": hold, "duration": tm.t_end - tm.t0,
            "amplitude": float(np.sqrt(subject.amplitude * subject.side_scale(side))), "clearance": float(clearance),
            "displacement_x": float(disp[0]), "displacement_z": float(disp[2]), "crossover": bool(cross),
            "apa_x": float(apa[0]), "apa_z": float(apa[1])}
    return finish(plan, class_key("step", side, direction), tm.t0, tm.t_end, meta)
