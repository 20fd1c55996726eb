"""The online loop: pad frames in at 12 Hz, avatar motion frames out at 60 Hz, fixed latency (§5, §6).

Scope: thread one session's state through the pure stages -- sensor-fault
checks (:mod:`footsee.faults`), features (:mod:`footsee.features`),
recognition (:mod:`footsee.recognition`) and editing (:mod:`footsee.editing`)
-- one pad frame at a time, and turn every recognizer decision into avatar
motion: a transition into the matched database motion, a timewarp, continued
playback, or quiet standing when nothing happens.

Timing (§5): pad frame ``i`` covers ``[i/12, (i+1)/12)`` s and is available
when it ends. The recognizer decides about frame ``i`` when frame ``i + k``
arrives (``k`` look-ahead frames); the controller then computes the five 60 Hz
frames ``5i .. 5i+4`` that show the user's motion during pad frame ``i`` and
puts them in a one-pad-frame output buffer; they are *emitted* when the next
pad frame, ``i + k + 1``, arrives, at ``(i + k + 2)/12`` s: 1 current + ``k``
look-ahead + 1 buffer frame (12 frames = 1 s with the paper's ``k = 10``). The
buffer starts with five frames of the initial neutral pose, so from the very
first pad frame on every arrival emits exactly five frames: before the
session's first frames are ready the controller emits *pre-roll* frames of
the neutral pose (pad frames ``-k-1 .. -1``, negative output indices, source
``"hold"``). The controller has no clock of its own: a frame may carry its
timestamp, and a hole in the timestamps stands for missing frames
(:func:`step`).

What plays (§6):

* **idle** -- a quiet-standing segment of the database, looped with smooth
  transitions (the avatar sways naturally);
* **start / switch** -- a displacement-mapped transition (the pose difference
  between the avatar's current pose, extrapolated one frame, and the database
  motion at the event's take frame ``x 5``, decaying over
  ``transition_time``) into the database take; or, with an
  :class:`AssociationRule` for the label, into the rule's motion;
* **warp / research** -- playback advances ``warp_rate`` database frames per
  pad frame; joints are slerped at the fractional frame and the planar root is
  *accumulated* from the clip's path (eq. 6, as in :mod:`footsee.editing.timewarp`):
  output frame ``t`` moves by ``P(u_t) - P(u_{t-1})``. A realignment of a few
  frames is absorbed by a brief speed change; a larger one is a transition;
* **end** -- a transition back to idle.

Foot contact (§6.2) is kept through every transition with the per-frame rule
of :func:`footsee.editing.contact.contact_step` (the one
:func:`~footsee.editing.contact.transition_offsets` walks): feet planted in
the motion before and after a transition become anchors; both anchored -> the
planar Delta aligns them (composed over transitions); one -> that foot stays
fixed; when the last anchored foot lifts, Delta returns smoothly to zero.

Foot position (§6.1): when the ankle estimated from pressure
(:attr:`footsee.features.FrameFeatures.ankle`) and the avatar's drift apart by
more than ``ik_threshold`` (2 sensels = 25 mm), a step action's landing is
corrected with :func:`footsee.editing.ik.correct_step`, and while idle with
both feet in full contact the avatar is re-centred smoothly
(:mod:`.corrections`).

Faults (beyond the paper): every frame is classified
(:mod:`footsee.faults`: missing, wrong shape or type, NaN, out of range, a
saturated flood, a dead pad, stuck sensels). A fault is a gap: the output
goes on at 60 Hz, the last good frame is repeated to the feature and
recognition stages (or, before any good frame, the quiet-standing mean is fed
to the recognizer), playback goes on, and the gap is logged with its kind;
stuck sensels are read as 0. Whatever the input, the avatar's root moves at
most ``max_root_speed`` (3 m/s) from one output frame to the next.

State: :class:`ControllerState` is immutable and of bounded size, in small
named pieces (clock, input stage, the stages' states, the ankle history and
the avatar's playback, pose, displacement, contacts, re-centring and step
plan); :func:`step` is pure and returns an :class:`Output`: the frames
emitted as arrays (a :class:`FrameBlock`) and the records made (decisions,
gaps, transitions, step fixes), which the caller keeps or writes out
(:class:`Recorder`). :func:`run` is the batch path (features extracted in one
batch), identical to feeding frames one by one and calling :func:`finish`.

Models: a :class:`~footsee.recognition.RecognitionModel` built on the raw
features (:func:`model_from_database`, the paper's), or a bundle carrying one
with its feature and per-user normalization settings
(:class:`footsee.pipeline.FootSeeModel`); then the normalization stage
(:mod:`footsee.normalization`) runs between the features and the recognizer.
"""

from __future__ import annotations

from ..faults import check_frame as check_pad_frame
from .frames import FrameBlock, OutputFrame
from .loop import ControllerState, finish, initial_state, run, run_from_state, step
from .params import AssociationRule, ControllerParams
from .records import GAP_REASONS, MODES, Decision, Gap, Output, Recorder, StepFix, TransitionRecord
from .run import ControllerRun
from .session import database_features, model_from_database

__all__ = [
    "AssociationRule",
    "ControllerParams",
    "OutputFrame",
    "FrameBlock",
    "Output",
    "Recorder",
    "Decision",
    "Gap",
    "TransitionRecord",
    "StepFix",
    "ControllerState",
    "ControllerRun",
    "MODES",
    "GAP_REASONS",
    "model_from_database",
    "database_features",
    "check_pad_frame",
    "initial_state",
    "step",
    "finish",
    "run",
    "run_from_state",
]
