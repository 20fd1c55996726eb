"""Takes and databases: synchronized motion + pressure + labelled segments (§4.1).

A :class:`Take` is one recording: a 60 Hz :class:`~footsee.motion.Motion`, the
pad's :class:`~footsee.pressure.PressureSequence` in sync with it (pad frame i
covers motion frames ``[i*r, (i+1)*r)`` with ``r = motion rate / pad rate``),
its labelled :class:`~footsee.labels.Segment` s and its performer. A
:class:`Database` is many takes plus an index of their action occurrences.

On disk a database is one ``.fsdb`` file: a compressed NPZ (zip) holding a
JSON header (``format``, ``version``, skeletons, pad specs, takes, segments)
and one array per take and field. Saving writes a temporary file in the same
folder and renames it over the target, so a failed save leaves nothing
half-written. Loading checks the format name and version.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Iterable, Iterator

import numpy as np
from scipy.spatial.transform import Rotation

from .errors import FormatError, ValidationError
from .labels import QUIET, Segment
from .motion import Motion
from .pressure import PadSpec, PressureSequence
from .skeleton import FootGeometry, Site, Skeleton

__all__ = ["Take", "Database", "FORMAT_NAME", "FORMAT_VERSION", "sync_ratio"]

FORMAT_NAME = "footsee-database"
FORMAT_VERSION = 1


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
# serialization

def _skeleton_to_json(sk: Skeleton) -> dict:
    return {
        "names": list(sk.names),
        "parents": list(sk.parents),
        "sites": [[s.name, s.joint, list(s.offset)] for s in sk.sites],
        "roles": [list(r) for r in sk.roles],
        "foot": None if sk.foot is None else asdict(sk.foot),
        "name": sk.name,
    }


def _skeleton_from_json(d: dict, offsets: np.ndarray) -> Skeleton:
    foot = None if d["foot"] is None else FootGeometry(**d["foot"])
    sites = tuple(Site(n, int(j), tuple(float(v) for v in o)) for n, j, o in d["sites"])
    roles = tuple((a, b) for a, b in d["roles"])
    return Skeleton(tuple(d["names"]), tuple(d["parents"]), offsets, sites, roles, foot, d["name"])


def _segment_to_json(s: Segment) -> list:
    return [s.label, s.start, s.end, s.pad_start, s.pad_end, [list(kv) for kv in s.meta]]


def _segment_from_json(v: list) -> Segment:
    return Segment(v[0], int(v[1]), int(v[2]), int(v[3]), int(v[4]), tuple((k, x) for k, x in v[5]))


def _jsonable_meta(meta: tuple) -> list:
    return [[k, v] for k, v in meta]


def save_database(db: Database, path: str | Path) -> Path:
    """Atomic save: temporary file in the target folder, then ``os.replace``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    header: dict = {"format": FORMAT_NAME, "version": FORMAT_VERSION, "name": db.name,
                    "meta": _jsonable_meta(db.meta), "takes": []}
    arrays: dict[str, np.ndarray] = {}
    for i, t in enumerate(db.takes):
        m, p = t.motion, t.pressure
        header["takes"].append({
            "name": t.name,
            "performer": t.performer,
            "meta": _jsonable_meta(t.meta),
            "motion": {"rate": m.rate, "name": m.name, "performer": m.performer,
                       "skeleton": _skeleton_to_json(m.skeleton)},
            "spec": asdict(p.spec),
            "segments": [_segment_to_json(s) for s in t.segments],
        })
        arrays[f"t{i}_quats"] = m.quats()
        arrays[f"t{i}_root"] = np.asarray(m.root_positions)
        arrays[f"t{i}_offsets"] = np.asarray(m.skeleton.offsets)
        arrays[f"t{i}_frames"] = np.asarray(p.frames)
        arrays[f"t{i}_timestamps"] = np.asarray(p.timestamps)
    arrays["header"] = np.frombuffer(json.dumps(header).encode("utf-8"), dtype=np.uint8)
    from .io.atomic import atomic_write

    with atomic_write(path) as fh:
        np.savez_compressed(fh, **arrays)
    return path


def load_database(path: str | Path) -> Database:
    """Load a database saved by :func:`save_database`; errors name the file and the problem."""
    path = Path(path)
    if not path.exists():
        raise FormatError(path, None, "no such database file")
    try:
        with np.load(path, allow_pickle=False) as z:
            if "header" not in z.files:
                raise FormatError(path, None, "not a footsee database (no header)")
            header = json.loads(bytes(z["header"]).decode("utf-8"))
            if header.get("format") != FORMAT_NAME:
                raise FormatError(path, None, f"not a footsee database (format {header.get('format')!r})")
            if header.get("version") != FORMAT_VERSION:
                raise FormatError(path, None, f"database version {header.get('version')!r} is not supported "
                                              f"(this footsee reads version {FORMAT_VERSION})")
            takes = []
            for i, th in enumerate(header["takes"]):
                sk = _skeleton_from_json(th["motion"]["skeleton"], z[f"t{i}_offsets"])
                motion = Motion(sk, Rotation(np.array(z[f"t{i}_quats"]), normalize=False), z[f"t{i}_root"],
                                th["motion"]["rate"], name=th["motion"]["name"],
                                performer=th["motion"]["performer"])
                spec = PadSpec(**th["spec"])
                pressure = PressureSequence(np.array(z[f"t{i}_frames"]), np.array(z[f"t{i}_timestamps"]), spec)
                segs = tuple(_segment_from_json(v) for v in th["segments"])
                takes.append(Take(th["name"], motion, pressure, segs, th["performer"],
                                  tuple((k, v) for k, v in th["meta"])))
    except FormatError:
        raise
    except (zipfile.BadZipFile, ValueError, KeyError, OSError, json.JSONDecodeError) as exc:
        raise FormatError(path, None, f"corrupt database file: {exc}") from exc
    return Database(tuple(takes), header.get("name", ""), tuple((k, v) for k, v in header.get("meta", [])))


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
