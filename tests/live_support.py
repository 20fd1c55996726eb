"""A small database for the live tests: one take of the database's performer (quiet, a step, a weight transfer).

Built with the capture protocol of :mod:`footsee.synth.sessions`; the live tests replay the take itself,
so recognition is reliable and decisions happen.
"""

from __future__ import annotations

from footsee.database import Database
from footsee.synth.sessions import build_session
from footsee.synth.subject import DATABASE_SUBJECT

LABELS = ("step/left/forward", "weight-transfer/-/left")


def small_database(seed: int = 1) -> Database:
    """About 15 s: quiet standing around a left step forward and a weight transfer to the left."""
    return build_session("live0", DATABASE_SUBJECT, list(LABELS), 15.0, seed=seed)


def decision_keys(decisions) -> list[tuple]:
    """What must agree between the live and the offline run: frame, decided-at, kind, label, take, action."""
    return [(d.event.frame, d.event.decided_at, d.event.kind, d.event.label, d.event.take_id, d.event.take_frame,
             d.action) for d in decisions]
