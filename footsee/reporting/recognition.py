"""Recognition (§5) and its evaluation (§7) as reported: runs, rate tables, the Fig. 6 moment.

:func:`run_recognition` is :func:`footsee.pipeline.evaluate_sessions` that
keeps what the figures need (each take's features, events and activity
score); :func:`rate_table` and :func:`comparison_table` are the §7 tables of
``figures/recognition_rates.csv`` and ``figures/recognition_matchers.csv``;
:func:`moment_at` gives any pad frame its verdict (right, which kind of
error, a false alarm) and :func:`fig6_moment` picks one for
:func:`footsee.viz.fig6.fig6`. Features are the expensive part and do not
depend on the recognizer's settings, the matcher or the per-user
normalization, so every function takes precomputed features
(:func:`database_features`, :func:`session_features`) and sweeps reuse them.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from ..database import Database, Take
from ..evaluation import ERROR_KINDS, Evaluation, evaluate
from ..features import FeatureParams, FeatureSet
from ..labels import kind_of
from ..matchers import MATCHERS
from ..normalization import NO_NORMALIZATION, NormalizationParams
from ..pipeline import FootSeeModel, model_from_database, recognize_take, take_features
from ..recognition import DECISION_KINDS, Event, RecognitionParams, activity_score

__all__ = [
    "TakeRun",
    "RecognitionRun",
    "database_features",
    "session_features",
    "run_recognition",
    "latency_seconds",
    "summary",
    "rate_table",
    "comparison_table",
    "playback_at",
    "recognized_at",
    "Moment",
    "moment_at",
    "fig6_moment",
    "NORMALIZATIONS",
    "TINY_CLASSES",
    "tiny_example",
]

#: The two feature normalizations compared: per-user quiet stance (default) and the paper's raw features.
NORMALIZATIONS = {"quiet": NormalizationParams(), "none": NO_NORMALIZATION}


@dataclass(frozen=True, eq=False)
class TakeRun:
    """One recognized take: its features, the recognizer's events and the activity score per pad frame."""

    name: str
    take: Take
    features: FeatureSet
    events: tuple[Event, ...]
    activity: np.ndarray

    @property
    def decisions(self) -> tuple[Event, ...]:
        return tuple(e for e in self.events if e.kind in DECISION_KINDS)


@dataclass(frozen=True, eq=False)
class RecognitionRun:
    """A model, the evaluation of the test sessions, and every take's run."""

    model: FootSeeModel
    evaluation: Evaluation
    runs: tuple[TakeRun, ...]
    seconds: float = 0.0

    @property
    def rate(self) -> float | None:
        return self.evaluation.rate


#: The classes of :func:`tiny_example`: a step, a kick, two weight transfers, a punch.
TINY_CLASSES = ("step/left/forward", "kick/right/middle", "weight-transfer/-/left", "weight-transfer/-/right",
                "punch/left/high")


def tiny_example(classes: Sequence[str] = TINY_CLASSES, seed: int = 1, spec=None) -> tuple[Database, Database]:
    """Even smaller data than :func:`footsee.synth.sessions.small_example` (for smoke tests and quick sweeps).

    A database with each class once (the database subject) and a session with
    each class once in another order (the test subject), about
    ``3 * len(classes) + 6`` seconds each.
    """
    from ..pressure import PAPER_PAD
    from ..synth.sessions import build_session
    from ..synth.subject import DATABASE_SUBJECT, TEST_SUBJECT

    spec = spec or PAPER_PAD
    classes = list(classes)
    seconds = 3.0 * len(classes) + 6.0
    db = build_session("tiny_db", DATABASE_SUBJECT, classes, seconds, seed, spec)
    order = [classes[i] for i in np.random.default_rng(seed).permutation(len(classes))]
    session = build_session("tiny_session", TEST_SUBJECT, order, seconds, seed + 1, spec)
    return db, session


def database_features(db: Database, fparams: FeatureParams | None = None) -> list[FeatureSet]:
    """Features of every database take."""
    return [take_features(t, fparams) for t in db.takes]


def session_features(sessions: Sequence[Database], fparams: FeatureParams | None = None) -> list[list[FeatureSet]]:
    """Features of every take of every session."""
    return [[take_features(t, fparams) for t in s.takes] for s in sessions]


def _run_name(s: Database, take: Take) -> str:
    return take.name if len(s.takes) == 1 else f"{s.name}/{take.name}"


