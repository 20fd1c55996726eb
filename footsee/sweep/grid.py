"""The sweep's grid: settings (one recognizer and pad configuration each), protocols and cell keys.

A *cell* is one (setting, fold): the database of the protocol, built into a
model with the setting, recognizing the fold's session, scored as §7 counts.
Its key hashes the setting, the fold's name and the protocol's files' content
(SHA-256), so a cached cell is found again exactly when the same computation
would run.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import asdict, dataclass, fields
from pathlib import Path

from ..errors import ValidationError

__all__ = ["Setting", "Protocol", "make_grid", "cell_key", "AXES", "CELL_VERSION"]

#: Bump when a cell's computation changes, so cached cells are recomputed.
CELL_VERSION = 1


@dataclass(frozen=True)
class Setting:
    """One point of the grid.

    ``look_back`` / ``look_ahead``: the recognizer's window ``l`` / ``k`` in
    pad frames (§5); ``threshold``: the activity threshold (``None``: the
    default chi-square quantile); ``matcher``: ``hat`` (eq. 2), ``dtw`` or
    ``frame``; ``pitch_mm`` / ``pad_rate``: the pad the takes are simulated on
    (the paper's 12.7 mm at 12 Hz keeps the recorded pad; others re-simulate
    it under the same motion, §8); ``tempo_variants``: the database's tempo
    augmentation (rates; ``()`` none).
    """

    look_back: int = 6
    look_ahead: int = 10
    threshold: float | None = None
    matcher: str = "hat"
    pitch_mm: float = 12.7
    pad_rate: float = 12.0
    tempo_variants: tuple = (0.8, 1.25)

    def __post_init__(self) -> None:
        if self.matcher not in ("hat", "dtw", "frame"):
            raise ValidationError(f"Setting: matcher must be hat, dtw or frame, got {self.matcher!r}")
        object.__setattr__(self, "tempo_variants", tuple(float(r) for r in self.tempo_variants))

    def as_dict(self) -> dict:
        d = asdict(self)
        d["tempo_variants"] = list(self.tempo_variants)
        return d

    @property
    def paper_pad(self) -> bool:
        return abs(self.pitch_mm - 12.7) < 1e-9 and abs(self.pad_rate - 12.0) < 1e-9


#: The grid's axes (the :class:`Setting` fields).
AXES = tuple(f.name for f in fields(Setting))


def make_grid(**axes) -> list[Setting]:
    """Every combination of the given axes (lists of values); the other fields keep their defaults.

    >>> [(s.look_ahead, s.matcher) for s in make_grid(look_ahead=[6, 10], matcher=["hat", "dtw"])]
    [(6, 'hat'), (6, 'dtw'), (10, 'hat'), (10, 'dtw')]
    """
    bad = sorted(set(axes) - set(AXES))
    if bad:
        raise ValidationError(f"make_grid: unknown axes {bad}; the axes are {list(AXES)}")
    names = list(axes)
    return [Setting(**dict(zip(names, values))) for values in itertools.product(*(list(axes[n]) for n in names))]


@dataclass(frozen=True)
class Protocol:
    """A database file and the session files of its folds (one fold per session file)."""

    name: str
    database: str
    folds: tuple

    def __post_init__(self) -> None:
        object.__setattr__(self, "folds", tuple(str(f) for f in self.folds))
        if not self.folds:
            raise ValidationError(f"Protocol {self.name!r}: no fold files")

    def fold_names(self) -> list[str]:
        return [Path(f).stem for f in self.folds]

    def fingerprint(self) -> str:
        """SHA-256 over the database's and the folds' bytes: the data a cell reads."""
        h = hashlib.sha256()
        for p in (self.database, *self.folds):
            with open(p, "rb") as fh:
                for block in iter(lambda: fh.read(1 << 20), b""):
                    h.update(block)
        return h.hexdigest()


def cell_key(setting: Setting, fold: str, fingerprint: str) -> str:
    """The cell's cache key: SHA-256 of its setting, fold name, the protocol's data and :data:`CELL_VERSION`.

    >>> len(cell_key(Setting(), "session_1", "0" * 64))
    64
    """
    doc = {"setting": setting.as_dict(), "fold": fold, "data": fingerprint, "version": CELL_VERSION}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()
