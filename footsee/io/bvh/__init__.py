"""BVH (Biovision Hierarchy) motion files: read and write.

Modules: :mod:`.take` (the result type, constants), :mod:`.hierarchy` and
:mod:`.frames` (the two sections' parsers), :mod:`.reader`, :mod:`.writer`,
:mod:`.stream` (a file written as it goes).

The one place where BVH meets the project's data types. Everything is converted
at this boundary: lengths by ``scale`` (default 0.01, the centimetres of the
Bandai-Namco takes to metres; writing divides by it again), degrees to radians,
Euler channels to ``scipy.spatial.transform.Rotation``.

Conventions
-----------
* Rotation channels are *intrinsic* rotations in the order the channels are
  listed: ``CHANNELS 3 Zrotation Xrotation Yrotation`` gives the local rotation
  ``Rz @ Rx @ Ry``, i.e. ``Rotation.from_euler("ZXY", [z, x, y], degrees=True)``
  (upper-case axes are intrinsic in scipy). Any of the six orders may be used,
  joint by joint.
* Position channels *replace* the joint's OFFSET in that frame (the Bandai takes
  write the offset itself into every non-root joint's position channels). A
  joint may list any subset of the six channels in any order; a missing
  position axis keeps the OFFSET's component, a missing rotation axis is 0.
* ``End Site`` blocks become :class:`~footsee.skeleton.Site` ``f"{joint}_end"``
  (``_end2``, ``_end3``... should a joint hold several).
* ``Frame Time`` is snapped to an exact ``1/N`` s when within 0.01 % of one
  (``0.0333333`` -> 30 Hz), as pybvh does; the rate is ``1 / Frame Time``.
* ``skeleton.name`` is the ROOT joint's name (BVH names no skeleton);
  ``motion.name`` is the file stem.

Per-frame translations of non-root joints
-----------------------------------------
:class:`~footsee.skeleton.Skeleton` has one fixed offset per joint, so a
non-root joint whose position channels vary cannot be held by the
:class:`~footsee.motion.Motion` alone. :func:`read_bvh_take` returns a
:class:`BvhTake` holding the file's values faithfully (``translations`` per
joint, the root channels, the channel layout, the file OFFSETs), and a Motion
built as follows:

* position channels constant over the take and equal to the OFFSET (within
  ``translation_tol`` metres) are just the offset -- the case of every
  non-root joint of the Bandai takes but one (measured deviation <= 9e-8 m);
* a translating joint that is the root's *only* child (Bandai's ``Hips`` below
  a ``joint_Root`` that stays at the origin or slides along the floor) is
  *folded* into the root trajectory: ``root' = root + R_root (t_j - offset_j)``.
  FK of every joint but the root is then exact; the root joint's own
  position moves with the folded joint (``take.folded`` names it);
* any other translating joint gets the *mean* of its translations as the
  skeleton offset, so Motion's FK is approximate there. ``BvhTake.positions()``
  is always exact.

Why not pybvh
-------------
pybvh (0.9.0), tried first, refuses position channels on
non-root joints ("pybvh does not model position channels on non-root joints"),
so it cannot read a single Bandai take (every joint has 6 channels); it also
requires exactly 3 position + 3 rotation channels on the root, writes a fixed
6 decimals and reports problems as bare ``ValueError``. The parser and writer
here are therefore our own (and pybvh is not a dependency); they handle mixed
3/6-channel joints, all six rotation orders per joint and End Sites, and raise
:class:`~footsee.errors.FormatError` naming file, line and problem.
"""

from .reader import parse_bvh, read_bvh, read_bvh_take
from .take import BANDAI_ROLES, DEFAULT_SCALE, ROTATION_ORDERS, BvhTake
from .stream import BvhStreamWriter
from .writer import format_bvh, write_bvh

__all__ = [
    "BvhTake",
    "read_bvh",
    "read_bvh_take",
    "parse_bvh",
    "format_bvh",
    "write_bvh",
    "BvhStreamWriter",
    "ROTATION_ORDERS",
    "DEFAULT_SCALE",
    "BANDAI_ROLES",
]
