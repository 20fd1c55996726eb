"""Real takes ready to compose: retargeted to the common skeleton, at 60 Hz, labelled, mirrored where the rules say."""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from tqdm.auto import tqdm

from ...io.loader import find_takes, load_take
from ...labels import kind_of
from ...motion import Motion
from ..mocap_labels import LabelRule, label_for, load_label_rules

__all__ = ["RATE", "RATIO", "RealTake", "prepare_take", "load_real_takes", "take_seed"]

RATE = 60.0  # motion rate of every session (Hz)
RATIO = 5  # motion frames per pad frame (60 Hz / 12 Hz)


@dataclass(frozen=True, eq=False)
class RealTake:
    """One real take ready to compose: 60 Hz, common skeleton, labelled.

    ``name`` is unique per take and side (``<stem>`` or ``<stem>_mirror``),
    ``source`` the file stem, ``label`` the class key (the rule's ``mirror``
    class when ``mirrored``), ``kind`` its class kind.
    """

    name: str
    source: str
    performer: str
    motion: Motion
    label: str
    kind: str
    mirrored: bool = False
    rule: LabelRule | None = None


def prepare_take(motion: Motion, rule: LabelRule, mirrored: bool = False, rate: float = RATE,
                 name: str | None = None) -> RealTake:
    """A retargeted take at ``rate`` Hz (resampled when needed), mirrored if asked.

    ``motion`` must already be on the common skeleton (with foot sites).
    """
    m = motion if abs(motion.rate - rate) < 1e-9 else motion.resample(rate)
    label = rule.mirror if mirrored else rule.label
    if mirrored:
        m = m.mirror()
    stem = motion.name or (name or "take")
    nm = name or (stem + ("_mirror" if mirrored else ""))
    return RealTake(nm, stem, motion.performer, m.with_(name=nm), label, kind_of(label), mirrored, rule)


def _mirror_wanted(rule: LabelRule) -> bool:
    """Mirror a take only where the rules give its mirror image another class (the side the data lacks)."""
    return rule.mirror != rule.label


def load_real_takes(folder, rules: Sequence[LabelRule] | str | Path | None = None, mirror: bool = True,
                    rate: float = RATE, progress: bool = False, refs=None) -> list[RealTake]:
    """Every labelled take below ``folder`` (HDM05 AMC and BVH, any mix), with mirrors.

    Takes that no rule matches are skipped. With ``mirror``, a take whose
    rule's ``mirror`` class differs from its class (a sided action) is added
    a second time, mirrored. ``rules``: loaded rules, a rules file, or None
    (the package's rules).
    """
    if rules is None or isinstance(rules, (str, Path)):
        rules = load_label_rules(rules)
    rules = tuple(rules)
    refs = list(find_takes(folder)) if refs is None else list(refs)
    it = tqdm(refs, desc="real takes", unit="take") if progress else refs
    skeletons: dict = {}
    out: list[RealTake] = []
    for ref in it:
        rule = label_for(ref.name, rules)
        if rule is None:
            continue
        m = load_take(ref, common=True, skeletons=skeletons)
        m = m.with_(name=ref.name, performer=ref.performer)
        out.append(prepare_take(m, rule, False, rate))
        if mirror and _mirror_wanted(rule):
            out.append(prepare_take(m, rule, True, rate))
    return out


def take_seed(name: str, seed: int = 0) -> int:
    """A per-take seed from its name (independent of the order takes are processed in)."""
    return (zlib.crc32(name.encode("utf-8")) ^ (int(seed) * 2654435761)) & 0x7FFFFFFF
