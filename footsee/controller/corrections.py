"""Pressure-driven corrections (§6.1): the pad -> avatar calibration, idle re-centring, step landings by IK.

The user's ankles seen in pressure (:attr:`footsee.features.FrameFeatures.ankle`,
the heel region's centroid) are kept for the last :data:`HISTORY` pad frames
(:class:`AnkleHistory`). A per-foot offset pad -> avatar is calibrated at the
first frame where both feet are in full contact (or given). While idle with
both feet in full contact, the avatar is re-centred smoothly on the user's
feet when they drift apart by more than ``ik_threshold``; during a step
action, each database landing is corrected with the two-leg IK
(:func:`footsee.editing.ik.correct_step`) once the user's own landing is in
the look-ahead frames.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .. import quat as _quat
from ..editing.blend import ease_function
from ..editing.ik import correct_step
from ..editing.timewarp import path_at
from ..recognition import RecognitionParams
from .avatar import Avatar, Recentre
from .clips import Clip, StepPlan, frozen
from .records import StepFix
from .session import Kinematics, Session

__all__ = ["HISTORY", "AnkleHistory", "empty_history", "push", "calibrate", "recentre", "correct_steps"]

#: Pad frames of pressure ankles kept.
HISTORY = 128
_FEET = ("left", "right")


@dataclass(frozen=True, eq=False)
class AnkleHistory:
    """The last ``H`` pad frames, a ring: pressure ankles ``(H, 2, 2)``, their validity ``(H, 2)``, faults ``(H,)``.

    Pad frame ``f`` (of the ``n`` received) sits in row ``f % H`` while
    ``n - H <= f < n``; ``fault[row]`` tells that its slot was filled by a
    substitute (a sensor fault).
    """

    ankles: np.ndarray
    valid: np.ndarray
    fault: np.ndarray
    n: int = 0

    def any_fault(self, first: int, last: int) -> bool:
        """Whether a frame of ``first .. last`` (those held) was a fault."""
        lo, hi = max(first, self.n - self.valid.shape[0]), min(last, self.n - 1)
        return hi >= lo and bool(self.fault[self.rows(lo, hi)].any())

    def row(self, frame: int) -> int | None:
        """The row of pad frame ``frame`` (None when not held)."""
        h = self.valid.shape[0]
        return frame % h if self.n - h <= frame < self.n else None

    def rows(self, first: int, last: int) -> np.ndarray:
        return np.arange(first, last + 1) % self.valid.shape[0]


def empty_history(h: int = HISTORY) -> AnkleHistory:
    return AnkleHistory(frozen(np.full((h, 2, 2), np.nan)), frozen(np.zeros((h, 2), dtype=bool), bool),
                        frozen(np.zeros(h, dtype=bool), bool), 0)


def push(hist: AnkleHistory, ankle, valid, fault: bool = False) -> AnkleHistory:
    """The history with one more pad frame (``ankle`` None: a frame without an estimate)."""
    a = np.array(hist.ankles)
    v = np.array(hist.valid)
    f = np.array(hist.fault)
    r = hist.n % v.shape[0]
    if ankle is None:
        a[r] = np.nan
        v[r] = False
    else:
        a[r] = ankle
        v[r] = valid
    f[r] = fault
    for x in (a, v, f):
        x.setflags(write=False)
    return AnkleHistory(a, v, f, hist.n + 1)


def calibrate(hist: AnkleHistory, av: Avatar, offset, i: int):
    """The pad -> avatar offset ``(2, 2)``: as given, else from the first pad frame with both feet in full contact."""
    if offset is not None:
        return offset
    r = hist.row(i)
    if r is None or not bool(hist.valid[r].all()):
        return None
    return frozen(av.pose.shown_ankles - hist.ankles[r])


def recentre(session: Session, hist: AnkleHistory, av: Avatar, offset, i: int) -> Avatar:
    """While idle with both feet in full contact, aim the re-centring at the user's feet."""
    p = session.params
    if not (p.ik and p.recentre) or av.playback.mode != "idle" or offset is None:
        return av
    r = hist.row(i)
    if r is None or not bool(hist.valid[r].all()):
        return av
    drift = np.mean(hist.ankles[r] + offset - av.pose.shown_ankles, axis=0)
    if np.linalg.norm(drift) <= p.ik_threshold:
        return av
    sx, sz = av.recentre.shift
    return replace(av, recentre=Recentre(av.recentre.shift, (sx + float(drift[0]), sz + float(drift[1]))))


