"""Takes and databases: synchronized motion + pressure + labelled segments (§4.1).

A :class:`Take` is one recording: a 60 Hz :class:`~footsee.motion.Motion`, the
pad's :class:`~footsee.pressure.PressureSequence` in sync with it (pad frame i
covers motion frames ``[i*r, (i+1)*r)`` with ``r = motion rate / pad rate``),
its labelled :class:`~footsee.labels.Segment` s and its performer. A
:class:`Database` is many takes plus an index of their action occurrences.

On disk a database is one ``.fsdb`` file (:mod:`footsee.io.fsdb`): a
compressed NPZ (zip) holding a JSON header (``format``, ``version``,
skeletons, pad specs, takes, segments) and one array per take and field,
saved atomically and loaded with every field and array checked.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Iterator

import numpy as np

from .errors import ValidationError
from .labels import QUIET, Segment
from .motion import Motion
from .pressure import PadSpec, PressureSequence

__all__ = ["Take", "Database", "sync_ratio", "save_database", "load_database", "covering_segments",
           "quiet_frames_mask"]

def sync_ratio(motion_rate: float, pad_rate: float) -> int:
    """Motion frames per pad frame; must be a whole number (5 for 60 Hz and 12 Hz)."""
    r = motion_rate / pad_rate
    ri = int(round(r))
    if ri < 1 or abs(r - ri) > 1e-9:
        raise ValidationError(
            f"motion rate {motion_rate} Hz is not a whole multiple of the pad rate {pad_rate} Hz; resample the motion"
        )
    return ri


@dataclass(frozen=True, eq=False)
class Take:
    """A synchronized recording: motion, pad frames, labelled segments, performer.

    Checks on construction that the two clocks line up: the pad has
    ``n_frames // r`` frames and its timestamps are ``i / pad rate``
    (relative to the take's start), and every segment's pad frames follow from
    its motion frames.
    """

    name: str
    motion: Motion
    pressure: PressureSequence
    segments: tuple[Segment, ...] = ()
    performer: str = ""
    meta: tuple = ()

    def __post_init__(self) -> None:
        r = sync_ratio(self.motion.rate, self.pressure.spec.rate)
        n_pad = self.motion.n_frames // r
        if len(self.pressure) != n_pad:
            raise ValidationError(
                f"Take {self.name!r}: motion has {self.motion.n_frames} frames at {self.motion.rate:g} Hz, "
                f"which the pad at {self.pressure.spec.rate:g} Hz covers with {n_pad} frames, "
                f"but the pressure holds {len(self.pressure)}"
            )
        ts = self.pressure.timestamps
        if n_pad:
            expect = ts[0] + np.arange(n_pad) / self.pressure.spec.rate
            if not np.allclose(ts, expect, atol=1e-6):
                bad = int(np.flatnonzero(~np.isclose(ts, expect, atol=1e-6))[0])
                raise ValidationError(
                    f"Take {self.name!r}: pad frame {bad} is stamped {ts[bad]:.6f} s, expected {expect[bad]:.6f} s "
                    "(pad frames must be evenly spaced at the pad rate)"
                )
        segs = tuple(self.segments)
        for s in segs:
            if s.end > self.motion.n_frames:
                raise ValidationError(
                    f"Take {self.name!r}: segment {s.label} ends at motion frame {s.end}, "
                    f"past the take's {self.motion.n_frames} frames"
                )
            if s.pad_start != s.start // r:
                raise ValidationError(
                    f"Take {self.name!r}: segment {s.label} starts at motion frame {s.start} = pad frame "
                    f"{s.start // r}, but says pad frame {s.pad_start}"
                )
        object.__setattr__(self, "segments", segs)
        object.__setattr__(self, "meta", tuple(sorted(dict(self.meta).items())))

    @property
    def ratio(self) -> int:
        return sync_ratio(self.motion.rate, self.pressure.spec.rate)

    @property
    def actions(self) -> tuple[Segment, ...]:
        return tuple(s for s in self.segments if not s.is_quiet)

    @property
    def quiet(self) -> tuple[Segment, ...]:
        return tuple(s for s in self.segments if s.is_quiet)

    @property
    def duration(self) -> float:
        return self.motion.n_frames / self.motion.rate

    def get(self, key: str, default=None):
        return dict(self.meta).get(key, default)


@dataclass(frozen=True, eq=False)
class Database:
    """Many takes plus the index of their action occurrences."""

    takes: tuple[Take, ...]
    name: str = ""
    meta: tuple = ()
    _by_name: dict = field(default=None, repr=False, compare=False)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        takes = tuple(self.takes)
        names = [t.name for t in takes]
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise ValidationError(f"Database: duplicate take names {dup}")
        specs = {t.pressure.spec for t in takes}
        if len(specs) > 1:
            raise ValidationError("Database: takes were recorded on different pad specs")
        object.__setattr__(self, "takes", takes)
        object.__setattr__(self, "meta", tuple(sorted(dict(self.meta).items())))
        object.__setattr__(self, "_by_name", {t.name: t for t in takes})

    def __len__(self) -> int:
        return len(self.takes)

    def __iter__(self) -> Iterator[Take]:
        return iter(self.takes)

    def __getitem__(self, key) -> Take:
        if isinstance(key, str):
            try:
                return self._by_name[key]
            except KeyError:
                raise KeyError(f"database has no take {key!r}") from None
        return self.takes[key]

    @property
    def spec(self) -> PadSpec | None:
        return self.takes[0].pressure.spec if self.takes else None

    def index(self) -> list[tuple[str, Segment]]:
        """Every action occurrence as (take name, segment), in take order."""
        return [(t.name, s) for t in self.takes for s in t.actions]

    def counts(self) -> dict[str, int]:
        """Number of occurrences of each action class."""
        out: dict[str, int] = {}
        for _, s in self.index():
            out[s.label] = out.get(s.label, 0) + 1
        return dict(sorted(out.items()))

    @property
    def duration(self) -> float:
        return float(sum(t.duration for t in self.takes))

    def get(self, key: str, default=None):
        return dict(self.meta).get(key, default)

    # -- persistence -----------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        """Write the database atomically to ``path`` (conventionally ``*.fsdb``)."""
        return save_database(self, path)

    @classmethod
    def load(cls, path: str | Path) -> "Database":
        return load_database(path)


# ----------------------------------------------------------------------------
# persistence: the file format lives in footsee.io.fsdb


def save_database(db: Database, path: str | Path) -> Path:
    """Write ``db`` atomically to ``path``; see :func:`footsee.io.fsdb.save_database`."""
    from .io.fsdb import save_database as save

    return save(db, path)


def load_database(path: str | Path, **kwargs) -> Database:
    """Load a database file; see :func:`footsee.io.fsdb.load_database` (every problem a ``FormatError``)."""
    from .io.fsdb import load_database as load

    return load(path, **kwargs)


def covering_segments(segments: Iterable[Segment], n_frames: int) -> bool:
    """True when the segments tile motion frames [0, n_frames) without gaps or overlaps."""
    segs = sorted(segments, key=lambda s: s.start)
    pos = 0
    for s in segs:
        if s.start != pos:
            return False
        pos = s.end
    return pos == n_frames


def quiet_frames_mask(take: Take) -> np.ndarray:
    """Boolean mask over the take's pad frames that lie in quiet segments."""
    m = np.zeros(len(take.pressure), dtype=bool)
    for s in take.segments:
        if s.label == QUIET:
            m[s.pad_start:min(s.pad_end, len(m))] = True
    return m
