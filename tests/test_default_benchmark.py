"""The default benchmark: the default database against the four test sessions of another subject;
and the paper's own protocol: the same database against four sessions by its own performer.

Built once per test session (cached under data/default), then every check
reads the same results. The paper's figure is about 80 % recognition (§7),
over test sessions by the database's performer.
"""

import numpy as np
import pytest

from footsee.database import load_database
from footsee.labels import procedural_classes
from footsee.pipeline import evaluate_sessions, model_from_database
from footsee.synth.sessions import DEFAULT_SEEDS, ensure_default, load_same_performer
from footsee.synth.subject import DATABASE_SUBJECT, TEST_SUBJECT

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def default_data():
    paths = ensure_default(progress=False)
    db = load_database(paths["db"])
    sessions = [load_database(paths[f"session_{n}"]) for n in range(1, 5)]
    return db, sessions


@pytest.fixture(scope="module")
def model(default_data):
    return model_from_database(default_data[0])


@pytest.fixture(scope="module")
def result(default_data, model):
    return evaluate_sessions(model, default_data[1])


@pytest.fixture(scope="module")
def same_performer(default_data):
    return load_same_performer()


@pytest.fixture(scope="module")
def same_result(model, same_performer):
    return evaluate_sessions(model, same_performer)


def test_default_data_follows_the_protocol(default_data):
    db, sessions = default_data
    # about 5.5 minutes, about 49 actions covering the whole repertoire
    assert 4.5 * 60 <= db.duration <= 7.0 * 60
    counts = db.counts()
    assert sum(counts.values()) == 49
    assert set(counts) == set(procedural_classes())
    # four sessions, > 10 min and >= 100 actions together, by a different subject
    assert sum(s.duration for s in sessions) > 600
    assert sum(len(s.takes[0].actions) for s in sessions) >= 100
    assert all(s.takes[0].performer == TEST_SUBJECT.name for s in sessions)
    assert all(t.performer == DATABASE_SUBJECT.name for t in db)
    assert abs(TEST_SUBJECT.height / DATABASE_SUBJECT.height - 1) >= 0.08
    assert abs(TEST_SUBJECT.tempo / DATABASE_SUBJECT.tempo - 1) >= 0.15


# The bar, asserted as it stands: strict, so it turns red the day the bar is met. The recognition
# issue is marked blocked on it (the bar lies above every offline ceiling measured; README).
@pytest.mark.xfail(strict=True, reason="blocked (recognition issue): measured 0.67 on the default benchmark, "
                   "across performers (paper: ~0.80, same performer; the paper's protocol on the default data "
                   "measures 0.85, test_same_performer_reaches_the_papers_figure); offline with perfect "
                   "segmentation the features reach 0.36 / 0.60 (onset window k = 10 / 22) and 0.71 with the "
                   "whole segment, a classifier trained on whole segments 0.62 (figures/recognition_ceiling.csv); "
                   "most errors left are kick and punch extents")
def test_recognition_rate_reaches_the_papers(result):
    print()
    print(result.by_class().to_string())
    print(result.confusion().to_string())
    print(f"rate {result.rate:.3f} over {result.n} actions; false alarms in quiet standing: {result.false_alarms}")
    print("errors:", result.errors())
    assert result.n >= 100
    assert result.rate >= 0.80


def test_same_performer_sessions_follow_the_papers_protocol(default_data, same_performer):
    db = default_data[0]
    assert len(same_performer) == 4
    assert sum(s.duration for s in same_performer) > 600
    assert sum(len(s.takes[0].actions) for s in same_performer) >= 100
    assert all(s.takes[0].performer == DATABASE_SUBJECT.name for s in same_performer)
    for s in same_performer:
        assert s.counts() == {c: 1 for c in procedural_classes()}
    # fresh motion: seeds of their own (motion and pad noise), and every action drawn with generation
    # parameters (speed, amplitude, hold, ...) that no database action of its class has
    seeds = {t.get("seed") for t in db} | {s.takes[0].get("seed") for s in default_data[1]}
    seeds |= {t.get("pad_seed") for t in db} | {s.takes[0].get("pad_seed") for s in default_data[1]}
    assert not seeds & {s.takes[0].get("seed") for s in same_performer}
    assert not seeds & {s.takes[0].get("pad_seed") for s in same_performer}
    assert set(DEFAULT_SEEDS["same_performer_sessions"]).isdisjoint(DEFAULT_SEEDS["sessions"])
    db_meta = {}
    for t in db:
        for seg in t.actions:
            db_meta.setdefault(seg.label, []).append(dict(seg.meta))
    n = 0
    for s in same_performer:
        for seg in s.takes[0].actions:
            meta = dict(seg.meta)
            assert {"speed", "amplitude"} <= set(meta)
            assert all(meta != m for m in db_meta[seg.label]), seg.label
            n += 1
    assert n == 100


