"""Foot-ground contact during transitions (§6.2) and a footskate metric.

Splicing one motion into another makes the feet jump or slide: the new
motion's root continues from where the avatar is, but its feet sit
elsewhere relative to its root. The paper keeps planted feet where they are:

* **both feet planted** across a transition from source frame ``i`` to target
  frame ``j``: the lower body is displaced by ``Delta_ij``, the planar offset
  of the feet between source and target, applied to the target frame and all
  its followers; successive transitions compose their Deltas.
* **one foot planted**: the root is re-expressed at the stance ankle for as
  long as that contact lasts (the stance foot stays put) while the other
  joints follow the (morphed) motion.
* when the contact that carried a Delta breaks, the accumulated Delta is
  reset smoothly to zero over ``reset_time`` (0.5 s by default), so the avatar
  returns to the root path the relative root prescribes.

Here a transition is a window of frames (a blend, or a single cut frame);
inside it the correction is recomputed every frame, which is the composition
of the per-frame Deltas. The displacement is applied to the root and is
planar (x, z): a planted foot is on the floor in both motions, so only its
horizontal position jumps. Anchors are ankle joints; with both feet planted
the Delta is their mean offset (a change of stance width between the motions
cannot be absorbed by a rigid displacement and leaves half of it at each foot).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..errors import ValidationError
from ..motion import Motion
from ..sole import SOLE_SITES
from .blend import ease_function

__all__ = [
    "SOLE_SITES",
    "sole_site_indices",
    "detect_contacts",
    "ContactInterval",
    "contact_intervals",
    "footskate_per_contact",
    "footskate",
    "splice_contacts",
    "ContactState",
    "contact_state",
    "contact_step",
    "ContactOffsets",
    "transition_offsets",
    "fix_transition_contacts",
]

_FEET = ("left", "right")
_SFX = {"left": "_l", "right": "_r"}


def sole_site_indices(skeleton, side: str) -> list[int]:
    """Indices of a foot's sole sites (heel, ball, toe tip) in ``skeleton.sites``."""
    names = {n + _SFX[side] for n in SOLE_SITES}
    idx = [i for i, s in enumerate(skeleton.sites) if s.name in names]
    if not idx:
        raise ValidationError(f"skeleton {skeleton.name!r} has no sole sites for the {side} foot "
                              f"(expected {sorted(names)})")
    return idx


def detect_contacts(motion: Motion, height_tol: float = 0.025, speed_tol: float = 0.3, *,
                    floor: float = 0.0) -> np.ndarray:
    """Foot-ground contacts ``(T, 2)`` bool, columns (left, right).

    A foot is in contact at a frame when one of its sole sites is within
    ``height_tol`` metres of ``floor`` and that site's horizontal speed
    (central differences) is below ``speed_tol`` m/s.
    """
    sp = motion.site_positions()
    T = motion.n_frames
    if T > 1:
        vel = np.gradient(sp[..., [0, 2]], axis=0) * motion.rate
        speed = np.linalg.norm(vel, axis=-1)
    else:
        speed = np.zeros(sp.shape[:2])
    out = np.zeros((T, 2), dtype=bool)
    for k, side in enumerate(_FEET):
        idx = sole_site_indices(motion.skeleton, side)
        low = sp[:, idx, 1] <= floor + height_tol
        slow = speed[:, idx] <= speed_tol
        out[:, k] = np.any(low & slow, axis=1)
    return out


@dataclass(frozen=True)
class ContactInterval:
    """A maximal run of contact frames ``start <= t < stop`` of one foot (0 left, 1 right)."""

    foot: int
    start: int
    stop: int


def contact_intervals(contacts: np.ndarray) -> list[ContactInterval]:
    """The contact intervals of a ``(T, 2)`` contact mask, ordered by foot then start."""
    c = np.asarray(contacts, dtype=bool)
    if c.ndim != 2 or c.shape[1] != 2:
        raise ValidationError(f"contacts must have shape (T, 2), got {c.shape}")
    out = []
    for f in range(2):
        x = np.concatenate([[False], c[:, f], [False]]).astype(int)
        d = np.diff(x)
        for s, e in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)):
            out.append(ContactInterval(f, int(s), int(e)))
    return out


