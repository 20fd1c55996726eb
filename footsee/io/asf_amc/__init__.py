"""Acclaim ASF skeletons and AMC motions (HDM05, CMU).

An ASF file describes *bones*: each has a ``direction`` (unit vector in the
global rest frame), a ``length``, an ``axis`` (Euler angles and their order,
which give the bone's local coordinate system ``C``) and a list of rotational
degrees of freedom. An AMC file gives, frame by frame, the values of those
DOFs; the motion rotation ``M`` of a bone is composed from its DOF values in
the order they are listed, each applied after the previous one (for ``rx ry
rz``: ``M = Rz Ry Rx`` acting on column vectors, scipy's extrinsic ``"xyz"``),
and the bone's transform relative to its parent is ``L = C M C^-1``.

Mapping onto :class:`footsee.skeleton.Skeleton` (rest frames world aligned, FK
as in the rest of the library):

* joint 0 is ``"root"`` (the ASF root, positioned by the AMC ``TX TY TZ``);
* one joint per ASF bone, located at the bone's *start*, named like the bone;
  its offset is ``direction_p * length_p`` of its parent bone ``p`` (zero for
  children of the root) and its local rotation is ``L`` of the bone itself;
* the end of every leaf bone is a :class:`~footsee.skeleton.Site` named
  ``f"{bone}_end"`` (toe tips, finger tips, head top).

With all rotations identity the skeleton stands in the ASF rest pose (for
HDM05: upright, facing +Z, legs abducted by the bones' 20 degree axes). Takes
keep the performer's heading and position as recorded; nothing is rotated.

Units: ``:units length 0.45`` means one file unit is ``1/0.45`` inch, so
metres are ``value / 0.45 * 0.0254``; angles are degrees unless the ASF says
``angle rad`` (an AMC ``:RADIANS`` / ``:DEGREES`` header overrides it).

Modules: :mod:`.asf` (skeletons) and :mod:`.amc` (motions, vectorized with a
line-by-line fallback that names the offending line).

References: Acclaim ASF/AMC file format (Lander, *Working with motion
capture file formats*, Game Developer 1998); M. Müller et al.,
*Documentation: Mocap Database HDM05*, Tech. Rep. CG-2007-2, Univ. Bonn 2007.
"""

from __future__ import annotations

from ...motion import Motion
from .amc import read_amc
from .asf import INCH, AsfBone, AsfSkeleton, read_asf

__all__ = ["AsfBone", "AsfSkeleton", "read_asf", "read_amc", "read_asf_amc", "INCH"]


def read_asf_amc(asf, amc, rate: float = 120.0, performer: str = "") -> Motion:
    """Read a skeleton and one motion for it: ``read_amc(amc, read_asf(asf), rate)``."""
    return read_amc(amc, read_asf(asf), rate=rate, performer=performer)