def test_same_performer_reaches_the_papers_figure(same_result):
    """The paper's protocol (§7: test sessions by the database's performer), the default settings:
    measured 0.85 (85/100), 3 false alarms. Two other seed sets for the four sessions (8201-8204,
    8301-8304) measured 0.85 and 0.80."""
    print()
    print(same_result.by_class().to_string())
    print(f"same performer: rate {same_result.rate:.3f} over {same_result.n} actions; "
          f"false alarms {same_result.false_alarms}")
    assert same_result.n >= 100
    assert same_result.rate >= 0.80
    assert same_result.false_alarms <= 10


def test_false_alarms_are_counted_apart(result):
    d = result.to_dict()
    assert d["false_alarms"] == result.false_alarms >= 0
    assert 0.0 <= d["overall"]["rate"] <= 1.0 and d["overall"]["n"] == result.n


@pytest.fixture(scope="module")
def session_truth(default_data):
    from footsee.features import extract_features
    from footsee.synth.pad_model import simulate_pad
    from footsee.synth.sessions import take_pad_params

    take = default_data[1][0].takes[0]
    sim = simulate_pad(take.motion, take.pressure.spec, take_pad_params(take), rng=take.get("pad_seed"))
    np.testing.assert_array_equal(sim.pressure.frames, take.pressure.frames)  # the same simulation
    return sim, extract_features(sim.pressure)


def test_foot_labels_agree_with_the_simulator(session_truth):
    """Default features (box + nearer-foot split, left/right by continuity) against the simulator's
    labels on session 1: measured 1.000 of 2,000-odd loaded frames (also 1.000 on sessions 2-4 and
    with another pad-noise seed). The paper's rule alone (segmentation="box", left_right="facing")
    measured 0.968: every miss a cross-over step -- the crossed feet labelled in facing order, and
    the box cutting the touching feet."""
    sim, fs = session_truth
    lab, gt = fs.labels, sim.foot_labels
    loaded = np.flatnonzero((lab > 0).any(axis=(1, 2)) | (gt > 0).any(axis=(1, 2)))
    agree = []
    for i in loaded:
        both = (lab[i] > 0) & (gt[i] > 0)
        # a frame agrees when at least 90 % of the sensels both call loaded carry the same foot
        agree.append((lab[i][both] == gt[i][both]).mean() >= 0.9 if both.any() else True)
    print(f"\nfoot labels agree on {np.mean(agree):.4f} of {len(loaded)} loaded frames")
    assert len(loaded) > 1000
    assert np.mean(agree) >= 0.98


def test_ankle_from_pressure_near_the_simulated_ankle(session_truth):
    """The paper's estimate (rounded centroid of a foot's rear-most three rows) is a heel point: it
    sits a constant distance behind the ankle joint (about 0.2 foot lengths; measured offset
    (-/+3.7, -48.3) mm). With that per-foot constant removed -- the calibration the controller
    makes -- it lies within 2 sensels: measured 0.999-1.000 of ~1,870 full-contact frames per foot
    (sessions 1 and 2, two pad-noise seeds). Before: 0.958 / 0.970, the misses the swapped
    cross-over frames and single noise sensels behind the heel taken for the rear-most row."""
    sim, fs = session_truth
    pitch = sim.spec.pitch
    for f in range(2):
        v = fs.ankle_valid[:, f]
        d = fs.ankle[v, f] - sim.ankle_xz[v, f]
        offset = np.median(d, axis=0)
        err = np.linalg.norm(d - offset, axis=1)
        print(f"\nfoot {f}: offset {offset * 1000} mm, error median {np.median(err) * 1000:.1f} mm, "
              f"within 2 sensels {np.mean(err <= 2 * pitch):.3f} of {v.sum()} full-contact frames")
        assert v.sum() > 500
        assert abs(offset[0]) < pitch and -0.08 < offset[1] < -0.02  # behind the ankle, not beside it
        assert np.mean(err <= 2 * pitch) >= 0.98
