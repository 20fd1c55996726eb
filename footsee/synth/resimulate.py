"""Re-simulation of a database's takes as a virtual performer would produce them.

Beyond the paper: the pad is simulated from motion (:mod:`footsee.synth.pad_model`),
so a take can be recorded again by another body (:mod:`footsee.synth.performers`
samples them). Two ways, chosen per take (:func:`take_kind`):

* **procedural** takes (the default data, :mod:`footsee.synth.sessions`) are
  *re-generated*: the same action sequence and labels, the same quiet
  standing durations, every action generated anew by the performer's
  :class:`~footsee.synth.subject.Subject` (body, tempo, style) from its own
  seed (:func:`regenerate_take`);
* **real** takes (HDM05 sessions, :mod:`footsee.synth.real_sessions`) keep
  their motion, which is *transformed*: the body scaled by the stature scale
  (skeleton and root path, :func:`scale_body`), time-warped by the tempo
  (:func:`time_warp`; the labelled segments follow)
  (:func:`retransform_take`).

Then, both ways: the feet lengthened or shortened and widened
(:func:`scale_feet`), the whole take mirrored left-right if the performer is
mirrored (:meth:`~footsee.motion.Motion.mirror`; every label's sides swapped,
:func:`mirror_label`), placed on the pad with the performer's offset and
facing (:func:`perturbed_placement`) and the pad simulated with the
performer's body mass, plantar shape and noise. A mirrored take's pad frames
are the mirror image (columns reversed) of the unmirrored take's, up to the
sensor noise (tested). The result is a :class:`~footsee.database.Database`
whose takes are named ``<take>@<performer>`` and performed by the virtual
performer.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from ..database import Database, Take
from ..errors import ValidationError
from ..labels import Segment, class_key, kind_of, parse_class, procedural_classes, register_class
from ..motion import Motion
from ..pressure import PadSpec
from ..skeleton import FootGeometry, Site, Skeleton
from .anthropometry import REFERENCE_BMI, body_height, body_mass_from_height
from .pad_model import PadModelParams, PadPlacement, estimate_placement, simulate_pad
from .performers import VirtualPerformer
from .sessions import RATIO, compose_procedural

__all__ = [
    "mirror_label",
    "mirror_segments",
    "scale_body",
    "scale_feet",
    "time_warp",
    "perturbed_placement",
    "take_kind",
    "regenerate_take",
    "retransform_take",
    "resimulate_take",
    "resimulate",
]

_SIDES = ("l", "r")
_SWAP = {"left": "right", "right": "left"}


def mirror_label(label: str) -> str:
    """The class of a label's mirror image: ``left`` and ``right`` swapped in its side and extent.

    The mirrored class is registered with the original's kind.

    >>> mirror_label("kick/left/high"), mirror_label("step/right/left"), mirror_label("weight-transfer/-/down")
    ('kick/right/high', 'step/left/right', 'weight-transfer/-/down')
    """
    t, side, extent = parse_class(label)
    out = class_key(t, _SWAP.get(side, side), _SWAP.get(extent, extent))
    if out != label:
        register_class(out, kind_of(label))
    return out


def mirror_segments(segments: Sequence[Segment]) -> tuple[Segment, ...]:
    """Segments with mirrored labels (:func:`mirror_label`), frames unchanged."""
    return tuple(replace(s, label=mirror_label(s.label)) for s in segments)


def scale_body(motion: Motion, scale: float) -> Motion:
    """The motion performed by a body ``scale`` times as large: bone lengths, sites, feet and root path.

    Joint rotations and timing are kept, so every world position is exactly
    ``scale`` times the original's.
    """
    if not (0.5 <= scale <= 2.0):
        raise ValidationError(f"scale_body: scale {scale!r} outside [0.5, 2]")
    return motion.with_(skeleton=motion.skeleton.scaled(float(scale)),
                        root_positions=np.asarray(motion.root_positions) * float(scale))


def _horizontal_unit(v: np.ndarray) -> np.ndarray:
    v = np.array(v, dtype=float)
    v[1] = 0.0
    n = np.linalg.norm(v)
    if n < 1e-9:
        raise ValidationError("scale_feet: the foot has no horizontal heel -> toe-tip direction at frame 0")
    return v / n


def scale_feet(motion: Motion, length_ratio: float = 1.0, width_ratio: float = 1.0) -> Motion:
    """The motion on feet ``length_ratio`` times as long and ``width_ratio`` times as wide.

    The ankle and the ball (the toe joint) stay where they are; the heel
    moves back and the toe tip forward along the sole, sharing the change in
    proportion to their distances from the ankle and the ball, so the foot
    becomes ``length_ratio`` times ``FootGeometry.length``. Directions are
    taken at frame 0, where every session stands flat-footed. The width is
    :class:`~footsee.skeleton.FootGeometry`'s (the simulator's sole).
    """
    sk = motion.skeleton
    if sk.foot is None:
        raise ValidationError(f"scale_feet: skeleton {sk.name!r} has no FootGeometry")
    if length_ratio == 1.0 and width_ratio == 1.0:
        return motion
    if not (0.5 < length_ratio < 2.0 and 0.5 < width_ratio < 2.0):
        raise ValidationError(f"scale_feet: ratios {length_ratio!r}, {width_ratio!r} outside (0.5, 2)")
    pos, rw = motion[0].fk()
    wq = rw.as_quat()[0]
    sites = list(sk.sites)
    site_w = motion[0].site_positions()[0]
    L = sk.foot.length
    for s in _SIDES:
        ih, ib, it = (sk.site_index(f"{n}_{s}") for n in ("heel", "ball", "toetip"))
        heel, ball, tip = site_w[ih], site_w[ib], site_w[it]
        fwd = _horizontal_unit(tip - heel)
        if float(np.dot(ball - heel, fwd)) <= 0:
            raise ValidationError("scale_feet: the ball is not in front of the heel at frame 0")
        front = float(np.dot(tip - ball, fwd))  # ball -> toe tip
        ja, jt = sites[ih].joint, sites[it].joint
        # heel share: heel -> ankle part of heel -> ball; the ankle-ball stretch is rigid
        ankle = pos[0, ja]
        h_part = max(float(np.dot(ankle - heel, fwd)), 0.0)
        delta = (length_ratio - 1.0) * L
        d_heel = delta * h_part / max(h_part + front, 1e-9)
        d_tip = delta - d_heel
        ra, rt = Rotation.from_quat(wq[ja]), Rotation.from_quat(wq[jt])
        new_heel = np.asarray(sites[ih].offset) - d_heel * ra.inv().apply(fwd)
        new_tip = np.asarray(sites[it].offset) + d_tip * rt.inv().apply(fwd)
        sites[ih] = Site(sites[ih].name, ja, tuple(float(v) for v in new_heel))
        sites[it] = Site(sites[it].name, jt, tuple(float(v) for v in new_tip))
    foot = FootGeometry(L * length_ratio, sk.foot.width * width_ratio, sk.foot.ankle_height)
    new = Skeleton(sk.names, sk.parents, sk.offsets, tuple(sites), sk.roles, foot, sk.name)
    return motion.with_(skeleton=new)


def _warp_frame(f: int, tempo: float, n: int) -> int:
    return min(int(round(f * tempo / RATIO)) * RATIO, n)


def time_warp(motion: Motion, segments: Sequence[Segment], tempo: float) -> tuple[Motion, tuple[Segment, ...]]:
    """The motion ``tempo`` times as long (1.2: 20 % slower), at the same rate; segments follow.

    Frame ``i`` of the result is the original at time ``i / (rate * tempo)``
    (slerp per joint). The result is trimmed to whole pad frames
    (:data:`~footsee.synth.sessions.RATIO` motion frames each); segment
    boundaries ``b`` move to ``b * tempo`` rounded to whole pad frames, the
    last to the end, and a segment never shrinks below one pad frame.
    """
    if not (0.25 <= tempo <= 4.0):
        raise ValidationError(f"time_warp: tempo {tempo!r} outside [0.25, 4]")
    rate = motion.rate
    n = int(math.floor((motion.n_frames - 1) * tempo + 1e-9)) + 1
    n = max((n // RATIO) * RATIO, RATIO)
    warped = motion.sample(np.arange(n) / (rate * tempo)).with_(rate=rate)
    segs = sorted(segments, key=lambda s: s.start)
    bounds = [_warp_frame(s.end, tempo, n) for s in segs[:-1]] + [n]
    out = []
    pos = 0
    for k, (s, end) in enumerate(zip(segs, bounds)):
        room = n - RATIO * (len(segs) - 1 - k)  # leave a pad frame for each segment still to come
        end = n if k == len(segs) - 1 else min(max(end, pos + RATIO), room)
        if end <= pos:  # no room left (a take far shorter than its segments): the last one takes the rest
            break
        out.append(Segment.from_motion_frames(s.label, pos, end, RATIO, dict(s.meta)))
        pos = end
    if out and out[-1].end != n:
        out[-1] = Segment.from_motion_frames(out[-1].label, out[-1].start, n, RATIO, dict(out[-1].meta))
    return warped, tuple(out)


def perturbed_placement(base: PadPlacement, dx: float, dz: float, yaw: float) -> PadPlacement:
    """``base`` with the performer turned by ``yaw`` about the placed origin and moved by ``(dx, dz)`` on the pad.

    A point at the base placement's origin lands at the pad centre plus
    ``(dx, dz)``; the performer's facing turns from the pad's +Z by ``-yaw``
    (the placement turns the motion world by ``-(base.yaw + yaw)``).
    """
    p = PadPlacement(base.yaw + float(yaw), base.origin, base.floor, base.pad_centre)
    R = p.matrix()[:3, :3]
    shift = R.T @ np.array([dx, 0.0, dz])  # pad-frame shift expressed in the motion world
    origin = (base.origin[0] - float(shift[0]), base.origin[1] - float(shift[2]))
    return PadPlacement(p.yaw, origin, base.floor, base.pad_centre)


def take_kind(take: Take) -> str:
    """``"procedural"`` for a take of the procedural default data (its actions can be re-generated), else ``"real"``."""
    classes = set(procedural_classes())
    if take.get("subject") is not None and take.get("quiet_durations") is not None and \
            take.get("take_start") is None and all(s.label in classes for s in take.actions):
        return "procedural"
    return "real"


def _feet(motion: Motion, performer: VirtualPerformer) -> Motion:
    return scale_feet(motion, performer.value("foot_length_ratio"), performer.value("foot_width_ratio"))


def _finish(name: str, motion: Motion, segments, performer: VirtualPerformer, spec: PadSpec,
            pad_params: PadModelParams, base_placement: PadPlacement, meta: dict) -> Take:
    """Mirror, placement and pad: the part shared by both ways (``base_placement`` of the unmirrored motion)."""
    if performer.mirrored:
        motion = motion.mirror()
        segments = mirror_segments(segments)
        base_placement = PadPlacement(-base_placement.yaw, (-base_placement.origin[0], base_placement.origin[1]),
                                      base_placement.floor, base_placement.pad_centre)
    dx, dz, yaw = performer.placement_offset
    if performer.mirrored:  # the mirror image of the whole recording, placement included
        dx, yaw = -dx, -yaw
    placement = perturbed_placement(base_placement, dx, dz, yaw)
    sim = simulate_pad(motion, spec, pad_params, rng=np.random.default_rng(performer.pad_seed), placement=placement)
    motion = motion.with_(name=name, performer=performer.name)
    m = dict(meta)
    m.update({"virtual_performer": performer.name, "mirrored": performer.mirrored, "seed": performer.seed,
              "pad_seed": performer.pad_seed, "body_mass": float(sim.body_mass)})
    return Take(name, motion, sim.pressure, tuple(segments), performer.name, m)


def regenerate_take(take: Take, performer: VirtualPerformer, index: int = 0, spec: PadSpec | None = None) -> Take:
    """A procedural take performed again by ``performer``: same actions and quiet durations, new motion.

    ``index`` (the take's position in its database) seeds the movements
    together with the performer's seed.
    """
    quiet = take.get("quiet_durations")
    labels = [s.label for s in take.actions]
    if quiet is None or len(quiet) != len(labels) + 1:
        raise ValidationError(f"regenerate_take: take {take.name!r} is not a procedural session "
                              "(needs quiet_durations for every gap between its actions)")
    rng = np.random.default_rng([performer.seed, int(index)])
    name = f"{take.name}@{performer.name}"
    composed = compose_procedural(performer.subject, labels, quiet, rng, name=name)
    spec = spec or take.pressure.spec
    motion = _feet(composed.motion, performer)
    base = estimate_placement(motion, spec, performer.pad_params)
    meta = {"source_take": take.name, "resimulation": "procedural", "subject": performer.subject.name,
            "quiet_durations": list(composed.quiet_durations)}
    return _finish(name, motion, composed.segments, performer, spec, performer.pad_params, base, meta)


def retransform_take(take: Take, performer: VirtualPerformer, spec: PadSpec | None = None) -> Take:
    """A take's own motion as ``performer`` would move it: scaled by the stature scale, time-warped by the tempo.

    The body mass follows the scaled body's height at the performer's BMI
    scale; the pad placement is :func:`footsee.synth.real_sessions.session_placement`'s
    (the take's footprints kept on the pad), then perturbed.
    """
    from .real_sessions import session_placement

    spec = spec or take.pressure.spec
    motion = scale_body(take.motion, performer.stature_scale)
    motion, segs = time_warp(motion, take.segments, performer.tempo)
    motion = _feet(motion, performer)
    mass = body_mass_from_height(body_height(motion.skeleton), REFERENCE_BMI * performer.value("bmi_scale"))
    params = performer.pad_params.with_(body_mass=float(mass))
    base = session_placement(motion, spec)
    name = f"{take.name}@{performer.name}"
    meta = {"source_take": take.name, "resimulation": "real", "source_performer": take.performer}
    for k in ("source", "label", "kind"):
        if take.get(k) is not None:
            meta[k] = take.get(k)
    if performer.mirrored and take.get("label") is not None:
        meta["label"] = mirror_label(take.get("label"))
    return _finish(name, motion, segs, performer, spec, params, base, meta)


def resimulate_take(take: Take, performer: VirtualPerformer, index: int = 0, mode: str = "auto",
                    spec: PadSpec | None = None) -> Take:
    """:func:`regenerate_take` or :func:`retransform_take` by ``mode`` (``"auto"``: :func:`take_kind`)."""
    if mode not in ("auto", "procedural", "real"):
        raise ValidationError(f"resimulate: mode must be 'auto', 'procedural' or 'real', got {mode!r}")
    kind = take_kind(take) if mode == "auto" else mode
    if kind == "procedural":
        return regenerate_take(take, performer, index, spec)
    return retransform_take(take, performer, spec)


def resimulate(database: Database, performer: VirtualPerformer, mode: str = "auto",
               spec: PadSpec | None = None) -> Database:
    """Every take of ``database`` re-simulated as ``performer`` (module docstring)."""
    takes = tuple(resimulate_take(t, performer, k, mode, spec) for k, t in enumerate(database.takes))
    return Database(takes, name=f"{database.name}@{performer.name}",
                    meta=(("virtual_performer", performer.name), ("source", database.name),
                          ("kind", "virtual-performer")))
