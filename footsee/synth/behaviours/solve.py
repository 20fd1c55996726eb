"""The kinematics core: a behaviour's plan of per-frame tracks, and its analytic solve into a Motion.

A :class:`Plan` holds smooth tracks (the horizontal COM path, the pelvis
height offset and orientation, the trunk's lean and twist, the head's gaze;
per foot the ankle target, pitch, yaw and toe bend; per arm the wrist target
and the elbow's hinge direction in the chest frame). :func:`realize` solves
the legs and arms with :func:`footsee.synth.legik.two_bone` (planted feet stay
*exactly* fixed and flat), lowers the pelvis smoothly wherever a planted leg
would have to overstretch, and moves the pelvis horizontally until the
whole-body COM (Winter's segment table, :mod:`footsee.synth.anthropometry`)
follows the planned COM path (a few fixed-point iterations), so heavy limbs
(a kicking leg, a punching arm) are counterbalanced. :func:`finish` makes
the :class:`~footsee.synth.behaviours.datatypes.Behaviour`.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import gaussian_filter1d, maximum_filter1d
from scipy.spatial.transform import Rotation

from ... import quat
from ...motion import Motion
from ...skeleton import COMMON_JOINTS
from ..anthropometry import center_of_mass as com_from_positions
from ..legik import hip_drop_for_reach, two_bone
from ..subject import Subject
from .contacts import contacts_and_load
from .datatypes import RATE, Behaviour, Stance
from .geometry import JOINT, X_AXIS, Q, euler, foot_rotation, geometry, rx, ry
from .params import GRAVITY, SOLVE

__all__ = ["Plan", "pose", "pelvis_drop", "realize", "point_mass_cop", "finish"]


class Plan:
    """Mutable per-frame tracks of one behaviour, initialised to the neutral ``stance``."""

    def __init__(self, subject: Subject, duration: float, stance: Stance):
        self.subject = subject
        self.geo = geometry(subject.skeleton)
        self.stance = stance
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
        """The plan's frame nearest time ``t`` (s), clipped to the plan."""
        return int(np.clip(round(t * RATE), 0, self.T - 1))


def _trunk(plan: Plan, pelvis_pos: np.ndarray, q: np.ndarray, pos: np.ndarray):
    """Pelvis, spine, chest, neck and head (the neck takes half the head's turn); returns the chest rotation."""
    g = plan.geo
    Rp = euler(plan.pelvis)
    q[:, JOINT["pelvis"]] = Rp.as_quat()
    pos[:, JOINT["pelvis"]] = pelvis_pos
    lean = np.array([0.0, 0.5 * plan.subject.trunk_lean, 0.0])
    S = euler(plan.spine + lean)
    C = euler(plan.chest + lean)
    Rs = Rp * S
    Rc = Rs * C
    pos[:, JOINT["spine"]] = pelvis_pos + Rp.apply(g.spine_off)
    pos[:, JOINT["chest"]] = pos[:, JOINT["spine"]] + Rs.apply(g.chest_off)
    pos[:, JOINT["neck"]] = pos[:, JOINT["chest"]] + Rc.apply(g.neck_off)
    Rh = ry(plan.head_yaw)
    rel = Rc.inv() * Rh
    N = Q(quat.sqrt(rel.q))
    Rn = Rc * N
    pos[:, JOINT["head"]] = pos[:, JOINT["neck"]] + Rn.apply(g.head_off)
    q[:, JOINT["spine"]] = S.as_quat()
    q[:, JOINT["chest"]] = C.as_quat()
    q[:, JOINT["neck"]] = N.as_quat()
    q[:, JOINT["head"]] = (Rn.inv() * Rh).as_quat()
    return Rp, Rc


def _arms(plan: Plan, Rc: Q, q: np.ndarray, pos: np.ndarray) -> None:
    """Both arms to their wrist targets (chest frame), the clavicles at rest."""
    g = plan.geo
    chest = pos[:, JOINT["chest"]]
    for k, sfx in ((0, "l"), (1, "r")):
        clav = chest + Rc.apply(g.clav_off[k])
        sh = clav + Rc.apply(g.sh_off[k])
        target = chest + Rc.apply(plan.wrist[:, k])
        hint = Rc.apply(plan.hinge[:, k])
        sol = two_bone(sh, target, g.lu, g.lf, hint, bend=-1.0, max_flexion=np.radians(SOLVE.elbow_max_flexion_deg))
        up, lo = Q(sol.upper), Q(sol.lower)
        q[:, JOINT[f"shoulder_{sfx}"]] = (Rc.inv() * up).as_quat()
        q[:, JOINT[f"elbow_{sfx}"]] = (up.inv() * lo).as_quat()
        pos[:, JOINT[f"clavicle_{sfx}"]] = clav
        pos[:, JOINT[f"shoulder_{sfx}"]] = sh
        pos[:, JOINT[f"elbow_{sfx}"]] = sol.middle
        pos[:, JOINT[f"wrist_{sfx}"]] = sol.end


