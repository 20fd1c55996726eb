"""Sessions composed from real mocap takes: quiet standing, the take, quiet standing (§4.1, §7).

The paper records its database and test sessions as one performer standing on
the pad, performing actions with quiet standing between them. No public data
pairs a pad with mocap, so a real take (HDM05 AMC, Bandai BVH ...) becomes a
session here: it is retargeted onto the common skeleton
(:func:`footsee.retarget.to_common`), resampled to 60 Hz
(:meth:`~footsee.motion.Motion.resample`; HDM05 120 Hz -> every other frame,
Bandai 30 Hz -> slerp), labelled by the label rules
(:mod:`footsee.synth.mocap_labels`), optionally mirrored for the side the data
lacks (:meth:`~footsee.motion.Motion.mirror` with the rule's ``mirror`` class),
framed by synthesized quiet standing of the same performer, and put on a
simulated pad (:func:`footsee.synth.pad_model.simulate_pad`).

Composition (:func:`compose_real`), along the session's timeline::

    | quiet hold (sway) | blend in | the take, frame for frame | blend out | quiet hold (sway) |

* **Quiet pose** (:func:`standing_pose`). The take's first (last) frame, with
  both feet put flat on the floor straight below where they are (a foot
  lifted in that frame -- the HDM05 "cut" takes start and end mid-motion --
  is set down), the foot's own heading kept; the root is shifted horizontally
  so that the whole-body COM (Winter's segment table,
  :func:`footsee.synth.anthropometry.center_of_mass`) lies on the segment
  between the two feet's centres, and lowered where a leg could not reach its
  foot; the legs then follow by analytic two-bone IK (:func:`leg_ik`). The
  upper body keeps the take's posture.
* **Quiet hold.** That pose held with postural sway as an inverted pendulum
  about the ankles: the whole body (root position and orientation) is turned
  about the horizontal axes through the midpoint of the ankles by
  ``theta = x_com / h_com``, where ``x_com`` is low-passed noise (2nd-order
  Butterworth at 0.4 Hz, zero phase) of RMS 5 mm antero-posterior and 3 mm
  medio-lateral times a per-session factor in [0.85, 1.15] (Prieto et al.
  1996: a few mm of sway, AP > ML, power below ~1 Hz; the values of
  :class:`footsee.synth.subject.Subject`). The feet are then put back exactly
  (ankle position and foot rotation) by leg IK every frame, so they do not
  slide. The sway tapers to zero over 0.8 s towards the blend.
* **Blends.** Over ``blend`` seconds (default 0.4 s) the pose moves from the
  quiet pose ``Q`` to the take: frame ``u`` in [0, 1) of the blend is
  ``slerp(Q, X(t), smoothstep(u))`` per joint (root: lerp), where ``X(t)`` is
  the take's boundary frame extrapolated with its own velocity to the
  blend's time ``t`` (< 0 before the take, > 0 after). The smoothstep has
  zero slope at both ends, so position and velocity are continuous where the
  hold ends (velocity 0) and where the take begins (the take's velocity). The
  ankles and feet are blended the same way (the ankle kept at least at its
  flat-foot height) and imposed by leg IK, so a foot planted in both ``Q``
  and the take stays planted and a foot that the take has in the air lifts
  off smoothly. Blending out is the mirror image in time.
* **The take** is copied frame for frame: inside ``[take_start, take_end)``
  the session's rotations and root positions *are* the retargeted 60 Hz
  take's (tested), up to the pad placement that :func:`simulate_pad` applies
  to the whole session.

Ground truth. Segments tile the session in both clocks (boundaries are
multiples of the 5 motion frames per pad frame): quiet, the action, quiet.
The action segment is *where the body moves* (:func:`active_range`): frames
whose RMS joint speed (world, low-passed by a 0.1 s moving average) exceeds
``activity_speed`` (0.15 m/s; quiet standing stays below a few cm/s), widened
by 0.1 s. When the take is already moving at its first frame -- true of
almost every HDM05 cut take -- the blend in belongs to the action (the
performer starts moving there), and likewise at the end; a static lead-in or
lead-out inside the take counts as quiet standing. ``meta`` records the
source take, ``take_start``/``take_end``, mirroring and the quiet durations.

Placement on the pad (:func:`session_placement`). The floor and the facing
are :func:`~footsee.synth.pad_model.estimate_placement`'s (from the first
0.5 s: the quiet stance); the pad is centred on the extent of all the
session's footprints as far as the first stance stays on the pad -- the
HDM05 takes travel up to 1.2 m (hops, sneaking steps, kicks that step
forward), more than the pad's 0.81 m depth.

Sessions that do not end standing on the pad. A take that ends off the pad
(jogging away) or not standing (lying on the floor: pelvis below half its
standing height) gets no trailing quiet standing: the action runs to the end
of the session (the quiet model must learn quiet standing on the pad, not an
empty pad or a body on the floor).
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np
from scipy.signal import butter, sosfiltfilt
from scipy.spatial.transform import Rotation

from ..database import Database, Take
from ..errors import ValidationError
from ..labels import QUIET, Segment, kind_of
from ..motion import Motion
from ..pressure import PAPER_PAD, PadSpec
from ..skeleton import site_positions
from .anthropometry import center_of_mass
from .mocap_labels import LabelRule, label_for, load_label_rules
from .pad_model import PadModelParams, PadPlacement, estimate_floor, estimate_placement, simulate_pad

__all__ = [
    "RATE",
    "RATIO",
    "RealTake",
    "RealComposition",
    "CompositionParams",
    "prepare_take",
    "load_real_takes",
    "active_range",
    "leg_ik",
    "standing_pose",
    "compose_real",
    "session_placement",
    "body_speed",
    "real_session",
    "real_sessions",
    "take_seed",
]

RATE = 60.0  # motion rate of every session (Hz)
RATIO = 5  # motion frames per pad frame (60 Hz / 12 Hz)
_SIDES = ("l", "r")
_SOLE = ("heel", "ball", "toetip")


# ---------------------------------------------------------------------------
# Takes
# ---------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class RealTake:
    """One real take ready to compose: 60 Hz, common skeleton, labelled.

    ``name`` is unique per take and side (``<stem>`` or ``<stem>_mirror``),
    ``source`` the file stem, ``label`` the class key (the rule's ``mirror``
    class when ``mirrored``), ``kind`` its class kind.
    """

    name: str
    source: str
    performer: str
    motion: Motion
    label: str
    kind: str
    mirrored: bool = False
    rule: LabelRule | None = None


def prepare_take(motion: Motion, rule: LabelRule, mirrored: bool = False, rate: float = RATE,
                 name: str | None = None) -> RealTake:
    """A retargeted take at ``rate`` Hz (resampled when needed), mirrored if asked.

    ``motion`` must already be on the common skeleton (with foot sites).
    """
    m = motion if abs(motion.rate - rate) < 1e-9 else motion.resample(rate)
    label = rule.mirror if mirrored else rule.label
    if mirrored:
        m = m.mirror()
    stem = motion.name or (name or "take")
    nm = name or (stem + ("_mirror" if mirrored else ""))
    return RealTake(nm, stem, motion.performer, m.with_(name=nm), label, kind_of(label), mirrored, rule)


def _mirror_wanted(rule: LabelRule) -> bool:
    """Mirror a take only where the rules give its mirror image another class (the side the data lacks)."""
    return rule.mirror != rule.label


def load_real_takes(folder, rules: Sequence[LabelRule] | str | Path | None = None, mirror: bool = True,
                    rate: float = RATE, progress: bool = False, refs=None) -> list[RealTake]:
    """Every labelled take below ``folder`` (HDM05 AMC and BVH, any mix), with mirrors.

    Takes that no rule matches are skipped. With ``mirror``, a take whose
    rule's ``mirror`` class differs from its class (a sided action) is added
    a second time, mirrored. ``rules``: loaded rules, a rules file, or None
    (the package's rules).
    """
    from ..io.loader import find_takes, load_take

    if rules is None or isinstance(rules, (str, Path)):
        rules = load_label_rules(rules)
    rules = tuple(rules)
    refs = list(find_takes(folder)) if refs is None else list(refs)
    it = refs
    if progress:
        try:
            from tqdm.auto import tqdm

            it = tqdm(refs, desc="real takes", unit="take")
        except ImportError:  # pragma: no cover
            pass
    skeletons: dict = {}
    out: list[RealTake] = []
    for ref in it:
        rule = label_for(ref.name, rules)
        if rule is None:
            continue
        m = load_take(ref, common=True, skeletons=skeletons)
        m = m.with_(name=ref.name, performer=ref.performer)
        out.append(prepare_take(m, rule, False, rate))
        if mirror and _mirror_wanted(rule):
            out.append(prepare_take(m, rule, True, rate))
    return out


def take_seed(name: str, seed: int = 0) -> int:
    """A per-take seed from its name (independent of the order takes are processed in)."""
    return (zlib.crc32(name.encode("utf-8")) ^ (int(seed) * 2654435761)) & 0x7FFFFFFF


# ---------------------------------------------------------------------------
# Activity
# ---------------------------------------------------------------------------
def _moving_average(x: np.ndarray, n: int) -> np.ndarray:
    if n <= 1 or x.size < 2:
        return x.astype(float)
    k = np.ones(n) / n
    pad = n // 2
    xp = np.concatenate([np.full(pad, x[0]), x, np.full(n - 1 - pad, x[-1])])
    return np.convolve(xp, k, mode="valid")


def body_speed(motion: Motion, positions: np.ndarray | None = None, smooth: float = 0.1) -> np.ndarray:
    """RMS world speed of all joints per frame (m/s), moving average over ``smooth`` seconds."""
    pos = motion.positions() if positions is None else positions
    if pos.shape[0] < 2:
        return np.zeros(pos.shape[0])
    v = np.gradient(pos, 1.0 / motion.rate, axis=0)
    s = np.sqrt(np.mean(np.sum(v * v, axis=-1), axis=-1))
    return _moving_average(s, int(round(smooth * motion.rate)))


def active_range(motion: Motion, speed: float = 0.15, margin: float = 0.1,
                 positions: np.ndarray | None = None) -> tuple[int, int]:
    """``[a, b)``: the frames where the body moves (RMS joint speed above ``speed`` m/s), widened by ``margin`` s.

    A take that never exceeds the speed is active throughout.
    """
    s = body_speed(motion, positions)
    idx = np.flatnonzero(s > speed)
    if idx.size == 0:
        return 0, motion.n_frames
    m = int(round(margin * motion.rate))
    return max(int(idx[0]) - m, 0), min(int(idx[-1]) + 1 + m, motion.n_frames)


# ---------------------------------------------------------------------------
# Leg IK
# ---------------------------------------------------------------------------
def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-12, n, 1.0)


def _swing(a: np.ndarray, b: np.ndarray) -> Rotation:
    """Smallest rotations taking directions ``a`` to ``b`` (``(N, 3)`` each)."""
    a, b = _unit(a), _unit(b)
    cross = np.cross(a, b)
    s = np.linalg.norm(cross, axis=-1, keepdims=True)
    c = np.sum(a * b, axis=-1, keepdims=True)
    axis = np.where(s > 1e-12, cross / np.where(s > 1e-12, s, 1.0), 0.0)
    return Rotation.from_rotvec(axis * np.arctan2(s, c))


def leg_ik(motion: Motion, ankle_targets: dict, foot_rotations: dict, hint: dict | None = None) -> Motion:
    """Analytic two-bone leg IK: put each ankle on its target and the foot in its world rotation.

    Parameters
    ----------
    motion
        On the common skeleton (``hip_l``, ``knee_l``, ``ankle_l`` ...).
    ankle_targets
        ``{"l": (T, 3), "r": (T, 3)}`` world ankle positions (a side may be absent).
    foot_rotations
        ``{"l": Rotation (T,), ...}`` world rotations of the ankle joint (the foot).
    hint
        Optional ``{"l": (T, 3)}`` bend directions for straight legs (default:
        the foot's forward direction).

    The knee stays in the plane through hip, target and its current position
    (law of cosines for the knee angle), the thigh and the shank are swung by
    the smallest rotations, the ankle's local rotation gives the foot its
    world rotation; the toe keeps its local rotation. A target out of reach is
    approached along the hip -> target line. Everything is batched over frames.
    """
    sk = motion.skeleton
    pos, rw = motion.fk()
    q = motion.quats().copy()
    W = rw.as_quat()
    for s in _SIDES:
        if s not in ankle_targets:
            continue
        ih, ik, ia = sk.index(f"hip_{s}"), sk.index(f"knee_{s}"), sk.index(f"ankle_{s}")
        ip = sk.parents[ih]
        off_k, off_a = np.array(sk.offsets[ik]), np.array(sk.offsets[ia])
        l1, l2 = float(np.linalg.norm(off_k)), float(np.linalg.norm(off_a))
        H, K = pos[:, ih], pos[:, ik]
        tgt = np.asarray(ankle_targets[s], dtype=float)
        D = tgt - H
        dist = np.linalg.norm(D, axis=-1)
        u = _unit(D)
        d = np.clip(dist, abs(l1 - l2) + 1e-6, (l1 + l2) * (1.0 - 1e-6))
        Rf = foot_rotations[s]
        v = (K - H) - np.sum((K - H) * u, axis=-1, keepdims=True) * u
        if hint is not None and s in hint:
            fb = np.asarray(hint[s], dtype=float)
        else:
            fb = Rf.apply(np.array(sk.offsets[sk.index(f"toe_{s}")]))
        fb = fb - np.sum(fb * u, axis=-1, keepdims=True) * u
        straight = np.linalg.norm(v, axis=-1) < 1e-3 * l1
        v = np.where(straight[:, None], fb, v)
        v = _unit(v)
        cos_a = np.clip((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d), -1.0, 1.0)
        sin_a = np.sqrt(1.0 - cos_a * cos_a)
        K2 = H + l1 * (cos_a[:, None] * u + sin_a[:, None] * v)
        sw1 = _swing(K - H, K2 - H)
        Rh = sw1 * Rotation.from_quat(W[:, ih])
        Rk_tmp = sw1 * Rotation.from_quat(W[:, ik])
        A_tmp = K2 + Rk_tmp.apply(off_a)
        A2 = H + d[:, None] * u
        sw2 = _swing(A_tmp - K2, A2 - K2)
        Rk = sw2 * Rk_tmp
        Rp = Rotation.from_quat(W[:, ip])
        q[:, ih] = (Rp.inv() * Rh).as_quat()
        q[:, ik] = (Rh.inv() * Rk).as_quat()
        q[:, ia] = (Rk.inv() * Rf).as_quat()
    return motion.with_(rotations=Rotation.from_quat(q))


# ---------------------------------------------------------------------------
# Quiet pose
# ---------------------------------------------------------------------------
def _sole_index(sk) -> dict:
    return {s: [sk.site_index(f"{n}_{s}") for n in _SOLE] for s in _SIDES}


def _flat_foot_rotation(motion: Motion, side: str, positions, world_q, sites) -> Rotation:
    """The ankle's world rotation with the foot flat and heading +Z (from the take's flattest frame).

    The frame where the foot's heel and ball are lowest together gives the
    foot's orientation; its heading is removed and the residual pitch of the
    heel -> ball line levelled.
    """
    sk = motion.skeleton
    si = _sole_index(sk)[side]
    h = sites[:, si[0], 1]
    b = sites[:, si[1], 1]
    f = int(np.argmin(np.maximum(h, b) + 0.5 * np.abs(h - b)))
    Ra = Rotation.from_quat(world_q[f, sk.index(f"ankle_{side}")])
    hb = sites[f, si[1]] - sites[f, si[0]]
    yaw = np.arctan2(hb[0], hb[2])
    Ry = Rotation.from_rotvec([0.0, -yaw, 0.0])
    Ra = Ry * Ra
    hb = Ry.apply(hb)
    pitch = _swing(hb[None], np.array([[hb[0], 0.0, hb[2]]]))
    return pitch[0] * Ra


def _foot_heading(sites_f: np.ndarray, si: list) -> float:
    hb = sites_f[si[2]] - sites_f[si[0]]
    return float(np.arctan2(hb[0], hb[2]))


@dataclass(frozen=True)
class _FootPlan:
    ankle: np.ndarray  # (3,) world
    rotation: Rotation  # world rotation of the ankle joint


def _flat_ankle_height(motion: Motion, side: str, Rf: Rotation, floor: float) -> float:
    """Ankle height above the floor that puts heel and ball of a foot in rotation ``Rf`` on the floor."""
    sk = motion.skeleton
    heel = sk.sites[sk.site_index(f"heel_{side}")]
    ball = sk.sites[sk.site_index(f"ball_{side}")]
    it = sk.index(f"toe_{side}")
    # with the toe joint at its rest (identity) local rotation relative to the foot
    heel_w = Rf.apply(np.asarray(heel.offset))
    ball_w = Rf.apply(np.array(sk.offsets[it]) + np.asarray(ball.offset))
    return float(floor - 0.5 * (heel_w[1] + ball_w[1]))


def standing_pose(motion: Motion, frame: int, floor: float | None = None, flat: dict | None = None):
    """The take's pose at ``frame`` made to stand: feet flat on the floor, COM over the feet, legs by IK.

    Returns ``(pose, feet)``: a 1-frame :class:`Motion` and ``{"l": _FootPlan, "r": ...}``
    (see the module docstring, *Quiet pose*).
    """
    sk = motion.skeleton
    pos, rw = motion.fk()
    Wq = rw.as_quat()
    sites = site_positions(sk, pos, rw)
    if floor is None:
        floor = _floor(motion, sites)
    if flat is None:
        flat = {s: _flat_foot_rotation(motion, s, pos, Wq, sites) for s in _SIDES}
    si = _sole_index(sk)
    f = int(frame) % motion.n_frames
    feet = {}
    for s in _SIDES:
        yaw = _foot_heading(sites[f], si[s])
        Rf = Rotation.from_rotvec([0.0, yaw, 0.0]) * flat[s]
        a = pos[f, sk.index(f"ankle_{s}")].copy()
        a[1] = _flat_ankle_height(motion, s, Rf, floor)
        feet[s] = _FootPlan(a, Rf)
    pose = motion[f]
    root = pose.root_positions.copy()
    # COM onto the segment between the feet's centres (heel-toe midpoints in the new stance)
    centres = []
    for s in _SIDES:
        fwd = feet[s].rotation.apply(np.array(sk.offsets[sk.index(f"toe_{s}")]))
        fwd[1] = 0.0
        centres.append(feet[s].ankle + 0.25 * (sk.foot.length if sk.foot else 0.25) * _unit(fwd))
    c0, c1 = centres[0][[0, 2]], centres[1][[0, 2]]
    com = center_of_mass(pos[f], sk)[[0, 2]]
    seg = c1 - c0
    lam = float(np.clip(np.dot(com - c0, seg) / max(float(np.dot(seg, seg)), 1e-12), 0.0, 1.0))
    target = c0 + lam * seg
    root[0, [0, 2]] += target - com
    # lower the root where a leg cannot reach its foot (2 % of the leg short of straight)
    pose = pose.with_(root_positions=root)
    ppos = pose.positions()[0]
    drop = 0.0
    for s in _SIDES:
        ih, ik, ia = sk.index(f"hip_{s}"), sk.index(f"knee_{s}"), sk.index(f"ankle_{s}")
        reach = 0.98 * (np.linalg.norm(sk.offsets[ik]) + np.linalg.norm(sk.offsets[ia]))
        d = feet[s].ankle - ppos[ih]
        horiz = np.hypot(d[0], d[2])
        if np.linalg.norm(d) > reach:
            need = -d[1] - np.sqrt(max(reach * reach - horiz * horiz, 0.0))
            drop = max(drop, need)
    if drop > 0:
        root = root.copy()
        root[0, 1] -= drop
        pose = pose.with_(root_positions=root)
    rots = {s: Rotation.from_quat(feet[s].rotation.as_quat()[None]) for s in _SIDES}
    pose = leg_ik(pose, {s: feet[s].ankle[None] for s in _SIDES}, rots)
    # level: the lower of heel and ball of each foot exactly on the floor (the toe keeps the take's flexion)
    sp = pose.site_positions()[0]
    for s in _SIDES:
        low = min(sp[si[s][0], 1], sp[si[s][1], 1])
        a = feet[s].ankle.copy()
        a[1] += floor - low
        feet[s] = _FootPlan(a, feet[s].rotation)
    pose = leg_ik(pose, {s: feet[s].ankle[None] for s in _SIDES}, rots)
    return pose, feet


def _floor(motion: Motion, sites: np.ndarray) -> float:
    sk = motion.skeleton
    idx = [i for s in _SIDES for i in _sole_index(sk)[s]]
    sole = sites[:, idx]
    if sole.shape[0] >= 2:
        v = np.linalg.norm(np.gradient(sole, 1.0 / motion.rate, axis=0), axis=-1)
    else:
        v = np.zeros(sole.shape[:2])
    return estimate_floor(sole[..., 1], v)


# ---------------------------------------------------------------------------
# Composition
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class CompositionParams:
    """Settings of :func:`compose_real` (module docstring).

    ``quiet_before`` / ``quiet_after``: ranges (s) the quiet durations are drawn
    from (uniform); ``blend``: blend length (s); ``sway_ap`` / ``sway_ml``: COM
    sway RMS (m); ``sway_frequency``: its corner frequency (Hz); ``sway_taper``
    (s); ``activity_speed`` (m/s) and ``activity_margin`` (s) of
    :func:`active_range`; ``standing_fraction``: a take ends standing when its
    last pelvis height is at least this fraction of the first; ``placement``:
    ``"extent"`` or ``"start"`` (:func:`session_placement`).
    """

    quiet_before: tuple[float, float] = (2.0, 3.0)
    quiet_after: tuple[float, float] = (2.0, 3.0)
    blend: float = 0.4
    sway_ap: float = 0.005
    sway_ml: float = 0.003
    sway_frequency: float = 0.4
    sway_taper: float = 0.8
    activity_speed: float = 0.15
    activity_margin: float = 0.1
    standing_fraction: float = 0.5
    placement: str = "extent"

    def __post_init__(self) -> None:
        for nm in ("quiet_before", "quiet_after"):
            lo, hi = getattr(self, nm)
            if not (0.0 <= lo <= hi):
                raise ValidationError(f"CompositionParams: {nm} must be a range 0 <= lo <= hi, got {(lo, hi)}")
        if self.quiet_before[0] < 1.0:
            raise ValidationError("CompositionParams: quiet_before must be at least 1 s (the quiet model and "
                                  "the onset window's look-back need quiet standing before the action)")
        if not (self.blend > 0):
            raise ValidationError(f"CompositionParams: blend must be > 0 s, got {self.blend}")
        if self.placement not in ("extent", "start"):
            raise ValidationError(f"CompositionParams: placement must be 'extent' or 'start', got {self.placement!r}")
        if self.sway_ap < 0 or self.sway_ml < 0 or not (self.sway_frequency > 0):
            raise ValidationError("CompositionParams: sway RMS must be >= 0 and its frequency > 0")


@dataclass(frozen=True, eq=False)
class RealComposition:
    """A composed session: the motion, its segments (tiling it) and where the take sits in it."""

    motion: Motion
    segments: tuple[Segment, ...]
    take_start: int
    take_end: int
    quiet_durations: tuple[float, float]
    label: str
    take: RealTake
    placement: PadPlacement | None = None
    trailing_quiet: bool = True


def _sway_noise(rng: np.random.Generator, T: int, rate: float, p: CompositionParams) -> np.ndarray:
    pad = int(4 * rate)
    sos = butter(2, p.sway_frequency, fs=rate, output="sos")
    n = sosfiltfilt(sos, rng.standard_normal((T + 2 * pad, 2)), axis=0)[pad:pad + T]
    n = n - n.mean(axis=0)
    rms = np.sqrt(np.mean(n * n, axis=0))
    n = n * np.array([p.sway_ml, p.sway_ap]) * rng.uniform(0.85, 1.15, size=2) / np.maximum(rms, 1e-12)
    return n  # (T, 2): ML (x), AP (z) COM displacement in the body's frame


def _smoothstep(u):
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def _hold(pose: Motion, feet: dict, n: int, rng: np.random.Generator, p: CompositionParams,
          taper_end: bool, taper_start: bool) -> Motion:
    """``n`` frames of the quiet pose with inverted-pendulum sway about the ankles, feet fixed by IK."""
    sk = pose.skeleton
    rate = pose.rate
    q0 = pose.quats()[0]
    r0 = pose.root_positions[0]
    if n <= 0:
        raise ValidationError("quiet hold needs at least one frame")
    noise = _sway_noise(rng, n, rate, p)
    t = np.arange(n) / rate
    tt = min(p.sway_taper, 0.5 * n / rate)
    w = np.ones(n)
    if tt > 0:
        if taper_end:
            w *= 1.0 - _smoothstep((t - (t[-1] - tt)) / tt)
        if taper_start:
            w *= _smoothstep(t / tt)
    noise = noise * w[:, None]
    # the body's heading: the pelvis' left-right axis (hip_l - hip_r) in the quiet pose
    pos = pose.positions()[0]
    left = pos[sk.index("hip_l")] - pos[sk.index("hip_r")]
    left[1] = 0.0
    left = _unit(left)
    fwd = np.cross(left, [0.0, 1.0, 0.0])
    pivot = 0.5 * (feet["l"].ankle + feet["r"].ankle)
    h_com = max(float(center_of_mass(pos, sk)[1] - pivot[1]), 0.3)
    # AP sway tilts about the left-right axis, ML sway about the forward axis (small angles)
    ang_ap = noise[:, 1] / h_com  # forward tilt (COM moves along fwd)
    ang_ml = noise[:, 0] / h_com  # tilt towards the left (COM moves along left)
    # a turn by +a about `left` moves points above the pivot forwards (left x up = fwd); a turn by
    # +b about `fwd` moves them to the right (fwd x up = -left)
    rotvec = ang_ap[:, None] * left[None] - ang_ml[:, None] * fwd[None]
    R = Rotation.from_rotvec(rotvec)
    quats = np.repeat(q0[None], n, axis=0)
    quats[:, 0] = (R * Rotation.from_quat(np.repeat(q0[None, 0], n, axis=0))).as_quat()
    root = R.apply(r0 - pivot) + pivot
    m = Motion(sk, Rotation.from_quat(quats), root, rate, pose.name, pose.performer)
    return leg_ik(m, {s: np.repeat(feet[s].ankle[None], n, axis=0) for s in _SIDES},
                  {s: Rotation.from_quat(np.repeat(feet[s].rotation.as_quat()[None], n, axis=0)) for s in _SIDES})


def _extrapolate(motion: Motion, boundary: str, times: np.ndarray, max_angle: float = 0.3,
                 max_shift: float = 0.1) -> Motion:
    """The take's first (``"start"``) or last frame moved on with its own velocity to ``times`` (s from it).

    Each joint turns about its angular-velocity axis by ``c tanh(|w| t / c)``
    (``c = max_angle`` rad) and the root moves along its velocity by
    ``c' tanh(|v| t / c')`` (``c' = max_shift`` m): the velocity at ``t = 0`` is
    the take's, the excursion stays bounded however fast the take moves (arm
    circles reach 13 rad/s).
    """
    rate = motion.rate
    n = motion.n_frames
    if boundary == "start":
        i0, i1 = 0, min(1, n - 1)
    else:
        i0, i1 = n - 1, max(n - 2, 0)
    q0 = motion.rotations[i0]
    q1 = motion.rotations[i1]
    sign = 1.0 if boundary == "start" else -1.0
    omega = (q0.inv() * q1).as_rotvec() * rate * sign  # local angular velocity (J, 3), rad/s
    vel = (motion.root_positions[i1] - motion.root_positions[i0]) * rate * sign
    t = np.asarray(times, dtype=float)
    wn = np.linalg.norm(omega, axis=-1)  # (J,)
    ang = max_angle * np.tanh(wn[None] * t[:, None] / max_angle)  # (N, J) signed
    axis = omega / np.where(wn > 1e-12, wn, 1.0)[:, None]
    rots = Rotation.from_quat(np.repeat(q0.as_quat()[None], t.size, axis=0)) * \
        Rotation.from_rotvec(axis[None] * ang[..., None])
    vn = float(np.linalg.norm(vel))
    shift = max_shift * np.tanh(vn * t / max_shift)
    root = motion.root_positions[i0][None] + (vel / vn if vn > 1e-12 else vel)[None] * shift[:, None]
    return Motion(motion.skeleton, rots, root, rate, motion.name, motion.performer)


def _blend(Q: Motion, feet: dict, take: Motion, boundary: str, n: int, floor: float) -> Motion:
    """``n`` blend frames between the quiet pose and the take's boundary (module docstring)."""
    sk = take.skeleton
    rate = take.rate
    i = np.arange(n)
    if boundary == "start":
        u = i / n  # 0 at the hold, -> 1 at the take's first frame
        t = (i - n) / rate
    else:
        u = 1.0 - (i + 1) / n  # 1 next to the take's last frame, -> 0 at the hold
        t = (i + 1) / rate
    w = _smoothstep(u)
    X = _extrapolate(take, boundary, t)
    Xq = X.quats()
    Qq = np.repeat(Q.quats(), n, axis=0)
    dot = np.sum(Xq * Qq, axis=-1, keepdims=True)
    Xq = np.where(dot < 0, -Xq, Xq)
    Rq, Rx = Rotation.from_quat(Qq), Rotation.from_quat(Xq)
    rel = (Rq.inv() * Rx).as_rotvec()
    rots = Rq * Rotation.from_rotvec(rel * w[:, None, None])
    root = (1.0 - w)[:, None] * Q.root_positions[0][None] + w[:, None] * X.root_positions
    m = Motion(sk, rots, root, rate, take.name, take.performer)
    xpos, xrw = X.fk()
    targets, frots = {}, {}
    for s in _SIDES:
        ia = sk.index(f"ankle_{s}")
        a = (1.0 - w)[:, None] * feet[s].ankle[None] + w[:, None] * xpos[:, ia]
        a[:, 1] = np.maximum(a[:, 1], feet[s].ankle[1] - 0.005)
        targets[s] = a
        Rq_f = Rotation.from_quat(np.repeat(feet[s].rotation.as_quat()[None], n, axis=0))
        Rx_f = Rotation.from_quat(xrw.as_quat()[:, ia])
        frots[s] = Rq_f * Rotation.from_rotvec((Rq_f.inv() * Rx_f).as_rotvec() * w[:, None])
    return leg_ik(m, targets, frots)


