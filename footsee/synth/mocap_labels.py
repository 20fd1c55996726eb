"""Label rules for real mocap takes (HDM05, Bandai-Namco), from one JSON file.

The rules live in ``footsee/resources/mocap_labels.json`` (or a file of the
same schema given by the user): the first rule whose regular expression
matches a take's file stem gives its class key and kind, and the class of its
mirror image. Loading the rules registers their classes in
:mod:`footsee.labels` with the kind and the reason for it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from ..errors import FormatError
from ..labels import KINDS, parse_class, register_class

__all__ = ["LabelRule", "load_label_rules", "label_for", "DEFAULT_RULES_NAME"]

DEFAULT_RULES_NAME = "mocap_labels.json"


@dataclass(frozen=True)
class LabelRule:
    source: str
    pattern: str
    label: str
    kind: str
    mirror: str
    reason: str

    def matches(self, stem: str) -> bool:
        return re.search(self.pattern, stem) is not None


def load_label_rules(path: str | Path | None = None) -> tuple[LabelRule, ...]:
    """Read and check the label rules; register every class they name."""
    from ..io.safejson import loads
    from ..io.source import read_bytes

    if path is None:
        raw = resources.files("footsee.resources").joinpath(DEFAULT_RULES_NAME).read_bytes()
        where = DEFAULT_RULES_NAME
    else:
        where = str(path)
        raw = read_bytes(path, max_bytes=2**24)
    doc = loads(raw, where, "label rules")
    if not isinstance(doc, dict) or doc.get("format") != "footsee-mocap-labels" or doc.get("version") != 1:
        raise FormatError(where, None, "not a footsee-mocap-labels file of version 1")
    rules = []
    if not isinstance(doc.get("rules", []), list):
        raise FormatError(where, None, "'rules' must be a list")
    for n, r in enumerate(doc.get("rules", [])):
        try:
            if not isinstance(r, dict) or not all(isinstance(r.get(k, ""), str) for k in
                                                  ("source", "pattern", "label", "kind", "mirror", "reason")):
                raise ValueError("a rule is an object of strings")
            rule = LabelRule(r["source"], r["pattern"], r["label"], r["kind"], r.get("mirror", r["label"]),
                             r.get("reason", ""))
            re.compile(rule.pattern)
            parse_class(rule.label)
            parse_class(rule.mirror)
        except (KeyError, re.error, ValueError) as exc:
            raise FormatError(where, None, f"rule {n}: {exc}") from exc
        if rule.kind not in KINDS:
            raise FormatError(where, None, f"rule {n}: kind {rule.kind!r} is not one of {KINDS}")
        register_class(rule.label, rule.kind, rule.reason)
        register_class(rule.mirror, rule.kind, rule.reason)
        rules.append(rule)
    return tuple(rules)


def label_for(stem: str, rules: tuple[LabelRule, ...] | None = None, mirrored: bool = False) -> LabelRule | None:
    """The first rule matching a take's file stem (None if no rule matches)."""
    for rule in rules if rules is not None else load_label_rules():
        if rule.matches(stem):
            return rule
    return None
