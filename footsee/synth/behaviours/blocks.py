"""Building blocks of the plans: postural sway, a foot's swing, keeping a foot clear, arm keys, the guard."""

from __future__ import annotations

import numpy as np
from scipy.ndimage import gaussian_filter1d, maximum_filter1d
from scipy.signal import butter, sosfiltfilt

from .datatypes import RATE
from .geometry import SIDE_INDEX, SIDE_SIGN, SIDES, Geometry, foot_rotation, rx
from .params import GUARD, SWAY, SWING
from .solve import Plan
from .tracks import hermite_track, ramp

__all__ = ["sway", "swing", "sole_heights", "keep_clear", "guard_targets", "arms_to"]


def sway(plan: Plan, rng: np.random.Generator, scale: float = 1.0, taper: float = SWAY.taper) -> None:
    """Add quiet-standing sway: low-pass filtered noise on the COM (ML = x, AP = z), tapered at the ends.

    The COM of healthy young adults sways a few millimetres RMS, more
    antero-posteriorly than medio-laterally, with its power below ~1 Hz
    (Prieto et al. 1996 for the COP; the COM is a low-passed version of it,
    Winter 1995). Noise through a 2nd-order Butterworth low-pass at
    ``subject.sway_frequency`` (applied forward and backward) is normalised
    to ``subject.sway_ap`` / ``sway_ml`` times a per-take factor in
    [0.85, 1.15]. The AP sway is an ankle strategy (the whole body tilts
    about the ankles, ``pitch = x_ap / h_com``), the ML one a hip
    load/unload strategy (the pelvis translates, the trunk stays upright).
    """
    s = plan.subject
    T = plan.T
    pad = int(SWAY.filter_padding * RATE)
    sos = butter(SWAY.filter_order, s.sway_frequency, fs=RATE, output="sos")
    noise = sosfiltfilt(sos, rng.standard_normal((T + 2 * pad, 2)), axis=0)[pad:pad + T]
    noise -= noise.mean(axis=0)
    rms = np.sqrt(np.mean(noise ** 2, axis=0))
    factor = rng.uniform(*SWAY.take_factor, size=2)
    noise *= np.array([s.sway_ml, s.sway_ap]) * factor * scale / np.maximum(rms, 1e-12)
    tt = min(taper, 0.5 * plan.t[-1])
    w = ramp(plan.t, 0.0, tt) * (1.0 - ramp(plan.t, plan.t[-1] - tt, plan.t[-1])) if tt > 0 else np.zeros(T)
    noise *= w[:, None]
    plan.com += noise
    h_com = plan.stance.com[1]
    plan.pelvis[:, 1] += noise[:, 1] / h_com


def swing(plan: Plan, side: str, t_heel: float, t_off: float, t_land: float, t_flat: float,
           end_ankle: np.ndarray, end_yaw: float, clearance: float, heel_rise: float,
           landing: str, land_pitch: float) -> None:
    """Write one swing of a foot: heel-off about the ball, toe-off, swing, landing, foot flat.

    The foot starts planted where the plan has it at ``t_heel``. ``landing``
    is ``"heel"`` (heel strike, foot pitched toes-up by ``land_pitch``) or
    ``"ball"`` (forefoot first, heel up by ``land_pitch``). Rise after toe-off
    and descent before contact are vertical, so a site meets the floor
    without sliding. From ``t_heel`` on, the foot ends planted at
    ``end_ankle``/``end_yaw``.
    """
    g = plan.geo
    k = SIDE_INDEX[side]
    i0 = plan.frame(t_heel)
    a0 = plan.ankle[i0, k].copy()
    y0 = float(plan.yaw[i0, k])
    ball0 = a0 + foot_rotation(np.array([y0]), np.zeros(1)).apply(g.mtp)[0]
    a1 = np.asarray(end_ankle, dtype=float).copy()
    a1[1] = g.ankle_h
    pv_land = g.heel if landing == "heel" else g.mtp
    p_land = -abs(land_pitch) if landing == "heel" else abs(land_pitch)
    toe_land = 0.0 if landing == "heel" else -abs(land_pitch)
    land_pt = a1 + foot_rotation(np.array([end_yaw]), np.zeros(1)).apply(pv_land)[0]
    # Key times: heel-off start, toe-off, rise, apex, pre-landing, contact, flat.
    dt = t_land - t_off
    t_rise = t_off + SWING.rise_at * dt
    t_apex = t_off + SWING.apex_at * dt
    t_pre = t_off + SWING.descent_at * dt
    hover = min(SWING.hover_fraction * clearance, SWING.hover_max)
    apex = 0.5 * (a0 + a1)
    apex[1] = g.ankle_h + clearance
    v_apex = (a1 - a0) / dt * SWING.apex_speed
    v_apex[1] = 0.0
    up = np.array([0.0, hover, 0.0])
    v_up = np.array([0.0, hover / (SWING.rise_at * dt) * SWING.rise_speed, 0.0])
    times = [t_heel, t_off, t_rise, t_apex, t_pre, t_land, t_flat]
    P = [ball0, ball0, ball0 + up, apex, land_pt + up, land_pt, land_pt]
    V = [np.zeros(3), np.zeros(3), v_up, v_apex, -v_up, np.zeros(3), np.zeros(3)]
    OFF = [g.mtp, g.mtp, g.mtp, np.zeros(3), pv_land, pv_land, pv_land]
    PITCH = [0.0, heel_rise, heel_rise, 0.5 * (heel_rise + p_land) * SWING.apex_pitch, p_land, p_land, 0.0]
    TOE = [0.0, -heel_rise, -heel_rise, 0.0, toe_land, toe_land, 0.0]
    YAW = [y0, y0, y0, 0.5 * (y0 + end_yaw), end_yaw, end_yaw, end_yaw]
    sel = plan.t >= t_heel
    t = plan.t[sel]
    pp = hermite_track(t, times, np.array(P), np.array(V))
    off = hermite_track(t, times, np.array(OFF))
    # The foot keeps rolling through contact (pitch and toe bend already moving toward flat when
    # the pivot touches down), so the ankle's descent -- and the knee -- do not stop dead at contact.
    roll = SWING.roll_through / (t_flat - t_land)
    pitch = hermite_track(t, times, PITCH, [0.0, 0.0, 0.0, 0.0, 0.0, -roll * p_land, 0.0])
    yaw = hermite_track(t, times, YAW)
    plan.ankle[sel, k] = pp - foot_rotation(yaw, pitch).apply(off)
    plan.pitch[sel, k] = pitch
    plan.toe[sel, k] = hermite_track(t, times, TOE, [0.0, 0.0, 0.0, 0.0, 0.0, -roll * toe_land, 0.0])
    plan.yaw[sel, k] = yaw


