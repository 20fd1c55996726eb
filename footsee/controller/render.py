"""Rendering one pad frame's five 60 Hz output frames (§6), and the root speed limit.

For pad frame ``i`` the clip is sampled at the next five positions
(``rate`` clip frames per output frame, plus any realignment), joints
slerped at the fractional frames in one call, the planar root *accumulated*
from the clip's path (eq. 6: output frame ``t`` moves by
``P(u_t) - P(u_{t-1})``), the decaying transition displacement applied, the
ankles found by FK of the two legs, then per frame the contact Delta (§6.2,
:func:`footsee.editing.contact.contact_step`) and the idle re-centring
offset added to the root. Last, the root's step from one output frame to the
next is clamped to ``max_root_speed`` (beyond the paper: whatever the input,
the avatar does not fly).
"""

from __future__ import annotations

import numpy as np

from .. import quat as _quat
from ..editing.blend import ease_function
from ..editing.contact import ContactState, contact_step
from ..editing.timewarp import path_at
from ..labels import QUIET
from .avatar import Avatar, Contacts, Displacement, Playback, Pose, Recentre
from .frames import FrameBlock
from .session import Session

__all__ = ["render", "hold_frames", "limit_steps"]


def hold_frames(session: Session, i: int) -> FrameBlock:
    """The five pre-roll frames of pad frame ``i < 0``: the neutral pose."""
    t, kin = session.timing, session.kin
    r = t.ratio
    j = np.arange(r)
    te = t.emit_time(i)
    return FrameBlock(r * i + j, np.full(r, i), np.full(r, te), te + j / t.rate,
                      np.broadcast_to(kin.neutral_q, (r,) + kin.neutral_q.shape).copy(),
                      np.broadcast_to(kin.neutral_root, (r, 3)).copy(), np.full(r, np.nan), np.zeros(r),
                      ("hold",) * r, (None,) * r, ("hold",) * r, (QUIET,) * r).freeze()


def limit_steps(start: np.ndarray, roots: np.ndarray, max_step: float) -> np.ndarray:
    """Roots ``(N, 3)`` whose steps (from ``start`` on) are at most ``max_step`` long: clamped, then caught up.

    >>> limit_steps(np.zeros(3), np.array([[0.1, 0, 0], [0.1, 0, 0], [0.1, 0, 0]]), 0.05)[:, 0]
    array([0.05, 0.1 , 0.1 ])
    """
    if not np.isfinite(max_step):
        return roots
    steps = np.diff(np.vstack([start[None], roots]), axis=0)
    if float(np.max(np.einsum("ij,ij->i", steps, steps))) <= max_step * max_step:
        return roots
    out = np.empty_like(roots)
    cur = np.asarray(start, dtype=float)
    for j, want in enumerate(roots):
        d = want - cur
        n = float(np.sqrt(d @ d))
        cur = want if n <= max_step else cur + d * (max_step / n)
        out[j] = cur
    return out


def _positions(play: Playback, r: int) -> tuple[np.ndarray, int]:
    """The clip positions of the next ``r`` output frames (clamped to the clip) and the realignment frames left."""
    us = np.empty(r)
    u = play.u
    extra_left = play.extra_left
    for j in range(r):
        step_u = play.rate
        if extra_left > 0:
            step_u += play.extra
            extra_left -= 1
        u = u + step_u
        us[j] = u
    return np.clip(us, 0.0, play.clip.n - 1), extra_left


def _displaced(session: Session, disp: Displacement, rots: np.ndarray, y: np.ndarray, r: int):
    """Poses and root heights with the transition displacement (weight ``1 - ease(age / L)``), and the weights."""
    L = session.editing.trans_frames
    if disp.rv is None or L == 0 or disp.age >= L:  # no displacement left: the weights are all 0
        return rots, y, np.zeros(r)
    ages = disp.age + np.arange(r)
    w = np.where(ages <= L, 1.0 - ease_function(session.params.ease)(ages / L), 0.0)
    q = _quat.mul(_quat.from_rotvec(w[:, None, None] * disp.rv[None]), rots)
    return q, y + w * disp.dy, w


def _offsets(session: Session, av: Avatar, cont: list, ank: list, r: int):
    """Per output frame the contact Delta plus the re-centring shift ``(r, 2)``; the new contact and re-centring state."""
    p, ed = session.params, session.editing
    cs: ContactState = av.contacts.state
    window = av.contacts.window
    sx, sz = av.recentre.shift
    tx, tz = av.recentre.target
    alpha = ed.recentre_alpha
    off = np.empty((r, 2))
    for j in range(r):
        if p.contacts:
            cs, _ = contact_step(cs, cont[j], ank[j], window > 0, ed.reset_frames, p.ease)
        else:
            cs = ContactState(cs.anchors, cs.delta, cs.reset, tuple(cont[j]), tuple(map(tuple, ank[j])))
        window = max(window - 1, 0)
        sx = sx + alpha * (tx - sx)
        sz = sz + alpha * (tz - sz)
        off[j, 0] = cs.delta[0] + sx
        off[j, 1] = cs.delta[1] + sz
    return off, Contacts(cs, window), Recentre((sx, sz), (tx, tz))


def render(session: Session, av: Avatar, i: int) -> tuple[Avatar, FrameBlock]:
    """The output frames ``5i .. 5i+4`` of pad frame ``i`` and the avatar after them."""
    t, kin = session.timing, session.kin
    r = t.ratio
    play, pose, disp = av.playback, av.pose, av.displacement
    clip = play.clip
    us, extra_left = _positions(play, r)
    rots = _quat.interpolate_frames(clip.quats, us)
    P = path_at(clip.root, np.concatenate([[max(play.u, 0.0)], us]))
    steps = np.diff(P[:, [0, 2]], axis=0)
    if disp.pending_step is not None:
        steps[0] = disp.pending_step
    raw_xz = pose.raw_root[[0, 2]] + np.cumsum(steps, axis=0)
    q, y, w = _displaced(session, disp, rots, P[1:, 1], r)
    raw_root = np.column_stack([raw_xz[:, 0], y, raw_xz[:, 1]])
    ank = kin.ankle_positions(q, raw_root)[:, :, [0, 2]]
    cont = clip.contacts[np.clip(np.rint(us).astype(int), 0, clip.n - 1)]
    off, contacts, recentre = _offsets(session, av, cont.tolist(), ank.tolist(), r)
    roots = raw_root.copy()
    roots[:, 0] += off[:, 0]
    roots[:, 2] += off[:, 1]
    shown = limit_steps(pose.shown_root, roots, session.editing.max_root_step)
    te = t.emit_time(i)
    j = np.arange(r)
    take_frame = np.full(r, np.nan) if clip.kind == "hold" else clip.offset + us
    block = FrameBlock(r * i + j, np.full(r, i), np.full(r, te), te + j / t.rate, q, shown, take_frame, w,
                       (clip.source,) * r, (clip.take,) * r, (play.mode,) * r, (play.label,) * r).freeze()
    new_pose = Pose(q[-1], q[-2], raw_root[-1], raw_root[-2], ank[-1] + off[-1][None, :], shown[-1])
    new_play = Playback(clip, play.mode, play.label, float(us[-1]), play.rate, play.extra, extra_left)
    new_disp = Displacement(disp.rv, disp.dy, disp.age + r, None)
    return Avatar(new_play, new_pose, new_disp, contacts, recentre, av.plan), block
