"""Offline ceilings (footsee.ceiling): nearest neighbours and classifiers, on streams whose answer is known."""

import numpy as np
import pytest

from footsee.ceiling import (action_samples, ceiling_rates, nearest_labels, segment_dtw_distances,
                             window_distances)
from footsee.errors import ValidationError
from footsee.labels import QUIET, Segment
from footsee.recognition import LabelledFeatures, database_variance, quiet_model

A, B = "step/left/forward", "step/left/backward"


def _take(name, labels, rng, late=15, length=30, gap=20):
    """Quiet, then actions whose dim 0 rises at once and whose dim 1 tells A (+1) from B (-1) only ``late`` frames in."""
    rows, segs, n = [], [], 0
    for lab in labels:
        q = rng.normal(0, 0.01, (gap, 2))
        a = np.zeros((length, 2))
        a[:, 0] = 1.0
        a[late:, 1] = 1.0 if lab == A else -1.0
        a += rng.normal(0, 0.01, a.shape)
        segs += [Segment(QUIET, 5 * n, 5 * (n + gap), n, n + gap),
                 Segment(lab, 5 * (n + gap), 5 * (n + gap + length), n + gap, n + gap + length)]
        rows += [q, a]
        n += gap + length
    rows.append(rng.normal(0, 0.01, (gap, 2)))
    segs.append(Segment(QUIET, 5 * n, 5 * (n + gap), n, n + gap))
    return LabelledFeatures(name, np.concatenate(rows), tuple(segs))


@pytest.fixture(scope="module")
def data():
    rng = np.random.default_rng(3)
    train = [_take("db", [A, B, A, B], rng)]
    test = [_take("user", [B, A, B, A, A, B], rng)]
    var = database_variance(train)
    quiet = quiet_model(train, var)
    return action_samples(train, quiet), action_samples(test, quiet), var


def test_samples_sit_at_the_activity_onset(data):
    train, test, _ = data
    assert [s.label for s in test] == [B, A, B, A, A, B]
    for s in train + test:  # dim 0 jumps at the segment start: the onset is the first frame
        assert s.onset == s.start and s.end - s.start == 30


def test_a_short_window_cannot_tell_what_comes_late(data):
    train, test, var = data
    labels = [s.label for s in train]
    # k = 10 (+ shifts up to 4) ends before frame 15, where the classes part: both classes are equally near
    D10 = window_distances(test, train, var, 6, 10)
    for row in D10:
        assert abs(row[[0, 2]].min() - row[[1, 3]].min()) < 0.05 * row.min() + 1e-3
    # a window reaching past frame 15, and the whole segment, get every action right
    for D in (window_distances(test, train, var, 6, 22), segment_dtw_distances(test, train, var)):
        pred = nearest_labels(D, labels)
        assert ceiling_rates([s.label for s in test], pred)["overall"] == {"rate": 1.0, "n": 6}


def test_an_exact_copy_is_at_distance_zero(data):
    train, _, var = data
    assert np.allclose(np.diag(window_distances(train, train, var, 6, 10, (0, 0))), 0.0)
    assert np.allclose(np.diag(segment_dtw_distances(train, train, var)), 0.0)


def test_nearest_labels_respects_the_mask_and_rates_count_exact_classes():
    D = np.array([[0.0, 1.0, 2.0], [3.0, 1.0, 0.5]])
    assert nearest_labels(D, ["a/-/-", "b/-/-", "c/-/-"]) == ["a/-/-", "c/-/-"]
    allowed = np.array([[False, True, True], [False, False, False]])
    assert nearest_labels(D, ["a/-/-", "b/-/-", "c/-/-"], allowed) == ["b/-/-", None]
    # two neighbours per label: a's columns (0.0, 3.0) average 1.5, b's (1.0, 1.5) 1.25
    D2 = np.array([[0.0, 3.0, 1.0, 1.5]])
    two = ["a/-/-", "a/-/-", "b/-/-", "b/-/-"]
    assert nearest_labels(D2, two) == ["a/-/-"] and nearest_labels(D2, two, neighbours=2) == ["b/-/-"]
    # a label with one allowed column caps k at 1 for every label: the nearest again
    assert nearest_labels(D2, two, np.array([[True, True, True, False]]), neighbours=2) == ["a/-/-"]
    with pytest.raises(ValidationError, match="neighbours"):
        nearest_labels(D2, two, neighbours=0)
    with pytest.raises(ValidationError, match="no train samples"):
        window_distances([], [], np.ones(2))
    r = ceiling_rates(["kick/left/high", "kick/left/low"], ["kick/left/high", None], kind=lambda k: "footwork")
    assert r["overall"] == {"rate": 0.5, "n": 2} and r["by_kind"]["footwork"]["rate"] == 0.5
    with pytest.raises(ValidationError, match="2 true labels but 1"):
        ceiling_rates(["a/-/-", "b/-/-"], ["a/-/-"])
    with pytest.raises(ValidationError, match="shifts"):
        window_distances([], [], np.ones(2), shifts=(1, 2))


