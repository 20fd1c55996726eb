"""Recognition rate as the paper counts it (§7), on hand-built event lists."""

from __future__ import annotations

import json

import pytest

from footsee.errors import ValidationError
from footsee.evaluation import ERROR_KINDS, MISSED, classify_error, confusion_matrix, evaluate, score_session
from footsee.labels import QUIET, Segment
from footsee.recognition import Event, RecognitionParams


def seg(label, a, b):
    return Segment(label, 5 * a, 5 * b, a, b)


def ev(frame, kind, label):
    return Event(frame=frame, kind=kind, label=label, take_id=None if label == QUIET else "db", take_frame=None,
                 warp_rate=1.0, distance=1.0, normalized=0.1, activity=40.0, decided_at=frame + 10)


# one session: quiet / punch / quiet / kick / quiet / wt-down / quiet / punch / quiet / step / quiet
SEGS = [seg(QUIET, 0, 20), seg("punch/left/middle", 20, 40), seg(QUIET, 40, 60),
        seg("kick/right/low", 60, 80), seg(QUIET, 80, 100), seg("weight-transfer/-/down", 100, 120),
        seg(QUIET, 120, 140), seg("punch/right/high", 140, 160), seg(QUIET, 160, 180),
        seg("step/left/forward", 180, 200), seg(QUIET, 200, 230)]


def session_events():
    return [
        ev(10, "rejected", QUIET),               # not a decision
        ev(16, "start", "punch/left/middle"),    # l = 6 frames before the onset at 20: counts, correct
        ev(30, "warp", "punch/left/middle"),
        ev(45, "start", "kick/left/low"),        # in quiet, > l before the kick: a false alarm
        ev(62, "start", "step/right/forward"),   # kick taken for a step
        ev(64, "switch", "kick/right/low"),      # right, but not the first decision: still wrong
        # weight transfer at 100..120: no decision -> missed
        ev(141, "start", "punch/right/middle"),  # wrong extent of the same punch
        ev(173, "start", "step/left/forward"),   # 7 frames before the step's onset: a false alarm
        ev(175, "switch", "step/left/forward"),  # 5 frames before: this is the step's first decision
    ]


def test_first_decision_rule_and_error_kinds():
    s = score_session(session_events(), SEGS, "s1", look_back=6)
    got = {o.label: (o.predicted, o.correct, o.error, o.decision_frame) for o in s.outcomes}
    assert got == {
        "punch/left/middle": ("punch/left/middle", True, "", 16),
        "kick/right/low": ("step/right/forward", False, "small kick vs small step", 62),
        "weight-transfer/-/down": (None, False, "missed slow weight transfer", None),
        "punch/right/high": ("punch/right/middle", False, "upper-body variation", 141),
        "step/left/forward": ("step/left/forward", True, "", 175),
    }
    assert [e.frame for e in s.false_alarms] == [45, 173]
    assert s.n == 5 and s.n_correct == 2 and s.rate == pytest.approx(0.4)


def test_look_back_window_edge():
    segs = [seg(QUIET, 0, 20), seg("kick/left/high", 20, 30), seg(QUIET, 30, 40)]
    at_edge = score_session([ev(14, "start", "kick/left/high")], segs, look_back=6)
    assert at_edge.n_correct == 1 and not at_edge.false_alarms
    too_early = score_session([ev(13, "start", "kick/left/high")], segs, look_back=6)
    assert too_early.n_correct == 0 and len(too_early.false_alarms) == 1
    assert too_early.outcomes[0].missed
    late = score_session([ev(30, "start", "kick/left/high")], segs, look_back=6)  # pad_end is exclusive
    assert late.n_correct == 0 and len(late.false_alarms) == 1


def test_classify_error_table():
    assert classify_error("punch/left/low", "punch/left/low") == ""
    assert classify_error("punch/left/low", "punch/left/high") == "upper-body variation"
    assert classify_error("punch/left/low", "punch/right/low") == "other"       # side differs
    assert classify_error("kick/left/high", "kick/left/low") == "other"         # not a punch
    assert classify_error("step/right/left", "kick/right/low") == "small kick vs small step"
    assert classify_error("weight-transfer/-/left", None) == "missed slow weight transfer"
    assert classify_error("kick/left/high", None) == "other"
    assert classify_error("weight-transfer/-/down", "weight-transfer/-/left") == "other"


def test_evaluate_sessions_confusion_and_json():
    s2_segs = [seg(QUIET, 0, 20), seg("kick/right/low", 20, 40), seg(QUIET, 40, 60)]
    s2_events = [ev(22, "start", "kick/right/low")]
    params = RecognitionParams().with_(look_back=6)
    res = evaluate({"s1": (session_events(), SEGS), "s2": (s2_events, s2_segs)}, params=params)
    assert res.n == 6 and res.n_correct == 3 and res.rate == pytest.approx(0.5)
    assert res.false_alarms == 2
    bs = res.by_session()
    assert bs.loc["s1", "rate"] == pytest.approx(0.4) and bs.loc["s2", "rate"] == 1.0

    conf = res.confusion()
    assert list(conf.columns)[-1] == MISSED
    assert conf.loc["kick/right/low", "kick/right/low"] == 1
    assert conf.loc["kick/right/low", "step/right/forward"] == 1
    assert conf.loc["weight-transfer/-/down", MISSED] == 1
    assert conf.loc["punch/right/high", "punch/right/middle"] == 1
    assert conf.values.sum() == 6 and (conf.sum(axis=1) == res.by_class()["n"]).all()

    assert res.errors() == {"upper-body variation": 1, "small kick vs small step": 1,
                            "missed slow weight transfer": 1, "other": 0}
    assert set(res.errors()) == set(ERROR_KINDS)
    kinds = res.by_kind()
    assert kinds.loc["upper-body", "n"] == 2 and kinds.loc["upper-body", "rate"] == 0.5
    assert kinds.loc["footwork", "n"] == 4 and kinds.loc["footwork", "correct"] == 2

    d = json.loads(json.dumps(res.to_dict()))
    assert d["overall"] == {"rate": 0.5, "n": 6}
    assert d["by_class"]["kick/right/low"] == {"rate": 0.5, "n": 2}
    assert d["by_kind"]["upper-body"] == {"rate": 0.5, "n": 2}
    assert d["confusion"]["weight-transfer/-/down"] == {MISSED: 1}
    assert d["false_alarms"] == 2 and d["params"]["look_back"] == 6
    assert set(d) >= {"overall", "by_kind", "by_class", "confusion", "false_alarms", "params"}


def test_sequence_input_and_validation():
    res = evaluate([("a", [], [seg("kick/left/high", 0, 10)])], look_back=3)
    assert res.rate == 0.0 and res.outcomes[0].error == "other"
    assert confusion_matrix(res.outcomes).loc["kick/left/high", MISSED] == 1
    empty = evaluate([])
    assert empty.rate is None and empty.to_dict()["overall"] == {"rate": None, "n": 0}
    with pytest.raises(ValidationError):
        evaluate([("a", [], []), ("a", [], [])])
    with pytest.raises(ValidationError):
        score_session([], [], look_back=-1)
