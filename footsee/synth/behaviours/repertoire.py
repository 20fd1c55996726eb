"""The repertoire: every procedural class (:func:`footsee.labels.procedural_classes`) and its generator."""

from __future__ import annotations

from functools import partial
from typing import Callable

import numpy as np

from ...labels import QUIET, parse_class, procedural_classes
from ..subject import Subject
from .datatypes import Behaviour
from .kicks import kick
from .punches import punch
from .quiet import quiet_standing
from .steps import step
from .weight_transfers import weight_transfer

__all__ = ["REPERTOIRE", "generate"]


def _build_repertoire() -> dict[str, Callable[..., Behaviour]]:
    rep: dict[str, Callable[..., Behaviour]] = {QUIET: quiet_standing}
    for key in procedural_classes():
        typ, side, extent = parse_class(key)
        if typ == "kick":
            rep[key] = partial(kick, side=side, height=extent)
        elif typ == "punch":
            rep[key] = partial(punch, side=side, height=extent)
        elif typ == "step":
            rep[key] = partial(step, side=side, direction=extent)
        elif typ == "weight-transfer":
            rep[key] = partial(weight_transfer, direction=extent)
    return rep


#: Class key -> generator ``(subject, rng, **params) -> Behaviour``, every
#: class of :func:`footsee.labels.procedural_classes` plus quiet standing.
REPERTOIRE: dict[str, Callable[..., Behaviour]] = _build_repertoire()


def generate(label: str, subject: Subject, rng: np.random.Generator, **params) -> Behaviour:
    """Generate one behaviour of class ``label`` (see :data:`REPERTOIRE`)."""
    try:
        gen = REPERTOIRE[label]
    except KeyError:
        raise KeyError(f"no procedural behaviour for class {label!r}; known: {sorted(REPERTOIRE)}") from None
    return gen(subject, rng, **params)
