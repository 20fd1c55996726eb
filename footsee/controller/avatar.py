"""The avatar's editing state in small named pieces, and how recognizer events change what it plays (§6).

* :class:`Playback` -- the clip, where in it (``u``) and how fast;
* :class:`Pose` -- the last two raw output frames (for the transitions'
  extrapolation) and what was shown (ankles, root);
* :class:`Displacement` -- the decaying transition displacement (displacement
  mapping: the pose difference at the transition, eased out over
  ``transition_time``);
* :class:`Contacts` -- the contact keeping of §6.2
  (:class:`footsee.editing.contact.ContactState`) and the frames left in the
  transition window in which feet become anchors;
* :class:`Recentre` -- the idle re-centring offset and its target (§6.1);
* the :class:`~footsee.controller.clips.StepPlan` of landings still to correct.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .. import quat as _quat
from ..editing.contact import ContactState
from ..editing.timewarp import path_at
from ..labels import QUIET, parse_class
from ..errors import ValidationError
from ..recognition import Event
from .clips import Clip, StepPlan, action_clip, frozen, plan_steps, rule_clip
from .records import TransitionRecord
from .session import Session

__all__ = ["Playback", "Pose", "Displacement", "Contacts", "Recentre", "Avatar", "initial_avatar", "transition",
           "go_idle", "apply_event", "ensure_room"]


@dataclass(frozen=True, eq=False)
class Playback:
    """The clip being played, the clip position ``u`` of the last output frame, the clip frames per output frame.

    ``extra`` is added to the rate for ``extra_left`` more frames (a small
    realignment absorbed by a brief speed change).
    """

    clip: Clip
    mode: str
    label: str
    u: float
    rate: float
    extra: float = 0.0
    extra_left: int = 0


@dataclass(frozen=True, eq=False)
class Pose:
    """The last two raw output frames (displacement included; no contact Delta, no re-centring) and what was shown.

    ``shown_ankles`` ``(2, 2)``: the displayed planar ankles of the last
    frame (before the root speed limit); ``shown_root`` ``(3,)``: the root
    last emitted (after it).
    """

    last_q: np.ndarray
    prev_q: np.ndarray
    raw_root: np.ndarray
    prev_raw_root: np.ndarray
    shown_ankles: np.ndarray
    shown_root: np.ndarray


@dataclass(frozen=True, eq=False)
class Displacement:
    """The transition displacement: joint rotation vectors ``rv`` ``(J, 3)`` and root height ``dy``, ``age`` frames old.

    ``pending_step``: the planar root step of the first frame after a
    transition (the avatar's own last step, carried over).
    """

    rv: np.ndarray | None = None
    dy: float = 0.0
    age: int = 0
    pending_step: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class Contacts:
    """Foot-contact keeping (§6.2) and the output frames left in the current transition window."""

    state: ContactState
    window: int = 0


@dataclass(frozen=True, eq=False)
class Recentre:
    """The idle re-centring offset ``shift`` ``(dx, dz)`` and the ``target`` it approaches."""

    shift: tuple[float, float] = (0.0, 0.0)
    target: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True, eq=False)
class Avatar:
    """The whole editing state between two pad frames."""

    playback: Playback
    pose: Pose
    displacement: Displacement
    contacts: Contacts
    recentre: Recentre
    plan: StepPlan | None = None


def initial_avatar(session: Session) -> Avatar:
    """Idle, standing in the neutral pose (the idle loop's first frame)."""
    kin, idle = session.kin, session.library.idle
    q, root = kin.neutral_q, kin.neutral_root
    ank = frozen(kin.ankle_positions(q[None], root[None])[0][:, [0, 2]])
    from ..editing.contact import contact_state

    pose = Pose(q, q, root, root, ank, root)
    return Avatar(Playback(idle, "idle", QUIET, -1.0, 1.0), pose, Displacement(),
                  Contacts(contact_state(idle.contacts[0], ank)), Recentre())


def transition(session: Session, av: Avatar, clip: Clip, u0: float, rate: float, mode: str,
               label: str) -> tuple[Avatar, float]:
    """Start playing ``clip`` at ``u0`` with a displacement-mapped transition from the avatar's pose (§6).

    The displacement is the difference between the avatar's pose extrapolated
    one frame at its current angular velocity and the clip's pose at ``u0``;
    returns the new avatar and the displacement's largest joint angle.
    """
    L = session.editing.trans_frames
    u0 = float(np.clip(u0, 0.0, clip.n - 1))
    pose = av.pose
    last, prev = pose.last_q, pose.prev_q
    target = _quat.mul(last, _quat.mul(_quat.inv(prev), last))
    src0 = _quat.interpolate_frames(clip.quats, np.array([u0]))[0]
    rv = _quat.as_rotvec(_quat.mul(target, _quat.inv(src0)))
    y_t = 2.0 * pose.raw_root[1] - pose.prev_raw_root[1]
    y_src = float(path_at(clip.root, np.array([u0]))[0, 1])
    step_xz = pose.raw_root[[0, 2]] - pose.prev_raw_root[[0, 2]]
    if L == 0:
        rv = np.zeros_like(rv)
        dy = 0.0
    else:
        dy = y_t - y_src
    ang = float(np.max(np.linalg.norm(rv, axis=1))) if L > 0 else 0.0
    play = Playback(clip, mode, label, u0 - rate, float(rate))
    disp = Displacement(frozen(rv), float(dy), 0, frozen(step_xz))
    return Avatar(play, pose, disp, Contacts(av.contacts.state, max(L, 1)), av.recentre, None), ang


def go_idle(session: Session, av: Avatar) -> tuple[Avatar, float]:
    return transition(session, av, session.library.idle, 0.0, 1.0, "idle", QUIET)


def _type(label: str) -> str:
    try:
        return parse_class(label)[0]
    except ValidationError:
        return ""


def _into_take(session: Session, av: Avatar, ev: Event, i: int) -> tuple[Avatar, float]:
    """A transition into the event's database take (with the landings to correct planned for a step)."""
    lib, t = session.library, session.timing
    clip, u0 = action_clip(lib.takes[ev.take_id], ev.take_frame, ev.label, t.ratio, session.editing.post_roll_frames)
    new, ang = transition(session, av, clip, u0, ev.warp_rate, "action", ev.label)
    if session.params.ik and _type(ev.label) in session.params.ik_types:
        new = replace(new, plan=plan_steps(clip, u0, i, t.ratio))
    return new, ang


def _warp(session: Session, av: Avatar, ev: Event, i: int) -> tuple[Avatar, str, float | None]:
    """A warp or re-search event: a new rate (a small realignment absorbed) or a realigning transition."""
    play = av.playback
    if play.mode == "idle":  # the clip already ran out (segment + post-roll): the recognizer will end it
        return av, "none", None
    if play.mode == "rule":
        if session.library.rules[play.label][0].follow_warp:
            return replace(av, playback=replace(play, rate=float(ev.warp_rate))), "warp", None
        return av, "none", None
    if ev.take_id is None or ev.take_frame is None:
        return av, "none", None
    if play.mode != "action" or ev.take_id != play.clip.take:
        lib, t = session.library, session.timing
        clip, u0 = action_clip(lib.takes[ev.take_id], ev.take_frame, ev.label, t.ratio,
                               session.editing.post_roll_frames)
        new, ang = transition(session, av, clip, u0, ev.warp_rate, "action", ev.label)
        return new, "realign", ang
    # the first output frame of pad frame i should show clip frame x; after the n frames of the
    # realignment playback is where it would have been from x at the new rate
    x = ev.take_frame * session.timing.ratio - play.clip.offset
    err = x - (play.u + ev.warp_rate)
    if abs(err) <= session.params.realign_jump and 0 <= x < play.clip.n - 1:
        n = session.params.realign_frames
        return replace(av, playback=replace(play, rate=float(ev.warp_rate), extra=err / n, extra_left=n)), "warp", None
    new, ang = _into_take(session, av, ev, i)
    return new, "realign", ang


def apply_event(session: Session, av: Avatar, ev: Event, i: int) -> tuple[Avatar, str, tuple]:
    """Turn one recognizer event about pad frame ``i`` into playback: (avatar, action, transition records)."""
    ang = None
    new, action = av, "none"
    if ev.kind in ("start", "switch"):
        if ev.label in session.library.rules:
            rule, take = session.library.rules[ev.label]
            rate = ev.warp_rate if rule.follow_warp else 1.0
            new, ang = transition(session, av, rule_clip(take, ev.label, bool(rule.loop)), 0.0, rate, "rule", ev.label)
            action = "rule"
        elif ev.take_id is not None and ev.take_frame is not None:
            new, ang = _into_take(session, av, ev, i)
            action = "transition"
    elif ev.kind in ("warp", "research"):
        new, action, ang = _warp(session, av, ev, i)
    elif ev.kind == "end" and av.playback.mode in ("action", "rule"):
        new, ang = go_idle(session, av)
        action = "idle"
    if ang is None:
        return new, action, ()
    rec = TransitionRecord(session.timing.ratio * i, i, av.playback.clip.source, new.playback.clip.source, ang,
                           session.editing.trans_frames)
    return new, action, (rec,)


def ensure_room(session: Session, av: Avatar) -> tuple[Avatar, tuple]:
    """At a pad-frame boundary: wrap a loop or go idle when the clip cannot fill the next pad frame."""
    play = av.playback
    r = session.timing.ratio
    need = play.u + r * play.rate + (play.extra * min(play.extra_left, r))
    if play.mode == "hold" or need <= play.clip.n - 1:
        return av, ()
    if play.clip.loop:
        new, ang = transition(session, av, play.clip, 0.0, play.rate, play.mode, play.label)
    else:
        new, ang = go_idle(session, av)
    return new, ((play.clip.source, new.playback.clip.source, ang),)