def _on_pad(points_xz: np.ndarray, spec: PadSpec) -> bool:
    r, c = spec.world_to_cell(points_xz[..., 0], points_xz[..., 1])
    return bool(np.all((r >= -0.5) & (r <= spec.rows - 0.5) & (c >= -0.5) & (c <= spec.cols - 0.5)))


def _to_ratio(n: int) -> int:
    return int(round(n / RATIO)) * RATIO


def session_placement(motion: Motion, spec: PadSpec = PAPER_PAD, how: str = "extent",
                      contact_height: float = 0.02, start_seconds: float = 0.5,
                      margin: float = 0.0127) -> PadPlacement:
    """Where the performer stands on the pad for a session.

    ``"start"``: :func:`~footsee.synth.pad_model.estimate_placement` (floor,
    facing of the first 0.5 s, the first stance's feet on the pad centre).
    ``"extent"`` (default): the same floor and facing; the pad is centred on
    the extent of every footprint of the session (sole sites within
    ``contact_height`` of the floor, in the facing-aligned frame) as far as
    the first stance (the first ``start_seconds``) stays on the pad with
    ``margin`` to spare -- a performer who knows the action places themself
    so that its steps stay on the pad as far as they can. The features do not
    depend on where the feet are (COP velocity, areas and Hu moments are
    translation invariant), only on whether they are on the pad.
    """
    base = estimate_placement(motion, spec)
    if how == "start":
        return base
    if how != "extent":
        raise ValidationError(f"session_placement: how must be 'start' or 'extent', got {how!r}")
    sk = motion.skeleton
    idx = [i for s_ in _SIDES for i in _sole_index(sk)[s_]]
    allp = site_positions(sk, *motion.fk())[:, idx]  # (T, 6, 3)
    c, s_ = np.cos(-base.yaw), np.sin(-base.yaw)

    def facing(p):
        return c * p[..., 0] + s_ * p[..., 2], -s_ * p[..., 0] + c * p[..., 2]

    n0 = max(1, min(motion.n_frames, int(round(start_seconds * motion.rate))))
    x0, z0 = facing(allp[:n0].reshape(-1, 3))
    pts = allp.reshape(-1, 3)
    pts = pts[pts[:, 1] <= base.floor + contact_height]
    if pts.shape[0] == 0:
        return base
    x, z = facing(pts)
    half_x, half_z = 0.5 * spec.width - margin, 0.5 * spec.depth - margin
    mids = []
    for v, v0, half in ((x, x0, half_x), (z, z0, half_z)):
        mid = 0.5 * (v.min() + v.max())
        lo, hi = v0.max() - half, v0.min() + half
        mids.append(float(np.clip(mid, lo, hi)) if lo <= hi else 0.5 * float(v0.min() + v0.max()))
    mid_x, mid_z = mids
    # back to the motion world (inverse of the turn by -yaw)
    ox = c * mid_x - s_ * mid_z
    oz = s_ * mid_x + c * mid_z
    return PadPlacement(base.yaw, (float(ox), float(oz)), base.floor, base.pad_centre)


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
    Wq = rw.as_quat()
    sites = site_positions(sk, pos, rw)
    floor = _floor(m, sites)
    flat = {s: _flat_foot_rotation(m, s, pos, Wq, sites) for s in _SIDES}
    q_before = float(rng.uniform(*p.quiet_before))
    q_after = float(rng.uniform(*p.quiet_after))
    nb = max(int(round(p.blend * rate)), 1)
    n_pre = max(_to_ratio(q_before * rate), RATIO)
    n_post = max(_to_ratio(q_after * rate), RATIO)

    Q0, feet0 = standing_pose(m, 0, floor, flat)
    hold0 = _hold(Q0, feet0, n_pre, rng, p, taper_end=True, taper_start=False)
    blend0 = _blend(Q0, feet0, m, "start", nb, floor)
    Q1, feet1 = standing_pose(m, T - 1, floor, flat)
    blend1 = _blend(Q1, feet1, m, "end", nb, floor)
    hold1 = _hold(Q1, feet1, n_post, rng, p, taper_end=False, taper_start=True)
    take_start = n_pre + nb
    take_end = take_start + T

    def assemble(pieces):
        q = np.concatenate([x.quats() for x in pieces])
        r = np.concatenate([np.asarray(x.root_positions) for x in pieces])
        n = (q.shape[0] // RATIO) * RATIO
        # no renormalization: the take's own quaternions are kept bit for bit
        return Motion(sk, Rotation(q[:n], normalize=False), r[:n], rate, name=take.name, performer=take.performer)

    # Does the take end standing on the pad? Standing: the pelvis keeps at least standing_fraction of
    # its first height; on the pad: every sole site of the last stance within the pad as placed.
    ip = sk.index("pelvis")
    standing = (pos[-1, ip, 1] - floor) >= p.standing_fraction * (pos[0, ip, 1] - floor)
    motion = assemble([hold0, blend0, m, blend1, hold1])
    placement = session_placement(motion, spec, p.placement)
    end_sites = site_positions(sk, *hold1[0].fk())[0][[i for s in _SIDES for i in _sole_index(sk)[s]]]
    on_pad = _on_pad(placement.apply(end_sites)[:, [0, 2]], spec)
    trailing = bool(standing and on_pad)
    if not trailing:
        motion = assemble([hold0, blend0, m])
        placement = session_placement(motion, spec, p.placement)
    total = motion.n_frames

    # ground truth: the active part of the take; blends belong to the action where the take moves at its ends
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
    after = float((total - take_end - nb) / rate) if trailing else 0.0
    return RealComposition(motion, tuple(segs), int(take_start), te, (float(n_pre / rate), max(after, 0.0)),
                           take.label, take, placement, trailing)


def real_session(take: RealTake, seed: int = 0, spec: PadSpec = PAPER_PAD,
                 pad_params: PadModelParams | None = None, params: CompositionParams | None = None,
                 composition: RealComposition | None = None) -> Database:
    """A one-take session (a :class:`Database` of one :class:`Take`) from a real take, pad simulated.

    The composition and the pad noise are seeded from ``seed`` and the take's
    name (:func:`take_seed`), so a take gives the same session whatever else
    is built with it. Real takes carry no body mass: unless
    ``pad_params.body_mass`` is set, the simulator derives it from the
    retargeted skeleton's height; the mass used goes into the take's
    ``meta["body_mass"]``.
    """
    ts = take_seed(take.name, seed)
    comp = composition if composition is not None else compose_real(take, np.random.default_rng(ts), params, spec)
    sim = simulate_pad(comp.motion, spec, pad_params, rng=np.random.default_rng(ts + 1), placement=comp.placement)
    meta = {"source": take.source, "label": take.label, "kind": take.kind, "mirrored": bool(take.mirrored),
            "take_start": comp.take_start, "take_end": comp.take_end,
            "quiet_durations": list(comp.quiet_durations), "seed": int(seed), "pad_seed": int(ts + 1),
            "body_mass": float(sim.body_mass)}
    t = Take(take.name, comp.motion, sim.pressure, comp.segments, take.performer, meta)
    return Database((t,), name=take.name, meta=(("performer", take.performer), ("source", take.source)))


def real_sessions(takes: Iterable[RealTake], seed: int = 0, spec: PadSpec = PAPER_PAD,
                  pad_params: PadModelParams | None = None, params: CompositionParams | None = None,
                  progress: bool = False) -> list[Database]:
    """:func:`real_session` for every take."""
    takes = list(takes)
    it = takes
    if progress:
        try:
            from tqdm.auto import tqdm

            it = tqdm(takes, desc="sessions", unit="take")
        except ImportError:  # pragma: no cover
            pass
    return [real_session(t, seed, spec, pad_params, params) for t in it]
