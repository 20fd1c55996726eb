"""The neutral stance every behaviour starts and ends in, and the arm carriages keyed on top of it."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ... import quat
from ...motion import Motion
from ..anthropometry import center_of_mass as com_from_positions
from ..legik import reach_for_flexion
from ..subject import Subject
from .datatypes import Stance
from .geometry import SIDE_SIGN, SIDES, X_AXIS, Z_AXIS, Geometry, Q, euler, foot_rotation, geometry, rx
from .params import STANCE
from .solve import Plan, pose, realize

__all__ = ["arm_carriage", "carriage", "neutral_stance", "neutral_pose", "new_plan"]


def arm_carriage(subject: Subject, g: Geometry, abduction=(0.0, 0.0), flexion=(0.0, 0.0), elbow=(0.0, 0.0)):
    """Wrist targets and hinge hints (chest frame) of an arm carriage.

    The neutral carriage (shoulder abducted by ``subject.arm_abduction``,
    flexed by ``STANCE.shoulder_flexion_deg``, elbow bent by
    ``subject.elbow_flexion``, upper arm hanging in the world with the
    neutral trunk lean) plus per-arm (left, right) extra shoulder abduction,
    shoulder flexion (forward) and elbow flexion. Angle-defined keys keep the
    wrist within reach (a Cartesian offset of a nearly straight arm would not).
    """
    Rc0 = euler([0.0, subject.trunk_lean, 0.0])  # spine + chest share the lean
    wrists, hinges = [], []
    for k, side in enumerate(SIDES):
        sg = SIDE_SIGN[side]
        ua = (Q(quat.from_axis_angle(Z_AXIS, sg * (subject.arm_abduction + abduction[k])))
              * rx(-np.radians(STANCE.shoulder_flexion_deg) - flexion[k]))
        fa = ua * rx(-subject.elbow_flexion - elbow[k])
        world = ua.apply([0.0, -g.lu, 0.0]) + fa.apply([0.0, -g.lf, 0.0])
        sh = g.clav_off[k] + g.sh_off[k]
        wrists.append(sh + Rc0.inv().apply(world))
        hinges.append(Rc0.inv().apply(ua.apply(X_AXIS)))
    return np.array(wrists), np.array(hinges)


def carriage(plan: Plan, abduction=(0.0, 0.0), flexion=(0.0, 0.0), elbow=(0.0, 0.0)):
    """:func:`arm_carriage` of a plan's subject."""
    return arm_carriage(plan.subject, plan.geo, abduction, flexion, elbow)


def _stance_feet(subject: Subject, g: Geometry):
    """Ankles ``(2, 3)``, yaws ``(2,)`` and sole centres ``(2, 3)`` of the neutral stance."""
    yaws = np.array([subject.toe_out, -subject.toe_out])
    ankles = np.zeros((2, 3))
    for k, side in enumerate(SIDES):
        # heel x = ankle x + sin(yaw) * heel_z: the heels are stance_width apart;
        # the sole's middle is at z = 0.
        ankles[k, 0] = SIDE_SIGN[side] * 0.5 * subject.stance_width - np.sin(yaws[k]) * g.heel[2]
        ankles[k, 1] = g.ankle_h
        ankles[k, 2] = -np.cos(yaws[k]) * g.centre[2]
    centres = ankles + foot_rotation(yaws, np.zeros(2)).apply(g.centre)
    centres[:, 1] = 0.0
    return ankles, yaws, centres


@lru_cache(maxsize=32)
def neutral_stance(subject: Subject) -> Stance:
    """The subject's neutral stance: feet placement, pelvis, COM, arm carriage.

    The heels are ``subject.stance_width`` apart, each foot turned out by
    ``subject.toe_out`` (McIlroy & Maki 1997), the soles' common centre at the
    world origin; the knees are bent by ``subject.knee_flexion``; the COM is
    ``lateral_bias`` to the left and ``STANCE.com_ahead_of_ankle`` (0.027 H)
    in front of the ankles (the quiet-stance COP lies about 4-5 cm in front
    of the ankle joints: Winter 1995).
    """
    g = geometry(subject.skeleton)
    ankles, yaws, centres = _stance_feet(subject, g)
    wrists, hinges = arm_carriage(subject, g)
    com_xz = np.array([subject.lateral_bias, ankles[0, 2] + STANCE.com_ahead_of_ankle * g.H])
    d0 = reach_for_flexion(g.l1, g.l2, subject.knee_flexion)
    pelvis = np.array([com_xz[0], g.ankle_h + d0 - g.hip_off[0, 1], com_xz[1] - STANCE.pelvis_guess_behind_com])
    tmp = Stance(ankles, yaws, pelvis, np.array([com_xz[0], 0.0, com_xz[1]]), wrists, hinges, centres)
    plan = Plan(subject, 0.0, tmp)
    # Alternate: pelvis height for the knee bend, pelvis xz for the COM.
    for _ in range(STANCE.iterations):
        _, pos, hips, _ = pose(plan, pelvis[None])
        r2 = (hips[0, :, 0] - ankles[:, 0]) ** 2 + (hips[0, :, 2] - ankles[:, 2]) ** 2
        hip_y = ankles[:, 1] + np.sqrt(d0 * d0 - r2)
        pelvis[1] += float(np.mean(hip_y - hips[0, :, 1]))
        com = com_from_positions(pos, g.sk)[0]
        pelvis[[0, 2]] += com_xz - com[[0, 2]]
    _, pos, _, _ = pose(plan, pelvis[None])
    com = com_from_positions(pos, g.sk)[0]
    return Stance(ankles, yaws, pelvis, com, wrists, hinges, centres)


def new_plan(subject: Subject, duration: float) -> Plan:
    """A :class:`~footsee.synth.behaviours.solve.Plan` of ``duration`` seconds at the subject's neutral stance."""
    return Plan(subject, duration, neutral_stance(subject))


def neutral_pose(subject: Subject) -> Motion:
    """The neutral stance as a one-frame motion (every behaviour starts and ends here)."""
    return realize(new_plan(subject, 0.0), name="neutral")[0]
