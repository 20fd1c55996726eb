"""Weight transfers left, right, forward, backward and down (§4.1, §7): both feet stay planted and flat.

Sideways the COM moves 55-90 % of the way to a foot's centre (hip
load/unload strategy); forward 4.5-7.5 cm and backward 4-5.5 cm (ankle
strategy: the body tilts about the ankles; within the limits of stability,
which extend further forward than back); ``down`` is a squat-like knee bend
of 8-20 cm (x H/1.75) with the hips flexing and the trunk leaning forward
over the feet, the arms reaching forward a little. A horizontal shift takes
at least as long as the feet allow: its minimum-jerk COM path must not need
a COP (``p = x - h x''/g``) beyond 2.5 cm inside the soles, which for a
near-complete shift onto one foot is ~1 s. The constants are
:class:`~footsee.synth.behaviours.action_params.WeightTransferParams`.
"""

from __future__ import annotations

import numpy as np

from ...errors import ValidationError
from ...labels import class_key
from ..subject import Subject
from .action_params import WEIGHT_TRANSFER as WT
from .blocks import sway
from .datatypes import Behaviour, Stance
from .geometry import SIDE_INDEX, SIDE_SIGN, SIDES, geometry
from .params import GRAVITY, REFERENCE_HEIGHT
from .solve import Plan, finish
from .stance import carriage, neutral_stance, new_plan
from .tracks import Clock, default_amplitude, default_speed, hermite_track

__all__ = ["weight_transfer"]

_DIRECTIONS = ("left", "right", "forward", "backward", "down")


def _amount(rng: np.random.Generator, subject: Subject, st: Stance, direction: str, amount, amp: float):
    """The shift (m) checked, or drawn from the direction's range; returns it with the amplitude used."""
    H = geometry(subject.skeleton).H
    if amount is None:
        lo, hi = WT.amount_range(direction)
        amp = float(np.clip(amp, *WT.amplitude_clip))
        amount = float(rng.uniform(lo, hi)) * (amp if direction != "down" else amp * H / REFERENCE_HEIGHT)
        if direction in SIDES:
            k = SIDE_INDEX[direction]
            amount = float(min(amount, WT.side_max)) * abs(st.foot_centres[k][0] - st.com[0])
    amount = float(amount)
    lo_ok, hi_ok = WT.amount_valid
    if not (lo_ok <= amount <= hi_ok):
        raise ValidationError(f"weight_transfer: amount must be in [{lo_ok:g}, {hi_ok:g}] m, got {amount!r}")
    return amount, amp


def _min_duration(subject: Subject, st: Stance, direction: str, amount: float) -> float:
    """The shortest shift the feet allow (s).

    A minimum-jerk shift of the COM by ``amount`` in ``T`` puts the COP
    5.77 amount h / (g T^2) behind the COM while it speeds up and as far
    beyond it while it slows down (p = x - h x''/g): not faster than the feet
    allow, however fast the performer -- the COP stays ``WT.cop_margin``
    inside the soles (sideways: the far edges of the feet;
    antero-posteriorly: heels and toes).
    """
    g = geometry(subject.skeleton)
    m = WT.cop_margin
    edge_x = 0.5 * (st.foot_centres[0, 0] - st.foot_centres[1, 0]) + 0.5 * subject.skeleton.foot.width - m
    back = st.com[2] - (st.ankles[0, 2] + g.heel[2]) - m
    front = (st.ankles[0, 2] + g.toetip[2]) - st.com[2] - m
    room = {"left": (edge_x, edge_x - amount), "right": (edge_x, edge_x - amount),
            "forward": (back, front - amount), "backward": (front, back - amount)}.get(direction)
    if room is None:
        return 0.0
    return float(np.sqrt(WT.min_jerk_cop * amount * st.com[1] / (GRAVITY * max(min(room), WT.room_min))))


def _shift_sideways(plan: Plan, direction: str, amount: float, env: np.ndarray) -> None:
    sg = SIDE_SIGN[direction]
    plan.com[:, 0] += sg * amount * env
    plan.pelvis[:, 2] += sg * np.radians(WT.side_hip_roll_deg) * env  # the loaded hip rises a touch
    plan.chest[:, 2] += -sg * np.radians(WT.side_chest_roll_deg) * env
    plan.dy += -WT.side_dip * env


