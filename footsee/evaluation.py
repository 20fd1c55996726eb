"""Recognition rate as the paper counts it, confusion and error kinds (§7).

An action of a test session counts as recognized when the *first* decision
(a ``start`` or ``switch`` event) made about a pad frame in
``[onset - l, end)`` of its labelled segment carries the right type, side and
extent (§7: "motion type and extent must both match"). Decisions about frames
in quiet standing (outside every action's window) are false alarms, counted
apart. The rate is correct actions / actions, per session and overall.

Attribution: a decision inside an action's segment belongs to that action; one
in the ``l`` frames before an onset (and in no segment of another action)
belongs to the action that starts there; all others are false alarms.

Errors are sorted into the paper's three typical kinds (§7) plus "other":

* ``upper-body variation`` -- a punch taken for a punch of the same side and
  another extent (middle vs high punch);
* ``small kick vs small step`` -- a kick taken for a step or the reverse;
* ``missed slow weight transfer`` -- a weight transfer without any decision;
* ``other`` -- everything else (other confusions, other misses).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Sequence

import pandas as pd

from .errors import ValidationError
from .labels import Segment, kind_of, parse_class
from .recognition import DECISION_KINDS, Event, RecognitionParams

__all__ = [
    "ERROR_KINDS",
    "MISSED",
    "ActionOutcome",
    "SessionScore",
    "Evaluation",
    "is_correct",
    "classify_error",
    "score_session",
    "attribute",
    "decision_truth",
    "evaluate",
    "confusion_matrix",
]

ERROR_KINDS = ("upper-body variation", "small kick vs small step", "missed slow weight transfer", "other")
MISSED = "missed"


@dataclass(frozen=True)
class ActionOutcome:
    """How one labelled test action was recognized.

    ``predicted``/``decision_frame``/``decision_kind``: the first decision
    attributed to the action (``None`` when missed); ``error``: ``""`` when
    correct, else one of :data:`ERROR_KINDS`.
    """

    session: str
    label: str
    pad_start: int
    pad_end: int
    predicted: str | None
    decision_frame: int | None
    decision_kind: str | None
    correct: bool
    error: str

    @property
    def missed(self) -> bool:
        return self.predicted is None


def is_correct(true: str, predicted: str | None) -> bool:
    """Type, side and extent all match."""
    return predicted is not None and parse_class(true) == parse_class(predicted)


def classify_error(true: str, predicted: str | None) -> str:
    """The paper's error kind of a (true, predicted) pair; ``""`` when correct (§7).

    >>> classify_error("punch/left/middle", "punch/left/high")
    'upper-body variation'
    >>> classify_error("kick/right/low", "step/right/forward")
    'small kick vs small step'
    >>> classify_error("weight-transfer/-/down", None)
    'missed slow weight transfer'
    """
    tt, ts, te = parse_class(true)
    if predicted is None:
        return "missed slow weight transfer" if tt == "weight-transfer" else "other"
    pt, ps, pe = parse_class(predicted)
    if (tt, ts, te) == (pt, ps, pe):
        return ""
    if tt == pt == "punch" and ts == ps and te != pe:
        return "upper-body variation"
    if {tt, pt} == {"kick", "step"}:
        return "small kick vs small step"
    return "other"


def _kind(label: str) -> str:
    try:
        return kind_of(label)
    except KeyError:
        return "unknown"


@dataclass(frozen=True)
class SessionScore:
    """The outcomes of one test session and its false alarms."""

    session: str
    outcomes: tuple[ActionOutcome, ...]
    false_alarms: tuple[Event, ...] = ()

    @property
    def n(self) -> int:
        return len(self.outcomes)

    @property
    def n_correct(self) -> int:
        return sum(o.correct for o in self.outcomes)

    @property
    def rate(self) -> float | None:
        return self.n_correct / self.n if self.n else None


def _actions(segments: Iterable[Segment]) -> list[Segment]:
    return sorted((s for s in segments if not s.is_quiet), key=lambda s: (s.pad_start, s.pad_end))


def attribute(frame: int, actions: Sequence[Segment], look_back: int = 6) -> int | None:
    """Index into ``actions`` of the action a decision about pad ``frame`` belongs to (``None``: a false alarm).

    Inside a segment: that action; else in the ``look_back`` frames before an
    onset: the action starting there (the nearest onset); else none.

    >>> acts = [Segment("kick/left/high", 50, 100, 10, 20), Segment("step/left/forward", 150, 200, 30, 40)]
    >>> attribute(12, acts), attribute(26, acts), attribute(22, acts, look_back=6)
    (0, 1, None)
    """
    for n, s in enumerate(actions):
        if s.pad_start <= frame < s.pad_end:
            return n
    ahead = [n for n, s in enumerate(actions) if s.pad_start - look_back <= frame < s.pad_start]
    return min(ahead, key=lambda n: actions[n].pad_start) if ahead else None


def score_session(events: Iterable[Event], segments: Iterable[Segment], session: str = "",
                  look_back: int = 6) -> SessionScore:
    """Score one session's events against its labelled segments (pad clock).

    Parameters
    ----------
    events : iterable of Event
        The recognizer's events (only ``start``/``switch`` are decisions).
    segments : iterable of Segment
        The session's ground truth; quiet segments only matter as "no action".
    look_back : int
        ``l``: decisions up to ``l`` frames before an onset count for it.
    """
    if look_back < 0:
        raise ValidationError(f"look_back must be >= 0, got {look_back}")
    actions = _actions(segments)
    decisions = sorted((e for e in events if e.kind in DECISION_KINDS), key=lambda e: e.frame)
    firsts: dict[int, Event] = {}
    false_alarms = []
    for e in decisions:
        owner = attribute(e.frame, actions, look_back)
        if owner is None:
            false_alarms.append(e)
        elif owner not in firsts:
            firsts[owner] = e
    outcomes = []
    for n, s in enumerate(actions):
        e = firsts.get(n)
        pred = None if e is None else e.label
        err = classify_error(s.label, pred)
        outcomes.append(ActionOutcome(session, s.label, s.pad_start, s.pad_end, pred,
                                      None if e is None else e.frame, None if e is None else e.kind,
                                      err == "", err))
    return SessionScore(session, tuple(outcomes), tuple(false_alarms))


def decision_truth(events: Sequence[Event], segments: Iterable[Segment], look_back: int = 6) -> list[dict]:
    """The ground truth beside each event, as :func:`score_session` counts it.

    One dict per event, in the order given: ``truth`` (the label of the
    action the event is attributed to, else of the segment holding its frame,
    ``""`` outside every segment), ``truth_start`` / ``truth_end`` (that
    segment's pad frames, ``None`` outside), ``counted`` (the event is the
    first decision of its action: the one the rate scores) and ``correct``
    (for decisions: type, side and extent match ``truth``; ``None`` for the
    events that are not decisions).
    """
    segs = list(segments)
    actions = _actions(segs)
    order = sorted(range(len(events)), key=lambda n: events[n].frame)  # score_session's order
    first: dict[int, int] = {}
    for n in order:
        e = events[n]
        if e.kind in DECISION_KINDS:
            owner = attribute(e.frame, actions, look_back)
            if owner is not None:
                first.setdefault(owner, n)
    counted = set(first.values())
    out = []
    for n, e in enumerate(events):
        owner = attribute(e.frame, actions, look_back)
        seg = actions[owner] if owner is not None else next(
            (s for s in segs if s.pad_start <= e.frame < s.pad_end), None)
        truth = "" if seg is None else seg.label
        decision = e.kind in DECISION_KINDS
        out.append({"truth": truth, "truth_start": None if seg is None else seg.pad_start,
                    "truth_end": None if seg is None else seg.pad_end, "counted": n in counted,
                    "correct": (owner is not None and is_correct(truth, e.label)) if decision else None})
    return out


def confusion_matrix(outcomes: Iterable[ActionOutcome]) -> pd.DataFrame:
    """Counts, rows the true class, columns the predicted class plus ``"missed"``."""
    outs = list(outcomes)
    rows = sorted({o.label for o in outs})
    cols = sorted({o.predicted for o in outs if o.predicted is not None} | set(rows)) + [MISSED]
    df = pd.DataFrame(0, index=pd.Index(rows, name="true"), columns=pd.Index(cols, name="predicted"), dtype=int)
    for o in outs:
        df.loc[o.label, MISSED if o.predicted is None else o.predicted] += 1
    return df


def _rate_table(outs: Sequence[ActionOutcome], key) -> pd.DataFrame:
    groups: dict[str, list[ActionOutcome]] = {}
    for o in outs:
        groups.setdefault(key(o), []).append(o)
    recs = [{"group": g, "n": len(v), "correct": sum(o.correct for o in v),
             "rate": sum(o.correct for o in v) / len(v)} for g, v in sorted(groups.items())]
    return pd.DataFrame(recs, columns=["group", "n", "correct", "rate"]).set_index("group")


@dataclass(frozen=True)
class Evaluation:
    """Scores over several sessions (§7): rates, confusion, error kinds."""

    sessions: tuple[SessionScore, ...]
    params: Mapping = field(default_factory=dict)

    @property
    def outcomes(self) -> tuple[ActionOutcome, ...]:
        return tuple(o for s in self.sessions for o in s.outcomes)

    @property
    def n(self) -> int:
        return len(self.outcomes)

    @property
    def n_correct(self) -> int:
        return sum(o.correct for o in self.outcomes)

    @property
    def rate(self) -> float | None:
        return self.n_correct / self.n if self.n else None

    @property
    def false_alarms(self) -> int:
        return sum(len(s.false_alarms) for s in self.sessions)

    def confusion(self) -> pd.DataFrame:
        return confusion_matrix(self.outcomes)

    def by_session(self) -> pd.DataFrame:
        recs = [{"session": s.session, "n": s.n, "correct": s.n_correct, "rate": s.rate,
                 "false_alarms": len(s.false_alarms)} for s in self.sessions]
        return pd.DataFrame(recs, columns=["session", "n", "correct", "rate", "false_alarms"]).set_index("session")

    def by_class(self) -> pd.DataFrame:
        return _rate_table(self.outcomes, lambda o: o.label)

    def by_kind(self) -> pd.DataFrame:
        """Rates per class kind (:func:`footsee.labels.kind_of`; ``unknown`` if unregistered)."""
        return _rate_table(self.outcomes, lambda o: _kind(o.label))

    def errors(self) -> dict[str, int]:
        """Error counts per kind (all of :data:`ERROR_KINDS`, zeros included)."""
        c = Counter(o.error for o in self.outcomes if not o.correct)
        return {k: int(c.get(k, 0)) for k in ERROR_KINDS}

    def to_dict(self) -> dict:
        """JSON-ready summary (``rate`` is ``None`` for an empty group)."""
        def table(df: pd.DataFrame) -> dict:
            return {str(g): {"rate": float(r.rate), "n": int(r.n)} for g, r in df.iterrows()}

        conf = self.confusion()
        return {
            "overall": {"rate": None if self.rate is None else float(self.rate), "n": int(self.n)},
            "by_session": {s.session: {"rate": None if s.rate is None else float(s.rate), "n": s.n,
                                       "false_alarms": len(s.false_alarms)} for s in self.sessions},
            "by_kind": table(self.by_kind()),
            "by_class": table(self.by_class()),
            "confusion": {str(t): {str(p): int(v) for p, v in row.items() if v} for t, row in conf.iterrows()},
            "errors": self.errors(),
            "false_alarms": int(self.false_alarms),
            "params": dict(self.params),
        }


def evaluate(sessions, look_back: int | None = None, params: RecognitionParams | Mapping | None = None) -> Evaluation:
    """Score several test sessions (§7).

    Parameters
    ----------
    sessions : mapping ``name -> (events, segments)`` or sequence of ``(name, events, segments)``
    look_back : int, optional
        ``l``; default ``params.look_back`` or 6.
    params : RecognitionParams or mapping, optional
        Recorded in the result (``to_dict()["params"]``).
    """
    if isinstance(params, RecognitionParams):
        pdict = params.to_dict()
        lb = params.look_back
    else:
        pdict = dict(params or {})
        lb = int(pdict.get("look_back", 6))
    if look_back is not None:
        lb = int(look_back)
    items = list(sessions.items()) if isinstance(sessions, Mapping) else list(sessions)
    scores = []
    for item in items:
        if isinstance(sessions, Mapping):
            name, (events, segs) = item
        else:
            if len(item) != 3:
                raise ValidationError(f"a session must be (name, events, segments), got {len(item)} items")
            name, events, segs = item
        scores.append(score_session(events, segs, str(name), lb))
    names = [s.session for s in scores]
    if len(set(names)) != len(names):
        raise ValidationError(f"session names must be unique, got {names}")
    return Evaluation(tuple(scores), pdict)
