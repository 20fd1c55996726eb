"""A database augmented with virtual performers, cached on disk.

:func:`augment` gives the database's own takes followed by ``n`` virtual
performers' re-simulations of them (:func:`footsee.synth.performers.sample_performers`,
:func:`footsee.synth.resimulate.resimulate`): one :class:`~footsee.database.Database`,
every take labelled, each virtual take's ``performer`` naming its virtual
performer (so leave-one-performer-out can group by it). Recognition sees
only that Database.

Each virtual performer's database is cached as one ``.fsdb`` file under
``data/augmented/`` (``cache_dir``), named by a key of the source database's
content, the performer's sampled values and seeds, the range table, the
exclusions and :data:`AUGMENT_VERSION`; so growing ``n`` re-uses the
performers already built and any change of database, seed or ranges builds
afresh. ``workers > 1`` builds performers in parallel processes (the result
is the same: every performer is seeded by its own index).
"""

from __future__ import annotations

import hashlib
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Sequence

import numpy as np

from ..database import Database, load_database
from ..errors import FormatError, ValidationError
from ..paths import data_dir
from ..pressure import PadSpec
from .performers import (DEFAULT_EXCLUSION, PERFORMER_RANGES, ParameterRange, VirtualPerformer, parameter_table,
                         sample_performers)
from .resimulate import resimulate
from .subject import TEST_SUBJECT, Subject

__all__ = ["DEFAULT_N", "AUGMENT_VERSION", "database_key", "performer_key", "virtual_databases", "augment",
           "combine"]

#: Virtual performers :func:`augment` adds unless told otherwise.
DEFAULT_N = 8
#: Bump when the re-simulation changes, so cached performers are rebuilt.
AUGMENT_VERSION = 1


def database_key(database: Database) -> str:
    """A content hash of a database: take names, performers, segments, motion and pad frames."""
    h = hashlib.sha256()
    for t in database.takes:
        h.update(json.dumps([t.name, t.performer, [[s.label, s.start, s.end] for s in t.segments]]).encode())
        h.update(np.ascontiguousarray(t.pressure.frames).tobytes())
        h.update(np.ascontiguousarray(t.motion.quats(), dtype=np.float64).tobytes())
        h.update(np.ascontiguousarray(t.motion.root_positions, dtype=np.float64).tobytes())
        h.update(np.ascontiguousarray(t.motion.skeleton.offsets, dtype=np.float64).tobytes())
    return h.hexdigest()


def performer_key(db_key: str, performer: VirtualPerformer, ranges: Sequence[ParameterRange], mode: str,
                  spec: PadSpec | None) -> str:
    """The cache key of one performer's re-simulation of a database."""
    doc = {"db": db_key, "performer": performer.to_dict(), "ranges": parameter_table(ranges), "mode": mode,
           "spec": None if spec is None else repr(spec), "version": AUGMENT_VERSION}
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()


def _build(args) -> Database:
    database, performer, mode, spec, path = args
    out = resimulate(database, performer, mode, spec)
    if path is not None:
        out.save(path)
    return out


def _cached(path: Path | None) -> Database | None:
    if path is None or not path.exists():
        return None
    try:
        return load_database(path)
    except FormatError:  # a stale or broken cache entry is rebuilt
        return None


def virtual_databases(database: Database, n: int = DEFAULT_N, seed: int = 0,
                      ranges: Sequence[ParameterRange] = PERFORMER_RANGES,
                      exclude: Sequence[Subject] = (TEST_SUBJECT,), exclusion: float = DEFAULT_EXCLUSION,
                      mode: str = "auto", spec: PadSpec | None = None, cache: bool = True,
                      cache_dir: str | Path | None = None, workers: int = 1,
                      progress: bool = False) -> list[Database]:
    """One re-simulated database per virtual performer (:func:`augment`'s parameters)."""
    performers = sample_performers(n, seed, ranges, exclude, exclusion)
    root = Path(cache_dir) if cache_dir is not None else data_dir() / "augmented"
    key = database_key(database) if cache else ""
    paths = [root / f"vp-{performer_key(key, p, ranges, mode, spec)[:24]}.fsdb" if cache else None
             for p in performers]
    out: list[Database | None] = [_cached(p) for p in paths]
    todo = [k for k, d in enumerate(out) if d is None]
    jobs = [(database, performers[k], mode, spec, paths[k]) for k in todo]
    bar = None
    if progress and jobs:
        try:
            from tqdm.auto import tqdm

            bar = tqdm(total=len(jobs), desc="virtual performers", unit="performer")
        except ImportError:  # pragma: no cover
            bar = None
    if int(workers) > 1 and len(jobs) > 1:
        with ProcessPoolExecutor(max_workers=int(workers)) as ex:
            for k, d in zip(todo, ex.map(_build, jobs)):
                out[k] = d
                if bar:
                    bar.update(1)
    else:
        for k, job in zip(todo, jobs):
            out[k] = _build(job)
            if bar:
                bar.update(1)
    if bar:
        bar.close()
    return [d for d in out if d is not None]


def combine(databases: Sequence[Database], name: str = "augmented", meta: dict | None = None) -> Database:
    """All takes of several databases in one (take names must be unique)."""
    if not databases:
        raise ValidationError("combine: no databases")
    takes = tuple(t for d in databases for t in d.takes)
    return Database(takes, name=name, meta=tuple(sorted((meta or {}).items())))


def augment(database: Database, n: int = DEFAULT_N, seed: int = 0,
            ranges: Sequence[ParameterRange] = PERFORMER_RANGES, exclude: Sequence[Subject] = (TEST_SUBJECT,),
            exclusion: float = DEFAULT_EXCLUSION, mode: str = "auto", spec: PadSpec | None = None,
            cache: bool = True, cache_dir: str | Path | None = None, workers: int = 1,
            include_database: bool = True, progress: bool = False) -> Database:
    """The database plus ``n`` virtual performers' re-simulations of it, as one Database.

    Parameters
    ----------
    database
        Procedural (the default data) or real-mocap sessions (mixed is fine:
        each take is re-simulated its own way, :func:`footsee.synth.resimulate.take_kind`).
    n, seed
        How many performers (default :data:`DEFAULT_N`) and their seed.
    ranges, exclude, exclusion
        :func:`footsee.synth.performers.sample_performers`' ranges and the
        performers whose values are cut out of them (default the default
        benchmark's test performer).
    mode
        ``"auto"``, ``"procedural"`` or ``"real"`` (:func:`footsee.synth.resimulate.resimulate`).
    spec
        The pad to simulate (default each take's own).
    cache, cache_dir
        Cache each performer's database on disk (default ``data/augmented``).
    workers
        Processes building performers in parallel.
    include_database
        Put the database's own takes first (default) or return the virtual ones alone.
    """
    virtual = virtual_databases(database, n, seed, ranges, exclude, exclusion, mode, spec, cache, cache_dir,
                                workers, progress)
    parts = ([database] if include_database else []) + virtual
    if not parts:
        raise ValidationError("augment: n = 0 without the database leaves nothing")
    return combine(parts, name=f"{database.name}+{len(virtual)}vp",
                   meta={"source": database.name, "virtual_performers": len(virtual), "seed": int(seed),
                         "excluded": ",".join(s.name for s in exclude)})
