"""Procedural behaviours: the paper's repertoire on the common 21-joint skeleton.

The embedded default database and the test sessions are made of these
(issue: the repertoire). Each generator takes a :class:`~footsee.synth.subject.Subject`,
a ``numpy.random.Generator`` and optional parameters and returns a
:class:`Behaviour`: a 60 Hz :class:`~footsee.motion.Motion` that starts and
ends in the subject's neutral stance, its class label (``footsee.labels``),
the action's onset/end frames and meta data. The repertoire follows the
paper's database (§4.1, §7): kicks and punches, left and right, low /
middle / high; steps forward, backward, left and right with either leading
foot, back to stance; weight transfers left, right, forward, backward and
down; and quiet standing.

How a behaviour is made
-----------------------
A behaviour is a *plan* of smooth tracks, then an analytic solve:

* the horizontal centre of mass (COM) path, the pelvis height offset and
  orientation, the trunk's lean and twist, the head's gaze;
* per foot: the ankle target, the foot's pitch and yaw and the toe bend, for
  the ground phases through a *pivot* (the ball while the heel rises, the
  heel or the ball while the foot lands), so a foot rolling on the floor
  keeps its contact point exactly fixed; in the air of a kick, a hip-relative
  path from hip and knee angles (chamber, extension, rechamber);
* per arm: the wrist target and the elbow's hinge direction in the chest frame.

Tracks are piecewise quintic Hermite curves through keys with zero
acceleration (zero velocity too unless a key says otherwise): minimum-jerk
point-to-point profiles (Flash & Hogan, *The coordination of arm
movements*, J. Neurosci. 5, 1985), so joint angular velocities are
continuous. :func:`_realize` then solves the legs and arms with
:func:`footsee.synth.legik.two_bone` (planted feet stay *exactly* fixed and
flat), lowers the pelvis smoothly wherever a planted leg would have to
overstretch, and moves the pelvis horizontally until the whole-body COM
(Winter's segment table, :mod:`footsee.synth.anthropometry`) follows the
planned COM path (a few fixed-point iterations), so heavy limbs (a kicking
leg, a punching arm) are counterbalanced.

Where the feet's loading matters -- steps and kicks -- the COM path is not
keyed directly: the *centre of pressure* is, and the COM follows as the
linear inverted pendulum ``p = x - h x'' / g`` that the pad simulator
renders (:func:`pendulum_com`). A body at rest has to push its COP away
from where it is going before it can go (the anticipatory postural
adjustment, APA) and past where it stops before it can stop, so the first
few hundred milliseconds on the pad carry where the action is heading: for
a forward step the COP goes back and toward the swing foot while the COM
starts forward and toward the stance foot, for a backward step the COP goes
forward, for a side step it shifts sideways only, and the size of a kick's
weight shift grows with the kick's height (see :func:`step`, :func:`kick`
and their sources). Weight transfers and punches keep minimum-jerk COM
paths (both feet stay planted), paced so that the COP they imply stays
under the feet.

Quiet standing sway is low-pass filtered noise on the COM, driven by an ankle
strategy antero-posteriorly (the whole body tilts about the ankles) and a
hip load/unload strategy medio-laterally (Winter 1995), with the size of
healthy young adults' sway (Prieto et al. 1996): see :func:`quiet_standing`.
Every behaviour carries the same sway, tapered to zero at its ends.

The world frame is the project's: Y up, the subject faces +Z, +X is the
subject's left; the neutral stance is centred on the pad (the feet's common
centre at x = z = 0).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache, partial
from typing import Callable

import numpy as np
from scipy.linalg import solve_banded
from scipy.ndimage import gaussian_filter1d, maximum_filter1d
from scipy.signal import butter, sosfiltfilt
from scipy.spatial.transform import Rotation

from ..errors import ValidationError
from ..labels import QUIET, Segment, class_key, parse_class, procedural_classes
from ..motion import Motion
from ..pressure import PAPER_PAD
from ..skeleton import COMMON_JOINTS, Skeleton
from ..sole import sole_site_names
from .anthropometry import center_of_mass as _com_from_positions
from .legik import (hip_drop_for_reach, planar_leg, planar_leg_angles, quat_apply, quat_axis_angle, quat_conj,
                    quat_mul, quat_sqrt, reach_for_flexion, two_bone)
from .subject import Subject

__all__ = [
    "RATE",
    "Behaviour",
    "Stance",
    "neutral_stance",
    "neutral_pose",
    "center_of_mass",
    "foot_contacts",
    "pendulum_com",
    "quiet_standing",
    "kick",
    "punch",
    "step",
    "weight_transfer",
    "REPERTOIRE",
    "generate",
    "SOLE_SITES",
    "CONTACT_THRESHOLD",
]

#: Motion frame rate of the behaviours (Hz), the paper's mocap rate (§4.1).
RATE = 60.0

#: Height (m) below which a sole site counts as touching the floor.
CONTACT_THRESHOLD = 0.005

#: The sole sites of the common skeleton, per side.
SOLE_SITES = {side: sole_site_names(side) for side in ("left", "right")}

_SIDES = ("left", "right")
_SI = {"left": 0, "right": 1}
_SGN = {"left": 1.0, "right": -1.0}  # +X is the subject's left
_J = {n: i for i, n in enumerate(COMMON_JOINTS)}
_COM_ITERATIONS = 3  # COM tracking error < 0.2 mm
_X = np.array([1.0, 0.0, 0.0])


# =============================================================================
# Data types
# =============================================================================
@dataclass(frozen=True, eq=False)
class Behaviour:
    """One generated behaviour.

    Parameters
    ----------
    motion
        The 60 Hz motion; its first and last frames are the neutral stance.
    label
        Class key (``kick/left/high``, ``quiet/-/-`` ...).
    onset, end
        Motion frames ``[onset, end)`` of the action proper; before and after
        are short lead-in/out stretches at the neutral stance.
    meta
        Sorted ``(name, value)`` pairs. All: ``speed`` (rate factor, 1
        nominal), ``duration`` (s, onset to end), ``hold`` (s) and
        ``amplitude`` (extent factor); kicks ``target_ankle_height`` (m);
        punches ``wrist_elevation`` (deg); steps ``distance``,
        ``displacement_x``/``_z`` (m), ``clearance`` (m), ``crossover``;
        steps and kicks ``apa_x``/``apa_z`` (m: the planned COP's APA peak
        relative to the quiet-standing COM, world x and z); weight transfers
        ``amount`` (m); quiet standing ``duration`` only.
    contacts
        ``(T, 2)`` bool: left, right foot touching the floor (any sole site
        below :data:`CONTACT_THRESHOLD`).
    load
        ``(T, 2)`` share of body weight on the left and right foot: the lever
        rule of the centre of pressure between the feet's contact points
        (1/0 in single support), the COP being that of the planned COM as a
        point mass, ``p = x - h x'' / g`` (the pad simulator's relation,
        vertical acceleration neglected). Sums to 1 per frame.
    """

    motion: Motion
    label: str
    onset: int
    end: int
    meta: tuple = ()
    contacts: np.ndarray | None = None
    load: np.ndarray | None = None

    def __post_init__(self) -> None:
        parse_class(self.label)
        T = self.motion.n_frames
        if abs(self.motion.rate - RATE) > 1e-9:
            raise ValidationError(f"Behaviour {self.label}: motion rate must be {RATE} Hz, got {self.motion.rate}")
        if not (0 <= self.onset < self.end <= T):
            raise ValidationError(
                f"Behaviour {self.label}: onset/end frames [{self.onset}, {self.end}) do not fit {T} frames")
        for name in ("contacts", "load"):
            a = getattr(self, name)
            if a is not None:
                a = np.asarray(a)
                if a.shape != (T, 2):
                    raise ValidationError(f"Behaviour {self.label}: {name} must have shape ({T}, 2), got {a.shape}")
                a = a.copy()
                a.setflags(write=False)
                object.__setattr__(self, name, a)
        object.__setattr__(self, "meta", tuple(sorted(dict(self.meta).items())))

    @property
    def n_frames(self) -> int:
        return self.motion.n_frames

    def get(self, name: str, default=None):
        """A meta value by name."""
        return dict(self.meta).get(name, default)

    def segment(self, offset: int = 0, ratio: int = 5) -> Segment:
        """The action as a labelled :class:`~footsee.labels.Segment`, shifted by ``offset`` motion frames."""
        return Segment.from_motion_frames(self.label, self.onset + offset, self.end + offset, ratio,
                                          dict(self.meta))


@dataclass(frozen=True, eq=False)
class Stance:
    """A subject's neutral stance (world frame, metres, radians).

    ``ankles`` ``(2, 3)`` and ``yaws`` ``(2,)`` of the left and right foot
    (flat on the floor), ``pelvis`` the root position, ``com`` the
    whole-body COM, ``wrists``/``hinges`` ``(2, 3)`` the wrist targets and
    elbow hinge directions in the chest frame, ``foot_centres`` ``(2, 3)``
    the middle of each sole on the floor.
    """

    ankles: np.ndarray
    yaws: np.ndarray
    pelvis: np.ndarray
    com: np.ndarray
    wrists: np.ndarray
    hinges: np.ndarray
    foot_centres: np.ndarray


# =============================================================================
# Geometry of a subject's skeleton
# =============================================================================
@dataclass(frozen=True, eq=False)
class _Geo:
    sk: Skeleton
    H: float
    hip_off: np.ndarray  # (2, 3) pelvis -> hip
    l1: float
    l2: float
    toe_off: np.ndarray  # ankle -> toe joint (ankle frame)
    heel: np.ndarray  # heel site, ankle frame
    ball: np.ndarray  # ball site, ankle frame (toe flat)
    mtp: np.ndarray  # toe joint (metatarsophalangeal), ankle frame: the forefoot's rolling axis
    toetip: np.ndarray  # toe tip, ankle frame (toe flat)
    centre: np.ndarray  # sole middle, ankle frame
    ankle_h: float
    spine_off: np.ndarray
    chest_off: np.ndarray
    neck_off: np.ndarray
    head_off: np.ndarray
    clav_off: np.ndarray  # (2, 3)
    sh_off: np.ndarray  # (2, 3)
    lu: float
    lf: float
    stance_max_reach: float  # planted legs keep the knee bent at least this much


@lru_cache(maxsize=16)
def _geometry(sk: Skeleton) -> _Geo:
    off = np.array(sk.offsets)
    H = float(sk.height())
    site = {s.name: np.asarray(s.offset, float) for s in sk.sites}
    toe_off = off[_J["toe_l"]].copy()
    toe_off[0] = 0.0
    heel = site["heel_l"].copy()
    ball = toe_off + site["ball_l"]
    toetip = toe_off + site["toetip_l"]
    centre = np.array([0.0, heel[1], 0.5 * (heel[2] + toetip[2])])
    l1 = float(np.linalg.norm(off[_J["knee_l"]]))
    l2 = float(np.linalg.norm(off[_J["ankle_l"]]))
    return _Geo(
        sk=sk, H=H,
        hip_off=np.stack([off[_J["hip_l"]], off[_J["hip_r"]]]),
        l1=l1, l2=l2, toe_off=toe_off, heel=heel, ball=ball, mtp=toe_off.copy(), toetip=toetip, centre=centre,
        ankle_h=float(-heel[1]),
        spine_off=off[_J["spine"]], chest_off=off[_J["chest"]], neck_off=off[_J["neck"]], head_off=off[_J["head"]],
        clav_off=np.stack([off[_J["clavicle_l"]], off[_J["clavicle_r"]]]),
        sh_off=np.stack([off[_J["shoulder_l"]], off[_J["shoulder_r"]]]),
        lu=float(np.linalg.norm(off[_J["elbow_l"]])), lf=float(np.linalg.norm(off[_J["wrist_l"]])),
        # A planted knee never straightens beyond 3 deg of flexion.
        stance_max_reach=reach_for_flexion(l1, l2, np.radians(3.0)),
    )


# =============================================================================
# Small helpers
# =============================================================================
class _Q:
    """Batched unit quaternions (xyzw) with the few ``Rotation`` methods the solve needs, in plain numpy."""

    __slots__ = ("q",)

    def __init__(self, q):
        self.q = np.asarray(q, dtype=float)

    def __mul__(self, other: "_Q") -> "_Q":
        return _Q(quat_mul(self.q, other.q))

    def inv(self) -> "_Q":
        return _Q(quat_conj(self.q))

    def apply(self, v) -> np.ndarray:
        return quat_apply(self.q, np.asarray(v, dtype=float))

    def as_quat(self) -> np.ndarray:
        return self.q


_YAXIS = np.array([0.0, 1.0, 0.0])
_ZAXIS = np.array([0.0, 0.0, 1.0])


def _rx(a) -> _Q:
    return _Q(quat_axis_angle(_X, a))


def _ry(a) -> _Q:
    return _Q(quat_axis_angle(_YAXIS, a))


def _euler(e) -> _Q:
    """yaw (about Y), pitch (about X, + leans forward), roll (about Z, + tilts the top to -X): R_y R_x R_z."""
    e = np.asarray(e, dtype=float)
    return _ry(e[..., 0]) * _rx(e[..., 1]) * _Q(quat_axis_angle(_ZAXIS, e[..., 2]))


def _foot_rot(yaw, pitch) -> _Q:
    return _ry(yaw) * _rx(pitch)


def hermite_track(t: np.ndarray, times, values, velocities=None) -> np.ndarray:
    """Piecewise quintic Hermite curve through keys with zero acceleration at each key.

    Between two keys with zero velocities this is the minimum-jerk profile
    ``10 s^3 - 15 s^4 + 6 s^5`` (Flash & Hogan 1985). Before the first and
    after the last key the curve holds the end values.

    Parameters
    ----------
    t
        ``(T,)`` sample times.
    times
        ``(K,)`` strictly increasing key times, ``K >= 1``.
    values
        ``(K,)`` or ``(K, D)`` key values.
    velocities
        Same shape as ``values`` (default zeros).

    Returns
    -------
    ndarray, ``(T,)`` or ``(T, D)``

    >>> y = hermite_track(np.array([0.0, 0.5, 1.0]), [0.0, 1.0], [0.0, 1.0])
    >>> [round(float(v), 6) for v in y]
    [0.0, 0.5, 1.0]
    """
    t = np.asarray(t, dtype=float)
    times = np.asarray(times, dtype=float)
    vals = np.asarray(values, dtype=float)
    scalar = vals.ndim == 1
    if scalar:
        vals = vals[:, None]
    vel = np.zeros_like(vals) if velocities is None else np.asarray(velocities, dtype=float).reshape(vals.shape)
    K = times.size
    if K == 0 or vals.shape[0] != K:
        raise ValidationError(f"hermite_track: {K} key times but {vals.shape[0]} key values")
    if K == 1:
        out = np.broadcast_to(vals[0], (t.size, vals.shape[1])).copy()
        return out[:, 0] if scalar else out
    if np.any(np.diff(times) <= 0):
        raise ValidationError(f"hermite_track: key times must increase strictly, got {np.round(times, 4)}")
    i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, K - 2)
    t0, t1 = times[i], times[i + 1]
    h = t1 - t0
    s = np.clip((t - t0) / h, 0.0, 1.0)
    s2, s3 = s * s, s * s * s
    s4, s5 = s3 * s, s3 * s2
    h0 = 1 - 10 * s3 + 15 * s4 - 6 * s5
    h1 = s - 6 * s3 + 8 * s4 - 3 * s5
    h3 = 10 * s3 - 15 * s4 + 6 * s5
    h4 = -4 * s3 + 7 * s4 - 3 * s5
    out = (h0[:, None] * vals[i] + (h1 * h)[:, None] * vel[i]
           + h3[:, None] * vals[i + 1] + (h4 * h)[:, None] * vel[i + 1])
    return out[:, 0] if scalar else out


def _ramp(t, t0, t1):
    """Minimum-jerk step from 0 (t <= t0) to 1 (t >= t1)."""
    return hermite_track(t, [t0, t1], [0.0, 1.0])


def _pulse(t, t0, t1, t2, t3):
    """0 -> 1 over [t0, t1], 1 until t2, -> 0 over [t2, t3] (minimum-jerk edges)."""
    return _ramp(t, t0, t1) - _ramp(t, t2, t3)


class _Clock:
    """Phase durations for one repetition: nominal x tempo / speed x jitter."""

    def __init__(self, subject: Subject, rng: np.random.Generator, speed: float):
        self.s = subject
        self.rng = rng
        self.speed = float(speed)

    def jitter(self, scale: float = 1.0) -> float:
        v = self.s.variability * scale
        return float(np.clip(1.0 + v * self.rng.standard_normal(), 1.0 - 2.5 * v, 1.0 + 2.5 * v))

    def d(self, nominal: float) -> float:
        return nominal * self.s.tempo / self.speed * self.jitter()

    def lead(self) -> float:
        return float(self.rng.uniform(0.25, 0.5))


def _default_speed(rng, subject: Subject, speed, lo=0.9, hi=1.1) -> float:
    if speed is not None:
        if not (0.1 <= float(speed) <= 3.0):
            raise ValidationError(f"speed must be in [0.1, 3], got {speed!r}")
        return float(speed)
    return float(rng.uniform(lo, hi))


def _default_amp(rng, subject: Subject, amplitude, side: str | None = None) -> float:
    if amplitude is not None:
        if not (0.2 <= float(amplitude) <= 2.0):
            raise ValidationError(f"amplitude must be in [0.2, 2], got {amplitude!r}")
        a = float(amplitude)
    else:
        v = subject.variability
        a = subject.amplitude * float(np.clip(1.0 + v * rng.standard_normal(), 1 - 2 * v, 1 + 2 * v))
    return a * (subject.side_scale(side) if side in _SIDES else 1.0)


# =============================================================================
# Plans and the solve
# =============================================================================
class _Plan:
    """Mutable per-frame tracks of one behaviour, initialised to the neutral stance."""

    def __init__(self, subject: Subject, duration: float, stance: "Stance | None" = None):
        self.subject = subject
        self.geo = _geometry(subject.skeleton)
        self.stance = neutral_stance(subject) if stance is None else stance
        T = int(round(duration * RATE)) + 1
        self.T = T
        self.t = np.arange(T) / RATE
        st = self.stance
        self.com = np.tile(st.com[[0, 2]], (T, 1))
        self.dy = np.zeros(T)
        self.pelvis = np.zeros((T, 3))  # yaw, pitch, roll (world)
        self.spine = np.zeros((T, 3))
        self.chest = np.zeros((T, 3))
        self.head_yaw = np.zeros(T)
        self.ankle = np.tile(st.ankles, (T, 1, 1))
        self.yaw = np.tile(st.yaws, (T, 1))
        self.pitch = np.zeros((T, 2))
        self.toe = np.zeros((T, 2))
        self.follow = np.zeros((T, 2))
        self.hip_nom = np.zeros((2, 3))
        self.wrist = np.tile(st.wrists, (T, 1, 1))
        self.hinge = np.tile(st.hinges, (T, 1, 1))

    def frame(self, t: float) -> int:
        return int(np.clip(round(t * RATE), 0, self.T - 1))


def _pose(plan: _Plan, pelvis_pos: np.ndarray):
    """Solve every joint for given pelvis positions.

    Returns quats ``(T, J, 4)``, joint positions ``(T, J, 3)``, hips ``(T, 2, 3)`` and the
    heel/ball/toe-tip sites ``(T, 2, 3, 3)``.
    """
    g = plan.geo
    st_lean = plan.subject.trunk_lean
    T = plan.T
    q = np.zeros((T, len(COMMON_JOINTS), 4))
    q[..., 3] = 1.0
    pos = np.zeros((T, len(COMMON_JOINTS), 3))
    Rp = _euler(plan.pelvis)
    q[:, _J["pelvis"]] = Rp.as_quat()
    pos[:, _J["pelvis"]] = pelvis_pos
    # ---- trunk and head
    lean = np.array([0.0, 0.5 * st_lean, 0.0])
    S = _euler(plan.spine + lean)
    C = _euler(plan.chest + lean)
    Rs = Rp * S
    Rc = Rs * C
    pos[:, _J["spine"]] = pelvis_pos + Rp.apply(g.spine_off)
    pos[:, _J["chest"]] = pos[:, _J["spine"]] + Rs.apply(g.chest_off)
    pos[:, _J["neck"]] = pos[:, _J["chest"]] + Rc.apply(g.neck_off)
    Rh = _ry(plan.head_yaw)
    rel = Rc.inv() * Rh
    N = _Q(quat_sqrt(rel.q))
    Rn = Rc * N
    pos[:, _J["head"]] = pos[:, _J["neck"]] + Rn.apply(g.head_off)
    q[:, _J["spine"]] = S.as_quat()
    q[:, _J["chest"]] = C.as_quat()
    q[:, _J["neck"]] = N.as_quat()
    q[:, _J["head"]] = (Rn.inv() * Rh).as_quat()
    # ---- arms (clavicles at rest)
    chest = pos[:, _J["chest"]]
    for k, sfx in ((0, "l"), (1, "r")):
        clav = chest + Rc.apply(g.clav_off[k])
        sh = clav + Rc.apply(g.sh_off[k])
        target = chest + Rc.apply(plan.wrist[:, k])
        hint = Rc.apply(plan.hinge[:, k])
        sol = two_bone(sh, target, g.lu, g.lf, hint, bend=-1.0, max_flexion=np.radians(160.0))
        up, lo = _Q(sol.upper), _Q(sol.lower)
        q[:, _J[f"shoulder_{sfx}"]] = (Rc.inv() * up).as_quat()
        q[:, _J[f"elbow_{sfx}"]] = (up.inv() * lo).as_quat()
        pos[:, _J[f"clavicle_{sfx}"]] = clav
        pos[:, _J[f"shoulder_{sfx}"]] = sh
        pos[:, _J[f"elbow_{sfx}"]] = sol.middle
        pos[:, _J[f"wrist_{sfx}"]] = sol.end
    # ---- legs
    soles = np.zeros((T, 2, 3, 3))  # heel, ball, toe tip of each foot
    hips = np.stack([pelvis_pos + Rp.apply(g.hip_off[k]) for k in (0, 1)], axis=1)
    for k, sfx in ((0, "l"), (1, "r")):
        Rf = _foot_rot(plan.yaw[:, k], plan.pitch[:, k])
        target = plan.ankle[:, k] + plan.follow[:, k, None] * (hips[:, k] - plan.hip_nom[k])
        hint = Rf.apply(_X)
        sol = two_bone(hips[:, k], target, g.l1, g.l2, hint, bend=1.0, max_flexion=np.radians(150.0))
        up, lo = _Q(sol.upper), _Q(sol.lower)
        q[:, _J[f"hip_{sfx}"]] = (Rp.inv() * up).as_quat()
        q[:, _J[f"knee_{sfx}"]] = (up.inv() * lo).as_quat()
        q[:, _J[f"ankle_{sfx}"]] = (lo.inv() * Rf).as_quat()
        q[:, _J[f"toe_{sfx}"]] = _rx(plan.toe[:, k]).as_quat()
        pos[:, _J[f"hip_{sfx}"]] = hips[:, k]
        pos[:, _J[f"knee_{sfx}"]] = sol.middle
        pos[:, _J[f"ankle_{sfx}"]] = sol.end
        pos[:, _J[f"toe_{sfx}"]] = sol.end + Rf.apply(g.toe_off)
        Rt = Rf * _rx(plan.toe[:, k])
        soles[:, k, 0] = sol.end + Rf.apply(g.heel)
        soles[:, k, 1] = pos[:, _J[f"toe_{sfx}"]] + Rt.apply(g.ball - g.mtp)
        soles[:, k, 2] = pos[:, _J[f"toe_{sfx}"]] + Rt.apply(g.toetip - g.mtp)
    return q, pos, hips, soles


def _pelvis_drop(plan: _Plan, pelvis_pos: np.ndarray) -> np.ndarray:
    """Smooth downward pelvis correction so no foot target is beyond a bent-knee reach."""
    g = plan.geo
    Rp = _euler(plan.pelvis)
    need = np.zeros(plan.T)
    for k in (0, 1):
        hip = pelvis_pos + Rp.apply(g.hip_off[k])
        target = plan.ankle[:, k] + plan.follow[:, k, None] * (hip - plan.hip_nom[k])
        need = np.maximum(need, (1.0 - plan.follow[:, k]) * hip_drop_for_reach(hip, target, g.stance_max_reach))
    if not np.any(need > 0):
        return need
    need = need + np.where(need > 0, 1e-3, 0.0)
    w = 9  # frames: the correction starts and ends over ~0.15 s
    return gaussian_filter1d(maximum_filter1d(need, size=2 * w + 1, mode="nearest"), sigma=w / 3.0,
                             mode="nearest", truncate=3.0)


def _realize(plan: _Plan, name: str = ""):
    """Solve a plan: pelvis height (reach), pelvis xz (COM tracking), joint rotations. Returns (Motion, positions)."""
    st = plan.stance
    sk = plan.geo.sk
    base_y = st.pelvis[1] + plan.dy
    xz = plan.com + (st.pelvis[[0, 2]] - st.com[[0, 2]])
    for it in range(_COM_ITERATIONS + 1):
        p = np.column_stack([xz[:, 0], base_y, xz[:, 1]])
        p[:, 1] -= _pelvis_drop(plan, p)
        q, pos, _, soles = _pose(plan, p)
        if it == _COM_ITERATIONS:
            break
        com = _com_from_positions(pos, sk)
        xz = xz + (plan.com - com[:, [0, 2]])
    motion = Motion(sk, Rotation.from_quat(q), p, RATE, name=name, performer=plan.subject.name)
    return motion, pos, soles


def _point_mass_cop(plan: _Plan) -> np.ndarray:
    """``(T, 2)`` COP of the planned COM as a point mass, ``p = x - h x'' / g`` (vertical acceleration neglected)."""
    if plan.T < 3:
        return plan.com.copy()
    acc = np.gradient(np.gradient(plan.com, 1.0 / RATE, axis=0), 1.0 / RATE, axis=0)
    return plan.com - (plan.stance.com[1] + plan.dy)[:, None] / 9.81 * acc


def _finish(plan: _Plan, label: str, onset_t: float, end_t: float, meta: dict) -> Behaviour:
    motion, pos, soles = _realize(plan, name=label)
    contacts, load = _contacts_and_load(motion.skeleton, pos, soles, _point_mass_cop(plan))
    onset = plan.frame(onset_t)
    end = max(plan.frame(end_t), onset + 1)
    return Behaviour(motion, label, onset, min(end, plan.T), tuple(meta.items()), contacts, load)


# =============================================================================
# The neutral stance
# =============================================================================
def _arm_carriage(subject: Subject, g: _Geo, abduction=(0.0, 0.0), flexion=(0.0, 0.0), elbow=(0.0, 0.0)):
    """Wrist targets and hinge hints (chest frame) of an arm carriage.

    The neutral carriage (shoulder abducted by ``subject.arm_abduction``,
    flexed 3 deg, elbow bent by ``subject.elbow_flexion``, upper arm hanging
    in the world with the neutral trunk lean) plus per-arm (left, right)
    extra shoulder abduction, shoulder flexion (forward) and elbow flexion.
    Angle-defined keys keep the wrist within reach (a Cartesian offset of a
    nearly straight arm would not).
    """
    Rc0 = _euler([0.0, subject.trunk_lean, 0.0])  # spine + chest share the lean
    wrists, hinges = [], []
    for k, side in enumerate(_SIDES):
        sg = _SGN[side]
        ua = (_Q(quat_axis_angle(_ZAXIS, sg * (subject.arm_abduction + abduction[k])))
              * _rx(-np.radians(3.0) - flexion[k]))
        fa = ua * _rx(-subject.elbow_flexion - elbow[k])
        world = ua.apply([0.0, -g.lu, 0.0]) + fa.apply([0.0, -g.lf, 0.0])
        sh = g.clav_off[k] + g.sh_off[k]
        wrists.append(sh + Rc0.inv().apply(world))
        hinges.append(Rc0.inv().apply(ua.apply(_X)))
    return np.array(wrists), np.array(hinges)


@lru_cache(maxsize=32)
def neutral_stance(subject: Subject) -> Stance:
    """The subject's neutral stance: feet placement, pelvis, COM, arm carriage.

    The heels are ``subject.stance_width`` apart, each foot turned out by
    ``subject.toe_out`` (McIlroy & Maki 1997), the soles' common centre at the
    world origin; the knees are bent by ``subject.knee_flexion``; the COM is
    ``lateral_bias`` to the left and 0.027 H in front of the ankles (the
    quiet-stance COP lies about 4-5 cm in front of the ankle joints: Winter
    1995).
    """
    g = _geometry(subject.skeleton)
    yaws = np.array([subject.toe_out, -subject.toe_out])
    ankles = np.zeros((2, 3))
    for k, side in enumerate(_SIDES):
        # heel x = ankle x + sin(yaw) * heel_z: the heels are stance_width apart;
        # the sole's middle is at z = 0.
        ankles[k, 0] = _SGN[side] * 0.5 * subject.stance_width - np.sin(yaws[k]) * g.heel[2]
        ankles[k, 1] = g.ankle_h
        ankles[k, 2] = -np.cos(yaws[k]) * g.centre[2]
    centres = ankles + _foot_rot(yaws, np.zeros(2)).apply(g.centre)
    centres[:, 1] = 0.0
    wrists, hinges = _arm_carriage(subject, g)
    com_xz = np.array([subject.lateral_bias, ankles[0, 2] + 0.027 * g.H])
    d0 = reach_for_flexion(g.l1, g.l2, subject.knee_flexion)
    pelvis = np.array([com_xz[0], g.ankle_h + d0 - g.hip_off[0, 1], com_xz[1] - 0.02])
    tmp = Stance(ankles, yaws, pelvis, np.array([com_xz[0], 0.0, com_xz[1]]), wrists, hinges, centres)
    plan = _Plan(subject, 0.0, stance=tmp)
    # Alternate: pelvis height for the knee bend, pelvis xz for the COM.
    for _ in range(8):
        _, pos, hips, _ = _pose(plan, pelvis[None])
        r2 = (hips[0, :, 0] - ankles[:, 0]) ** 2 + (hips[0, :, 2] - ankles[:, 2]) ** 2
        hip_y = ankles[:, 1] + np.sqrt(d0 * d0 - r2)
        pelvis[1] += float(np.mean(hip_y - hips[0, :, 1]))
        com = _com_from_positions(pos, g.sk)[0]
        pelvis[[0, 2]] += com_xz - com[[0, 2]]
    _, pos, _, _ = _pose(plan, pelvis[None])
    com = _com_from_positions(pos, g.sk)[0]
    return Stance(ankles, yaws, pelvis, com, wrists, hinges, centres)


def neutral_pose(subject: Subject) -> Motion:
    """The neutral stance as a one-frame motion (every behaviour starts and ends here)."""
    return _realize(_Plan(subject, 0.0), name="neutral")[0]


# =============================================================================
# Analysis helpers (also used by the tests and the pad simulator)
# =============================================================================
def center_of_mass(motion: Motion) -> np.ndarray:
    """Whole-body COM ``(T, 3)`` of a motion: Winter's segment table (:mod:`footsee.synth.anthropometry`)."""
    return _com_from_positions(motion.positions(), motion.skeleton)