def test_segment_summary_is_resampled_on_the_actions_clock():
    from footsee.ceiling import ActionSample, segment_summary

    # a 5-frame ramp of two features: dim 0 = frame, dim 1 = 10 - 2 * frame, inside a longer take
    X = np.zeros((12, 2))
    X[3:8, 0] = np.arange(5)
    X[3:8, 1] = 10 - 2 * np.arange(5)
    s = ActionSample("a/-/-", "t", 3, 3, 8, X)
    v = segment_summary(s, n_points=3)
    assert v.shape == (2 * (3 + 3) + 1,)
    np.testing.assert_allclose(v[:6], [0, 10, 2, 6, 4, 2])  # frames 0, 2, 4 of the segment, time-major
    np.testing.assert_allclose(v[6:8], [4, 10])  # maxima
    np.testing.assert_allclose(v[8:10], [0, 2])  # minima
    np.testing.assert_allclose(v[10:12], [np.std(np.arange(5.0)), 2 * np.std(np.arange(5.0))])
    assert v[-1] == 5
    # the same action at another speed: the resampled part is the same, only its length differs
    slow = np.zeros((20, 2))
    slow[2:11, 0] = np.arange(9) / 2
    slow[2:11, 1] = 10 - np.arange(9)
    w = segment_summary(ActionSample("a/-/-", "t", 2, 2, 11, slow), n_points=3)
    np.testing.assert_allclose(w[:10], v[:10])
    assert w[-1] == 9
    with pytest.raises(ValidationError, match="n_points"):
        segment_summary(s, n_points=1)
    with pytest.raises(ValidationError, match="empty segment"):
        segment_summary(ActionSample("a/-/-", "t", 3, 3, 3, X))


def _timed(label, rng, n=30):
    """A segment whose dim 1 is 1 in its first (B) or its second half (A): the same values, the same
    maximum, minimum and spread -- only *when* tells the classes apart."""
    from footsee.ceiling import ActionSample

    X = rng.normal(0, 0.05, (n + 10, 2))
    X[5:5 + n, 0] += 1.0
    half = slice(5 + n // 2, 5 + n) if label == A else slice(5, 5 + n // 2)
    X[half, 1] += 1.0
    return ActionSample(label, "t", 5, 5, 5 + n, X)


@pytest.mark.parametrize("classifier", ["forest", "logistic"])
def test_classifiers_learn_when_things_happen(classifier):
    pytest.importorskip("sklearn", reason="the classifier ceilings need scikit-learn (the experiments extra)")
    from footsee.ceiling import classifier_labels, segment_summary

    rng = np.random.default_rng(5)
    train = [_timed(lab, rng) for lab in [A, B] * 4]
    test = [_timed(lab, rng, n=n) for lab, n in zip([B, A, A, B, A, B], (30, 24, 40, 36, 30, 20))]
    # the order-free part of the summary (max, min, std) does not tell the classes apart ...
    tail = np.stack([segment_summary(s)[-7:-1] for s in train])
    assert np.abs(tail[0::2].mean(axis=0) - tail[1::2].mean(axis=0)).max() < 0.1
    # ... the resampled clock does, at any speed
    assert classifier_labels(train, test, classifier) == [s.label for s in test]
    # swapping the train labels swaps every prediction: the classifier reads the features, not the order
    swapped = [type(s)(B if s.label == A else A, s.take_id, s.onset, s.start, s.end, s.features) for s in train]
    assert classifier_labels(swapped, test, classifier) == [B if s.label == A else A for s in test]


def test_classifier_labels_checks_its_arguments(data):
    from footsee.ceiling import classifier_labels

    train, test, _ = data
    with pytest.raises(ValidationError, match="classifier must be one of"):
        classifier_labels(train, test, "svm")
    with pytest.raises(ValidationError, match="no train samples"):
        classifier_labels([], test)
    assert classifier_labels(train, []) == []
    one = [s for s in train if s.label == A]
    assert classifier_labels(one, test) == [A] * len(test)  # a single class needs no fit