def _user_landing(hist: AnkleHistory, foot: int, lo: int):
    """The user's landing of ``foot`` after pad frame ``lo``: (frame, lead ankle, stance ankle) or None.

    The foot must lose full contact at or after ``lo`` for at least two pad
    frames (shorter dropouts are weight-shift flicker) and regain it; the
    stance ankle is the other foot's estimate at the landing frame, or the
    nearest valid one within three frames before it.
    """
    newest = hist.n - 1
    first = max(lo, newest - hist.valid.shape[0] + 1)
    if first > newest:
        return None
    valid = hist.valid[hist.rows(first, newest), foot]
    x = np.concatenate([[True], valid, [True]]).astype(int)
    d = np.diff(x)
    g = None
    for a, b in zip(np.flatnonzero(d == -1), np.flatnonzero(d == 1)):
        if b - a >= 2 and b < valid.size:
            g = first + int(b)
            break
    if g is None:
        return None
    lead = hist.ankles[hist.row(g), foot]
    for f in range(g, max(first, g - 3) - 1, -1):
        rf = hist.row(f)
        if hist.valid[rf, 1 - foot]:
            return g, lead, hist.ankles[rf, 1 - foot]
    return None


def _landing_correction(session: Session, av: Avatar, clip: Clip, foot: int, touchdown: int, lead, offset):
    """The planar correction ``c`` that puts the clip's landing of ``foot`` on the user's (None if within threshold).

    Where the avatar's foot would land: the clip's ankle at touchdown carried
    into the avatar's frame (accumulated raw root, contact Delta, re-centring),
    with the stance foot where it is now.
    """
    p = session.params
    play = av.playback
    ank = session.kin.ankle_positions(clip.quats[[touchdown]], clip.root[[touchdown]])[0][:, [0, 2]]
    carry = (av.pose.raw_root[[0, 2]] - path_at(clip.root, np.array([max(play.u, 0.0)]))[0, [0, 2]]
             + np.asarray(av.contacts.state.delta) + np.asarray(av.recentre.target))
    c = (lead + offset[foot]) - (ank[foot] + carry)
    if np.linalg.norm(c) <= p.ik_threshold:
        return None
    if np.linalg.norm(c) > p.ik_max:
        c = c * (p.ik_max / np.linalg.norm(c))
    return c


def _corrected(session: Session, clip: Clip, c, foot: int, t0: int, touchdown: int):
    """The clip with its landing moved by ``c``: the IK on the swing, carried on by :func:`_release`; and the IK's result."""
    kin, t = session.kin, session.timing
    w0 = max(t0 - 1, 0)  # the IK on the swing only; _release carries it on (and keeps it cheap)
    try:
        res = correct_step(clip.motion(kin.skeleton, t.rate, w0, touchdown + 1), c, _FEET[foot], t0 - w0,
                           touchdown - w0, com_check=False)
    except (ValueError, ArithmeticError):  # a solve that fails on its input (ValidationError, LinAlgError, ...)
        # leaves the step as it is: an online loop must not stop; a programming error still surfaces
        return None, None
    q = np.array(clip.quats)
    q[w0:touchdown + 1] = res.motion.quats()
    root = np.array(clip.root)
    root[w0:touchdown + 1] = res.motion.root_positions
    q, root = _release(kin, session.params.ease, q, root, clip.quats, clip.root, clip.contacts, foot, touchdown)
    return replace(clip, quats=frozen(q), root=frozen(root)), res