def foot_contacts(motion: Motion, threshold: float = CONTACT_THRESHOLD) -> np.ndarray:
    """``(T, 2)`` bool: does any sole site of the left / right foot lie below ``threshold`` (m)?"""
    sites = motion.site_positions()
    sk = motion.skeleton
    out = np.zeros((motion.n_frames, 2), dtype=bool)
    for k, side in enumerate(_SIDES):
        idx = [sk.site_index(n) for n in SOLE_SITES[side]]
        out[:, k] = np.min(sites[:, idx, 1], axis=1) < threshold
    return out


def _contacts_and_load(sk: Skeleton, pos: np.ndarray, soles: np.ndarray, cop: np.ndarray | None = None):
    """Contacts and the load share from joint positions and sole sites ``(T, 2, 3, 3)``.

    The share is the lever rule of ``cop`` ``(T, 2)`` (xz) between the feet's contact points, or
    of the COM when ``cop`` is None (the static share).
    """
    com = _com_from_positions(pos, sk)[:, [0, 2]] if cop is None else np.asarray(cop, dtype=float)
    T = pos.shape[0]
    contacts = np.zeros((T, 2), dtype=bool)
    points = np.zeros((T, 2, 2))
    capacity = np.zeros((T, 2))
    for k in (0, 1):
        xz = soles[:, k][:, :, [0, 2]]
        y = soles[:, k, :, 1]
        touching = y < CONTACT_THRESHOLD
        contacts[:, k] = touching.any(axis=1)
        # Contact point: the touching sites' mean, the sole's middle when flat.
        w = touching.astype(float) + 1e-9
        points[:, k] = np.einsum("ts,tsc->tc", w, xz) / w.sum(axis=1, keepdims=True)
        flat = touching.all(axis=1)
        points[flat, k] = 0.5 * (xz[flat, 0] + xz[flat, 2])
        # A foot about to leave the floor bears less and less: a smooth capacity of its lowest site's height.
        s = np.clip(1.0 - y.min(axis=1) / CONTACT_THRESHOLD, 0.0, 1.0)
        capacity[:, k] = s * s * (3.0 - 2.0 * s)
    d = points[:, 0] - points[:, 1]
    lam = np.sum((com - points[:, 1]) * d, axis=1) / np.maximum(np.sum(d * d, axis=1), 1e-12)
    lam = np.clip(lam, 0.0, 1.0)
    wl, wr = capacity[:, 0] * lam, capacity[:, 1] * (1.0 - lam)
    tot = wl + wr
    lam = np.where(tot > 1e-12, wl / np.maximum(tot, 1e-12), 0.5)
    return contacts, np.column_stack([lam, 1.0 - lam])