def footskate_per_contact(motion: Motion, contacts: np.ndarray) -> tuple[list[ContactInterval], np.ndarray]:
    """Sliding of each planted foot, in millimetres, per contact interval.

    For each interval the foot's sole site with the lowest mean height (the
    one bearing the contact) is followed, and its horizontal frame-to-frame
    displacements are summed over the interval.
    """
    c = np.asarray(contacts, dtype=bool)
    if c.shape != (motion.n_frames, 2):
        raise ValidationError(f"footskate: contacts must be ({motion.n_frames}, 2), got {c.shape}")
    sp = motion.site_positions()
    ivs = contact_intervals(c)
    mm = np.zeros(len(ivs))
    for n, iv in enumerate(ivs):
        idx = sole_site_indices(motion.skeleton, _FEET[iv.foot])
        seg = sp[iv.start:iv.stop][:, idx]
        k = int(np.argmin(seg[:, :, 1].mean(axis=0)))
        xz = seg[:, k][:, [0, 2]]
        mm[n] = 1000.0 * float(np.sum(np.linalg.norm(np.diff(xz, axis=0), axis=-1)))
    return ivs, mm


def footskate(motion: Motion, contacts: np.ndarray) -> float:
    """Mean planted-foot sliding per contact interval, millimetres (``nan`` when there is no contact)."""
    _, mm = footskate_per_contact(motion, contacts)
    return float(mm.mean()) if mm.size else float("nan")


def splice_contacts(contacts_a: np.ndarray, contacts_b: np.ndarray, at_a: int, at_b: int, length: int) -> np.ndarray:
    """Contacts of :func:`footsee.editing.blend.blend_transition`'s output from those of its two sources.

    ``a``'s rows before ``at_a``, then for the ``length`` transition frames the
    contacts both sources agree on (``a`` past its end holds its last row),
    then ``b``'s rows from ``at_b + length``.
    """
    ca = np.asarray(contacts_a, dtype=bool)
    cb = np.asarray(contacts_b, dtype=bool)
    ia = np.minimum(at_a + np.arange(length), len(ca) - 1)
    ib = at_b + np.arange(length)
    return np.concatenate([ca[:at_a], ca[ia] & cb[ib], cb[at_b + length:]], axis=0)


@dataclass(frozen=True)
class ContactOffsets:
    """Result of :func:`transition_offsets`.

    Attributes
    ----------
    delta
        ``(T, 3)`` planar displacement added to the root (y is zero).
    anchored
        ``(T, 2)`` bool: which feet hold the correction at each frame.
    resets
        ``(break_frame, done_frame)`` of each reset: the contact broke at
        ``break_frame`` (first frame without an anchored foot) and the Delta
        is zero from ``done_frame`` on.
    reset_frames
        Frames a reset takes (``round(reset_time * rate)``, at least 1).
    """

    delta: np.ndarray
    anchored: np.ndarray
    resets: tuple[tuple[int, int], ...]
    reset_frames: int


def _windows(transitions, T: int) -> list[tuple[int, int]]:
    out = []
    for tr in transitions:
        if np.ndim(tr) == 0:
            s, e = int(tr), int(tr) + 1
        else:
            s, e = (int(v) for v in tr)
        if not (1 <= s < e <= T):
            raise ValidationError(f"transition window ({s}, {e}) must satisfy 1 <= start < stop <= {T}")
        out.append((s, e))
    return sorted(out)


@dataclass(frozen=True)
class ContactState:
    """The contact keeping (§6.2) between two frames: the state of :func:`contact_step`.

    Attributes
    ----------
    anchors
        Per foot (left, right): its anchored, corrected planar position
        ``(x, z)``, or None when that foot does not hold the correction.
    delta
        The planar Delta ``(dx, dz)`` of the last frame.
    reset
        ``(frames into the reset, dx, dz)`` while a Delta returns to zero after
        its contact broke (the Delta before the break), else None.
    contact
        The sources' contacts ``(left, right)`` at the last frame.
    ankles
        The raw planar ankles ``((x, z), (x, z))`` at the last frame (before Delta).
    """

    anchors: tuple = (None, None)
    delta: tuple[float, float] = (0.0, 0.0)
    reset: tuple[int, float, float] | None = None
    contact: tuple[bool, bool] = (False, False)
    ankles: tuple = ((0.0, 0.0), (0.0, 0.0))

    @property
    def anchored(self) -> tuple[bool, bool]:
        return (self.anchors[0] is not None, self.anchors[1] is not None)