def correct_steps(session: Session, hist: AnkleHistory, av: Avatar, offset, i: int) -> tuple[Avatar, tuple]:
    """Correct the next planned landing once the user's landing is in the look-ahead frames (§6.1)."""
    plan = av.plan
    play = av.playback
    if plan is None or play.mode != "action" or offset is None:
        return av, ()
    rp: RecognitionParams = session.rparams
    steps = list(plan.steps)
    clip = play.clip
    fixes = []
    while steps:
        foot, takeoff, touchdown = steps[0]
        if touchdown <= play.u + 1:  # too late: the landing is (almost) shown
            steps.pop(0)
            continue
        speed = max(play.rate * session.timing.ratio, 1e-6)  # clip frames per pad frame
        lo = i + int(np.floor((takeoff - play.u) / speed)) - 2
        land = _user_landing(hist, foot, max(lo, plan.start_frame - rp.look_back))
        if land is None:
            break  # not visible yet: try again at the next pad frame
        steps.pop(0)
        g, lead, _stance = land
        c = _landing_correction(session, av, clip, foot, touchdown, lead, offset)
        t0 = int(max(takeoff, np.ceil(play.u)))
        if c is None or t0 >= touchdown:
            continue
        new_clip, res = _corrected(session, clip, c, foot, t0, touchdown)
        if new_clip is None:
            continue
        clip = new_clip
        applied = np.asarray(c, dtype=float) - np.asarray(res.solution.remainder_c)[[0, 2]]
        fixes.append(StepFix(i, g, _FEET[foot], clip.offset + touchdown, float(c[0]), float(c[1]),
                             float(applied[0]), float(applied[1])))
    if not fixes and len(steps) == len(plan.steps):
        return av, ()
    new_plan = StepPlan(tuple(steps), plan.start_frame) if steps else None
    return replace(av, playback=replace(play, clip=clip), plan=new_plan), tuple(fixes)


def _release(kin: Kinematics, ease: str, qc: np.ndarray, rc: np.ndarray, qo: np.ndarray, ro: np.ndarray,
             contacts: np.ndarray, foot: int, touchdown: int) -> tuple[np.ndarray, np.ndarray]:
    """Continue a corrected step past its touchdown, and let the correction go at the foot's next swing.

    ``qc``/``rc`` (quaternions ``(T, J, 4)``, roots ``(T, 3)``) hold the IK's
    frames up to ``touchdown`` (§6.1, :func:`~footsee.editing.ik.correct_step`
    on a window ending there); later frames are rebuilt from the original
    ``qo``/``ro``: the corrected pose's difference to the original at the
    touchdown (per joint, left-multiplied as the IK's hip rotation is) is held
    until the corrected foot lifts again at ``a``, then decays to zero by its
    next touchdown ``b`` (displacement mapping). The root is re-expressed at a
    planted ankle (the stance foot, else the corrected one; held while both
    are in the air), so planted feet do not slide; after ``b`` the original
    motion plays with the translation reached there. Without a later swing
    the correction is held to the end.
    """
    T = qo.shape[0]
    td = int(touchdown)
    if td >= T - 1:
        return qc, rc
    c = contacts
    lifts = np.flatnonzero(~c[td + 1:, foot])
    a = td + 1 + int(lifts[0]) if lifts.size else T
    lands = np.flatnonzero(c[a:, foot]) if a < T else np.array([], dtype=int)
    b = a + int(lands[0]) if lands.size else T
    D = _quat.as_rotvec(_quat.mul(qc[td], _quat.inv(qo[td])))  # (J, 3)
    t = np.arange(td + 1, T)
    ef = ease_function(ease)
    w = np.where(t < a, 1.0, np.where(t <= b, 1.0 - ef((t - a) / max(b - a, 1)), 0.0))
    q = np.array(qc)
    q[td + 1:] = _quat.mul(_quat.from_rotvec(w[:, None, None] * D[None]), qo[td + 1:])
    root = np.array(rc)
    root[td + 1:] = ro[td + 1:]
    root[td + 1:, 1] += w * (rc[td, 1] - ro[td, 1])
    # re-root at a planted ankle, frame by frame (the IK's own rule, carried on)
    stop = min(b, T - 1) + 1
    ank = kin.ankle_positions(q[td:stop], root[td:stop])[:, :, [0, 2]]  # row 0: the touchdown frame (corrected)
    X = np.zeros((stop - td, 2))
    anchor, target = None, None
    for n in range(1, stop - td):
        fr = td + n
        f = (1 - foot) if c[fr, 1 - foot] else (foot if c[fr, foot] else None)
        if f is None:
            X[n] = X[n - 1]
            anchor = None
            continue
        if f != anchor:
            target = ank[n - 1, f] + X[n - 1]
            anchor = f
        X[n] = target - ank[n, f]
    root[td + 1:stop, 0] += X[1:, 0]
    root[td + 1:stop, 2] += X[1:, 1]
    root[stop:, 0] += X[-1, 0]
    root[stop:, 2] += X[-1, 1]
    return q, root
