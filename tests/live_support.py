"""A small procedural database and session for the live tests (quiet standing, a step, a weight transfer).

Built from the procedural behaviours on the pad simulator, as the controller's tests build theirs;
the session is the database take itself, so recognition is reliable and decisions happen.
"""

from __future__ import annotations

import numpy as np

from footsee import controller as C
from footsee.database import Database, Take
from footsee.labels import QUIET, Segment
from footsee.motion import concatenate
from footsee.pressure import PadSpec
from footsee.synth.behaviours import generate, quiet_standing
from footsee.synth.pad_model import PadPlacement, simulate_pad
from footsee.synth.subject import DATABASE_SUBJECT

SPEC = PadSpec()


def small_database(seed: int = 1) -> Database:
    """One take: 2 s quiet, a left step forward, 1.5 s quiet, a weight transfer to the left, 1.5 s quiet."""
    rng = np.random.default_rng(seed)
    S = DATABASE_SUBJECT
    parts = [(QUIET, quiet_standing(S, rng, 2.0)),
             ("step/left/forward", generate("step/left/forward", S, rng)),
             (QUIET, quiet_standing(S, rng, 1.5)),
             ("weight-transfer/-/left", generate("weight-transfer/-/left", S, rng)),
             (QUIET, quiet_standing(S, rng, 1.5))]
    motions, segs, n = [], [], 0
    for label, b in parts:
        m = b.motion
        if label == QUIET:
            segs.append((QUIET, n, n + m.n_frames))
        else:
            if b.onset > 0:
                segs.append((QUIET, n, n + b.onset))
            segs.append((label, n + b.onset, n + b.end))
            if b.end < m.n_frames:
                segs.append((QUIET, n + b.end, n + m.n_frames))
        motions.append(m)
        n += m.n_frames
    mot = concatenate(motions, name="live0")
    T = (mot.n_frames // 5) * 5
    mot = mot[:T]
    segments = tuple(Segment.from_motion_frames(lab, s, min(e, T)) for lab, s, e in segs if s < T)
    sim = simulate_pad(mot, SPEC, placement=PadPlacement.identity(SPEC), rng=rng)
    return Database((Take("live0", mot, sim.pressure, segments, "database"),), "live-test")


def offline(db, model, pressure, params=None):
    """The offline run on the same frames (the batch path)."""
    return C.run(db, model, pressure, params)


def decision_keys(decisions) -> list[tuple]:
    """What must agree between the live and the offline run: frame, decided-at, kind, label, take, action."""
    return [(d.event.frame, d.event.decided_at, d.event.kind, d.event.label, d.event.take_id, d.event.take_frame,
             d.action) for d in decisions]