def contact_state(contact, ankles, delta=(0.0, 0.0)) -> ContactState:
    """A state with no anchors whose last frame had ``contact`` ``(2,)`` and planar ``ankles`` ``(2, 2)``."""
    c = tuple(bool(v) for v in np.asarray(contact).reshape(2))
    a = np.asarray(ankles, dtype=float).reshape(2, 2)
    return ContactState((None, None), (float(delta[0]), float(delta[1])), None, c,
                        ((float(a[0, 0]), float(a[0, 1])), (float(a[1, 0]), float(a[1, 1]))))


def contact_step(state: ContactState, contact, ankles, transition: bool, reset_frames: int,
                 ease: str = "smoothstep", carry_to_planted: bool = False) -> tuple[ContactState, bool]:
    """One frame of contact keeping (§6.2): the written-once rule of :func:`transition_offsets` and the controller.

    Parameters
    ----------
    state
        The state after the previous frame.
    contact
        This frame's source contacts ``(left, right)`` (a foot planted in the
        motions being spliced).
    ankles
        This frame's raw planar ankles ``((x, z), (x, z))`` (before Delta).
    transition
        Whether this frame lies inside a transition window: only there do
        feet planted at the previous and this frame become anchors.
    reset_frames
        Frames ``N`` over which a Delta returns to zero once its contact breaks.
    ease, carry_to_planted
        As in :func:`transition_offsets`.

    Returns
    -------
    state : ContactState
        With this frame's Delta in ``state.delta``.
    broke : bool
        Whether the last anchored contact broke at this frame (a reset began).

    Notes
    -----
    An anchored foot that lifts drops out and the other anchors are re-set at
    their corrected positions of the previous frame (no jump); when none is
    left, the Delta decays as ``Delta_before (1 - ease(n / N))`` over the
    reset's frames ``n = 1 .. N``. In a transition, every foot planted at the
    previous frame and this one becomes an anchor at its corrected position
    of the previous frame (cancelling a reset). With anchors the Delta is the
    mean of ``anchor - ankle`` over them; otherwise it is held.
    """
    c = (bool(contact[0]), bool(contact[1]))
    ank = ((float(ankles[0][0]), float(ankles[0][1])), (float(ankles[1][0]), float(ankles[1][1])))
    px, pz = state.delta
    prev_a = state.ankles
    anchors = list(state.anchors)
    reset = state.reset
    broke = False
    lifted = [f for f in (0, 1) if anchors[f] is not None and not c[f]]
    if lifted:
        for f in lifted:
            anchors[f] = None
        for f in (0, 1):
            if anchors[f] is not None:
                anchors[f] = (prev_a[f][0] + px, prev_a[f][1] + pz)
        if carry_to_planted and anchors == [None, None]:
            for f in (0, 1):
                if state.contact[f] and c[f]:
                    anchors[f] = (prev_a[f][0] + px, prev_a[f][1] + pz)
        if anchors == [None, None]:
            reset = (0, px, pz)
            broke = True
    if transition:
        for f in (0, 1):
            if state.contact[f] and c[f] and anchors[f] is None:
                anchors[f] = (prev_a[f][0] + px, prev_a[f][1] + pz)
                reset = None
    held = [f for f in (0, 1) if anchors[f] is not None]
    if len(held) == 2:
        dx = ((anchors[0][0] - ank[0][0]) + (anchors[1][0] - ank[1][0])) / 2
        dz = ((anchors[0][1] - ank[0][1]) + (anchors[1][1] - ank[1][1])) / 2
    elif held:
        f = held[0]
        dx, dz = anchors[f][0] - ank[f][0], anchors[f][1] - ank[f][1]
    elif reset is not None:
        n, d0x, d0z = reset
        u = (n + 1) / reset_frames
        k = 1.0 - float(ease_function(ease)(min(u, 1.0)))
        dx, dz = d0x * k, d0z * k
        reset = None if u >= 1 else (n + 1, d0x, d0z)
    else:
        dx, dz = px, pz
    return ContactState(tuple(anchors), (dx, dz), reset, c, ank), broke


