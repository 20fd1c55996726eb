"""Recognition on real HDM05 takes, small enough for a notebook: one performer, a database and a test set.

:func:`hdm05_recognition` loads one performer's labelled HDM05 takes
(:func:`footsee.synth.real_sessions.load_real_takes`: retargeted, 60 Hz,
mirrored for the side the data lacks), turns each into a session on the
simulated pad (:func:`footsee.protocols.prepare`: quiet standing, the take,
quiet standing), puts the first recording of every class into the database
and recognizes the others (§5), scored as §7 counts: a same-subject split in
the spirit of :func:`footsee.protocols.same_subject`, with one database
instead of one per held-out recording, so that every figure of
:mod:`footsee.viz` (Fig. 6, its grid, the confusion matrix) can be drawn on
real motion in seconds. Returns None without the shared data.
"""

from __future__ import annotations

from typing import Sequence

from ..database import Database
from ..labels import register_class
from ..paths import shared_path
from .recognition import RecognitionRun, run_recognition

__all__ = ["hdm05_takes", "hdm05_recognition"]


def hdm05_takes(performer: str = "bd", kinds: Sequence[str] = ("footwork",), mirror: bool = True):
    """One performer's labelled HDM05 takes of the given kinds (RealTake s), or None without the shared data."""
    folder = shared_path("mocap", "hdm05")
    if not folder.is_dir():
        return None
    from ..io.loader import find_takes
    from ..synth.real_sessions import load_real_takes

    refs = [r for r in find_takes(folder) if r.performer == performer]
    takes = [t for t in load_real_takes(folder, refs=refs, mirror=mirror) if t.kind in set(kinds)]
    return takes or None


def hdm05_recognition(performer: str = "bd", kinds: Sequence[str] = ("footwork",), seed: int = 0,
                      max_test: int | None = None, mirror: bool = True) -> RecognitionRun | None:
    """Database: the first recording of each class; test: the other recordings (one session each).

    ``max_test``: keep at most this many test sessions, taking one of each
    class in turn; ``mirror``: add the mirrored takes (the side the data lacks). The
    recognizer's settings are the same-subject defaults
    (:func:`footsee.protocols.default_params`).
    """
    from ..protocols import default_params, prepare

    takes = hdm05_takes(performer, kinds, mirror=mirror)
    if takes is None:
        return None
    by_label: dict[str, list] = {}
    for t in sorted(takes, key=lambda t: t.name):
        by_label.setdefault(t.label, []).append(t)
    db_takes = [v[0] for v in by_label.values()]
    rest = [v[1:] for v in by_label.values()]
    test_takes = [t for round_ in range(max((len(v) for v in rest), default=0)) for v in rest if round_ < len(v)
                  for t in [v[round_]]]  # one of each class in turn, so a cut keeps the classes mixed
    if max_test is not None:
        test_takes = test_takes[:int(max_test)]
    if not test_takes:
        return None
    prepared = prepare(db_takes + test_takes, seed=seed)
    for p in prepared:
        register_class(p.label, p.kind)
    db = Database(tuple(p.session.takes[0] for p in prepared[:len(db_takes)]), f"hdm05-{performer}-database")
    test = prepared[len(db_takes):]
    return run_recognition(db, [p.session for p in test], default_params("same-subject"),
                           sess_features=[[p.features] for p in test])