def sole_heights(g: Geometry, ankle: np.ndarray, yaw: np.ndarray, pitch: np.ndarray, toe: np.ndarray) -> np.ndarray:
    """Heights ``(T, 3)`` of the heel, ball and toe tip of a foot posed by ankle position, yaw, pitch, toe bend."""
    Rf = foot_rotation(yaw, pitch)
    Rt = Rf * rx(toe)
    heel = ankle + Rf.apply(g.heel)
    mtp = ankle + Rf.apply(g.mtp)
    ball = mtp + Rt.apply(g.ball - g.mtp)
    tip = mtp + Rt.apply(g.toetip - g.mtp)
    return np.stack([heel[:, 1], ball[:, 1], tip[:, 1]], axis=1)


def keep_clear(plan: Plan, k: int, sel: np.ndarray, weight: np.ndarray, margin: float = SWING.clear_margin) -> None:
    """Raise a foot's airborne path smoothly wherever its planned sole would come within ``margin`` of the floor.

    ``weight`` (0 on the floor phases, 1 in the air) scales the correction, so
    contacts are untouched; two passes cover partly airborne frames.
    """
    g = plan.geo
    for _ in range(SWING.clear_passes):
        h = sole_heights(g, plan.ankle[sel, k], plan.yaw[sel, k], plan.pitch[sel, k], plan.toe[sel, k]).min(axis=1)
        short = np.maximum(margin - h, 0.0) / np.maximum(weight, SWING.clear_weight_floor)
        need = np.where(weight > SWING.clear_weight, short, 0.0)
        if not np.any(need > 0):
            return
        w = SWING.clear_frames
        lift = gaussian_filter1d(maximum_filter1d(need, size=2 * w + 1, mode="nearest"), sigma=w / 3.0,
                                 mode="nearest", truncate=3.0)
        plan.ankle[sel, k, 1] += weight * lift


def guard_targets(plan: Plan) -> np.ndarray:
    """Wrist targets (chest frame) of a fists-up guard: in front of the lower face."""
    H = plan.geo.H
    gh = plan.subject.guard_height
    out = np.zeros((2, 3))
    for k, side in enumerate(SIDES):
        out[k] = [SIDE_SIGN[side] * GUARD.lateral * H, (GUARD.height + GUARD.height_per_guard * gh) * H,
                  GUARD.forward * H]
    return out


def arms_to(plan: Plan, times, poses) -> None:
    """Arms through keys from ``times[0]`` on: ``poses`` is a list of (wrists (2, 3), hinges (2, 3))."""
    sel = plan.t >= times[0]
    w = np.array([p[0] for p in poses]).reshape(len(times), -1)
    h = np.array([p[1] for p in poses]).reshape(len(times), -1)
    plan.wrist[sel] = hermite_track(plan.t[sel], times, w).reshape(-1, 2, 3)
    plan.hinge[sel] = hermite_track(plan.t[sel], times, h).reshape(-1, 2, 3)

