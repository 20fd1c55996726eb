"""Labelled feature takes grouped by performer: what the learned label stage trains and is tested on.

A :class:`Corpus` is a list of :class:`~footsee.recognition.LabelledFeatures`
(pad-rate feature vectors and labelled segments), each with the performer who
recorded it and the recording it comes from (a take and its mirror image share
one, so a leave-one-out never trains on the mirror of what it tests). Built
from the default data (:func:`default_corpus`) or from prepared real-mocap
sessions (:func:`corpus_from_sessions`), and cached on disk as one ``.npz``
(:func:`save_corpus` / :func:`load_corpus`) so that experiments do not re-simulate the pad.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from ..errors import FormatError, ValidationError
from ..labels import Segment, register_class
from ..normalization import NormalizationParams, normalize
from ..recognition import LabelledFeatures

__all__ = ["Corpus", "corpus_from_sessions", "default_corpus", "save_corpus", "load_corpus", "cached_corpus", "source_key",
           "mocap_corpus"]


@dataclass(frozen=True, eq=False)
class Corpus:
    """Takes with their performer, recording group and the kind of each class.

    ``kinds`` maps class keys to their kind (:func:`footsee.labels.kind_of`),
    registered again on load so that real-mocap classes are known.
    """

    takes: tuple[LabelledFeatures, ...]
    performers: tuple[str, ...]
    groups: tuple[str, ...]
    kinds: tuple[tuple[str, str], ...] = ()

    def __post_init__(self) -> None:
        n = len(self.takes)
        if len(self.performers) != n or len(self.groups) != n:
            raise ValidationError(f"Corpus: {n} takes but {len(self.performers)} performers, {len(self.groups)} groups")
        ids = [t.take_id for t in self.takes]
        if len(set(ids)) != n:
            raise ValidationError("Corpus: take ids must be unique")
        object.__setattr__(self, "takes", tuple(self.takes))
        object.__setattr__(self, "performers", tuple(str(p) for p in self.performers))
        object.__setattr__(self, "groups", tuple(str(g) for g in self.groups))
        for key, kind in self.kinds:
            register_class(key, kind)

    def __len__(self) -> int:
        return len(self.takes)

    @property
    def performer_names(self) -> tuple[str, ...]:
        return tuple(sorted(set(self.performers)))

    def subset(self, idx: Iterable[int]) -> "Corpus":
        idx = list(idx)
        return Corpus(tuple(self.takes[i] for i in idx), tuple(self.performers[i] for i in idx),
                      tuple(self.groups[i] for i in idx), self.kinds)

    def of(self, performers: Sequence[str]) -> "Corpus":
        """The takes of these performers."""
        want = set(performers)
        return self.subset(i for i, p in enumerate(self.performers) if p in want)

    def without(self, performers: Sequence[str]) -> "Corpus":
        """The takes of every other performer."""
        drop = set(performers)
        return self.subset(i for i, p in enumerate(self.performers) if p not in drop)

    def normalized(self, params: NormalizationParams) -> "Corpus":
        """Every take's features through the per-user normalization (:mod:`footsee.normalization`)."""
        takes = tuple(LabelledFeatures(t.take_id, normalize(t.features, params), t.segments) for t in self.takes)
        return Corpus(takes, self.performers, self.groups, self.kinds)

    def __add__(self, other: "Corpus") -> "Corpus":
        return Corpus(self.takes + other.takes, self.performers + other.performers, self.groups + other.groups,
                      tuple(dict(self.kinds + other.kinds).items()))


def corpus_from_sessions(sessions) -> Corpus:
    """From :class:`footsee.protocols.PreparedSession` s (raw feature vectors, no transform)."""
    takes, perf, groups, kinds = [], [], [], {}
    for s in sessions:
        takes.append(LabelledFeatures(s.name, s.features.vector, tuple(s.take.segments)))
        perf.append(s.performer)
        groups.append(s.group)
        kinds[s.label] = s.kind
    return Corpus(tuple(takes), tuple(perf), tuple(groups), tuple(sorted(kinds.items())))