def transition_offsets(motion: Motion, contacts: np.ndarray, transitions: Sequence, *,
                       reset_time: float = 0.5, ease: str = "smoothstep",
                       carry_to_planted: bool = False) -> ContactOffsets:
    """The root displacement that keeps planted feet in place through transitions (§6.2).

    Parameters
    ----------
    motion
        The spliced motion (e.g. :func:`~footsee.editing.blend.blend_transition` output).
    contacts
        ``(T, 2)`` contacts of the spliced motion's *sources* (a foot planted in
        both sources; see :func:`splice_contacts`), not of the spliced motion,
        whose feet slide.
    transitions
        Frames ``j`` of hard cuts (source frame ``j - 1`` -> target ``j``) or
        ``(start, stop)`` windows of blended frames.
    reset_time
        Seconds over which the Delta returns to zero after its contact breaks.
    carry_to_planted
        Not in the paper: when the last anchored foot lifts while another foot
        is planted, hand the correction over to that foot instead of resetting,
        so the reset waits for a moment with no foot planted. The paper's
        reset makes a foot that is planted during the reset slide with it;
        this option trades that sliding for a lasting offset of the root path.

    Notes
    -----
    Walking forward through the frames with :func:`contact_step`: at a
    transition frame ``k`` every foot planted at ``k - 1`` and ``k`` becomes
    an anchor at its corrected position of frame ``k - 1``. While anchors
    exist, ``Delta(k)`` is the mean over them of ``anchor - ankle(k)``
    (planar): both feet planted gives the paper's ``Delta_ij`` (composed with
    any earlier Delta, since anchors are corrected positions), one foot the
    stance-ankle re-rooting. When an anchored foot lifts, the remaining
    anchors are re-set at their corrected positions of the previous frame (no
    jump). When the last anchor lifts at frame ``b``, the Delta decays as
    ``Delta(b-1) (1 - ease((k - b + 1) / N))`` and is zero from ``b + N - 1``
    on (``N`` frames = ``reset_time``). Feet that land outside a transition do
    not become anchors, so any foot planted during a reset slides with it.
    """
    c = np.asarray(contacts, dtype=bool)
    T = motion.n_frames
    if c.shape != (T, 2):
        raise ValidationError(f"transition_offsets: contacts must be ({T}, 2), got {c.shape}")
    if not (reset_time >= 0):
        raise ValidationError(f"transition_offsets: reset_time must be >= 0, got {reset_time}")
    wins = _windows(transitions, T)
    in_tr = np.zeros(T, dtype=bool)
    for s, e in wins:
        in_tr[s:e] = True
    pos = motion.positions()
    sk = motion.skeleton
    ank = np.stack([pos[:, sk.role("ankle", s)][:, [0, 2]] for s in _FEET], axis=1)  # (T, 2, 2)
    N = max(1, int(round(reset_time * motion.rate)))
    ease_function(ease)
    delta = np.zeros((T, 2))
    anchored = np.zeros((T, 2), dtype=bool)
    resets: list[tuple[int, int]] = []
    state = contact_state(c[0], ank[0])
    for k, (ck, ak) in enumerate(zip(c.tolist(), ank.tolist())):
        state, broke = contact_step(state, ck, ak, bool(in_tr[k]) and k > 0, N, ease, carry_to_planted)
        if broke:
            resets.append((k, k + N - 1))
        delta[k] = state.delta
        anchored[k] = state.anchored
    d3 = np.zeros((T, 3))
    d3[:, [0, 2]] = delta
    return ContactOffsets(d3, anchored, tuple(resets), N)


def fix_transition_contacts(motion: Motion, contacts: np.ndarray, transitions: Sequence, *,
                            reset_time: float = 0.5, ease: str = "smoothstep",
                            carry_to_planted: bool = False) -> Motion:
    """The motion with :func:`transition_offsets` added to its root (§6.2)."""
    off = transition_offsets(motion, contacts, transitions, reset_time=reset_time, ease=ease,
                             carry_to_planted=carry_to_planted)
    return motion.with_(root_positions=motion.root_positions + off.delta)