def run_recognition(db: Database, sessions: Sequence[Database] | Database, rparams: RecognitionParams | None = None,
                    matcher: str | None = None, normalization: NormalizationParams | None = None,
                    fparams: FeatureParams | None = None, db_features: Sequence[FeatureSet] | None = None,
                    sess_features: Sequence[Sequence[FeatureSet]] | None = None,
                    model: FootSeeModel | None = None) -> RecognitionRun:
    """Build the model on ``db`` and recognize every session take (§5), scored as in §7.

    Equivalent to :func:`footsee.pipeline.evaluate_sessions` on
    :func:`footsee.pipeline.model_from_database`; ``model`` skips the build.
    """
    if isinstance(sessions, Database):
        sessions = [sessions]
    t0 = time.perf_counter()
    if model is None:
        if db_features is None:
            db_features = database_features(db, fparams)
        model = model_from_database(db, rparams, fparams, matcher=matcher, features=db_features,
                                    normalization=normalization)
    if sess_features is None:
        sess_features = session_features(sessions, model.features)
    runs, scored = [], []
    for s, feats in zip(sessions, sess_features):
        for take, fs in zip(s.takes, feats):
            ev = recognize_take(model, take, fs)
            act = activity_score(model.vectors(fs), model.recognition.quiet)
            name = _run_name(s, take)
            runs.append(TakeRun(name, take, fs, tuple(ev), np.asarray(act)))
            scored.append((name, ev, take.segments))
    evaluation = evaluate(scored, params=model.params)
    return RecognitionRun(model, evaluation, tuple(runs), time.perf_counter() - t0)


def latency_seconds(params: RecognitionParams, pad_rate: float = 12.0) -> float:
    """The system's fixed latency (§5): 1 current + k look-ahead + 1 buffer pad frames."""
    return (params.look_ahead + 2) / float(pad_rate)


def _decision_offsets(ev: Evaluation, pad_rate: float) -> np.ndarray:
    return np.array([(o.decision_frame - o.pad_start) / pad_rate for o in ev.outcomes
                     if o.correct and o.decision_frame is not None])


def summary(ev: Evaluation, params: RecognitionParams | None = None, pad_rate: float = 12.0) -> dict:
    """Rate, counts, false alarms, error kinds; latency and when (relative to onset) correct decisions fall."""
    off = _decision_offsets(ev, pad_rate)
    out = {"rate": None if ev.rate is None else float(ev.rate), "n": int(ev.n), "correct": int(ev.n_correct),
           "false_alarms": int(ev.false_alarms),
           "mean_decision_offset_s": float(off.mean()) if off.size else float("nan")}
    out.update({f"err: {k}": int(v) for k, v in ev.errors().items()})
    if params is not None:
        out["latency_s"] = latency_seconds(params, pad_rate)
    return out


def rate_table(ev: Evaluation) -> pd.DataFrame:
    """The §7 table: per class its kind, occurrences, correct, rate and the errors by kind; an ``all`` row last."""
    recs = {}
    for o in ev.outcomes:
        r = recs.setdefault(o.label, {"kind": kind_of(o.label), "n": 0, "correct": 0,
                                      **{k: 0 for k in ERROR_KINDS}})
        r["n"] += 1
        r["correct"] += int(o.correct)
        if not o.correct:
            r[o.error] += 1
    df = pd.DataFrame.from_dict(recs, orient="index").sort_index()
    if df.empty:
        df = pd.DataFrame(columns=["kind", "n", "correct", *ERROR_KINDS])
    tot = {"kind": "", "n": int(df["n"].sum()), "correct": int(df["correct"].sum()),
           **{k: int(df[k].sum()) for k in ERROR_KINDS}}
    df.loc["all"] = tot
    df.insert(3, "rate", df["correct"] / df["n"].where(df["n"] > 0))
    df.index.name = "class"
    return df


def comparison_table(db: Database, sessions: Sequence[Database], matchers: Sequence[str] = tuple(MATCHERS),
                     normalizations: Mapping[str, NormalizationParams] = NORMALIZATIONS,
                     rparams: RecognitionParams | None = None, db_features=None, sess_features=None) -> pd.DataFrame:
    """Recognition rate for every matcher x normalization (the three matchers of :mod:`footsee.matchers`)."""
    db_features = db_features if db_features is not None else database_features(db)
    sess_features = sess_features if sess_features is not None else session_features(sessions)
    recs = []
    for norm_name, norm in normalizations.items():
        for m in matchers:
            rr = run_recognition(db, sessions, rparams, matcher=m, normalization=norm, db_features=db_features,
                                 sess_features=sess_features)
            rec = {"matcher": m, "normalization": norm_name, **summary(rr.evaluation), "seconds": rr.seconds}
            recs.append(rec)
    return pd.DataFrame(recs).set_index(["normalization", "matcher"])


# ---------------------------------------------------------------------------------------
# A moment for Fig. 6
# ---------------------------------------------------------------------------------------
def playback_at(events: Sequence[Event], i: int) -> Event | None:
    """The event that set the database alignment in force at frame ``i`` (None when nothing plays).

    Events come in decision order; start/switch/warp/research (re)align the
    playback, ``end`` stops it.
    """
    best = None
    for e in events:
        if e.frame > i:
            continue
        if e.kind in ("start", "switch", "warp", "research") and e.take_frame is not None:
            best = e
        elif e.kind == "end":
            best = None
    return best


