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

import math

import numpy as np

from .. import quat as _quat
from ..editing.blend import ease_function
from ..editing.contact import ContactState, contact_step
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


def limit_steps(start, roots, max_step: float) -> np.ndarray:
    """Roots ``(N, 3)`` whose steps (from ``start`` on) are at most ``max_step`` long: clamped, then caught up.

    >>> limit_steps(np.zeros(3), np.array([[0.1, 0, 0], [0.1, 0, 0], [0.1, 0, 0]]), 0.05)[:, 0]
    array([0.05, 0.1 , 0.1 ])
    """
    return np.array(_limit([float(v) for v in start], np.asarray(roots, dtype=float).tolist(), max_step))


def _limit(cur: list, rows: list, max_step: float) -> list:
    """:func:`limit_steps` on lists of floats (rows are replaced where a step is clamped)."""
    for j, want in enumerate(rows):
        d0, d1, d2 = want[0] - cur[0], want[1] - cur[1], want[2] - cur[2]
        n = (d0 * d0 + d1 * d1 + d2 * d2) ** 0.5
        if n > max_step:
            k = max_step / n
            want = [cur[0] + d0 * k, cur[1] + d1 * k, cur[2] + d2 * k]
            rows[j] = want
        cur = want
    return rows


def _positions(play: Playback, r: int) -> list:
    """The clip positions of the next ``r`` output frames, clamped to the clip; and the realignment frames left."""
    us = []
    u = play.u
    extra_left = play.extra_left
    top = float(play.clip.n - 1)
    for _ in range(r):
        step_u = play.rate
        if extra_left > 0:
            step_u += play.extra
            extra_left -= 1
        u = u + step_u
        us.append(min(max(u, 0.0), top))
    return us, extra_left


def _path(root: np.ndarray, ts: list) -> list:
    """:func:`footsee.editing.timewarp.path_at` of a clip's root at a few positions, in plain floats."""
    m = root.shape[0]
    if m == 1:
        return [root[0].tolist()] * len(ts)
    ts = [min(max(t, 0.0), m - 1.0) for t in ts]
    i0 = [min(math.floor(t), m - 2) for t in ts]
    lo = min(i0)
    rows = root[lo:max(i0) + 2].tolist()
    out = []
    for t, i in zip(ts, i0):
        f = t - i
        a, b = rows[i - lo], rows[i - lo + 1]
        out.append([(1.0 - f) * a[0] + f * b[0], (1.0 - f) * a[1] + f * b[1], (1.0 - f) * a[2] + f * b[2]])
    return out


def _raw_roots(pose: Pose, disp: Displacement, P: list, r: int) -> tuple[list, list]:
    """The raw roots of the ``r`` frames: planar steps of the clip's path accumulated (eq. 6), heights from it."""
    cx = cz = 0.0
    x0, z0 = float(pose.raw_root[0]), float(pose.raw_root[2])
    xs, zs = [], []
    for j in range(r):
        if j == 0 and disp.pending_step is not None:
            sx, sz = float(disp.pending_step[0]), float(disp.pending_step[1])
        else:
            sx, sz = P[j + 1][0] - P[j][0], P[j + 1][2] - P[j][2]
        cx += sx
        cz += sz
        xs.append(x0 + cx)
        zs.append(z0 + cz)
    return xs, zs


def _displaced(session: Session, disp: Displacement, rots: np.ndarray, y: list, r: int):
    """Poses and root heights with the transition displacement (weight ``1 - ease(age / L)``), and the weights."""
    L = session.editing.trans_frames
    if disp.rv is None or L == 0 or disp.age >= L:  # no displacement left: the weights are all 0
        return rots, y, _ZEROS[r]
    ages = disp.age + np.arange(r)
    w = np.where(ages <= L, 1.0 - ease_function(session.params.ease)(ages / L), 0.0)
    q = _quat.mul(_quat.from_rotvec(w[:, None, None] * disp.rv[None]), rots)
    return q, [yj + wj * disp.dy for yj, wj in zip(y, w.tolist())], w


_ZEROS = {n: np.zeros(n) for n in range(1, 17)}
for _z in _ZEROS.values():
    _z.setflags(write=False)


def _offsets(session: Session, av: Avatar, cont: list, ank: list, r: int):
    """Per output frame the contact Delta plus the re-centring shift; the new contact and re-centring state."""
    p, ed = session.params, session.editing
    cs: ContactState = av.contacts.state
    window = av.contacts.window
    sx, sz = av.recentre.shift
    tx, tz = av.recentre.target
    alpha = ed.recentre_alpha
    off = []
    for j in range(r):
        if p.contacts:
            cs, _ = contact_step(cs, cont[j], ank[j], window > 0, ed.reset_frames, p.ease)
        else:
            cs = ContactState(cs.anchors, cs.delta, cs.reset, tuple(cont[j]), tuple(map(tuple, ank[j])))
        window = max(window - 1, 0)
        sx = sx + alpha * (tx - sx)
        sz = sz + alpha * (tz - sz)
        off.append((cs.delta[0] + sx, cs.delta[1] + sz))
    return off, Contacts(cs, window), Recentre((sx, sz), (tx, tz))


def render(session: Session, av: Avatar, i: int) -> tuple[Avatar, FrameBlock]:
    """The output frames ``5i .. 5i+4`` of pad frame ``i`` and the avatar after them."""
    t, kin = session.timing, session.kin
    r = t.ratio
    play, pose, disp = av.playback, av.pose, av.displacement
    clip = play.clip
    us, extra_left = _positions(play, r)
    u = np.array(us)
    rots = _quat.interpolate_frames(clip.quats, u)
    P = _path(clip.root, [max(play.u, 0.0)] + us)
    xs, zs = _raw_roots(pose, disp, P, r)
    q, y, w = _displaced(session, disp, rots, [p[1] for p in P[1:]], r)
    raw_root = np.array([xs, y, zs]).T
    ank = kin.ankle_positions(q, raw_root)[:, :, 0::2].tolist()
    top = clip.n - 1
    cont = clip.contacts[[min(max(int(round(v)), 0), top) for v in us]].tolist()
    off, contacts, recentre = _offsets(session, av, cont, ank, r)
    rows = [[xs[j] + off[j][0], y[j], zs[j] + off[j][1]] for j in range(r)]
    shown = np.array(_limit(pose.shown_root.tolist(), rows, session.editing.max_root_step))
    te = t.emit_time(i)
    jj = _FRAME[r]
    take_frame = np.full(r, np.nan) if clip.kind == "hold" else clip.offset + u
    block = FrameBlock(r * i + jj, np.full(r, i), np.full(r, te), te + jj / t.rate, q, shown, take_frame, w,
                       (clip.source,) * r, (clip.take,) * r, (play.mode,) * r, (play.label,) * r).freeze()
    a_last = ank[-1]
    o_last = off[-1]
    shown_ankles = np.array([[a_last[0][0] + o_last[0], a_last[0][1] + o_last[1]],
                             [a_last[1][0] + o_last[0], a_last[1][1] + o_last[1]]])
    shown_ankles.setflags(write=False)
    raw_root.setflags(write=False)
    new_pose = Pose(q[-1], q[-2], raw_root[-1], raw_root[-2], shown_ankles, shown[-1])
    new_play = Playback(clip, play.mode, play.label, us[-1], play.rate, play.extra, extra_left)
    new_disp = Displacement(disp.rv, disp.dy, disp.age + r, None)
    return Avatar(new_play, new_pose, new_disp, contacts, recentre, av.plan), block


_FRAME = {n: np.arange(n) for n in range(1, 17)}
