"""The pieces around a real take: the quiet hold with postural sway, and the blends into and out of the take.

* **Quiet hold** (:func:`hold`). The standing pose held with postural sway
  as an inverted pendulum about the ankles: the whole body (root position
  and orientation) is turned about the horizontal axes through the midpoint
  of the ankles by ``theta = x_com / h_com``, where ``x_com`` is low-passed
  noise (2nd-order Butterworth at 0.4 Hz, zero phase) of RMS 5 mm
  antero-posterior and 3 mm medio-lateral times a per-session factor in
  [0.85, 1.15] (Prieto et al. 1996: a few mm of sway, AP > ML, power below
  ~1 Hz; the values of :class:`footsee.synth.subject.Subject`). The feet are
  then put back exactly (ankle position and foot rotation) by leg IK every
  frame, so they do not slide. The sway tapers to zero over 0.8 s towards
  the blend.
* **Blends** (:func:`blend`). Over ``blend`` seconds (default 0.4 s) the
  pose moves from the quiet pose ``Q`` to the take: frame ``u`` in [0, 1) of
  the blend is ``slerp(Q, X(t), smoothstep(u))`` per joint (root: lerp),
  where ``X(t)`` is the take's boundary frame extrapolated with its own
  velocity to the blend's time ``t`` (< 0 before the take, > 0 after). The
  smoothstep has zero slope at both ends, so position and velocity are
  continuous where the hold ends (velocity 0) and where the take begins (the
  take's velocity). The ankles and feet are blended the same way (the ankle
  kept at least at its flat-foot height) and imposed by leg IK, so a foot
  planted in both ``Q`` and the take stays planted and a foot that the take
  has in the air lifts off smoothly. Blending out is the mirror image in time.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import butter, sosfiltfilt
from scipy.spatial.transform import Rotation

from ...errors import ValidationError
from ...motion import Motion
from ..anthropometry import center_of_mass
from .leg_ik import SIDES, leg_ik, unit
from .params import CompositionParams

__all__ = ["hold", "extrapolate", "blend"]

#: Lowest COM height over the ankles (m) the sway's tilt is computed with (a crouched take's guard).
MIN_PENDULUM_HEIGHT = 0.3

#: The blended ankle stays at least at its flat-foot height less this (m): it may not sink into the floor.
ANKLE_SINK_TOLERANCE = 0.005


def _sway_noise(rng: np.random.Generator, T: int, rate: float, p: CompositionParams) -> np.ndarray:
    """``(T, 2)`` zero-mean low-passed noise of the sway's RMS (ML, AP) times a per-session factor."""
    pad = int(4 * rate)
    sos = butter(2, p.sway_frequency, fs=rate, output="sos")
    n = sosfiltfilt(sos, rng.standard_normal((T + 2 * pad, 2)), axis=0)[pad:pad + T]
    n = n - n.mean(axis=0)
    rms = np.sqrt(np.mean(n * n, axis=0))
    n = n * np.array([p.sway_ml, p.sway_ap]) * rng.uniform(0.85, 1.15, size=2) / np.maximum(rms, 1e-12)
    return n  # (T, 2): ML (x), AP (z) COM displacement in the body's frame


def _smoothstep(u):
    """``3u^2 - 2u^3`` on [0, 1] (clipped): zero slope at both ends."""
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def hold(pose: Motion, feet: dict, n: int, rng: np.random.Generator, p: CompositionParams,
          taper_end: bool, taper_start: bool) -> Motion:
    """``n`` frames of the quiet pose with inverted-pendulum sway about the ankles, feet fixed by IK."""
    sk = pose.skeleton
    rate = pose.rate
    q0 = pose.quats()[0]
    r0 = pose.root_positions[0]
    if n <= 0:
        raise ValidationError("quiet hold needs at least one frame")
    noise = _sway_noise(rng, n, rate, p)
    t = np.arange(n) / rate
    tt = min(p.sway_taper, 0.5 * n / rate)
    w = np.ones(n)
    if tt > 0:
        if taper_end:
            w *= 1.0 - _smoothstep((t - (t[-1] - tt)) / tt)
        if taper_start:
            w *= _smoothstep(t / tt)
    noise = noise * w[:, None]
    # the body's heading: the pelvis' left-right axis (hip_l - hip_r) in the quiet pose
    pos = pose.positions()[0]
    left = pos[sk.index("hip_l")] - pos[sk.index("hip_r")]
    left[1] = 0.0
    left = unit(left)
    fwd = np.cross(left, [0.0, 1.0, 0.0])
    pivot = 0.5 * (feet["l"].ankle + feet["r"].ankle)
    h_com = max(float(center_of_mass(pos, sk)[1] - pivot[1]), MIN_PENDULUM_HEIGHT)
    # AP sway tilts about the left-right axis, ML sway about the forward axis (small angles)
    ang_ap = noise[:, 1] / h_com  # forward tilt (COM moves along fwd)
    ang_ml = noise[:, 0] / h_com  # tilt towards the left (COM moves along left)
    # a turn by +a about `left` moves points above the pivot forwards (left x up = fwd); a turn by
    # +b about `fwd` moves them to the right (fwd x up = -left)
    rotvec = ang_ap[:, None] * left[None] - ang_ml[:, None] * fwd[None]
    R = Rotation.from_rotvec(rotvec)
    quats = np.repeat(q0[None], n, axis=0)
    quats[:, 0] = (R * Rotation.from_quat(np.repeat(q0[None, 0], n, axis=0))).as_quat()
    root = R.apply(r0 - pivot) + pivot
    m = Motion(sk, Rotation.from_quat(quats), root, rate, pose.name, pose.performer)
    return leg_ik(m, {s: np.repeat(feet[s].ankle[None], n, axis=0) for s in SIDES},
                  {s: Rotation.from_quat(np.repeat(feet[s].rotation.as_quat()[None], n, axis=0)) for s in SIDES})