# =============================================================================
# Building blocks of the plans
# =============================================================================
def _sway(plan: _Plan, rng: np.random.Generator, scale: float = 1.0, taper: float = 0.8) -> None:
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
    pad = int(4 * RATE)
    sos = butter(2, s.sway_frequency, fs=RATE, output="sos")
    noise = sosfiltfilt(sos, rng.standard_normal((T + 2 * pad, 2)), axis=0)[pad:pad + T]
    noise -= noise.mean(axis=0)
    rms = np.sqrt(np.mean(noise ** 2, axis=0))
    factor = rng.uniform(0.85, 1.15, size=2)
    noise *= np.array([s.sway_ml, s.sway_ap]) * factor * scale / np.maximum(rms, 1e-12)
    tt = min(taper, 0.5 * plan.t[-1])
    w = _ramp(plan.t, 0.0, tt) * (1.0 - _ramp(plan.t, plan.t[-1] - tt, plan.t[-1])) if tt > 0 else np.zeros(T)
    noise *= w[:, None]
    plan.com += noise
    h_com = plan.stance.com[1]
    plan.pelvis[:, 1] += noise[:, 1] / h_com


def _swing(plan: _Plan, side: str, t_heel: float, t_off: float, t_land: float, t_flat: float,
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
    k = _SI[side]
    i0 = plan.frame(t_heel)
    a0 = plan.ankle[i0, k].copy()
    y0 = float(plan.yaw[i0, k])
    ball0 = a0 + _foot_rot(np.array([y0]), np.zeros(1)).apply(g.mtp)[0]
    a1 = np.asarray(end_ankle, dtype=float).copy()
    a1[1] = g.ankle_h
    pv_land = g.heel if landing == "heel" else g.mtp
    p_land = -abs(land_pitch) if landing == "heel" else abs(land_pitch)
    toe_land = 0.0 if landing == "heel" else -abs(land_pitch)
    land_pt = a1 + _foot_rot(np.array([end_yaw]), np.zeros(1)).apply(pv_land)[0]
    # Key times: heel-off start, toe-off, rise, apex, pre-landing, contact, flat.
    dt = t_land - t_off
    t_rise = t_off + 0.18 * dt
    t_apex = t_off + 0.5 * dt
    t_pre = t_off + 0.82 * dt
    hover = min(0.35 * clearance, 0.02)
    apex = 0.5 * (a0 + a1)
    apex[1] = g.ankle_h + clearance
    v_apex = (a1 - a0) / dt * 1.5
    v_apex[1] = 0.0
    up = np.array([0.0, hover, 0.0])
    v_up = np.array([0.0, hover / (0.18 * dt) * 1.2, 0.0])
    times = [t_heel, t_off, t_rise, t_apex, t_pre, t_land, t_flat]
    P = [ball0, ball0, ball0 + up, apex, land_pt + up, land_pt, land_pt]
    V = [np.zeros(3), np.zeros(3), v_up, v_apex, -v_up, np.zeros(3), np.zeros(3)]
    OFF = [g.mtp, g.mtp, g.mtp, np.zeros(3), pv_land, pv_land, pv_land]
    PITCH = [0.0, heel_rise, heel_rise, 0.5 * (heel_rise + p_land) * 0.3, p_land, p_land, 0.0]
    TOE = [0.0, -heel_rise, -heel_rise, 0.0, toe_land, toe_land, 0.0]
    YAW = [y0, y0, y0, 0.5 * (y0 + end_yaw), end_yaw, end_yaw, end_yaw]
    sel = plan.t >= t_heel
    t = plan.t[sel]
    pp = hermite_track(t, times, np.array(P), np.array(V))
    off = hermite_track(t, times, np.array(OFF))
    # The foot keeps rolling through contact (pitch and toe bend already moving toward flat when
    # the pivot touches down), so the ankle's descent -- and the knee -- do not stop dead at contact.
    roll = 0.8 / (t_flat - t_land)
    pitch = hermite_track(t, times, PITCH, [0.0, 0.0, 0.0, 0.0, 0.0, -roll * p_land, 0.0])
    yaw = hermite_track(t, times, YAW)
    plan.ankle[sel, k] = pp - _foot_rot(yaw, pitch).apply(off)
    plan.pitch[sel, k] = pitch
    plan.toe[sel, k] = hermite_track(t, times, TOE, [0.0, 0.0, 0.0, 0.0, 0.0, -roll * toe_land, 0.0])
    plan.yaw[sel, k] = yaw


def _sole_heights(g: _Geo, ankle: np.ndarray, yaw: np.ndarray, pitch: np.ndarray, toe: np.ndarray) -> np.ndarray:
    """Heights ``(T, 3)`` of the heel, ball and toe tip of a foot posed by ankle position, yaw, pitch, toe bend."""
    Rf = _foot_rot(yaw, pitch)
    Rt = Rf * _rx(toe)
    heel = ankle + Rf.apply(g.heel)
    mtp = ankle + Rf.apply(g.mtp)
    ball = mtp + Rt.apply(g.ball - g.mtp)
    tip = mtp + Rt.apply(g.toetip - g.mtp)
    return np.stack([heel[:, 1], ball[:, 1], tip[:, 1]], axis=1)


def _keep_clear(plan: _Plan, k: int, sel: np.ndarray, weight: np.ndarray, margin: float = 0.025) -> None:
    """Raise a foot's airborne path smoothly wherever its planned sole would come within ``margin`` of the floor.

    ``weight`` (0 on the floor phases, 1 in the air) scales the correction, so
    contacts are untouched; two passes cover partly airborne frames.
    """
    g = plan.geo
    for _ in range(2):
        h = _sole_heights(g, plan.ankle[sel, k], plan.yaw[sel, k], plan.pitch[sel, k], plan.toe[sel, k]).min(axis=1)
        need = np.where(weight > 0.05, np.maximum(margin - h, 0.0) / np.maximum(weight, 0.3), 0.0)
        if not np.any(need > 0):
            return
        w = 6
        lift = gaussian_filter1d(maximum_filter1d(need, size=2 * w + 1, mode="nearest"), sigma=w / 3.0,
                                 mode="nearest", truncate=3.0)
        plan.ankle[sel, k, 1] += weight * lift


def pendulum_com(t: np.ndarray, times, cop, free, com_height: float, start=None, gravity: float = 9.81):
    """COM path of a linear inverted pendulum whose centre of pressure follows keyed positions, to rest.

    The horizontal COM ``x`` and COP ``p`` of a body of (nearly) constant COM
    height ``h`` obey ``p = x - (h / g) x''`` -- the relation the pad
    simulator renders (:func:`footsee.synth.pad_model.com_dynamics`; Winter
    2009 §5; the linear inverted pendulum, e.g. Kajita et al., *Biped walking
    pattern generation by using preview control of zero-moment point*, ICRA
    2003). Here the COP is *designed* -- minimum-jerk keys
    (:func:`hermite_track`) -- and the COM is the pendulum's response.
    A body at rest can only start moving by first moving its COP *away* from
    the goal (the anticipatory postural adjustment, Brenière & Do 1986;
    Yiou et al. 2017) and can only stop by moving it *past* the goal. Two
    keys, ``free = (i, j)``, are therefore left open: their COP values are
    *solved* (per axis; the key value given is the base they are added to)
    so that the COM leaves ``cop[0]`` at rest at ``times[0]`` (or continues a
    motion, ``start``) and arrives at ``cop[-1]`` at rest at ``times[-1]`` --
    the size and direction of the APA follow from where the COM has to go
    and when.

    Discretely (step ``dt``): ``x_n - (x_{n+1} - 2 x_n + x_{n-1}) h / (g dt^2) = p_n``
    on the samples in ``[times[0], times[-1]]`` with ``x`` held at the end
    value after: a tridiagonal system, linear in the free keys.

    Parameters
    ----------
    t
        ``(T,)`` uniformly spaced sample times.
    times
        ``(K,)`` increasing key times, ``K >= 3``.
    cop
        ``(K, D)`` COP keys (``D`` horizontal axes).
    free
        Two distinct key indices strictly between the first and the last.
    com_height
        ``h`` (m).
    start
        ``None`` (at rest at ``cop[0]``) or ``(2, D)``: the COM at the sample
        before ``times[0]`` and at ``times[0]``, a motion to continue (then
        ``com`` before ``times[0]`` is left to the caller and returned as NaN).

    Returns
    -------
    com : ``(T, D)``
        Equal to ``cop[0]`` up to ``times[0]`` (at rest) and to ``cop[-1]`` from ``times[-1]`` on.
    cop_track : ``(T, D)``
        The COP through the solved keys (what a force plate would show under the point-mass body).
    keys : ``(K, D)``
        The COP keys with the solved values.

    >>> t = np.arange(0, 3, 1 / 60)
    >>> com, p, keys = pendulum_com(t, [0.5, 0.8, 1.6, 2.0], [[0.0], [0.0], [0.1], [0.1]], (1, 2), 1.0)
    >>> bool(keys[1, 0] < 0 < 0.1 < keys[2, 0])  # away from the goal first, past it to stop
    True
    >>> round(float(com[0, 0]), 9), round(float(com[-1, 0]), 9)
    (0.0, 0.1)
    """
    t = np.asarray(t, dtype=float)
    times = np.asarray(times, dtype=float)
    keys = np.array(cop, dtype=float)
    if keys.ndim == 1:
        keys = keys[:, None]
    K, D = keys.shape
    i_a, i_b = (int(v) for v in free)
    if K < 3 or times.size != K or not (0 < i_a < K - 1 and 0 < i_b < K - 1 and i_a != i_b):
        raise ValidationError(f"pendulum_com: need K >= 3 keys and two distinct inner free keys, got K={K}, "
                              f"free={tuple(free)}")
    if not (com_height > 0):
        raise ValidationError(f"pendulum_com: com_height must be positive, got {com_height!r}")
    x_in = np.tile(keys[0], (2, 1)) if start is None else np.asarray(start, dtype=float).reshape(2, D)
    dt = float(t[1] - t[0])
    s = int(np.searchsorted(t, times[0] - 1e-9))
    e = int(np.searchsorted(t, times[-1] + 1e-9)) - 1
    n = e - s + 1
    if n < 3:
        raise ValidationError("pendulum_com: the keys span fewer than three samples")
    lam = com_height / (gravity * dt * dt)
    ab = np.zeros((3, n))
    ab[0, 1:] = -lam
    ab[1, :] = 1.0 + 2.0 * lam
    ab[2, :-1] = -lam
    ts = t[s:e + 1]
    unit = np.zeros(K)
    phi = []
    for i in (i_a, i_b):
        unit[:] = 0.0
        unit[i] = 1.0
        phi.append(hermite_track(ts, times, unit))
    x_phi = solve_banded((1, 1), ab, np.column_stack(phi))  # zero Dirichlet ends
    A = np.array([[x_phi[0, 0], x_phi[0, 1]], [x_phi[-1, 0], x_phi[-1, 1]]])
    com = np.empty((t.size, D))
    track = np.empty((t.size, D))
    for d in range(D):
        v1 = keys[-1, d]
        base = hermite_track(ts, times, keys[:, d])
        rhs = base.copy()
        rhs[0] += lam * x_in[0, d]
        rhs[-1] += lam * v1
        xb = solve_banded((1, 1), ab, rhs)
        c = np.linalg.solve(A, np.array([x_in[1, d] - xb[0], v1 - xb[-1]]))
        keys[i_a, d] += c[0]
        keys[i_b, d] += c[1]
        com[:s, d] = keys[0, d] if start is None else np.nan
        com[s:e + 1, d] = xb + x_phi @ c
        com[e + 1:, d] = v1
        com[s, d], com[e, d] = x_in[1, d], v1  # the conditions hold to rounding; make them exact
        track[:, d] = hermite_track(t, times, keys[:, d])
    return com, track, keys


def _pendulum_launch(t: np.ndarray, times, cop, apa: int, at: float, com_height: float, capture: float,
                     gravity: float = 9.81) -> tuple[np.ndarray, np.ndarray]:
    """One axis of a pendulum launched from rest by its APA, aimed: the COP key ``apa`` is solved.

    Integrates ``x_{n+1} = 2 x_n - x_{n-1} + (x_n - p_n) g dt^2 / h`` forward
    (causal: only the COP so far matters) from rest at ``cop[0]`` at
    ``times[0]`` to the first sample at or after ``times[-1]``, the COP
    through the keys, with key ``apa`` set so that at time ``at`` the
    extrapolated COM ``x + x' / omega`` (the capture point, Hof et al. 2005)
    is ``capture``: a COP held there from then on brings the COM to rest over
    it. Returns the COM over ``t`` (held at rest before ``times[0]``, NaN
    after) and the keys.
    """
    t = np.asarray(t, dtype=float)
    times = np.asarray(times, dtype=float)
    keys = np.array(cop, dtype=float).ravel()
    dt = float(t[1] - t[0])
    s = int(np.searchsorted(t, times[0] - 1e-9))
    e = min(int(np.searchsorted(t, times[-1] - 1e-9)), t.size - 1)  # the first sample at or after the last key
    j = int(np.clip(np.searchsorted(t, at - 1e-9), s + 1, e - 1))
    k = dt * dt * gravity / com_height
    tau = np.sqrt(com_height / gravity) / (2.0 * dt)  # x + x'/omega = x_j + tau (x_{j+1} - x_{j-1})

    def run(vals):
        p = hermite_track(t[s:e + 1], times, vals)
        x = np.empty(e - s + 1)
        x[0] = vals[0]
        prev = vals[0]
        for n in range(e - s):
            nxt = 2.0 * x[n] - prev + (x[n] - p[n]) * k
            prev = x[n]
            x[n + 1] = nxt
        return x

    x0 = run(keys)
    unit = np.zeros_like(keys)
    unit[apa] = 1.0
    x1 = run(keys + unit) - x0
    js = j - s

    def xi(x):
        return x[js] + tau * (x[js + 1] - x[js - 1])

    c = (capture - xi(x0)) / xi(x1)
    keys[apa] += c
    com = np.full(t.size, np.nan)
    com[:s] = keys[0]
    com[s:e + 1] = x0 + c * x1
    return com, keys


def _guard_targets(plan: _Plan) -> np.ndarray:
    """Wrist targets (chest frame) of a fists-up guard: in front of the lower face."""
    H = plan.geo.H
    gh = plan.subject.guard_height
    out = np.zeros((2, 3))
    for k, side in enumerate(_SIDES):
        out[k] = [_SGN[side] * 0.07 * H, (0.02 + 0.05 * gh) * H, 0.16 * H]
    return out


def _arms_to(plan: _Plan, times, poses) -> None:
    """Arms through keys from ``times[0]`` on: ``poses`` is a list of (wrists (2, 3), hinges (2, 3))."""
    sel = plan.t >= times[0]
    w = np.array([p[0] for p in poses]).reshape(len(times), -1)
    h = np.array([p[1] for p in poses]).reshape(len(times), -1)
    plan.wrist[sel] = hermite_track(plan.t[sel], times, w).reshape(-1, 2, 3)
    plan.hinge[sel] = hermite_track(plan.t[sel], times, h).reshape(-1, 2, 3)


def _carriage(plan: _Plan, abduction=(0.0, 0.0), flexion=(0.0, 0.0), elbow=(0.0, 0.0)):
    return _arm_carriage(plan.subject, plan.geo, abduction, flexion, elbow)


def _sole_middle(g: _Geo, ankle, yaw) -> np.ndarray:
    """The middle of a flat sole (xz) for a foot's ankle position and yaw."""
    c = np.asarray(ankle, dtype=float) + _foot_rot(np.array([float(yaw)]), np.zeros(1)).apply(g.centre)[0]
    return c[[0, 2]]


def _foot_centre(plan: _Plan, k: int, ankle=None, yaw=None) -> np.ndarray:
    st = plan.stance
    a = st.ankles[k] if ankle is None else ankle
    y = st.yaws[k] if yaw is None else yaw
    c = a + _foot_rot(np.array([y]), np.zeros(1)).apply(plan.geo.centre)[0]
    return c[[0, 2]]


# =============================================================================
# Behaviours
# =============================================================================
def quiet_standing(subject: Subject, rng: np.random.Generator, duration: float | None = None) -> Behaviour:
    """Quiet standing with natural postural sway, both feet planted.

    Parameters
    ----------
    duration
        Seconds (default: uniform in [2, 6] s).

    The COM sways by filtered noise (see :func:`_sway`): AP RMS
    ``subject.sway_ap`` (database subject 5 mm), ML ``subject.sway_ml``
    (3 mm), power below ~1 Hz; for healthy young adults' COP Prieto et al.
    (1996) report sway of this order (a few mm RMS, AP > ML), and the COM
    sways somewhat less than the COP (Winter 1995).
    """
    if duration is None:
        duration = float(rng.uniform(2.0, 6.0))
    if not (0.1 <= duration <= 600.0):
        raise ValidationError(f"quiet_standing: duration must be in [0.1, 600] s, got {duration!r}")
    plan = _Plan(subject, duration)
    _sway(plan, rng)
    return _finish(plan, QUIET, 0.0, plan.t[-1] + 1.0 / RATE, {"duration": float(plan.t[-1])})


_KICK = {
    # target ankle height / H, chamber knee flexion (deg), extension knee flexion (deg),
    # pelvis posterior tilt (deg), trunk lean back (deg), pelvis yaw toward the kick (deg), guard fraction
    "low": (0.15, 60.0, 14.0, 3.0, 2.0, 3.0, 0.45),
    "middle": (0.37, 92.0, 13.0, 8.0, 4.0, 6.0, 0.75),
    "high": (0.58, 108.0, 12.0, 16.0, 6.0, 9.0, 1.0),
}

#: The kick's weight shift and the stance-foot COP, per height: the shift's duration (s at tempo 1,
#: APA onset to the COP under the stance foot), the wait from there to lift-off (s; longer if the
#: COM is not yet 12 mm inside the stance sole), how far short of the stance sole's middle the COM
#: stops toward the other foot (m, x H/1.75), and the COP's excursion along the stance foot while
#: the leg is swung up and braked (m, x H/1.75). A higher kick shifts faster and further (a
#: longer, more demanding single stance; the APA of a leg raise grows with its speed, Rogers & Pai,
#: Exp. Brain Res. 81, 1990): the foot leaves ~0.6-0.7 s after the APA onset, a small step's
#: ~0.5 s. While the hip flexes and the trunk leans back the body's angular momentum about the
#: lateral axis grows, which the floor supplies by a COP ahead of the COM (under the stance
#: forefoot), and braking the leg puts it behind; the pad simulator sees a point mass, so this
#: appears as the COM's small backward then forward excursion on the stance foot (pendulum_com).
_KICK_SHIFT = {"low": (0.50, 0.14, 0.006, 0.008), "middle": (0.47, 0.14, 0.003, 0.018),
               "high": (0.44, 0.14, 0.0, 0.028)}


def kick(subject: Subject, rng: np.random.Generator, side: str, height: str, speed: float | None = None,
         amplitude: float | None = None) -> Behaviour:
    """A front kick with the ``side`` leg to a ``height`` (``low``, ``middle``, ``high``).

    Phases: the weight shifts onto the stance foot -- the designed COP
    (:func:`pendulum_com`) first loads the kicking foot (the APA of a leg
    raise, Rogers & Pai 1990), then goes under the stance foot, and the COM
    settles over it (quasi-static: the single stance is long); the kicking
    heel rises (roll about the ball), the foot lifts; the knee chambers (hip
    flexes, knee bends), snaps out to the target (knee nearly straight) and
    rechambers while the COP runs forward along the stance foot and back
    (:data:`_KICK_SHIFT`); the foot comes down where it left (forefoot first)
    and the weight returns to both feet. The higher the kick, the faster and
    further the shift (larger APA, earlier lift-off, COM nearer the stance
    sole's middle) and the larger the stance-foot COP excursion, so the
    height shows in the footwork before the leg is up. The pelvis tilts back
    and the trunk leans back with kick height, the kicking hip turns forward;
    fists come up to a guard. A low kick's onset (weight shift, heel-off, a
    low forward lift) stays close to a small step's, the confusion the paper
    reports (§7).

    Target ankle heights above the floor: low 0.15 H, middle 0.37 H, high
    0.58 H (1.75 m subject: 0.26, 0.65, 1.02 m) times the amplitude; knee
    extension peaks stay below ~1000 deg/s at nominal speed (sub-maximal
    kicking; maximal front kicks reach higher, Vagner et al., Sports 11(8)
    141, 2023, review).
    """
    if side not in _SIDES or height not in _KICK:
        raise ValidationError(f"kick: side must be left/right and height low/middle/high, got {side!r}, {height!r}")
    speed = _default_speed(rng, subject, speed)
    amp = _default_amp(rng, subject, amplitude, side)
    clk = _Clock(subject, rng, speed)
    h_frac, kap_ch, kap_x, tilt, lean, pyaw, guard = _KICK[height]
    k = _SI[side]
    o = 1 - k
    sg = _SGN[side]
    lead = clk.lead()
    t0 = lead
    d_nom, wait, inward, swing_cop = _KICK_SHIFT[height]
    d_shift = clk.d(d_nom)
    t_heel = t0 + 0.65 * d_shift
    t_off = t0 + d_shift + clk.d(wait)
    # The sideways weight shift (see the COM below) depends on nothing later, so it is launched
    # first: the kicking foot does not leave before the COM is well inside the stance sole
    # (quasi-static: the single stance is long).
    st = neutral_stance(subject)
    sc = _geometry(subject.skeleton).H / 1.75
    c0 = st.com[[0, 2]]
    sup = st.foot_centres[o][[0, 2]] - np.array([_SGN[_SIDES[o]] * inward * sc, 0.0])
    sup[1] = c0[1]  # as far ahead of the ankle as in quiet standing
    h = float(st.com[1])
    t_pk, t_s = t0 + 0.55 * d_shift, t0 + d_shift
    t_loc = np.arange(int((t_s + 2.0) * RATE)) / RATE  # the plan's grid (from 0 at 60 Hz), long enough
    x_loc, kx = _pendulum_launch(t_loc, [t0, t_pk, t_s], [c0[0], c0[0], sup[0]], 1, t_s, h, sup[0])
    i_s = int(np.searchsorted(t_loc, t_s - 1e-9))
    gap = abs(sup[0] - x_loc[i_s])
    allowed = 0.5 * subject.skeleton.foot.width - 0.012 - inward * sc  # from sup: 12 mm inside the sole
    if gap > allowed > 0:  # the launched COM closes on sup as exp(-omega t)
        t_off = max(t_off, t_s + float(np.log(gap / allowed)) / np.sqrt(9.81 / h))
    d_lift = clk.d(0.14)
    t_ch = t_off + clk.d(0.22 if height == "low" else 0.30)
    t_x = t_ch + clk.d(0.16 if height == "low" else 0.19)
    t_hold = t_x + clk.d(0.07)
    t_r = t_hold + clk.d(0.22)
    t_land = t_r + clk.d(0.30)
    t_flat = t_land + clk.d(0.10)
    t_back = t_flat + clk.d(0.90)
    total = t_back + clk.lead()
    plan = _Plan(subject, total)
    g, t, H = plan.geo, plan.t, plan.geo.H
    _sway(plan, rng)
    # ---- COM from the designed COP (pendulum_com): the APA loads the kicking foot, the COP moves
    # under the stance foot, runs forward and back along it with the kick, and after landing
    # pushes the COM back to the middle.
    u = np.array([np.sin(st.yaws[o]), np.cos(st.yaws[o])])
    f = swing_cop * sc * np.sqrt(amp)
    # Sideways the APA loads the kicking foot just enough that the COM's extrapolated position
    # (the capture point, Hof et al. 2005) is over the support point when the COP arrives there
    # (_pendulum_launch): held there, the COP brings the COM to rest over the stance foot. From the
    # rechamber on the COP pushes from the stance foot's outer side (solved: the COM starts back
    # toward the middle as the leg comes down) and after landing passes the middle (solved) to
    # stop the COM there.
    x = np.full(t.size, np.nan)
    n = min(t.size, x_loc.size)
    x[:n] = x_loc[:n]  # the same grid: launched above
    i = i_s
    t_b2 = t_flat + 0.6 * (t_back - t_flat)
    xs, _, _ = pendulum_com(t, [t_s, t_ch, t_x, t_r, t_land, t_b2, t_back],
                            [[sup[0]]] * 5 + [[c0[0]]] * 2, (3, 5), h, start=x[i - 1:i + 1, None])
    x[i:] = xs[i:, 0]
    # Antero-posteriorly the COP runs forward along the stance foot while the leg is accelerated up
    # into the chamber (solved, with the APA) and behind as the chambered and extended leg is
    # braked; the COM is at rest over the foot when the leg rechambers and stays so.
    t_up = t_off + 0.5 * (t_ch - t_off)
    z, _, kz = pendulum_com(t, [t0, t_pk, t_s, t_off, t_up, t_x, t_r],
                            [[c0[1]], [c0[1]], [sup[1]], [sup[1]], [sup[1] + f * u[1]], [sup[1] - f * u[1]],
                             [sup[1]]], (1, 4), h)
    plan.com += np.column_stack([x, z[:, 0]]) - c0
    keys = np.column_stack([kx, kz[:3, 0]])
    # ---- pelvis and trunk: stance knee bends a little, pelvis tilts back, kicking hip forward.
    env = hermite_track(t, [t_off, t_x, t_hold, t_flat], [0.0, 1.0, 1.0, 0.0])
    env_shift = hermite_track(t, [t0, t0 + d_shift, t_flat, t_back], [0.0, 1.0, 1.0, 0.0])
    plan.dy += -0.008 * H / 1.75 * env_shift - 0.012 * (h_frac / 0.58) * env
    plan.pelvis[:, 0] += -sg * np.radians(pyaw) * env
    plan.pelvis[:, 1] += -np.radians(tilt) * amp * env
    plan.pelvis[:, 2] += sg * np.radians(2.0) * env_shift  # stance-side hip drops a touch
    plan.spine[:, 1] += -0.5 * np.radians(lean) * env
    plan.chest[:, 1] += -0.5 * np.radians(lean) * env
    plan.chest[:, 0] += sg * 0.5 * np.radians(pyaw) * env  # shoulders counter-rotate
    # ---- arms: guard, the kicking side's arm a little back.
    neutral = (st.wrists, st.hinges)
    gt = _guard_targets(plan)
    arm = st.wrists + guard * (gt - st.wrists)
    arm[k, 2] -= 0.03 * H * subject.arm_swing * guard
    _arms_to(plan, [t0 + 0.3 * d_shift, t_off, t_flat, t_back + 0.15],
             [neutral, (arm, st.hinges), (arm, st.hinges), neutral])
    # ---- kicking foot, ground part: heel-off, toe-off, lift to a hover point, and later land.
    a_home = st.ankles[k].copy()
    y_home = float(st.yaws[k])
    lift_pt = a_home + np.array([0.0, 0.055 * H / 1.75 + 0.03, 0.03])
    p_lift = np.radians(15.0)
    heel_rise = np.radians(18.0)
    ball0 = a_home + _foot_rot(np.array([y_home]), np.zeros(1)).apply(g.mtp)[0]
    land_pitch = np.radians(6.0)
    ball_rel = g.mtp
    # The forefoot leaves and meets the floor vertically (hover keys), so it does not slide.
    t_rise = t_off + 0.3 * d_lift
    t_pre = t_land - 0.35 * (t_land - t_r)
    hover = np.array([0.0, 0.015, 0.0])
    v_hover = np.array([0.0, 0.015 / (0.3 * d_lift), 0.0])
    times = [t_heel, t_off, t_rise, t_off + d_lift, t_r, t_pre, t_land, t_flat]
    P = [ball0, ball0, ball0 + hover, lift_pt, lift_pt, ball0 + hover, ball0, ball0]
    V = [np.zeros(3), np.zeros(3), v_hover, np.zeros(3), np.zeros(3), -0.6 * v_hover, np.zeros(3), np.zeros(3)]
    OFF = [ball_rel, ball_rel, ball_rel, np.zeros(3), np.zeros(3), ball_rel, ball_rel, ball_rel]
    PITCH = [0.0, heel_rise, heel_rise, p_lift, p_lift, land_pitch, land_pitch, 0.0]
    TOE = [0.0, -heel_rise, -heel_rise, 0.0, 0.0, -land_pitch, -land_pitch, 0.0]
    sel = t >= t_heel
    ts = t[sel]
    pitch_g = hermite_track(ts, times, PITCH)
    yaw_g = np.full(ts.size, y_home)
    ank_g = hermite_track(ts, times, np.array(P), np.array(V)) - _foot_rot(yaw_g, pitch_g).apply(
        hermite_track(ts, times, np.array(OFF)))
    toe_g = hermite_track(ts, times, TOE)
    # ---- the air part: hip-relative, from hip and knee angles.
    # Nominal kicking hip: pelvis over the stance foot, tilted, lowered.
    pel_nom = st.pelvis.copy()
    pel_nom[[0, 2]] += sup - c0
    pel_nom[1] += -0.008 * H / 1.75 - 0.012 * (h_frac / 0.58)
    Rn = _euler([-sg * np.radians(pyaw), -np.radians(tilt) * amp, sg * np.radians(2.0)])
    hip_nom = pel_nom + Rn.apply(g.hip_off[k])
    plan.hip_nom[k] = hip_nom
    # Kick heights scale with the square root of the amplitude, so the three heights stay apart.
    target_y = float(np.clip(h_frac * H * np.sqrt(amp), 0.12 * H, 0.64 * H))
    kx = np.radians(kap_x)
    A = np.hypot(g.l1 + g.l2 * np.cos(kx), g.l2 * np.sin(kx))
    delta = np.arctan2(g.l2 * np.sin(kx), g.l1 + g.l2 * np.cos(kx))
    phi_x = delta + np.arccos(np.clip((hip_nom[1] - target_y) / A, -1.0, 1.0))
    kap_c = np.radians(kap_ch) * subject.kick_chamber
    phi_c = phi_x - np.radians(4.0)
    rel_lift = lift_pt - hip_nom
    phi_l, kap_l = planar_leg_angles(rel_lift[1], rel_lift[2], g.l1, g.l2)
    # The chamber keeps the ankle at least as high as the lift point (a small
    # performer's low kick would otherwise chamber the toes into the floor).
    while hip_nom[1] + planar_leg(phi_c, kap_c, g.l1, g.l2)[1] < lift_pt[1] and phi_c < np.radians(100.0):
        phi_c += np.radians(2.0)
    pf_lift = p_lift - (kap_l - phi_l)
    hf = min(h_frac / 0.37, 1.0)
    pf_c, pf_x = np.radians(10.0 + 20.0 * hf), np.radians(20.0 + 15.0 * hf)
    akeys = [t_off, t_ch, t_x, t_hold, t_r, t_land]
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
    toe_a = hermite_track(ts, akeys, [0.0, -np.radians(25.0), -np.radians(25.0), -np.radians(25.0),
                                      -np.radians(25.0), 0.0])
    yaw_a = hermite_track(ts, akeys, [y_home, 0.0, 0.0, 0.0, 0.0, y_home])
    b = _pulse(ts, t_rise, t_off + d_lift, t_r, t_pre)
    plan.ankle[sel, k] = (1 - b)[:, None] * ank_g + b[:, None] * ank_a
    plan.pitch[sel, k] = (1 - b) * pitch_g + b * pitch_a
    plan.toe[sel, k] = (1 - b) * toe_g + b * toe_a
    plan.yaw[sel, k] = (1 - b) * yaw_g + b * yaw_a
    plan.follow[sel, k] = b
    _keep_clear(plan, k, sel, b)
    rel_x = planar_leg(phi_x, kx, g.l1, g.l2)
    apa = keys[1] - c0
    meta = {"speed": speed, "amplitude": amp, "target_ankle_height": float(hip_nom[1] + rel_x[1]),
            "hold": t_hold - t_x, "duration": t_back - t0, "apa_x": float(apa[0]), "apa_z": float(apa[1])}
    return _finish(plan, class_key("kick", side, height), t0, t_back, meta)


_PUNCH = {
    # wrist elevation in the chest frame (deg), trunk forward lean (deg), pelvis drop / H,
    # COM forward shift / H, pelvis yaw (deg), chest yaw (deg)
    "low": (-22.0, 12.0, 0.020, 0.016, 10.0, 10.0),
    "middle": (-4.0, 3.0, 0.006, 0.010, 10.0, 11.0),
    "high": (12.0, 1.5, 0.005, 0.009, 9.0, 12.0),
}


def punch(subject: Subject, rng: np.random.Generator, side: str, height: str, speed: float | None = None,
          amplitude: float | None = None) -> Behaviour:
    """A straight punch with the ``side`` arm to a ``height`` (``low``: belly, ``middle``: chest, ``high``: face).

    Both fists come up to a guard, the punching arm extends to the target
    (elbow about 30 deg short of straight) while the torso twists the
    punching shoulder forward and the weight shifts slightly forward and
    toward the other foot, then it retracts and the arms come down. The
    feet stay planted; the footwork differs only subtly between heights: a
    low punch bends the knees and leans the trunk, middle and high differ by
    the arm alone (the paper's middle/high confusion, §7).
    """
    if side not in _SIDES or height not in _PUNCH:
        raise ValidationError(f"punch: side must be left/right and height low/middle/high, got {side!r}, {height!r}")
    speed = _default_speed(rng, subject, speed)
    amp = _default_amp(rng, subject, amplitude, side)
    clk = _Clock(subject, rng, speed)
    elev, lean, drop, fwd, pyaw, cyaw = _PUNCH[height]
    k = _SI[side]
    sg = _SGN[side]
    t0 = clk.lead()
    t_g = t0 + clk.d(0.40)
    t_s = t_g + clk.d(0.15)
    t_x = t_s + clk.d(0.22)
    t_h = t_x + clk.d(0.10) * subject.hold_scale
    t_r = t_h + clk.d(0.25)
    t_p = t_r + clk.d(0.12)
    t_n = t_p + clk.d(0.45)
    total = t_n + clk.lead()
    plan = _Plan(subject, total)
    g, st, t, H = plan.geo, plan.stance, plan.t, plan.geo.H
    _sway(plan, rng)
    # ---- arms
    gt = _guard_targets(plan)
    sh = g.clav_off[k] + g.sh_off[k]
    az = np.radians(12.0)  # toward the midline
    el = np.radians(elev)
    reach = 0.93 * (g.lu + g.lf) * min(amp, 1.0)
    dirv = np.array([-sg * np.sin(az) * np.cos(el), np.sin(el), np.cos(az) * np.cos(el)])
    ext = gt.copy()
    ext[k] = sh + reach * dirv
    ext[1 - k, 2] -= 0.02 * H  # the other fist pulls back a little
    neutral, gp, xp = (st.wrists, st.hinges), (gt, st.hinges), (ext, st.hinges)
    _arms_to(plan, [t0, t_g, t_s, t_x, t_h, t_r, t_p, t_n], [neutral, gp, gp, xp, xp, gp, gp, neutral])
    # ---- torso twist, lean, slight weight shift
    env = hermite_track(t, [t_s, t_x, t_h, t_r + 0.5 * (t_p - t_r), t_n], [0.0, 1.0, 1.0, 0.35, 0.0])
    plan.pelvis[:, 0] += -sg * np.radians(pyaw) * env * amp
    plan.chest[:, 0] += -sg * np.radians(cyaw) * env * amp
    plan.spine[:, 1] += 0.5 * np.radians(lean) * env
    plan.chest[:, 1] += 0.5 * np.radians(lean) * env
    # The whole body moves more slowly than the arm: the weight shifts forward and toward the other
    # foot and the knees bend while the fists come up and the arm extends, and back (as fast as
    # the arm's 0.2 s the shift would need the COP far outside the feet, p = x - h x''/g; from
    # the guard on it keeps the COP within the soles).
    body = hermite_track(t, [t_g, t_h, t_n], [0.0, 1.0, 0.0])
    plan.dy += -drop * H * body
    shift = np.array([-sg * 0.008 * H, fwd * H]) * amp
    plan.com += body[:, None] * shift
    meta = {"speed": speed, "amplitude": amp, "hold": t_h - t_x, "duration": t_n - t0,
            "wrist_elevation": float(elev)}
    return _finish(plan, class_key("punch", side, height), t0, t_n, meta)


#: Phase times of a step (s, at tempo 1 and speed 1, before per-repetition jitter), from the
#: first change of the COP (the APA onset). Gait initiation from quiet standing: the APA
#: (COP backward and toward the swing foot) lasts until swing heel-off, ~0.3-0.5 s; toe-off
#: follows ~0.15-0.2 s later; the swing takes ~0.3-0.45 s (Brenière & Do, J. Biomech. 19,
#: 1986, and J. Mot. Behav. 23, 1991; Crenna & Frigo, J. Physiol. 437, 1991; Jian, Winter,
#: Ishac & Gilchrist, Gait & Posture 1, 1993; Caderby et al., J. Biomech. 47, 2014; review:
#: Yiou et al., World J. Orthop. 8(11), 2017). ``swing`` is for a 0.15 m step (+0.4 s/m beyond,
#: +0.06 s for a cross-over), so a 0.15-0.25 m step lands 0.84-0.88 s after the onset.
#: ``brake``: the landing foot takes the load and the COP passes beyond the final COM to stop
#: it; ``settle``: the COM at rest over the new stance (a single step, not gait), 1 s longer per
#: metre the COM travels sideways beyond 5 cm (a wide side step shifts the weight further).
_STEP_PHASES = {"heel_off": 0.30, "toe_off": 0.50, "swing": 0.34, "brake": 0.20, "settle": 0.65}

#: Where the COP lies on the stance foot (m along its heel-to-toe axis from the quiet-standing COP's
#: place on it, x H/1.75) at swing toe-off and at landing. Forward it runs from mid-foot to the forefoot while the
#: body falls forward over it (Jian et al. 1993); backward the reverse; sideways it stays.
_STANCE_ROLL = {"forward": (0.0, 0.045), "backward": (0.0, -0.035), "side": (0.0, 0.0)}
#: ... and how far medial of the sole's middle (m, x H/1.75): under the first metatarsal and the
#: medial heel, where the single-support COP of a step runs (Jian et al. 1993).
_STANCE_MEDIAL = 0.012


def step(subject: Subject, rng: np.random.Generator, side: str, direction: str, distance: float | None = None,
         speed: float | None = None, hold: float | None = None) -> Behaviour:
    """A step with the ``side`` foot leading in ``direction``, then back to stance.

    Step initiation as measured on force plates (Brenière & Do 1986, 1991;
    Crenna & Frigo 1991; Jian et al. 1993; Lyon & Day 1997; reviews: Yiou
    et al. 2012, 2017). The designed COP (:func:`pendulum_com`) first moves
    toward the swing foot -- loading it, which propels the COM toward the
    stance foot -- and, antero-posteriorly, *opposite* to the step (backward
    for a forward step, forward for a backward one; not at all for an open
    side step): that is what starts the COM moving the right way before
    toe-off. Around swing heel-off (0.3 s at tempo 1) the COP crosses to the
    stance foot, the swing foot leaves at ~0.5 s (heel first with a push-off
    forward, nearly flat backward and sideways), the COM, propelled toward
    the stance foot, falls back toward the swing side while the foot is in
    the air (an open side step falls toward the step, and the wider the step
    the smaller the sideways APA, Lyon & Day 1997; a cross-over step carries
    the body over the stance foot instead), the COP rolls along the stance foot
    in the direction of travel, and the foot lands ~0.85 s after the first
    COP change (heel first forward, forefoot first backward and sideways).
    The landing foot takes the load, the COP passes beyond the final COM to
    stop it with ``0.55-0.75`` of the weight on the new foot; the pose is
    held; then the same back to stance. The step's single support is
    therefore dynamic, not quasi-static: the COM lies between the feet, and
    the extrapolated COM (Hof et al. 2005) is inside the new base of support
    when the foot lands.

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
    if side not in _SIDES or direction not in dirs:
        raise ValidationError(f"step: side must be left/right and direction one of {dirs}, got {side!r}, {direction!r}")
    speed = _default_speed(rng, subject, speed)
    sscale = subject.side_scale(side)
    clk = _Clock(subject, rng, speed)
    k = _SI[side]
    o = 1 - k
    sg = _SGN[side]
    st = neutral_stance(subject)
    g = _geometry(subject.skeleton)
    H = g.H
    half_w, half_d = 0.5 * PAPER_PAD.width - 0.02, 0.5 * PAPER_PAD.depth - 0.02
    a_home = st.ankles[k].copy()
    y_home = float(st.yaws[k])
    foot_pts = _foot_rot(np.array([y_home] * 2), np.zeros(2)).apply(np.stack([g.heel, g.toetip]))
    cross = direction in ("left", "right") and direction != side
    if distance is None:
        lo, hi = {"forward": (0.15, 0.25), "backward": (0.14, 0.22)}.get(direction, (0.14, 0.24))
        distance = float(rng.uniform(lo, hi)) * np.sqrt(subject.amplitude * sscale) * H / 1.75
    distance = float(distance)
    if not (0.02 <= distance <= 0.6):
        raise ValidationError(f"step: distance must be in [0.02, 0.6] m, got {distance!r}")
    a1 = a_home.copy()
    y1 = y_home
    if direction == "forward":
        distance = min(distance, 0.25, half_d - (a_home[2] + foot_pts[1, 2]))
        a1[2] += distance
    elif direction == "backward":
        distance = min(distance, 0.25, half_d + (a_home[2] + foot_pts[0, 2]))
        a1[2] -= distance
    elif not cross:
        distance = min(distance, half_w - abs(a_home[0]) - 0.5 * g.sk.foot.width)
        a1[0] += sg * distance
    else:
        # Cross-over in front: the foot lands beyond the stance foot, clear of it.
        a_o = st.ankles[o]
        a1[0] = a_o[0] - sg * (1.15 * g.sk.foot.width + 0.01)
        a1[2] = a_o[2] + 0.10 * H / 1.75
        y1 = 0.5 * y_home
        distance = float(abs(a1[0] - a_home[0]))
    disp = a1 - a_home
    fwd_travel = disp[2]
    if fwd_travel > 0.05:
        landing, lp = "heel", np.radians(12.0)
    elif fwd_travel < -0.05:
        landing, lp = "ball", np.radians(12.0)
    else:
        landing, lp = "ball", np.radians(5.0)
    back_landing, back_lp = ("ball", np.radians(10.0)) if fwd_travel > 0.05 else (
        ("heel", np.radians(8.0)) if fwd_travel < -0.05 else ("ball", np.radians(5.0)))
    clearance = (0.045 + 0.02 * rng.random()) * H / 1.75 + (0.03 if cross else 0.0)
    if hold is None:
        hold = float(rng.uniform(0.15, 0.6)) * subject.hold_scale
    hold = float(hold)
    # ---- where the weight goes: ``lam`` of it onto the new foot, the COM keeping its place relative
    # to the feet of quiet standing (ahead of the soles' middles, lateral bias)
    c0 = st.com[[0, 2]]
    S, N, home = _sole_middle(g, st.ankles[o], st.yaws[o]), _sole_middle(g, a1, y1), _sole_middle(g, a_home, y_home)
    offset = c0 - 0.5 * (S + home)
    lam = float(rng.uniform(0.55, 0.75))
    mid = (1 - lam) * S + lam * N + offset
    settle = _STEP_PHASES["settle"] + max(abs(mid[0] - c0[0]) - 0.05, 0.0)
    # Back from a wide stance the weight has further to go onto the stance foot before the foot can
    # leave: the pendulum's time for a shift grows with the square root of its length.
    slow = float(np.sqrt(max(np.linalg.norm(mid - S) / max(np.linalg.norm(c0 - S), 1e-3), 1.0)))
    if cross:  # and the crossed foot is unloaded from beyond the stance foot
        slow = max(slow, 1.3)
    # ---- timeline (tempo 1, speed 1: the gait-initiation timing of _STEP_PHASES)
    t0 = clk.lead()
    t_ho = t0 + clk.d(_STEP_PHASES["heel_off"])
    t_off = t_ho + clk.d(_STEP_PHASES["toe_off"] - _STEP_PHASES["heel_off"])
    d_sw = _STEP_PHASES["swing"] + 0.4 * max(distance - 0.15, 0.0) + (0.06 if cross else 0.0)
    t_land = t_off + clk.d(d_sw)
    t_flat = t_land + clk.d(0.10)
    t_b = t_land + clk.d(_STEP_PHASES["brake"])
    t_w = t_land + clk.d(settle)
    t_hold = t_w + hold
    t_ho2 = t_hold + clk.d(_STEP_PHASES["heel_off"] * slow)
    t_off2 = t_ho2 + clk.d((_STEP_PHASES["toe_off"] - _STEP_PHASES["heel_off"]) * slow)
    t_land2 = t_off2 + clk.d(d_sw - 0.02)
    t_flat2 = t_land2 + clk.d(0.10)
    t_b2 = t_land2 + clk.d(_STEP_PHASES["brake"])
    t_end = t_land2 + clk.d(settle)
    total = t_end + clk.lead()
    plan = _Plan(subject, total)
    t = plan.t
    _sway(plan, rng)
    # ---- COM from the designed COP (pendulum_com): APA, transfer to the stance foot, roll along it,
    # the landing foot takes the load; the same back.
    sc = H / 1.75
    kind = "forward" if fwd_travel > 0.05 else ("backward" if fwd_travel < -0.05 else "side")
    back_kind = {"forward": "backward", "backward": "forward", "side": "side"}[kind]
    u = np.array([np.sin(st.yaws[o]), np.cos(st.yaws[o])])  # the stance foot's heel-to-toe axis (xz)
    # Stance-foot COP: medial of the sole's middle by _STANCE_MEDIAL, along the foot from the
    # quiet-standing COP's place on it by _STANCE_ROLL.
    base = S + (c0[1] - S[1]) / u[1] * u + _SGN[_SIDES[k]] * _STANCE_MEDIAL * sc * np.array([1.0, 0.0])
    r1, r2 = _STANCE_ROLL[kind]
    q1, q2 = _STANCE_ROLL[back_kind]
    h = float(st.com[1])

    def segment(times, keys):
        """COM (T, 2) and COP keys of one weight transfer by a step, from rest to rest (APA, braking solved)."""
        com, _, solved = pendulum_com(t, times, np.asarray(keys, dtype=float), (1, 4), h)
        return com, solved

    # Keys: onset, APA (swing heel-off), toe-off, landing, the landing foot takes the load, settled.
    com_a, keys_a = segment([t0, t_ho, t_off, t_land, t_b, t_w],
                            [c0, c0, base + r1 * sc * u, base + r2 * sc * u, mid, mid])
    com_b, _ = segment([t_hold, t_ho2, t_off2, t_land2, t_b2, t_end],
                       [mid, mid, base + q1 * sc * u, base + q2 * sc * u, c0, c0])
    plan.com += (com_a - c0) + (com_b - mid)
    # ---- feet: a forward step pushes off (the heel rises from the end of the APA, Jian et al. 1993);
    # backward and sideways the unloaded foot is lifted nearly flat.

    def heel(kd, ho, off):
        return (ho, np.radians(14.0)) if kd == "forward" else (max(ho, off - clk.d(0.15)), np.radians(8.0))
    t_heel, rise = heel(kind if not cross else "side", t_ho, t_off)
    t_heel2, rise2 = heel(back_kind if not cross else "side", t_ho2, t_off2)
    _swing(plan, side, t_heel, t_off, t_land, t_flat, a1, y1, clearance, rise, landing, lp)
    _swing(plan, side, t_heel2, t_off2, t_land2, t_flat2, a_home, y_home, clearance, rise2, back_landing, back_lp)
    # ---- pelvis and trunk: stance-side single support dips, the leading hip turns with a forward step.
    single1 = _pulse(t, t0, t_off, t_flat, t_w)
    single2 = _pulse(t, t_hold, t_off2, t_flat2, t_end)
    single = single1 + single2
    out = _pulse(t, t_off, t_flat, t_hold, t_flat2)
    plan.dy += -0.006 * H / 1.75 * single - 0.004 * out
    # The displaced stance is wider or longer: the pelvis comes down so that the landing leg
    # meets the floor with the knee still bent (~12 deg at contact, Winter 2009 gait data), not
    # straight -- a straight-knee landing would snap the knee's angular velocity to zero.
    est = st.pelvis + np.column_stack([plan.com[:, 0] - c0[0], plan.dy, plan.com[:, 1] - c0[1]])
    i_l, i_r = plan.frame(t_land), plan.frame(t_off2)
    need = hip_drop_for_reach(est[i_l:i_r + 1] + g.hip_off[k], plan.ankle[i_l:i_r + 1, k],
                              reach_for_flexion(g.l1, g.l2, np.radians(12.0)))
    plan.dy += -float(need.max(initial=0.0)) * _pulse(t, t_off, t_land, t_off2, t_land2)
    plan.pelvis[:, 2] += -sg * np.radians(2.5) * single  # pelvis drops on the swing side
    plan.chest[:, 2] += sg * np.radians(2.0) * single
    plan.pelvis[:, 0] += -sg * np.radians(6.0) * (disp[2] / 0.25) * out
    plan.chest[:, 0] += sg * np.radians(3.0) * (disp[2] / 0.25) * out
    plan.pelvis[:, 0] += (-np.radians(6.0) * sg if cross else 0.0) * out
    plan.pelvis[:, 1] += np.radians(2.0) * np.sign(disp[2]) * out
    # ---- arms: abduct a little for balance, the opposite arm swings forward with a forward step.
    sw = subject.arm_swing
    fz = float(np.clip(disp[2] / 0.2, -1.0, 1.0))
    flex = np.zeros(2)
    flex[o] = np.radians(12.0) * sw * fz
    flex[k] = -np.radians(7.0) * sw * fz
    abd = np.radians(np.array([8.0, 8.0])) * sw
    elb = np.radians(np.array([10.0, 10.0])) * sw
    swing = _carriage(plan, abd, flex, elb)
    half = _carriage(plan, 0.5 * abd, 0.5 * flex, 0.5 * elb)
    neutral = (st.wrists, st.hinges)
    _arms_to(plan, [t0, t_off, t_w, t_hold, t_land2, t_end], [neutral, swing, half, half, swing, neutral])
    apa = keys_a[1] - c0
    meta = {"speed": speed, "distance": distance, "hold": hold, "duration": t_end - t0,
            "amplitude": float(np.sqrt(subject.amplitude * sscale)), "clearance": float(clearance),
            "displacement_x": float(disp[0]), "displacement_z": float(disp[2]), "crossover": bool(cross),
            "apa_x": float(apa[0]), "apa_z": float(apa[1])}
    return _finish(plan, class_key("step", side, direction), t0, t_end, meta)


def weight_transfer(subject: Subject, rng: np.random.Generator, direction: str, amount: float | None = None,
                    speed: float | None = None, hold: float | None = None) -> Behaviour:
    """Shift the weight ``left``, ``right``, ``forward``, ``backward`` or ``down``, hold, come back.

    Both feet stay planted and flat. Sideways the COM moves 55-90 % of the
    way to a foot's centre (hip load/unload strategy); forward 4.5-7.5 cm and
    backward 4-5.5 cm (ankle strategy: the body tilts about the ankles;
    within the limits of stability, which extend further forward than back);
    ``down`` is a squat-like knee bend of 8-20 cm (x H/1.75) with the hips
    flexing and the trunk leaning forward over the feet, the arms reaching
    forward a little. A horizontal shift takes at least as long as the feet
    allow: its minimum-jerk COM path must not need a COP (``p = x - h x''/g``)
    beyond 2.5 cm inside the soles, which for a near-complete shift onto one
    foot is ~1 s.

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
    dirs = ("left", "right", "forward", "backward", "down")
    if direction not in dirs:
        raise ValidationError(f"weight_transfer: direction must be one of {dirs}, got {direction!r}")
    if speed is None:
        speed = float(np.exp(rng.uniform(np.log(0.4), np.log(1.3))))
    speed = _default_speed(rng, subject, speed)
    clk = _Clock(subject, rng, speed)
    st = neutral_stance(subject)
    H = _geometry(subject.skeleton).H
    amp = _default_amp(rng, subject, None, direction if direction in _SIDES else None)
    if amount is None:
        lo, hi = {"left": (0.55, 0.9), "right": (0.55, 0.9), "forward": (0.045, 0.075),
                  "backward": (0.04, 0.055), "down": (0.08, 0.20)}[direction]
        amp = float(np.clip(amp, 0.9, 1.1))
        amount = float(rng.uniform(lo, hi)) * (amp if direction != "down" else amp * H / 1.75)
        if direction in _SIDES:
            k = _SI[direction]
            amount = float(min(amount, 0.95)) * abs(_foot_centre_st(subject, k)[0] - st.com[0])
    amount = float(amount)
    if not (0.005 <= amount <= 0.4):
        raise ValidationError(f"weight_transfer: amount must be in [0.005, 0.4] m, got {amount!r}")
    if hold is None:
        hold = float(rng.uniform(0.4, 2.0)) * subject.hold_scale
    hold = float(hold)
    t0 = clk.lead()
    # A minimum-jerk shift of the COM by ``amount`` in ``T`` puts the COP 5.77 amount h / (g T^2) behind
    # the COM while it speeds up and as far beyond it while it slows down (p = x - h x''/g): not
    # faster than the feet allow, however fast the performer -- the COP stays 2.5 cm inside the
    # soles (sideways: the far edges of the feet; antero-posteriorly: heels and toes).
    g = _geometry(subject.skeleton)
    edge_x = 0.5 * (st.foot_centres[0, 0] - st.foot_centres[1, 0]) + 0.5 * subject.skeleton.foot.width - 0.025
    back = st.com[2] - (st.ankles[0, 2] + g.heel[2]) - 0.025
    front = (st.ankles[0, 2] + g.toetip[2]) - st.com[2] - 0.025
    room = {"left": (edge_x, edge_x - amount), "right": (edge_x, edge_x - amount),
            "forward": (back, front - amount), "backward": (front, back - amount)}.get(direction)
    t_min = 0.0 if room is None else float(np.sqrt(5.77 * amount * st.com[1] / (9.81 * max(min(room), 0.01))))
    d_go = max(clk.d(0.8 if direction != "down" else 1.0), t_min)
    t_a = t0 + d_go
    t_b = t_a + hold
    t_c = t_b + max(clk.d(0.8 if direction != "down" else 1.0), t_min)
    total = t_c + clk.lead()
    plan = _Plan(subject, total)
    t = plan.t
    _sway(plan, rng)
    env = hermite_track(t, [t0, t_a, t_b, t_c], [0.0, 1.0, 1.0, 0.0])
    h_com = st.com[1]
    if direction in _SIDES:
        sg = _SGN[direction]
        plan.com[:, 0] += sg * amount * env
        plan.pelvis[:, 2] += sg * np.radians(1.5) * env  # the loaded hip rises a touch
        plan.chest[:, 2] += -sg * np.radians(2.5) * env
        plan.dy += -0.004 * env
    elif direction in ("forward", "backward"):
        sg = 1.0 if direction == "forward" else -1.0
        plan.com[:, 1] += sg * amount * env
        plan.pelvis[:, 1] += sg * amount / h_com * env
        f = np.radians(8.0 if sg > 0 else 15.0) * subject.arm_swing
        arm, hin = _carriage(plan, flexion=(f, f), elbow=(np.radians(10.0),) * 2)
        plan.wrist += env[:, None, None] * (arm - st.wrists)[None]
        plan.hinge += env[:, None, None] * (hin - st.hinges)[None]
    else:
        depth = amount
        ratio = depth / (0.2 * H / 1.75)
        plan.dy += -depth * env
        plan.pelvis[:, 1] += np.radians(22.0) * ratio * env
        plan.spine[:, 1] += np.radians(4.0) * ratio * env
        plan.chest[:, 1] += np.radians(3.0) * ratio * env
        plan.com[:, 1] += 0.01 * ratio * env
        f = np.radians(40.0) * ratio * subject.arm_swing
        arm, hin = _carriage(plan, flexion=(f, f), elbow=(np.radians(20.0) * ratio,) * 2)
        plan.wrist += env[:, None, None] * (arm - st.wrists)[None]
        plan.hinge += env[:, None, None] * (hin - st.hinges)[None]
    meta = {"speed": speed, "amount": amount, "amplitude": amp, "hold": hold, "duration": t_c - t0}
    return _finish(plan, class_key("weight-transfer", "-", direction), t0, t_c, meta)


def _foot_centre_st(subject: Subject, k: int) -> np.ndarray:
    st = neutral_stance(subject)
    return st.foot_centres[k][[0, 2]]


# =============================================================================
# The repertoire
# =============================================================================
def _build_repertoire() -> dict[str, Callable[..., Behaviour]]:
    rep: dict[str, Callable[..., Behaviour]] = {QUIET: quiet_standing}
    for key in procedural_classes():
        typ, side, extent = parse_class(key)
        if typ == "kick":
            rep[key] = partial(kick, side=side, height=extent)
        elif typ == "punch":
            rep[key] = partial(punch, side=side, height=extent)
        elif typ == "step":
            rep[key] = partial(step, side=side, direction=extent)
        elif typ == "weight-transfer":
            rep[key] = partial(weight_transfer, direction=extent)
    return rep


#: Class key -> generator ``(subject, rng, **params) -> Behaviour``, every
#: class of :func:`footsee.labels.procedural_classes` plus quiet standing.
REPERTOIRE: dict[str, Callable[..., Behaviour]] = _build_repertoire()


def generate(label: str, subject: Subject, rng: np.random.Generator, **params) -> Behaviour:
    """Generate one behaviour of class ``label`` (see :data:`REPERTOIRE`)."""
    try:
        gen = REPERTOIRE[label]
    except KeyError:
        raise KeyError(f"no procedural behaviour for class {label!r}; known: {sorted(REPERTOIRE)}") from None
    return gen(subject, rng, **params)
