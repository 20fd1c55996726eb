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

One concept a module:

* :mod:`.takes` -- :class:`RealTake`, :func:`prepare_take`, :func:`load_real_takes`, :func:`take_seed`;
* :mod:`.activity` -- where the body moves (:func:`body_speed`, :func:`active_range`: the ground truth);
* :mod:`.leg_ik` -- analytic two-bone leg IK on a motion (:func:`leg_ik`);
* :mod:`.standing` -- the take's first / last pose made to stand (:func:`standing_pose`);
* :mod:`.transitions` -- the quiet hold with sway and the blends into and out of the take;
* :mod:`.placement` -- where the performer stands on the pad (:func:`session_placement`);
* :mod:`.params` and :mod:`.compose` -- :class:`CompositionParams`, :func:`compose_real`;
* this module -- :func:`real_session`, :func:`real_sessions`: a composition with its pad simulated.
"""

from __future__ import annotations

from typing import Iterable

import numpy as np
from tqdm.auto import tqdm

from ...database import Database, Take
from ...pressure import PAPER_PAD, PadSpec
from ..pad_model import PadModelParams, simulate_pad
from .activity import active_range, body_speed
from .compose import compose_real
from .leg_ik import leg_ik
from .params import CompositionParams, RealComposition
from .placement import session_placement
from .standing import standing_pose
from .takes import RATE, RATIO, RealTake, load_real_takes, prepare_take, take_seed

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
    it = tqdm(takes, desc="sessions", unit="take") if progress else takes
    return [real_session(t, seed, spec, pad_params, params) for t in it]
