"""The enrolment session of the default data: the test performer, every class once, at most 3 minutes,
disjoint from the test sessions."""

import pytest

from footsee.labels import procedural_classes
from footsee.synth.sessions import DEFAULT_SEEDS, ensure_default, load_default, load_enrolment, load_same_performer
from footsee.synth.subject import TEST_SUBJECT

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def data():
    db, sessions = load_default()
    return db, sessions, load_same_performer(), load_enrolment()


def test_enrolment_is_built_with_the_default_data():
    assert ensure_default(progress=False)["enrolment"].name == "enrolment.fsdb"


def test_enrolment_is_every_class_once_by_the_test_performer_within_three_minutes(data):
    enrol = data[3]
    assert len(enrol) == 1
    take = enrol.takes[0]
    assert take.performer == TEST_SUBJECT.name
    assert take.duration <= 180.0
    assert enrol.counts() == {c: 1 for c in procedural_classes()}
    assert take.actions and all(s.label in procedural_classes() for s in take.actions)


def test_enrolment_is_disjoint_from_the_test_sessions(data):
    db, sessions, same, enrol = data
    take = enrol.takes[0]
    others = list(db.takes) + [s.takes[0] for s in sessions] + [s.takes[0] for s in same]
    used = {t.get("seed") for t in others} | {t.get("pad_seed") for t in others}
    assert take.get("seed") == DEFAULT_SEEDS["enrolment"]
    assert take.get("seed") not in used and take.get("pad_seed") not in used
    # every enrolment action drawn with generation parameters that no test-session action of its class has
    test_meta = {}
    for s in sessions:
        for seg in s.takes[0].actions:
            test_meta.setdefault(seg.label, []).append(dict(seg.meta))
    for seg in take.actions:
        meta = dict(seg.meta)
        assert {"speed", "amplitude"} <= set(meta)
        assert all(meta != m for m in test_meta[seg.label]), seg.label