def _arms_forward(plan: Plan, f: float, elbow: float, env: np.ndarray) -> None:
    st = plan.stance
    arm, hin = carriage(plan, flexion=(f, f), elbow=(elbow,) * 2)
    plan.wrist += env[:, None, None] * (arm - st.wrists)[None]
    plan.hinge += env[:, None, None] * (hin - st.hinges)[None]


def _shift_sagittal(plan: Plan, direction: str, amount: float, env: np.ndarray) -> None:
    sg = 1.0 if direction == "forward" else -1.0
    h_com = plan.stance.com[1]
    plan.com[:, 1] += sg * amount * env
    plan.pelvis[:, 1] += sg * amount / h_com * env
    f = np.radians(WT.arm_forward_deg if sg > 0 else WT.arm_backward_deg) * plan.subject.arm_swing
    _arms_forward(plan, f, np.radians(WT.elbow_deg), env)


def _go_down(plan: Plan, depth: float, env: np.ndarray) -> None:
    H = plan.geo.H
    ratio = depth / (WT.down_reference * H / REFERENCE_HEIGHT)
    plan.dy += -depth * env
    plan.pelvis[:, 1] += np.radians(WT.down_pelvis_deg) * ratio * env
    plan.spine[:, 1] += np.radians(WT.down_spine_deg) * ratio * env
    plan.chest[:, 1] += np.radians(WT.down_chest_deg) * ratio * env
    plan.com[:, 1] += WT.down_com_forward * ratio * env
    f = np.radians(WT.down_arm_deg) * ratio * plan.subject.arm_swing
    _arms_forward(plan, f, np.radians(WT.down_elbow_deg) * ratio, env)


def weight_transfer(subject: Subject, rng: np.random.Generator, direction: str, amount: float | None = None,
                    speed: float | None = None, hold: float | None = None) -> Behaviour:
    """Shift the weight ``left``, ``right``, ``forward``, ``backward`` or ``down``, hold, come back.

    See the module docstring for the sizes and the pace.

    Parameters
    ----------
    amount
        The shift (m): COM displacement, or the pelvis drop for ``down``.
    speed
        Default log-uniform in [0.4, 1.3]: slow transfers too (the paper misses
        slow downward transfers, §7).
    hold
        Seconds in the shifted pose (default 0.4-2.0 s x ``hold_scale``).
    """
    if direction not in _DIRECTIONS:
        raise ValidationError(f"weight_transfer: direction must be one of {_DIRECTIONS}, got {direction!r}")
    if speed is None:
        speed = float(np.exp(rng.uniform(np.log(WT.speed[0]), np.log(WT.speed[1]))))
    speed = default_speed(rng, subject, speed)
    clk = Clock(subject, rng, speed)
    st = neutral_stance(subject)
    amp = default_amplitude(rng, subject, None, direction if direction in SIDES else None)
    amount, amp = _amount(rng, subject, st, direction, amount, amp)
    if hold is None:
        hold = float(rng.uniform(*WT.hold)) * subject.hold_scale
    hold = float(hold)
    t0 = clk.lead()
    t_min = _min_duration(subject, st, direction, amount)
    nominal = WT.shift_duration if direction != "down" else WT.down_duration
    d_go = max(clk.d(nominal), t_min)
    t_a = t0 + d_go
    t_b = t_a + hold
    t_c = t_b + max(clk.d(nominal), t_min)
    total = t_c + clk.lead()
    plan = new_plan(subject, total)
    sway(plan, rng)
    env = hermite_track(plan.t, [t0, t_a, t_b, t_c], [0.0, 1.0, 1.0, 0.0])
    if direction in SIDES:
        _shift_sideways(plan, direction, amount, env)
    elif direction in ("forward", "backward"):
        _shift_sagittal(plan, direction, amount, env)
    else:
        _go_down(plan, amount, env)
    meta = {"speed": speed, "amount": amount, "amplitude": amp, "hold": hold, "duration": t_c - t0}
    return finish(plan, class_key("weight-transfer", "-", direction), t0, t_c, meta)
