"""Procedural behaviours: the paper's repertoire on the common 21-joint skeleton.

The embedded default database and the test sessions are made of these. Each
generator takes a :class:`~footsee.synth.subject.Subject`, a
``numpy.random.Generator`` and optional parameters and returns a
:class:`Behaviour`: a 60 Hz :class:`~footsee.motion.Motion` that starts and
ends in the subject's neutral stance, its class label (``footsee.labels``),
the action's onset/end frames and meta data. The repertoire follows the
paper's database (§4.1, §7): kicks and punches, left and right, low /
middle / high; steps forward, backward, left and right with either leading
foot, back to stance; weight transfers left, right, forward, backward and
down; and quiet standing.

How a behaviour is made
-----------------------
A behaviour is a *plan* of smooth tracks (:mod:`.solve`), then an analytic
solve:

* the horizontal centre of mass (COM) path, the pelvis height offset and
  orientation, the trunk's lean and twist, the head's gaze;
* per foot: the ankle target, the foot's pitch and yaw and the toe bend, for
  the ground phases through a *pivot* (the ball while the heel rises, the
  heel or the ball while the foot lands), so a foot rolling on the floor
  keeps its contact point exactly fixed; in the air of a kick, a hip-relative
  path from hip and knee angles (chamber, extension, rechamber);
* per arm: the wrist target and the elbow's hinge direction in the chest frame.

Tracks are minimum-jerk Hermite curves through keys (:mod:`.tracks`). The
solve (:func:`.solve.realize`) fixes planted feet exactly and moves the
pelvis until the whole-body COM follows the planned path, so heavy limbs are
counterbalanced.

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

Every constant is named, with its unit and source, in :mod:`.params` and
:mod:`.action_params` (:func:`parameter_table` lists them all).

The world frame is the project's: Y up, the subject faces +Z, +X is the
subject's left; the neutral stance is centred on the pad (the feet's common
centre at x = z = 0).

Modules
-------
``datatypes`` (Behaviour, Stance), ``params`` and ``action_params`` (the
constants), ``geometry`` (the skeleton as the solve sees it), ``tracks``
(keys, clock), ``pendulum`` (COM from COP), ``solve`` (plan and solve),
``contacts`` (contacts, load, COM), ``stance`` (neutral stance, arm
carriages), ``blocks`` (sway, a foot's swing, the guard), one module per
family -- ``quiet``, ``kicks``, ``punches``, ``steps``,
``weight_transfers`` -- and ``repertoire`` (class key -> generator).
"""

from __future__ import annotations

from .contacts import center_of_mass, foot_contacts
from .datatypes import CONTACT_THRESHOLD, RATE, SOLE_SITES, Behaviour, Stance
from .kicks import kick
from .params import parameter_table
from .pendulum import pendulum_com
from .punches import punch
from .quiet import quiet_standing
from .repertoire import REPERTOIRE, generate
from .stance import neutral_pose, neutral_stance
from .steps import step
from .tracks import hermite_track
from .weight_transfers import weight_transfer

__all__ = [
    "RATE",
    "Behaviour",
    "Stance",
    "neutral_stance",
    "neutral_pose",
    "center_of_mass",
    "foot_contacts",
    "hermite_track",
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
    "parameter_table",
]
