"""A real take as a session: quiet standing, blend in, the take frame for frame, blend out, quiet standing.

Along the session's timeline::

    | quiet hold (sway) | blend in | the take, frame for frame | blend out | quiet hold (sway) |

The take is copied frame for frame: inside ``[take_start, take_end)`` the
session's rotations and root positions *are* the retargeted 60 Hz take's
(tested), up to the pad placement that :func:`simulate_pad` applies to the
whole session.

Ground truth. Segments tile the session in both clocks (boundaries are
multiples of the 5 motion frames per pad frame): quiet, the action, quiet.
The action segment is *where the body moves*
(:func:`~footsee.synth.real_sessions.activity.active_range`): frames whose
RMS joint speed (world, low-passed by a 0.1 s moving average) exceeds
``activity_speed`` (0.15 m/s; quiet standing stays below a few cm/s),
widened by 0.1 s. When the take is already moving at its first frame --
true of almost every HDM05 cut take -- the blend in belongs to the action
(the performer starts moving there), and likewise at the end; a static
lead-in or lead-out inside the take counts as quiet standing. ``meta``
records the source take, ``take_start``/``take_end``, mirroring and the
quiet durations.

Sessions that do not end standing on the pad. A take that ends off the pad
(jogging away) or not standing (lying on the floor: pelvis below half its
standing height) gets no trailing quiet standing: the action runs to the end
of the session (the quiet model must learn quiet standing on the pad, not an
empty pad or a body on the floor).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ...errors import ValidationError
from ...labels import QUIET, Segment
from ...motion import Motion
from ...pressure import PAPER_PAD, PadSpec
from ...skeleton import site_positions
from .activity import active_range
from .leg_ik import SIDES
from .params import CompositionParams, RealComposition
from .placement import on_pad, session_placement
from .standing import flat_foot_rotation, sole_index, standing_pose, take_floor
from .takes import RATE, RATIO, RealTake, take_seed
from .transitions import blend, hold

__all__ = ["compose_real"]


def _to_ratio(n: int) -> int:
    return int(round(n / RATIO)) * RATIO


def _assemble(take: RealTake, pieces) -> Motion:
    """The pieces end to end, cut to whole pad frames; no renormalization: the take's quaternions are
    kept bit for bit."""
    m = take.motion
    q = np.concatenate([x.quats() for x in pieces])
    r = np.concatenate([np.asarray(x.root_positions) for x in pieces])
    n = (q.shape[0] // RATIO) * RATIO
    return Motion(m.skeleton, Rotation(q[:n], normalize=False), r[:n], m.rate, name=take.name,
                  performer=take.performer)


def _segments(take: RealTake, p: CompositionParams, pos, n_pre: int, nb: int, take_start: int, total: int,
              trailing: bool) -> tuple[Segment, ...]:
    """Quiet, the action where the body moves (blends included where the take moves at its ends), quiet."""
    m = take.motion
    T = m.n_frames
    take_end = take_start + T
    a, b = active_range(m, p.activity_speed, p.activity_margin, pos)
    seg_a = n_pre if a == 0 else take_start + a
    if not trailing:
        seg_b = total
    else:
        seg_b = take_end + nb if b >= T else take_start + b
    seg_a = (seg_a // RATIO) * RATIO
    seg_b = min(-(-seg_b // RATIO) * RATIO, total)
    if seg_b <= seg_a:
        seg_b = min(seg_a + RATIO, total)
    te = int(min(take_end, total))
    meta = {"source": take.source, "take_start": int(take_start), "take_end": te,
            "mirrored": bool(take.mirrored), "performer": take.performer}
    segs = []
    if seg_a > 0:
        segs.append(Segment.from_motion_frames(QUIET, 0, seg_a, RATIO))
    segs.append(Segment.from_motion_frames(take.label, seg_a, seg_b, RATIO, meta))
    if seg_b < total:
        segs.append(Segment.from_motion_frames(QUIET, seg_b, total, RATIO))
    return tuple(segs)


def compose_real(take: RealTake, rng: np.random.Generator | int | None = None,
                 params: CompositionParams | None = None, spec: PadSpec = PAPER_PAD) -> RealComposition:
    """Quiet standing, blend, the take frame for frame, blend, quiet standing (module docstring).

    Parameters
    ----------
    take
        A :class:`RealTake` (60 Hz, common skeleton).
    rng
        Generator or seed for the quiet durations and the sway (default: the
        take's :func:`take_seed`).
    params
        :class:`CompositionParams`.
    spec
        The pad: where the session is placed on it and whether the take ends on it.
    """
    p = params or CompositionParams()
    if not isinstance(rng, np.random.Generator):
        rng = np.random.default_rng(take_seed(take.name) if rng is None else int(rng))
    m = take.motion
    if abs(m.rate - RATE) > 1e-9:
        raise ValidationError(f"compose_real: take {take.name!r} is at {m.rate:g} Hz; prepare it at {RATE:g} Hz")
    sk = m.skeleton
    rate = m.rate
    T = m.n_frames
    pos, rw = m.fk()
    sites = site_positions(sk, pos, rw)
    floor = take_floor(m, sites)
    flat = {s: flat_foot_rotation(m, s, pos, rw.as_quat(), sites) for s in SIDES}
    q_before = float(rng.uniform(*p.quiet_before))
    q_after = float(rng.uniform(*p.quiet_after))
    nb = max(int(round(p.blend * rate)), 1)
    n_pre = max(_to_ratio(q_before * rate), RATIO)
    n_post = max(_to_ratio(q_after * rate), RATIO)
    Q0, feet0 = standing_pose(m, 0, floor, flat)
    hold0 = hold(Q0, feet0, n_pre, rng, p, taper_end=True, taper_start=False)
    blend0 = blend(Q0, feet0, m, "start", nb)
    Q1, feet1 = standing_pose(m, T - 1, floor, flat)
    blend1 = blend(Q1, feet1, m, "end", nb)
    hold1 = hold(Q1, feet1, n_post, rng, p, taper_end=False, taper_start=True)
    take_start = n_pre + nb
    take_end = take_start + T
    # Does the take end standing on the pad? Standing: the pelvis keeps at least standing_fraction of
    # its first height; on the pad: every sole site of the last stance within the pad as placed.
    ip = sk.index("pelvis")
    standing = (pos[-1, ip, 1] - floor) >= p.standing_fraction * (pos[0, ip, 1] - floor)
    motion = _assemble(take, [hold0, blend0, m, blend1, hold1])
    placement = session_placement(motion, spec, p.placement)
    end_sites = site_positions(sk, *hold1[0].fk())[0][[i for s in SIDES for i in sole_index(sk)[s]]]
    trailing = bool(standing and on_pad(placement.apply(end_sites)[:, [0, 2]], spec))
    if not trailing:
        motion = _assemble(take, [hold0, blend0, m])
        placement = session_placement(motion, spec, p.placement)
    total = motion.n_frames
    segs = _segments(take, p, pos, n_pre, nb, take_start, total, trailing)
    te = int(min(take_end, total))
    after = float((total - take_end - nb) / rate) if trailing else 0.0
    return RealComposition(motion, segs, int(take_start), te, (float(n_pre / rate), max(after, 0.0)),
                           take.label, take, placement, trailing)
