"""Analytical stepping IK (§6.1 and appendix A of Yin & Pai 2003).

When the avatar's feet must land somewhere else than in the database motion
(the user's step was longer, shorter or sideways), the paper corrects the
step analytically instead of with an iterative IK solver:

* **one leg** (eqs. 3-5): the hip is rotated, in the world frame, by the
  quaternion that takes the hip-ankle vector ``a`` onto the desired one ``e``
  (:func:`leg_hip_rotation`). The knee angle is kept, so the hip-ankle
  distance ``|a|`` cannot change: the rotation reaches ``e`` only when
  ``|e| == |a|``. The two-leg solve below is what makes the distances agree.
* **two legs** (appendix A): to move the leading ankle by ``c`` relative to
  the stance ankle, the leading ankle is shifted by ``alpha c`` and the stance
  ankle by ``(alpha - 1) c`` relative to the pelvis, the pelvis moving only
  vertically by ``dy`` (the same for both hips, since the pelvis is rigid).
  ``alpha`` solves a quadratic (:func:`alpha_roots`, derivation there); the
  root in ``[0, 1]`` nearest 0.5 is kept (:func:`select_alpha`) and, if none
  exists, the correction is halved until one does and the remainder is carried
  into later steps (:func:`solve_two_leg`, :func:`correct_steps`).
* **the real step** (:func:`correct_step`) keeps the stance ankle fixed: the
  hip rotations are blended in over the swing, the root is re-expressed at the
  stance ankle, the ankles are counter-rotated so the feet keep their world
  orientation (the stance foot stays flat), the swing knee is flexed only
  where the swing sole would go through the floor, and the centre of mass is
  checked against the support polygon.

All vectors are world-frame metres, Y up.
"""


from .step import (StepCorrection, Step, apply_step_correction, center_of_mass, correct_step, correct_steps,
                   knee_angles, support_margin)
from .two_leg import (TwoLegSolution, alpha_quadratic, alpha_roots, leg_hip_rotation, select_alpha, solve_two_leg,
                      two_leg_residual)

from . import step as _step, two_leg as _two_leg

__all__ = [*_two_leg.__all__, *_step.__all__]