def _legs(plan: Plan, pelvis_pos: np.ndarray, Rp: Q, q: np.ndarray, pos: np.ndarray):
    """Both legs to their ankle targets, the feet in their yaw, pitch and toe bend; returns hips and soles."""
    g = plan.geo
    soles = np.zeros((plan.T, 2, 3, 3))  # heel, ball, toe tip of each foot
    hips = np.stack([pelvis_pos + Rp.apply(g.hip_off[k]) for k in (0, 1)], axis=1)
    for k, sfx in ((0, "l"), (1, "r")):
        Rf = foot_rotation(plan.yaw[:, k], plan.pitch[:, k])
        target = plan.ankle[:, k] + plan.follow[:, k, None] * (hips[:, k] - plan.hip_nom[k])
        hint = Rf.apply(X_AXIS)
        sol = two_bone(hips[:, k], target, g.l1, g.l2, hint, bend=1.0,
                       max_flexion=np.radians(SOLVE.knee_max_flexion_deg))
        up, lo = Q(sol.upper), Q(sol.lower)
        q[:, JOINT[f"hip_{sfx}"]] = (Rp.inv() * up).as_quat()
        q[:, JOINT[f"knee_{sfx}"]] = (up.inv() * lo).as_quat()
        q[:, JOINT[f"ankle_{sfx}"]] = (lo.inv() * Rf).as_quat()
        q[:, JOINT[f"toe_{sfx}"]] = rx(plan.toe[:, k]).as_quat()
        pos[:, JOINT[f"hip_{sfx}"]] = hips[:, k]
        pos[:, JOINT[f"knee_{sfx}"]] = sol.middle
        pos[:, JOINT[f"ankle_{sfx}"]] = sol.end
        pos[:, JOINT[f"toe_{sfx}"]] = sol.end + Rf.apply(g.toe_off)
        Rt = Rf * rx(plan.toe[:, k])
        soles[:, k, 0] = sol.end + Rf.apply(g.heel)
        soles[:, k, 1] = pos[:, JOINT[f"toe_{sfx}"]] + Rt.apply(g.ball - g.mtp)
        soles[:, k, 2] = pos[:, JOINT[f"toe_{sfx}"]] + Rt.apply(g.toetip - g.mtp)
    return hips, soles


def pose(plan: Plan, pelvis_pos: np.ndarray):
    """Solve every joint for given pelvis positions.

    Returns quats ``(T, J, 4)``, joint positions ``(T, J, 3)``, hips ``(T, 2, 3)`` and the
    heel/ball/toe-tip sites ``(T, 2, 3, 3)``.
    """
    q = np.zeros((plan.T, len(COMMON_JOINTS), 4))
    q[..., 3] = 1.0
    pos = np.zeros((plan.T, len(COMMON_JOINTS), 3))
    Rp, Rc = _trunk(plan, pelvis_pos, q, pos)
    _arms(plan, Rc, q, pos)
    hips, soles = _legs(plan, pelvis_pos, Rp, q, pos)
    return q, pos, hips, soles


def pelvis_drop(plan: Plan, pelvis_pos: np.ndarray) -> np.ndarray:
    """Smooth downward pelvis correction so no foot target is beyond a bent-knee reach."""
    g = plan.geo
    Rp = euler(plan.pelvis)
    need = np.zeros(plan.T)
    for k in (0, 1):
        hip = pelvis_pos + Rp.apply(g.hip_off[k])
        target = plan.ankle[:, k] + plan.follow[:, k, None] * (hip - plan.hip_nom[k])
        need = np.maximum(need, (1.0 - plan.follow[:, k]) * hip_drop_for_reach(hip, target, g.stance_max_reach))
    if not np.any(need > 0):
        return need
    need = need + np.where(need > 0, SOLVE.pelvis_drop_margin, 0.0)
    w = SOLVE.pelvis_drop_frames
    return gaussian_filter1d(maximum_filter1d(need, size=2 * w + 1, mode="nearest"), sigma=w / 3.0,
                             mode="nearest", truncate=3.0)


def realize(plan: Plan, name: str = ""):
    """Solve a plan: pelvis height (reach), pelvis xz (COM tracking), joint rotations.

    Returns ``(motion, joint positions (T, J, 3), sole sites (T, 2, 3, 3))``.
    """
    st = plan.stance
    sk = plan.geo.sk
    base_y = st.pelvis[1] + plan.dy
    xz = plan.com + (st.pelvis[[0, 2]] - st.com[[0, 2]])
    n = SOLVE.com_iterations
    for it in range(n + 1):
        p = np.column_stack([xz[:, 0], base_y, xz[:, 1]])
        p[:, 1] -= pelvis_drop(plan, p)
        q, pos, _, soles = pose(plan, p)
        if it == n:
            break
        com = com_from_positions(pos, sk)
        xz = xz + (plan.com - com[:, [0, 2]])
    motion = Motion(sk, Rotation.from_quat(q), p, RATE, name=name, performer=plan.subject.name)
    return motion, pos, soles


def point_mass_cop(plan: Plan) -> np.ndarray:
    """``(T, 2)`` COP of the planned COM as a point mass, ``p = x - h x'' / g`` (vertical acceleration neglected)."""
    if plan.T < 3:
        return plan.com.copy()
    acc = np.gradient(np.gradient(plan.com, 1.0 / RATE, axis=0), 1.0 / RATE, axis=0)
    return plan.com - (plan.stance.com[1] + plan.dy)[:, None] / GRAVITY * acc


def finish(plan: Plan, label: str, onset_t: float, end_t: float, meta: dict) -> Behaviour:
    """Solve the plan and wrap it as a :class:`Behaviour` with its onset and end (s), contacts and load."""
    motion, pos, soles = realize(plan, name=label)
    contacts, load = contacts_and_load(motion.skeleton, pos, soles, point_mass_cop(plan))
    onset = plan.frame(onset_t)
    end = max(plan.frame(end_t), onset + 1)
    return Behaviour(motion, label, onset, min(end, plan.T), tuple(meta.items()), contacts, load)