def extrapolate(motion: Motion, boundary: str, times: np.ndarray, max_angle: float = 0.3,
                 max_shift: float = 0.1) -> Motion:
    """The take's first (``"start"``) or last frame moved on with its own velocity to ``times`` (s from it).

    Each joint turns about its angular-velocity axis by ``c tanh(|w| t / c)``
    (``c = max_angle`` rad) and the root moves along its velocity by
    ``c' tanh(|v| t / c')`` (``c' = max_shift`` m): the velocity at ``t = 0`` is
    the take's, the excursion stays bounded however fast the take moves (arm
    circles reach 13 rad/s).
    """
    rate = motion.rate
    n = motion.n_frames
    if boundary == "start":
        i0, i1 = 0, min(1, n - 1)
    else:
        i0, i1 = n - 1, max(n - 2, 0)
    q0 = motion.rotations[i0]
    q1 = motion.rotations[i1]
    sign = 1.0 if boundary == "start" else -1.0
    omega = (q0.inv() * q1).as_rotvec() * rate * sign  # local angular velocity (J, 3), rad/s
    vel = (motion.root_positions[i1] - motion.root_positions[i0]) * rate * sign
    t = np.asarray(times, dtype=float)
    wn = np.linalg.norm(omega, axis=-1)  # (J,)
    ang = max_angle * np.tanh(wn[None] * t[:, None] / max_angle)  # (N, J) signed
    axis = omega / np.where(wn > 1e-12, wn, 1.0)[:, None]
    rots = Rotation.from_quat(np.repeat(q0.as_quat()[None], t.size, axis=0)) * \
        Rotation.from_rotvec(axis[None] * ang[..., None])
    vn = float(np.linalg.norm(vel))
    shift = max_shift * np.tanh(vn * t / max_shift)
    root = motion.root_positions[i0][None] + (vel / vn if vn > 1e-12 else vel)[None] * shift[:, None]
    return Motion(motion.skeleton, rots, root, rate, motion.name, motion.performer)


def blend(Q: Motion, feet: dict, take: Motion, boundary: str, n: int) -> Motion:
    """``n`` blend frames between the quiet pose and the take's boundary (module docstring, *Blends*)."""
    sk = take.skeleton
    rate = take.rate
    i = np.arange(n)
    if boundary == "start":
        u = i / n  # 0 at the hold, -> 1 at the take's first frame
        t = (i - n) / rate
    else:
        u = 1.0 - (i + 1) / n  # 1 next to the take's last frame, -> 0 at the hold
        t = (i + 1) / rate
    w = _smoothstep(u)
    X = extrapolate(take, boundary, t)
    Xq = X.quats()
    Qq = np.repeat(Q.quats(), n, axis=0)
    dot = np.sum(Xq * Qq, axis=-1, keepdims=True)
    Xq = np.where(dot < 0, -Xq, Xq)
    Rq, Rx = Rotation.from_quat(Qq), Rotation.from_quat(Xq)
    rel = (Rq.inv() * Rx).as_rotvec()
    rots = Rq * Rotation.from_rotvec(rel * w[:, None, None])
    root = (1.0 - w)[:, None] * Q.root_positions[0][None] + w[:, None] * X.root_positions
    m = Motion(sk, rots, root, rate, take.name, take.performer)
    xpos, xrw = X.fk()
    targets, frots = {}, {}
    for s in SIDES:
        ia = sk.index(f"ankle_{s}")
        a = (1.0 - w)[:, None] * feet[s].ankle[None] + w[:, None] * xpos[:, ia]
        a[:, 1] = np.maximum(a[:, 1], feet[s].ankle[1] - ANKLE_SINK_TOLERANCE)
        targets[s] = a
        Rq_f = Rotation.from_quat(np.repeat(feet[s].rotation.as_quat()[None], n, axis=0))
        Rx_f = Rotation.from_quat(xrw.as_quat()[:, ia])
        frots[s] = Rq_f * Rotation.from_rotvec((Rq_f.inv() * Rx_f).as_rotvec() * w[:, None])
    return leg_ik(m, targets, frots)
