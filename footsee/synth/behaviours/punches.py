"""Straight punches, low / middle / high, with either arm (§4.1, §7).

Both fists come up to a guard, the punching arm extends to the target
(elbow about 30 deg short of straight) while the torso twists the punching
shoulder forward and the weight shifts slightly forward and toward the
other foot, then it retracts and the arms come down. The feet stay planted;
the footwork differs only subtly between heights: a low punch bends the
knees and leans the trunk, middle and high differ by the arm alone (the
paper's middle/high confusion, §7). The constants are
:class:`~footsee.synth.behaviours.action_params.PunchParams`.
"""

from __future__ import annotations

import numpy as np

from ...errors import ValidationError
from ...labels import class_key
from ..subject import Subject
from .action_params import PUNCH, PunchHeight
from .blocks import arms_to, guard_targets, sway
from .datatypes import Behaviour
from .geometry import SIDE_INDEX, SIDE_SIGN, SIDES
from .solve import Plan, finish
from .stance import new_plan
from .tracks import Clock, default_amplitude, default_speed, hermite_track

__all__ = ["punch"]


def _timeline(subject: Subject, clk: Clock) -> tuple[float, ...]:
    """Onset, guard up, set, extended, held, retracted, pause, arms down, and the total (s)."""
    t0 = clk.lead()
    t_g = t0 + clk.d(PUNCH.guard_duration)
    t_s = t_g + clk.d(PUNCH.set_duration)
    t_x = t_s + clk.d(PUNCH.extend_duration)
    t_h = t_x + clk.d(PUNCH.hold_duration) * subject.hold_scale
    t_r = t_h + clk.d(PUNCH.retract_duration)
    t_p = t_r + clk.d(PUNCH.pause_duration)
    t_n = t_p + clk.d(PUNCH.down_duration)
    total = t_n + clk.lead()
    return t0, t_g, t_s, t_x, t_h, t_r, t_p, t_n, total


def _arms(plan: Plan, spec: PunchHeight, k: int, amp: float, times) -> None:
    """Guard, the punching fist out along its aim and back, the other fist pulled back a little."""
    g, st, H = plan.geo, plan.stance, plan.geo.H
    sg = SIDE_SIGN[SIDES[k]]
    gt = guard_targets(plan)
    sh = g.clav_off[k] + g.sh_off[k]
    az = np.radians(PUNCH.aim_inward_deg)  # toward the midline
    el = np.radians(spec.wrist_elevation_deg)
    reach = PUNCH.reach * (g.lu + g.lf) * min(amp, 1.0)
    dirv = np.array([-sg * np.sin(az) * np.cos(el), np.sin(el), np.cos(az) * np.cos(el)])
    ext = gt.copy()
    ext[k] = sh + reach * dirv
    ext[1 - k, 2] -= PUNCH.other_fist_back * H  # the other fist pulls back a little
    neutral, gp, xp = (st.wrists, st.hinges), (gt, st.hinges), (ext, st.hinges)
    arms_to(plan, list(times), [neutral, gp, gp, xp, xp, gp, gp, neutral])


def punch(subject: Subject, rng: np.random.Generator, side: str, height: str, speed: float | None = None,
          amplitude: float | None = None) -> Behaviour:
    """A straight punch with the ``side`` arm to a ``height`` (``low``: belly, ``middle``: chest, ``high``: face).

    See the module docstring for the phases.
    """
    if side not in SIDES or height not in ("low", "middle", "high"):
        raise ValidationError(f"punch: side must be left/right and height low/middle/high, got {side!r}, {height!r}")
    speed = default_speed(rng, subject, speed)
    amp = default_amplitude(rng, subject, amplitude, side)
    clk = Clock(subject, rng, speed)
    spec = getattr(PUNCH, height)
    k = SIDE_INDEX[side]
    sg = SIDE_SIGN[side]
    t0, t_g, t_s, t_x, t_h, t_r, t_p, t_n, total = _timeline(subject, clk)
    plan = new_plan(subject, total)
    t, H = plan.t, plan.geo.H
    sway(plan, rng)
    _arms(plan, spec, k, amp, (t0, t_g, t_s, t_x, t_h, t_r, t_p, t_n))
    # ---- torso twist, lean, slight weight shift
    env = hermite_track(t, [t_s, t_x, t_h, t_r + 0.5 * (t_p - t_r), t_n], [0.0, 1.0, 1.0, PUNCH.twist_residue, 0.0])
    plan.pelvis[:, 0] += -sg * np.radians(spec.pelvis_yaw_deg) * env * amp
    plan.chest[:, 0] += -sg * np.radians(spec.chest_yaw_deg) * env * amp
    plan.spine[:, 1] += 0.5 * np.radians(spec.trunk_lean_deg) * env
    plan.chest[:, 1] += 0.5 * np.radians(spec.trunk_lean_deg) * env
    # The whole body moves more slowly than the arm: the weight shifts forward and toward the other
    # foot and the knees bend while the fists come up and the arm extends, and back (as fast as
    # the arm's 0.2 s the shift would need the COP far outside the feet, p = x - h x''/g; from
    # the guard on it keeps the COP within the soles).
    body = hermite_track(t, [t_g, t_h, t_n], [0.0, 1.0, 0.0])
    plan.dy += -spec.pelvis_drop * H * body
    shift = np.array([-sg * PUNCH.com_lateral * H, spec.com_forward * H]) * amp
    plan.com += body[:, None] * shift
    meta = {"speed": speed, "amplitude": amp, "hold": t_h - t_x, "duration": t_n - t0,
            "wrist_elevation": float(spec.wrist_elevation_deg)}
    return finish(plan, class_key("punch", side, height), t0, t_n, meta)