#: Verdicts of a moment beside the error kinds of :data:`footsee.evaluation.ERROR_KINDS`.
CORRECT, FALSE_ALARM, QUIET_IDLE = "correct", "false alarm", "quiet standing, nothing recognized"


@dataclass(frozen=True, eq=False)
class Moment:
    """One pad frame of a recognized take, as Fig. 6 shows it, with its verdict.

    ``truth``: the labelled class at ``frame`` (an action whose segment or
    look-back window holds it, else quiet standing); ``segment``/``outcome``:
    that action and how it was scored (§7, :class:`footsee.evaluation.ActionOutcome`);
    ``decision``: the recognizer's decision in force (last ``start``/``switch``
    not ended); ``event``/``db_take``/``db_frame``: the database motion
    playing at ``frame`` and its aligned pad frame (None while idle);
    ``verdict``: ``"correct"``, one of the error kinds (``"missed"`` included
    in ``"other"``/``"missed slow weight transfer"``), ``"false alarm"`` or
    quiet standing with nothing recognized.
    """

    run: TakeRun
    frame: int
    truth: str
    segment: object | None
    outcome: object | None
    decision: Event | None
    event: Event | None
    db_take: Take | None
    db_frame: int | None
    verdict: str

    @property
    def correct(self) -> bool:
        return self.verdict in (CORRECT, QUIET_IDLE)

    @property
    def describe(self) -> str:
        """``"correct"``, or the error with what was taken for what."""
        if self.verdict in (CORRECT, QUIET_IDLE):
            return self.verdict
        said = self.outcome.predicted if self.outcome is not None else (self.decision.label if self.decision else None)
        return f"{self.verdict}: {said or 'nothing'} for {self.truth}"


def _owner(segments, frame: int, look_back: int):
    acts = [s for s in segments if not s.is_quiet]
    own = next((s for s in acts if s.pad_start <= frame < s.pad_end), None)
    if own is None:
        ahead = [s for s in acts if s.pad_start - look_back <= frame < s.pad_start]
        own = min(ahead, key=lambda s: s.pad_start) if ahead else None
    return own


def recognized_at(events: Sequence[Event], frame: int) -> Event | None:
    """The decision in force at pad frame ``frame``: the last ``start``/``switch`` about a frame
    ``<= frame`` not followed (up to ``frame``) by an ``end``; ``None`` while idle."""
    current = None
    for e in sorted(events, key=lambda e: e.frame):
        if e.frame > frame:
            break
        if e.kind in DECISION_KINDS:
            current = e
        elif e.kind == "end":
            current = None
    return current


def moment_at(rr: RecognitionRun, run: TakeRun | int | str, frame: int) -> Moment:
    """The :class:`Moment` of pad frame ``frame`` of one run (a :class:`TakeRun`, its index or its name)."""
    if not isinstance(run, TakeRun):
        runs = {r.name: r for r in rr.runs}
        run = rr.runs[run] if isinstance(run, int) else runs[run]
    i = int(np.clip(int(frame), 0, len(run.activity) - 1))
    lb = rr.model.params.look_back
    seg = _owner(run.take.segments, i, lb)
    outcome = None
    if seg is not None:
        outcome = next((o for o in rr.evaluation.outcomes if o.session == run.name and o.pad_start == seg.pad_start
                        and o.label == seg.label), None)
    decision = recognized_at(run.events, i)
    pb = playback_at(run.events, i)
    db_take = db_frame = None
    if pb is not None and pb.take_id is not None:
        db_take = rr.model.database[pb.take_id]
        p = pb.take_frame + (i - pb.frame) * pb.warp_rate
        db_frame = int(min(max(round(p), 0), len(db_take.pressure) - 1))
    if seg is not None:
        verdict = CORRECT if outcome is None or outcome.correct else (outcome.error or "other")
    else:
        verdict = FALSE_ALARM if decision is not None else QUIET_IDLE
    return Moment(run, i, seg.label if seg is not None else "quiet/-/-", seg, outcome, decision,
                  pb if db_take is not None else None, db_take, db_frame, verdict)


def fig6_moment(rr: RecognitionRun, prefer: Sequence[str] = ("kick", "step", "weight-transfer", "punch"),
                into: float = 0.45, correct: bool | None = True) -> Moment | None:
    """A moment for Fig. 6: ``into`` of the way through an action, with the database motion playing.

    ``correct=True`` picks an action the recognizer got right, ``False`` one
    it got wrong, ``None`` either; action types in the order of ``prefer``
    (then any). Returns None when no action qualifies.
    """
    types = list(prefer) + [None]
    for typ in types:
        for run in rr.runs:
            for seg in run.take.actions:
                if typ is not None and not seg.label.startswith(typ + "/"):
                    continue
                i = int(round(seg.pad_start + into * (seg.pad_end - seg.pad_start)))
                mo = moment_at(rr, run, i)
                if mo.db_take is None or mo.segment is None:
                    continue
                if correct is not None and (mo.verdict == CORRECT) != correct:
                    continue
                return mo
    return None