def default_corpus(database, sessions=(), performer: str = "database", session_performer: str = "test",
                   features=None) -> Corpus:
    """The default data's takes (raw feature vectors): the database's, then the sessions' (one performer each)."""
    from ..pipeline import take_features

    takes, perf = [], []
    for t in database.takes:  # a virtual performer's take names its performer (footsee.synth.augment)
        takes.append(LabelledFeatures(t.name, take_features(t, features).vector, tuple(t.segments)))
        perf.append(t.performer if str(getattr(t, "performer", "")).startswith("virtual") else performer)
    for s in sessions:
        for t in s.takes:
            name = t.name if len(s.takes) == 1 else f"{s.name}/{t.name}"
            takes.append(LabelledFeatures(name, take_features(t, features).vector, tuple(t.segments)))
            perf.append(session_performer)
    return Corpus(tuple(takes), tuple(perf), tuple(t.take_id for t in takes))


_SEG_FIELDS = ("label", "start", "end", "pad_start", "pad_end")


def save_corpus(corpus: Corpus, path: str | Path) -> Path:
    """One ``.npz``: every take's features plus a JSON header (ids, performers, groups, segments, kinds)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    header = {"takes": [{"id": t.take_id, "performer": p, "group": g,
                         "segments": [[getattr(s, f) for f in _SEG_FIELDS] for s in t.segments]}
                        for t, p, g in zip(corpus.takes, corpus.performers, corpus.groups)],
              "kinds": [list(k) for k in corpus.kinds]}
    arrays = {f"x{n}": t.features for n, t in enumerate(corpus.takes)}
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez_compressed(tmp, header=np.array(json.dumps(header)), **arrays)
    tmp.replace(path)
    return path


def load_corpus(path: str | Path) -> Corpus:
    """Read what :func:`save_corpus` wrote; a damaged file is a :class:`~footsee.errors.FormatError`."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            header = json.loads(str(z["header"]))
            xs = [z[f"x{n}"] for n in range(len(header["takes"]))]
        takes = tuple(LabelledFeatures(h["id"], x, tuple(Segment(*s) for s in h["segments"]))
                      for h, x in zip(header["takes"], xs))
    except (OSError, KeyError, ValueError, TypeError) as exc:
        raise FormatError(path, None, f"not a corpus file ({exc})") from exc
    return Corpus(takes, tuple(h["performer"] for h in header["takes"]), tuple(h["group"] for h in header["takes"]),
                  tuple((k, v) for k, v in header["kinds"]))


def source_key() -> str:
    """A digest of what a cached corpus depends on beyond its takes' sources.

    The default data's builder version, the pad, the pad simulator's and the
    features' parameters: a change to any of them gives the cache another
    name, so a corpus built from older data is never read back.
    """
    from ..features import FeatureParams
    from ..synth.pad_model import PAPER_PAD, PadModelParams
    from ..synth.sessions import BUILDER_VERSION

    doc = repr((BUILDER_VERSION, PAPER_PAD, PadModelParams(), FeatureParams()))
    return hashlib.sha256(doc.encode()).hexdigest()[:12]


def cached_corpus(name: str, build, rebuild: bool = False) -> Corpus:
    """The corpus cached as ``data/cache/<name>-<source_key()>.npz``, built by ``build()`` when missing (or ``rebuild``)."""
    from ..paths import data_dir

    path = data_dir() / "cache" / f"{name}-{source_key()}.npz"
    if path.is_file() and not rebuild:
        return load_corpus(path)
    corpus = build()
    save_corpus(corpus, path)
    return corpus


def mocap_corpus(folder, seed: int = 0, workers: int = 1, mirror: bool = True, rules=None) -> Corpus:
    """Every labelled real take below ``folder`` (and its mirror), composed, put on the simulated pad, raw features."""
    from ..protocols import prepare
    from ..synth.real_sessions import load_real_takes

    takes = load_real_takes(folder, rules, mirror=mirror)
    if not takes:
        raise ValidationError(f"{folder}: no labelled takes")
    return corpus_from_sessions(prepare(takes, seed=seed, workers=workers))
