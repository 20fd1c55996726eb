"""Capture sessions as the paper records them (§4.1, §7), and the default database.

The paper's protocol: the performer stands on the pad and performs the
repertoire's actions in random order, repeated, with quiet standing of random
length between them; the recording is segmented into quiet and action
stretches. Here the performer is a procedural :class:`~footsee.synth.subject.Subject`
(behaviours in :mod:`footsee.synth.behaviours`) and the pad is simulated
(:mod:`footsee.synth.pad_model`). A session is stored as a one-take
:class:`~footsee.database.Database`.

:func:`default_database` and :func:`default_sessions` build the embedded
default data deterministically from fixed seeds: a database of about 5.5
minutes holding 49 action occurrences that cover the whole repertoire
(performed by :data:`DATABASE_SUBJECT`), and four test sessions of together
more than 10 minutes and 100 actions performed by :data:`TEST_SUBJECT`, a
different body with another tempo and style (the default benchmark: recognition
across performers, harder than the paper's). :func:`same_performer_sessions`
are four more sessions of the same length by the database's own performer,
from other seeds: the paper's protocol (§7: "same performer as the
database"). :func:`ensure_default` caches all of them under ``data/default/``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from ..database import Database, Take, load_database
from ..errors import ValidationError
from ..labels import QUIET, Segment, procedural_classes
from ..motion import Motion
from ..paths import data_dir
from ..pressure import PAPER_PAD, PadSpec
from .behaviours import Behaviour, generate, quiet_standing
from .pad_model import PadModelParams, simulate_pad
from .subject import DATABASE_SUBJECT, TEST_SUBJECT, Subject

__all__ = [
    "ComposedSession",
    "compose_procedural",
    "session_take",
    "with_body_mass",
    "take_pad_params",
    "build_session",
    "default_database",
    "default_session",
    "default_sessions",
    "same_performer_session",
    "same_performer_sessions",
    "load_same_performer",
    "load_default",
    "small_example",
    "ensure_default",
    "DEFAULT_SEEDS",
    "RATIO",
]

RATIO = 5  # motion frames per pad frame (60 Hz / 12 Hz)
RATE_HZ = 60.0  # the behaviours' motion rate
#: Fixed seeds of the default data: database takes, the four test sessions (the other performer), and
#: the four sessions of the paper's own protocol (the database's performer).
DEFAULT_SEEDS = {"database": 20030726, "sessions": (7101, 7102, 7103, 7104),
                 "same_performer_sessions": (8101, 8102, 8103, 8104)}
DEFAULT_DB_TAKES = 3
DEFAULT_DB_SECONDS = 330.0  # 5.5 minutes (§7)
DEFAULT_DB_ACTIONS = 49
DEFAULT_SESSION_SECONDS = 170.0


@dataclass(frozen=True, eq=False)
class ComposedSession:
    """A composed motion with its ground-truth segments (tiling all frames)."""

    motion: Motion
    segments: tuple[Segment, ...]
    quiet_durations: tuple[float, ...]
    labels: tuple[str, ...]


def _merge_quiet(pieces: list[tuple[str, int, int, dict]]) -> list[tuple[str, int, int, dict]]:
    out: list[tuple[str, int, int, dict]] = []
    for lab, a, b, meta in pieces:
        if b <= a:
            continue
        if out and lab == QUIET and out[-1][0] == QUIET:
            out[-1] = (QUIET, out[-1][1], b, {})
        else:
            out.append((lab, a, b, meta if lab != QUIET else {}))
    return out


def compose_procedural(subject: Subject, labels: Sequence[str | Behaviour], quiet_durations: Sequence[float],
                       rng: np.random.Generator, name: str = "session") -> ComposedSession:
    """Quiet standing, then each action followed by quiet standing of the given durations.

    ``labels`` are class keys (generated here) or ready :class:`Behaviour` s.
    ``quiet_durations`` has ``len(labels) + 1`` entries (seconds): before the
    first action, between actions, and after the last. Every behaviour starts
    and ends in the subject's neutral stance, so the pieces join without a
    jump (the first frame of each later piece, equal to the last of the one
    before, is dropped). The frames before an action's onset and after its end
    count as quiet standing. The total length is trimmed to whole pad frames.
    """
    if len(quiet_durations) != len(labels) + 1:
        raise ValidationError("compose_procedural: need one quiet duration more than actions")
    behaviours: list[Behaviour] = [quiet_standing(subject, rng, float(quiet_durations[0]))]
    for lab, q in zip(labels, quiet_durations[1:]):
        behaviours.append(lab if isinstance(lab, Behaviour) else generate(lab, subject, rng))
        behaviours.append(quiet_standing(subject, rng, float(q)))
    quats, roots, pieces = [], [], []
    pos = 0
    for n, b in enumerate(behaviours):
        skip = 1 if n else 0
        q = b.motion.quats()[skip:]
        quats.append(q)
        roots.append(np.asarray(b.motion.root_positions)[skip:])
        T = b.n_frames - skip
        on, end = max(b.onset - skip, 0), b.end - skip
        if b.label == QUIET:
            pieces.append((QUIET, pos, pos + T, {}))
        else:
            pieces += [(QUIET, pos, pos + on, {}), (b.label, pos + on, pos + end, dict(b.meta)),
                       (QUIET, pos + end, pos + T, {})]
        pos += T
    total = (pos // RATIO) * RATIO
    q = np.concatenate(quats)[:total]
    root = np.concatenate(roots)[:total]
    first = behaviours[0].motion
    motion = Motion(first.skeleton, Rotation.from_quat(q), root, first.rate, name=name, performer=subject.name)
    segs = []
    for lab, a, b, meta in _merge_quiet(pieces):
        b = min(b, total)
        if b > a:
            segs.append(Segment.from_motion_frames(lab, a, b, RATIO, meta))
    action_labels = tuple(b.label if isinstance(b, Behaviour) else b for b in labels)
    return ComposedSession(motion, tuple(segs), tuple(float(x) for x in quiet_durations), action_labels)


def with_body_mass(pad_params: PadModelParams | None, body_mass: float | None) -> PadModelParams:
    """The pad parameters with the performer's body mass (kg) filled in.

    An explicit ``pad_params.body_mass`` wins (it overrides the performer's);
    ``body_mass=None`` leaves the parameters as they are (the simulator then
    derives the mass from the skeleton's height).

    >>> with_body_mass(None, 57.0).body_mass
    57.0
    >>> with_body_mass(PadModelParams(body_mass=80.0), 57.0).body_mass
    80.0
    """
    params = pad_params or PadModelParams()
    if body_mass is None or params.body_mass is not None:
        return params
    return params.with_(body_mass=float(body_mass))


def take_pad_params(take: Take, pad_params: PadModelParams | None = None) -> PadModelParams:
    """The pad parameters that re-simulate ``take`` as it was built: its recorded ``body_mass``."""
    return with_body_mass(pad_params, take.get("body_mass"))


def session_take(name: str, composed: ComposedSession, spec: PadSpec = PAPER_PAD,
                 pad_params: PadModelParams | None = None, seed: int = 0, meta: dict | None = None,
                 body_mass: float | None = None) -> Take:
    """Simulate the pad for a composed session and wrap it as a :class:`Take`.

    ``body_mass`` (kg) is the performer's (:func:`with_body_mass`); the mass the
    simulator used goes into the take's ``meta["body_mass"]``, so that the take
    can be simulated again alike (:func:`take_pad_params`).
    """
    sim = simulate_pad(composed.motion, spec, with_body_mass(pad_params, body_mass), rng=np.random.default_rng(seed))
    m = dict(meta or {})
    m.update({"quiet_durations": list(composed.quiet_durations), "pad_seed": int(seed),
              "body_mass": float(sim.body_mass)})
    return Take(name, composed.motion, sim.pressure, composed.segments, composed.motion.performer, m)


def _quiet_plan(rng: np.random.Generator, n_actions: int, total_quiet: float, minimum: float = 1.5) -> np.ndarray:
    """Random quiet durations (n_actions + 1 gaps) of at least ``minimum`` s summing to ``total_quiet``."""
    n = n_actions + 1
    spare = max(total_quiet - n * minimum, 0.0)
    w = rng.dirichlet(np.full(n, 2.0))
    return np.round(minimum + spare * w, 3)


def build_session(name: str, subject: Subject, labels: Sequence[str], seconds: float, seed: int,
                  spec: PadSpec = PAPER_PAD, pad_params: PadModelParams | None = None,
                  quiet_min: float = 1.5) -> Database:
    """A one-take session: the actions in the given order, quiet standing drawn to fill ``seconds``.

    The behaviours are generated first; the quiet standing between them (at
    least ``quiet_min`` s each, random lengths from a Dirichlet split) fills
    the rest of the requested duration. The pad is simulated under the
    subject's body mass (``subject.mass``, unless ``pad_params.body_mass`` is set).
    """
    rng = np.random.default_rng(seed)
    behaviours = [generate(lab, subject, rng) for lab in labels]
    action_seconds = sum(b.n_frames for b in behaviours) / RATE_HZ
    total_quiet = max(seconds - action_seconds, (len(labels) + 1) * quiet_min)
    quiet = _quiet_plan(rng, len(labels), total_quiet, quiet_min)
    composed = compose_procedural(subject, behaviours, quiet, rng, name=name)
    take = session_take(name, composed, spec, pad_params, seed=seed + 1,
                        meta={"subject": subject.name, "seed": int(seed)}, body_mass=subject.mass)
    return Database((take,), name=name, meta=(("subject", subject.name), ("seed", int(seed))))


def _database_labels(rng: np.random.Generator, n_actions: int) -> list[str]:
    classes = procedural_classes()
    reps = int(np.ceil(n_actions / len(classes)))
    labels = [c for c in classes for _ in range(reps)]
    drop = rng.choice(len(labels), size=len(labels) - n_actions, replace=False)
    labels = [lab for i, lab in enumerate(labels) if i not in set(drop.tolist())]
    return [labels[i] for i in rng.permutation(len(labels))]


def default_database(spec: PadSpec = PAPER_PAD, seed: int | None = None, n_actions: int = DEFAULT_DB_ACTIONS,
                     seconds: float = DEFAULT_DB_SECONDS, n_takes: int = DEFAULT_DB_TAKES,
                     subject: Subject = DATABASE_SUBJECT, pad_params: PadModelParams | None = None) -> Database:
    """The default database: ``n_actions`` occurrences covering the repertoire, in ``n_takes`` takes."""
    seed = DEFAULT_SEEDS["database"] if seed is None else seed
    rng = np.random.default_rng(seed)
    labels = _database_labels(rng, n_actions)
    chunks = np.array_split(np.arange(len(labels)), n_takes)
    takes = []
    for k, idx in enumerate(chunks):
        sub = [labels[i] for i in idx]
        part = build_session(f"db_take_{k + 1}", subject, sub, seconds * len(sub) / len(labels),
                             int(seed + 100 * (k + 1)), spec, pad_params)
        takes.append(part.takes[0])
    return Database(tuple(takes), name="default-db",
                    meta=(("subject", subject.name), ("seed", int(seed)), ("kind", "database")))


def default_session(n: int, spec: PadSpec = PAPER_PAD, seconds: float = DEFAULT_SESSION_SECONDS,
                    subject: Subject = TEST_SUBJECT, pad_params: PadModelParams | None = None,
                    seed: int | None = None, name: str | None = None) -> Database:
    """Test session ``n`` (1-based, named ``session_n`` unless ``name``): every class once, in random
    order, by the test subject."""
    seed = DEFAULT_SEEDS["sessions"][n - 1] if seed is None else seed
    rng = np.random.default_rng(seed)
    classes = procedural_classes()
    labels = [classes[i] for i in rng.permutation(len(classes))]
    return build_session(name or f"session_{n}", subject, labels, seconds, int(seed), spec, pad_params)


def default_sessions(spec: PadSpec = PAPER_PAD, seconds: float = DEFAULT_SESSION_SECONDS,
                     subject: Subject = TEST_SUBJECT, pad_params: PadModelParams | None = None) -> list[Database]:
    """The four test sessions."""
    return [default_session(n, spec, seconds, subject, pad_params) for n in range(1, len(DEFAULT_SEEDS["sessions"]) + 1)]


def same_performer_session(n: int, spec: PadSpec = PAPER_PAD, seconds: float = DEFAULT_SESSION_SECONDS,
                           pad_params: PadModelParams | None = None, seed: int | None = None) -> Database:
    """Session ``n`` (1-based, ``same_performer_n``) of the paper's protocol: every class once, in random
    order, by the database's own performer (:data:`DATABASE_SUBJECT`), from a seed of its own
    (``DEFAULT_SEEDS["same_performer_sessions"]`` unless ``seed``), so no motion is shared with the
    database."""
    seed = DEFAULT_SEEDS["same_performer_sessions"][n - 1] if seed is None else seed
    return default_session(n, spec, seconds, DATABASE_SUBJECT, pad_params, seed=seed, name=f"same_performer_{n}")


def same_performer_sessions(spec: PadSpec = PAPER_PAD, seconds: float = DEFAULT_SESSION_SECONDS,
                            pad_params: PadModelParams | None = None,
                            seeds: Sequence[int] | None = None) -> list[Database]:
    """The four sessions of the paper's protocol (:func:`same_performer_session`), from ``seeds``
    (default ``DEFAULT_SEEDS["same_performer_sessions"]``)."""
    seeds = tuple(DEFAULT_SEEDS["same_performer_sessions"] if seeds is None else seeds)
    return [same_performer_session(n, spec, seconds, pad_params, seed=int(s)) for n, s in enumerate(seeds, start=1)]


def ensure_default(out: str | Path | None = None, rebuild: bool = False, progress: bool = True) -> dict[str, Path]:
    """Build (or reuse) the default database and sessions under ``out`` (default ``data/default``).

    Returns the paths of ``db``, ``session_1`` ... ``session_4`` (the other
    performer) and ``same_performer_1`` ... ``same_performer_4`` (the paper's
    protocol). A cached build is reused when its manifest matches the current
    seeds and format.
    """
    out = Path(out) if out is not None else data_dir() / "default"
    out.mkdir(parents=True, exist_ok=True)
    builders = {"db": default_database}
    for n in range(1, len(DEFAULT_SEEDS["sessions"]) + 1):
        builders[f"session_{n}"] = partial(default_session, n)
    for n in range(1, len(DEFAULT_SEEDS["same_performer_sessions"]) + 1):
        builders[f"same_performer_{n}"] = partial(same_performer_session, n)
    paths = {n: out / f"{n}.fsdb" for n in builders}
    manifest = out / "manifest.json"
    want = {"seeds": {k: (list(v) if isinstance(v, tuple) else v) for k, v in DEFAULT_SEEDS.items()},
            "builder": BUILDER_VERSION, "pad": repr(PAPER_PAD), "pad_params": repr(PadModelParams())}
    if not rebuild and manifest.exists() and all(p.exists() for p in paths.values()):
        try:
            if json.loads(manifest.read_text()) == want:
                return paths
        except json.JSONDecodeError:
            pass
    try:
        from tqdm.auto import tqdm
    except ImportError:  # pragma: no cover
        tqdm = None
    bar = tqdm(total=len(builders), desc="building default data", disable=not progress) if tqdm else None
    for name, build in builders.items():
        build().save(paths[name])
        if bar:
            bar.update(1)
    if bar:
        bar.close()
    from ..io.atomic import write_text

    write_text(manifest, json.dumps(want))  # last, atomically: a killed build leaves no manifest
    return paths


#: Bump when the default data's generator changes, so caches are rebuilt.
BUILDER_VERSION = 7


def load_default(out: str | Path | None = None) -> tuple[Database, list[Database]]:
    """The default database and the four test sessions of the other performer (built on first use)."""
    paths = ensure_default(out, progress=False)
    db = load_database(paths["db"])
    sessions = [load_database(paths[k]) for k in sorted(paths) if k.startswith("session_")]
    return db, sessions


def load_same_performer(out: str | Path | None = None) -> list[Database]:
    """The four sessions of the paper's protocol, by the database's performer (built on first use)."""
    paths = ensure_default(out, progress=False)
    return [load_database(paths[k]) for k in sorted(paths) if k.startswith("same_performer_")]


def small_example(seed: int = 1, n_session_actions: int = 8, subject: Subject = TEST_SUBJECT,
                  spec: PadSpec = PAPER_PAD) -> tuple[Database, Database]:
    """Small data for notebooks and quick looks: a database with every class once
    (about 80 s, by the database subject) and a short session by ``subject``."""
    db = default_database(spec, seed=seed, n_actions=len(procedural_classes()), seconds=80.0, n_takes=1)
    rng = np.random.default_rng(seed + 1)
    classes = procedural_classes()
    labels = [classes[i] for i in rng.permutation(len(classes))[:n_session_actions]]
    session = build_session("example_session", subject, labels, 5.0 * n_session_actions + 10.0, seed + 2, spec)
    return db, session
