"""Recognition (§5, eqs. 1-2): hand-computed cases and synthetic feature streams with known answers."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.stats import chi2

from footsee.errors import ValidationError
from footsee.labels import QUIET, Segment
from footsee.matchers import DTWMatcher
from footsee.recognition import (
    DECISION_KINDS,
    LabelDecision,
    LabelledFeatures,
    LabelStage,
    RecognitionParams,
    activity_score,
    activity_threshold,
    build_model,
    database_variance,
    feature_window,
    feature_windows,
    finish,
    hat_weights,
    initial_state,
    mahalanobis_sq,
    onset_frame,
    onset_templates,
    quiet_model,
    quiet_template,
    label_scores,
    recognize,
    step,
    tempo_variant,
    window_distance,
)
from footsee.synth.streams import synthetic_feature_stream

L_BACK, K_AHEAD = 6, 10
LABELS = ("kick/left/high", "kick/right/middle", "punch/left/middle", "step/right/forward",
          "step/left/backward", "weight-transfer/-/left", "weight-transfer/-/down", "punch/right/high")


# ---------------------------------------------------------------------------------------
# synthetic feature streams: smooth action curves, Gaussian quiet standing
# ---------------------------------------------------------------------------------------
def _patterns(rng, d=10):
    """One distinct smooth curve per class, 15..25 frames, ~0 at both ends, rising early."""
    out = {}
    for lab in LABELS:
        n = int(rng.integers(15, 26))
        t = np.arange(n) / (n - 1)
        p = np.zeros((n, d))
        for k in range(d):
            for c, w in ((rng.uniform(0.15, 0.3), rng.uniform(0.08, 0.15)),
                         (rng.uniform(0.4, 0.75), rng.uniform(0.08, 0.2))):
                p[:, k] += rng.normal() * np.exp(-0.5 * ((t - c) / w) ** 2)
        out[lab] = p
    return out


def _compose(rng, world, order, take_id, speed=1.0, gap=(20, 40)):
    mu, sigma, pats = world
    return synthetic_feature_stream(rng, mu, sigma, pats, order, take_id, speed=speed, amplitude=(0.9, 1.1), gap=gap)


@pytest.fixture(scope="module")
def world():
    rng = np.random.default_rng(7)
    mu = rng.normal(size=10)
    sigma = rng.uniform(0.03, 0.06, size=10)
    return mu, sigma, _patterns(rng)


@pytest.fixture(scope="module")
def database(world):
    rng = np.random.default_rng(11)
    return [_compose(rng, world, [str(v) for v in rng.permutation(LABELS)], f"db{r}") for r in range(2)]


@pytest.fixture(scope="module")
def model(database):
    return build_model(database)


def _actions(take):
    return [s for s in take.segments if not s.is_quiet]


def _first_decision(events, seg, look_back=L_BACK):
    ds = [e for e in events if e.kind in DECISION_KINDS and seg.pad_start - look_back <= e.frame < seg.pad_end]
    return ds[0] if ds else None


# ---------------------------------------------------------------------------------------
# eq. 1, eq. 2, hat weights, threshold
# ---------------------------------------------------------------------------------------
def test_mahalanobis_eq1_hand_computed():
    # (1-0)^2/1 + (2-0)^2/4 + (3-1)^2/0.5 = 1 + 1 + 8
    assert mahalanobis_sq([1, 2, 3], [0, 0, 1], [1, 4, 0.5]) == pytest.approx(10.0)
    # broadcasting over frames; a zero-variance dimension is ignored
    x = np.array([[1.0, 5.0], [3.0, -7.0]])
    np.testing.assert_allclose(mahalanobis_sq(x, [1.0, 0.0], [2.0, 0.0]), [0.0, 2.0])


def test_window_distance_eq2_hand_computed():
    w = hat_weights(1, 1)
    np.testing.assert_allclose(w, [0.25, 0.5, 0.25])
    a = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    b = np.array([[1.0, 0.0], [1.0, 3.0], [2.0, 2.0]])
    var = np.array([1.0, 2.0])
    # per-frame d: 1/1 = 1; 4/2 = 2; 4/2 = 2  ->  D = .25*1 + .5*2 + .25*2 = 1.75
    assert window_distance(a, b, var, w) == pytest.approx(1.75)
    assert window_distance(a, a, var, w) == 0.0


def test_hat_weights_l6_k10():
    w = hat_weights(L_BACK, K_AHEAD)
    j = np.arange(-6, 11)
    assert w.shape == (17,)
    assert w.sum() == pytest.approx(1.0)
    # w_j = 1 - |j|/11 normalized; sum of (11 - |j|) over j = -6..10 is 111
    np.testing.assert_allclose(w, (11 - np.abs(j)) / 111.0)
    assert int(np.argmax(w)) == L_BACK
    assert w[0] == pytest.approx(5 / 111) and w[-1] == pytest.approx(1 / 111)


def test_chi2_threshold_default():
    assert activity_threshold(RecognitionParams(), 10) == pytest.approx(29.59, abs=0.005)
    assert activity_threshold(RecognitionParams().with_(activity_threshold=12.0), 10) == 12.0
    assert activity_threshold(RecognitionParams().with_(activity_quantile=0.99), 4) == pytest.approx(chi2.ppf(0.99, 4))


def test_model_threshold_is_29_59(model):
    assert model.quiet.dof == 10
    assert model.threshold == pytest.approx(29.588, abs=1e-3)


# ---------------------------------------------------------------------------------------
# quiet model, activity, windows, templates
# ---------------------------------------------------------------------------------------
def _tiny_db():
    x = np.array([[0.0, 1.0, 5.0], [0.2, 1.0, 5.0], [-0.2, 1.0, 5.0], [3.0, 1.0, 5.0], [4.0, 1.0, 5.0], [0.0, 1.0, 5.0]])
    x[:, 0] += 0.0
    x[:, 2] = [5.0, 5.1, 4.9, 8.0, 9.0, 5.0]
    segs = (Segment(QUIET, 0, 15, 0, 3), Segment("kick/left/high", 15, 25, 3, 5), Segment(QUIET, 25, 30, 5, 6))
    return [LabelledFeatures("tiny", x, segs)]


def test_database_variance_and_quiet_model_by_hand():
    db = _tiny_db()
    x = db[0].features
    var = database_variance(db)
    np.testing.assert_allclose(var[[0, 2]], x[:, [0, 2]].var(axis=0))
    assert var[1] == 0.0  # constant dimension: ignored
    q = quiet_model(db, var, RecognitionParams().with_(quiet_variance_floor=1e-4))  # a floor that does not bind here
    rows = x[[0, 1, 2, 5]]
    np.testing.assert_allclose(q.mean, rows.mean(axis=0))
    np.testing.assert_allclose(q.variance[[0, 2]], rows[:, [0, 2]].var(axis=0))
    assert q.variance[1] == 0.0 and q.dof == 2
    # the default floor (0.01 of the database variance) binds: quiet sd at least a tenth of the database's
    qd = quiet_model(db, var)
    np.testing.assert_allclose(qd.variance[[0, 2]], np.maximum(rows[:, [0, 2]].var(axis=0), 0.01 * var[[0, 2]]))
    assert np.all(qd.variance[[0, 2]] > q.variance[[0, 2]])
    assert q.threshold == pytest.approx(chi2.ppf(0.999, 2))
    s = activity_score(x, q)
    expected = ((x[:, 0] - q.mean[0]) ** 2 / q.variance[0] + (x[:, 2] - q.mean[2]) ** 2 / q.variance[2])
    np.testing.assert_allclose(s, expected)


def test_quiet_variance_floor():
    x = np.zeros((8, 2))
    x[4:, 0] = [1.0, 2.0, 1.0, 0.0]
    x[4:, 1] = [0.5, 1.0, 0.5, 0.0]
    segs = (Segment(QUIET, 0, 20, 0, 4), Segment("step/left/forward", 20, 40, 4, 8))
    db = [LabelledFeatures("f", x, segs)]
    var = database_variance(db)
    q = quiet_model(db, var, RecognitionParams().with_(quiet_variance_floor=0.01))
    np.testing.assert_allclose(q.variance, 0.01 * var)  # quiet frames are exactly constant
    with pytest.raises(ValidationError):
        quiet_model(db, var, RecognitionParams().with_(quiet_variance_floor=0.0))


def test_feature_window_repeats_edges():
    x = np.arange(20, dtype=float)[:, None] * [1.0, -1.0]
    w = feature_window(x, 0, 6, 10)
    assert w.shape == (17, 2)
    np.testing.assert_array_equal(w[:7, 0], 0.0)
    np.testing.assert_array_equal(w[6:, 0], np.arange(11))
    w = feature_window(x, 15, 6, 10)
    np.testing.assert_array_equal(w[:, 0], np.minimum(np.arange(9, 26), 19))
    np.testing.assert_array_equal(feature_windows(x, [3, 15], 6, 10)[1], w)


def test_quiet_template_and_onsets(model, database):
    q = quiet_template(model.quiet.mean, 6, 10)
    assert q.shape == (17, 10)
    np.testing.assert_array_equal(q, np.tile(model.quiet.mean, (17, 1)))
    recorded = [t for t in model.templates if t.take_index < len(database)]  # the rest: tempo variants
    assert len(recorded) == 2 * len(LABELS)
    assert len(model.templates) == (1 + len(model.params.tempo_variants)) * len(recorded)
    for t in recorded:
        act = model.activity[t.take_index]
        seg = database[t.take_index].segments[t.segment_index]
        assert t.label == seg.label and seg.pad_start <= t.onset < seg.pad_end
        assert act[t.onset] > model.threshold
        assert np.all(act[seg.pad_start:t.onset] <= model.threshold)  # the first frame above
        np.testing.assert_array_equal(t.window, feature_window(database[t.take_index].features, t.onset))


def test_onset_frame_fallback():
    act = np.array([0.0, 1.0, 50.0, 2.0])
    assert onset_frame(act, 0, 4, 29.6) == 2
    assert onset_frame(act, 3, 4, 29.6) == 3  # nothing above: segment start
    ts = onset_templates(_tiny_db(), quiet_model(_tiny_db()), RecognitionParams().with_(activity_threshold=1e9))
    assert ts[0].onset == 3


# ---------------------------------------------------------------------------------------
# the recognizer on synthetic streams
# ---------------------------------------------------------------------------------------
def test_synthetic_stream_recognized_within_latency(model, world):
    rng = np.random.default_rng(21)
    order = [str(v) for v in rng.permutation(LABELS)] + [str(v) for v in rng.permutation(LABELS)]
    test = _compose(rng, world, order, "test")
    events = recognize(model, test.features)
    slack = 3
    for seg in _actions(test):
        e = _first_decision(events, seg)
        assert e is not None, f"{seg.label} at {seg.pad_start} missed"
        assert e.kind == "start" and e.label == seg.label
        assert e.decided_at == e.frame + K_AHEAD
        assert e.decided_at <= seg.pad_start + K_AHEAD + slack  # latency bound
        assert e.take_id in ("db0", "db1") and e.warp_rate == 1.0
        assert e.activity > model.threshold
    # every action also ends, back in quiet standing
    ends = [e for e in events if e.kind == "end"]
    assert len(ends) == len(order)
    assert not [e for e in events if e.kind in ("switch", "research")]


@pytest.mark.parametrize("speed", [0.7, 1.4])
def test_timewarp_rate_estimated(model, world, speed):
    rng = np.random.default_rng(int(speed * 100))
    order = [str(v) for v in rng.permutation(LABELS)]
    test = _compose(rng, world, order, "warped", speed=speed)
    events = recognize(model, test.features)
    for seg in _actions(test):
        e = _first_decision(events, seg)
        assert e is not None and e.label == seg.label
        during = [v for v in events if seg.pad_start <= v.frame < seg.pad_end and v.kind in ("warp", "research")]
        assert during, f"{seg.label}: no timewarp at speed {speed}"
        est = during[-1].warp_rate
        assert abs(est - speed) <= 0.15 * speed, f"{seg.label}: rate {est} for speed {speed}"


class _Favour:
    """A fitted matcher stub: the real distances, with template ``favoured`` made the nearest."""

    def __init__(self, inner, favoured):
        self.inner, self.favoured = inner, favoured

    def distances(self, window):
        d = np.array(self.inner.distances(window), dtype=float)
        d[self.favoured] = 0.0
        return d


def _onset_search_favouring(model, template):
    """The model with its onset-search matchers (not the re-search's) stubbed to prefer ``template``."""
    return dataclasses.replace(model, matcher=_Favour(model.matcher, template),
                               offset_matchers=tuple(_Favour(m, template) for m in model.offset_matchers))


def test_wrong_first_match_is_abandoned(model, world):
    rng = np.random.default_rng(5)
    lab = "kick/left/high"
    test = _compose(rng, world, [lab], "forced", gap=(8, 9))
    seg = _actions(test)[0]
    wrong = next(n for n, t in enumerate(model.templates) if t.label.split("/")[0] != "kick")
    events = recognize(_onset_search_favouring(model, wrong), test.features)
    first = _first_decision(events, seg)
    assert first.kind == "start" and first.label == model.templates[wrong].label
    switches = [e for e in events if e.kind == "switch"]
    assert switches and switches[0].label == lab
    assert switches[0].frame - first.frame <= model.params.mismatch_frames + 2
    # with the model's own matchers the right one is found directly
    assert _first_decision(recognize(model, test.features), seg).label == lab


def test_streaming_equals_batch_and_step_is_pure(model, world):
    rng = np.random.default_rng(3)
    test = _compose(rng, world, ["step/right/forward", "punch/left/middle", "kick/right/middle"], "s", speed=0.8)
    batch = recognize(model, test.features)
    state = initial_state(model)
    stream = []
    for n, x in enumerate(test.features):
        before = state
        state, ev = step(state, x)
        if n == 50:  # re-stepping an old state gives the same answer (no hidden mutation)
            again, ev2 = step(before, x)
            assert ev2 == ev and again.n == state.n and np.array_equal(again.frames, state.frames)
        stream.extend(ev)
    state, ev = finish(state)
    stream.extend(ev)
    assert stream == batch
    assert len(batch) > 6 and {e.kind for e in batch} >= {"start", "end", "warp"}
    assert not state.frames.flags.writeable


def test_quiet_only_stream_no_false_alarms(model, world):
    mu, sigma, _ = world
    rng = np.random.default_rng(99)
    x = mu + rng.normal(size=(3000, 10)) * sigma  # ~4 minutes at 12 Hz
    events = recognize(model, x)
    assert [e for e in events if e.kind == "start"] == []
    # about 0.1 % of the frames exceed the chi-square 0.999 threshold; the quiet template rejects them
    assert all(e.kind == "rejected" for e in events)
    assert len(events) <= 12


def test_quiet_template_rejects_small_disturbance(model, world):
    mu, sigma, _ = world
    rng = np.random.default_rng(4)
    x = mu + rng.normal(size=(80, 10)) * sigma
    x[40:42] += 6 * sigma  # a two-frame twitch well above the activity threshold
    assert activity_score(x[40], model.quiet) > model.threshold
    events = recognize(model, x)
    assert [e.kind for e in events if 38 <= e.frame <= 42] == ["rejected"]
    assert not [e for e in events if e.kind == "start"]
    assert events[0].label == QUIET and events[0].take_id is None


def test_dtw_matcher_instance_drives_recognizer(database, world):
    m = build_model(database, RecognitionParams().with_(matcher="dtw"), matcher=DTWMatcher(window=3))
    rng = np.random.default_rng(8)
    test = _compose(rng, world, list(LABELS[:4]), "dtw")
    events = recognize(m, test.features)
    for seg in _actions(test):
        assert _first_decision(events, seg).label == seg.label


def test_cop_prefilter_excludes_opposite_direction():
    rng = np.random.default_rng(0)
    d, n = 6, 20
    t = np.arange(n) / (n - 1)
    bump = np.exp(-0.5 * ((t - 0.4) / 0.15) ** 2)
    other = np.outer(bump, [0.0, 0.0, 3.0, -2.0, 1.0, 2.0])
    cop = np.outer(bump, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    a = cop                  # COP moves +x like the user, nothing else moves
    b = other - cop          # the rest exactly like the user, COP the other way
    user = other + cop
    q = np.zeros((30, d))
    q[:, 1] = 0.0
    sigma = 0.02

    def take(parts, labels, tid):
        rows, segs, k = [], [], 0
        for p, lab in zip(parts, labels):
            rows.append(p)
            segs.append(Segment(lab, 5 * k, 5 * (k + len(p)), k, k + len(p)))
            k += len(p)
        return LabelledFeatures(tid, np.concatenate(rows) + rng.normal(size=(k, d)) * sigma, tuple(segs))

    db = [take([q, a, q, b, q], [QUIET, "step/left/forward", QUIET, "step/right/backward", QUIET], "db")]
    stream = take([q, user, q], [QUIET, "step/left/forward", QUIET], "user").features
    plain = build_model(db)
    first = [e for e in recognize(plain, stream) if e.kind == "start"][0]
    assert first.label == "step/right/backward"
    pre = build_model(db, RecognitionParams().with_(cop_prefilter=True))
    first = [e for e in recognize(pre, stream) if e.kind == "start"][0]
    assert first.label == "step/left/forward"


# ---------------------------------------------------------------------------------------
# validation
# ---------------------------------------------------------------------------------------
def test_params_and_inputs_validated(model, database):
    for bad in ({"look_back": -1}, {"activity_quantile": 1.0}, {"matcher": "nope"}, {"normalizer": "x"},
                {"warp_min": 1.2}, {"mismatch_frames": 0}, {"cop_dims": (0, 0)}):
        with pytest.raises(ValidationError):
            RecognitionParams().with_(**bad)
    with pytest.raises(ValidationError, match="look_back"):
        initial_state(model, RecognitionParams().with_(look_back=4))
    initial_state(model, RecognitionParams().with_(mismatch_threshold=0.3))  # runtime settings may differ
    state = initial_state(model)
    with pytest.raises(ValidationError, match="10"):
        step(state, np.zeros(9))
    with pytest.raises(ValidationError, match="NaN"):
        step(state, np.full(10, np.nan))
    with pytest.raises(ValidationError, match="NaN"):
        LabelledFeatures("bad", np.full((3, 10), np.nan))
    only_quiet = [LabelledFeatures("q", database[0].features[:10], (Segment(QUIET, 0, 50, 0, 10),))]
    with pytest.raises(ValidationError, match="action"):
        build_model(only_quiet)
    no_quiet = [LabelledFeatures("a", database[0].features[:10], (Segment("kick/left/high", 0, 50, 0, 10),))]
    with pytest.raises(ValidationError, match="QUIET"):
        build_model(no_quiet)
    assert RecognitionParams().to_dict()["look_ahead"] == 10


# ---------------------------------------------------------------------------------------
# onset alignment tolerance and deferred commitment (beyond the paper)
# ---------------------------------------------------------------------------------------
#: the paper's recognizer whatever the defaults: one onset window, immediate commitment
PAPER = RecognitionParams.paper()


def _paper_model(database):
    return build_model(database, PAPER)


def test_off_values_are_the_papers_onset_search(database, world):
    """Shifts (0, 0) and no deferral: every onset decision is eq. 2's nearest onset window, at once."""
    model = _paper_model(database)
    rng = np.random.default_rng(31)
    test = _compose(rng, world, [str(v) for v in rng.permutation(LABELS)], "off", speed=0.9)
    x = test.features
    events = recognize(model, x)
    # the "off" values of either knob alone give the same events
    for p in (PAPER.with_(commit_ratio=1.5), PAPER.with_(max_defer=8)):
        assert not p.aligned_search
        assert recognize(build_model(database, p), x) == events
    onsets = [e for e in events if e.kind in ("start", "rejected")]
    assert len([e for e in onsets if e.kind == "start"]) == len(LABELS)
    stack = [t.window for t in model.templates] + [quiet_template(model.quiet.mean)]
    for e in onsets:
        # an independent eq. 2 search over the onset windows and the quiet template
        d = np.array([window_distance(feature_window(x, e.frame), w, model.variance, model.weights) for w in stack])
        best = int(np.argmin(d))
        assert e.distance == pytest.approx(d[best], rel=1e-9)
        assert e.decided_at == e.frame + K_AHEAD
        assert activity_score(x[e.frame], model.quiet) > model.threshold  # decided at the trigger itself
        if e.kind == "rejected":
            assert best == len(model.templates)
        else:
            t = model.templates[best]
            assert (e.label, e.take_id, e.take_frame) == (t.label, t.take_id, float(t.onset))


def test_aligned_search_without_shifts_agrees_with_the_onset_search(database, world):
    """The research-window path at shift 0 (deferral that never waits) makes the paper's decisions."""
    model = _paper_model(database)
    rng = np.random.default_rng(32)
    test = _compose(rng, world, [str(v) for v in rng.permutation(LABELS)], "agree")
    ref = recognize(model, test.features)
    p = PAPER.with_(commit_ratio=1.0 + 1e-12, max_defer=1)
    assert p.aligned_search
    got = recognize(build_model(database, p), test.features)
    assert [(e.frame, e.kind, e.label, e.take_id, e.take_frame) for e in got] == \
        [(e.frame, e.kind, e.label, e.take_id, e.take_frame) for e in ref]
    np.testing.assert_allclose([e.distance for e in got], [e.distance for e in ref], rtol=1e-9)


def test_onset_shift_realigns_a_late_trigger(database):
    """The user's first two active frames are missing: the trigger comes 2 frames late; shifts find onset + 2."""
    src = database[0]
    model = build_model(database, PAPER)
    act = activity_score(src.features, model.quiet)
    tmpl = next(t for t in model.templates if t.take_index == 0 and act[t.onset + 2] > model.threshold
                and t.segment_end - t.onset > 8 and t.segment_start >= 20)
    a, b = tmpl.segment_start - 15, tmpl.segment_end + 15  # quiet gaps are >= 20 frames
    x = np.array(src.features[a:b])
    on = tmpl.onset - a
    x[on:on + 2] = model.quiet.mean  # the frames that would have triggered look like quiet standing
    assert activity_score(x[on - 10:on + 2], model.quiet).max() <= model.threshold
    assert activity_score(x[on + 2], model.quiet) > model.threshold

    def first_start(p):
        ev = [e for e in recognize(build_model(database, p), x) if e.kind == "start"]
        return ev[0]

    plain = first_start(PAPER)
    assert plain.frame == on + 2 and plain.label == tmpl.label
    assert plain.take_frame in [float(t.onset) for t in model.templates if t.take_id == plain.take_id]
    shifted = first_start(PAPER.with_(onset_shifts=(-2, 4)))
    assert shifted.frame == on + 2
    assert (shifted.label, shifted.take_id, shifted.take_frame) == (tmpl.label, src.take_id, float(tmpl.onset + 2))
    # its distance is eq. 2 between the user's window and the database window at onset + 2
    expect = window_distance(feature_window(x, on + 2), feature_window(src.features, tmpl.onset + 2),
                             model.variance, model.weights)
    assert shifted.distance == pytest.approx(expect, rel=1e-9)
    assert shifted.distance < plain.distance


# an ambiguous onset: two classes share their first 16 frames, their footwork differs only after
AMBIG = ("kick/left/high", "step/left/forward")


def _ambiguous_world(d=10, prefix=16, branch=16):
    rng = np.random.default_rng(41)
    mu = rng.normal(size=d)
    sigma = np.full(d, 0.05)
    t = np.arange(prefix) / (prefix - 1)
    head = np.outer(np.sin(np.pi * t) * np.minimum(1.0, 4 * t + 0.25), rng.normal(size=d))
    u = np.arange(branch) / (branch - 1)
    bump = np.sin(np.pi * u)[:, None]
    tails = {AMBIG[0]: bump * np.where(np.arange(d) < d // 2, 2.0, 0.0),
             AMBIG[1]: bump * np.where(np.arange(d) >= d // 2, -2.0, 0.0)}
    return mu, sigma, {lab: np.concatenate([head, tails[lab]]) for lab in AMBIG}


@pytest.fixture(scope="module")
def ambiguous():
    world = _ambiguous_world()
    rng = np.random.default_rng(43)
    db = [_compose(rng, world, list(AMBIG) * 2, f"amb{r}") for r in range(2)]
    test = _compose(rng, world, [AMBIG[n] for n in (0, 1, 1, 0, 1, 0, 0, 1)], "amb-test")
    return world, db, test


DEFER = PAPER.with_(onset_shifts=(-2, 4), commit_ratio=1.5, max_defer=12)


def test_deferral_waits_until_the_footwork_tells(ambiguous):
    world, db, test = ambiguous
    paper = recognize(build_model(db, PAPER), test.features)
    model = build_model(db, DEFER)
    events = recognize(model, test.features)
    act = activity_score(test.features, model.quiet)
    margins = []
    for seg in _actions(test):
        trigger = onset_frame(act, seg.pad_start, seg.pad_end, model.threshold)
        p0 = _first_decision(paper, seg)
        assert p0.kind == "start" and p0.frame == trigger
        margins.append(p0.runner_up_distance / p0.distance)
        e = _first_decision(events, seg)
        assert e.kind == "start" and e.label == seg.label
        waited = e.frame - trigger
        assert 0 < waited <= DEFER.max_defer
        assert e.decided_at == e.frame + K_AHEAD
        assert e.runner_up_distance / e.distance >= DEFER.commit_ratio or waited == DEFER.max_defer
        # take_frame aligned with the decision frame: the template's onset + waited frames (+- shifts)
        t = next(t for t in model.templates
                 if t.take_id == e.take_id and t.segment_start <= e.take_frame < t.segment_end)
        assert t.label == seg.label
        assert -2 <= e.take_frame - (t.onset + waited) <= 4
    # the onset windows themselves cannot tell the two apart (why the paper's first guess is a coin flip)
    assert np.median(margins) < DEFER.commit_ratio
    assert sum(e.kind == "start" for e in events) == len(_actions(test))


def test_deferral_state_is_pending_then_playing(ambiguous):
    _, db, test = ambiguous
    model = build_model(db, DEFER)
    state = initial_state(model)
    modes, starts = [], []
    for x in test.features:
        state, ev = step(state, x)
        modes.append(state.mode)
        starts += [e for e in ev if e.kind == "start"]
    assert "pending" in modes and "playing" in modes
    first = starts[0]
    # pending from the trigger until the start: the decisions about frames trigger..start-1 emitted nothing
    n_pending = sum(m == "pending" for m in modes[:first.decided_at + 1])
    trigger = onset_frame(activity_score(test.features, model.quiet), *_span(test), model.threshold)
    assert n_pending == first.frame - trigger
    assert modes[first.decided_at] == "playing"


def _span(take):
    s = _actions(take)[0]
    return s.pad_start, s.pad_end


def test_deferral_quiet_template_still_rejects(ambiguous):
    """Only the shared first frames, then quiet: the paper starts an action, deferral rejects it later."""
    world, db, _ = ambiguous
    mu, sigma, pats = world
    rng = np.random.default_rng(47)
    x = mu + rng.normal(size=(90, mu.size)) * sigma
    x[40:48] += pats[AMBIG[0]][:8]
    paper = recognize(build_model(db, PAPER), x)
    trigger = [e for e in paper if e.kind in ("start", "rejected")][0]
    assert trigger.kind == "start"  # the paper takes the twitch for an action
    events = recognize(build_model(db, DEFER), x)
    assert not [e for e in events if e.kind == "start"]
    rej = [e for e in events if e.kind == "rejected"]
    assert rej and rej[0].frame > trigger.frame and rej[0].label == QUIET
    assert rej[0].decided_at == rej[0].frame + K_AHEAD


@pytest.mark.parametrize("params", [PAPER, DEFER], ids=["paper", "deferral"])
def test_streaming_equals_batch_with_new_params(ambiguous, params):
    _, db, test = ambiguous
    model = build_model(db, params)
    batch = recognize(model, test.features)
    state = initial_state(model)
    stream = []
    for n, x in enumerate(test.features):
        before = state
        state, ev = step(state, x)
        if before.mode == "pending":  # re-stepping a pending state: same answer
            again, ev2 = step(before, x)
            assert ev2 == ev and again.mode == state.mode and again.pending == state.pending
        stream.extend(ev)
    state, ev = finish(state)
    stream.extend(ev)
    assert stream == batch and len(batch) > 8


def test_new_params_validated():
    for bad in ({"onset_shifts": (1, 4)}, {"onset_shifts": (-2, -1)}, {"onset_shifts": (0, 1, 2)},
                {"onset_shifts": (0, 1.5)}, {"commit_ratio": 0.9}, {"max_defer": -1}, {"max_defer": 2.5}):
        with pytest.raises(ValidationError):
            RecognitionParams().with_(**bad)
    # deferral needs both knobs; either alone at its off value switches it off
    assert not RecognitionParams().with_(commit_ratio=1.5, max_defer=0).defers
    assert not RecognitionParams().with_(commit_ratio=1.0, max_defer=8).defers
    assert RecognitionParams().with_(commit_ratio=1.5, max_defer=8, onset_shifts=(0, 0)).aligned_search
    assert RecognitionParams().with_(onset_shifts=(-2, 4)).to_dict()["onset_shifts"] == [-2, 4]


def test_aligned_search_does_not_depend_on_research_positions(ambiguous):
    """The aligned onset search uses every segment window whatever the re-search uses."""
    _, db, test = ambiguous
    a = recognize(build_model(db, DEFER), test.features)
    b = recognize(build_model(db, DEFER.with_(research_positions="onset")), test.features)

    def until_research(ev):
        out = []
        for e in ev:
            if e.kind in ("research", "switch"):
                break
            out.append(e)
        return out

    head = until_research(a)
    assert len([e for e in head if e.kind == "start"]) >= 2
    assert until_research(b)[:len(head)] == head


def test_offset_matchers_agree_with_every_segment_window(ambiguous):
    """The per-offset matchers (model built with the settings) = the all-positions fallback (runtime settings)."""
    _, db, test = ambiguous
    fast = build_model(db, DEFER)
    assert fast.offset_range == (-2, 4 + 12) and len(fast.offset_matchers) == 19
    slow = build_model(db, PAPER)
    assert slow.offset_matchers == ()
    a = recognize(fast, test.features)
    b = recognize(slow, test.features, DEFER)  # runtime deferral on a model built without it
    key = [(e.frame, e.kind, e.label, e.take_id, e.take_frame, e.runner_up) for e in a]
    assert key == [(e.frame, e.kind, e.label, e.take_id, e.take_frame, e.runner_up) for e in b]
    np.testing.assert_allclose([e.distance for e in a], [e.distance for e in b], rtol=1e-9)
    assert sum(e.kind == "start" for e in a) == len(_actions(test))


# ---------------------------------------------------------------------------------------
# label scores over several neighbours (beyond the paper)
# ---------------------------------------------------------------------------------------
def test_label_scores_use_as_many_neighbours_for_every_label():
    labels = ["a/-/-", "a/-/-", "a/-/-", "b/-/-", "b/-/-", "b/-/-"]
    d = np.array([2.0, 2.5, 3.0, 1.0, 9.0, 10.0])
    assert label_scores(labels, d, 1) == {"a/-/-": 2.0, "b/-/-": 1.0}
    s3 = label_scores(labels, d, 3)
    assert s3["a/-/-"] == pytest.approx(2.5) and s3["b/-/-"] == pytest.approx(20.0 / 3.0)
    # the nearest single template is b's; the label whose three nearest are nearest is a
    assert min(s3, key=s3.get) == "a/-/-"
    # a label with fewer finite distances caps k for all (a mean over fewer would favour it)
    d2 = np.array([2.0, 2.5, 3.0, 1.0, np.inf, np.inf])
    assert label_scores(labels, d2, 3) == {"a/-/-": 2.0, "b/-/-": 1.0}
    assert label_scores(labels, np.full(6, np.inf), 3) == {}


def _doubled(database):
    return [LabelledFeatures(f"{t.take_id}-{c}", t.features, t.segments) for t in database for c in "ab"]


def test_label_neighbours_over_duplicated_templates_is_the_nearest_template(world, database):
    # every template twice: a label's two nearest are the same window, so k = 2 must decide exactly as k = 1
    model2 = build_model(_doubled(database))
    rng = np.random.default_rng(5)
    take = _compose(rng, world, [str(v) for v in LABELS], "user")
    ev1 = recognize(model2, take.features)
    ev2 = recognize(model2, take.features, RecognitionParams().with_(label_neighbours=2))
    assert [(e.frame, e.kind, e.label, e.take_frame) for e in ev1] == [(e.frame, e.kind, e.label, e.take_frame)
                                                                      for e in ev2]
    assert sum(e.kind == "start" for e in ev1) >= len(LABELS) - 1


def test_label_neighbours_voting_recovers_the_actions(model, world):
    rng = np.random.default_rng(5)
    take = _compose(rng, world, [str(v) for v in LABELS], "user")
    ev2 = recognize(model, take.features, RecognitionParams().with_(label_neighbours=2))
    for seg in _actions(take):
        e = _first_decision(ev2, seg)
        assert e is not None and e.label == seg.label
    starts = [e for e in ev2 if e.kind == "start"]
    assert starts and all(e.runner_up != e.label for e in starts)
    with pytest.raises(ValidationError, match="label_neighbours"):
        RecognitionParams().with_(label_neighbours=0)


# ---------------------------------------------------------------------------------------
# tempo variants (beyond the paper): templates of the database performed faster or slower
# ---------------------------------------------------------------------------------------
def test_tempo_variant_resamples_features_velocities_and_segments():
    i = np.arange(11.0)
    t = LabelledFeatures("a", np.column_stack([i, -i, i ** 2]), (Segment("kick/left/high", 10, 40, 2, 8),))
    fast = tempo_variant(t, 2.0)  # frame n is the take at 2n: 0, 2, .., 10
    assert fast.take_id == "a@x2" and fast.n_frames == 6
    n = np.arange(6.0)
    np.testing.assert_allclose(fast.features[:, 2], (2 * n) ** 2)        # sampled, not scaled
    np.testing.assert_allclose(fast.features[:, :2], 2.0 * np.column_stack([2 * n, -2 * n]))  # velocity x rate
    s = fast.segments[0]
    assert (s.label, s.start, s.end, s.pad_start, s.pad_end) == ("kick/left/high", 5, 20, 1, 4)
    slow = tempo_variant(t, 0.5)  # frame n at n / 2: linear interpolation between frames
    assert slow.n_frames == 21
    assert slow.features[1, 2] == pytest.approx(0.5) and slow.features[3, 2] == pytest.approx(2.5)
    np.testing.assert_allclose(slow.features[:, 0], 0.5 * np.arange(21) / 2)
    assert (slow.segments[0].pad_start, slow.segments[0].pad_end) == (4, 16)
    with pytest.raises(ValidationError, match="rate"):
        tempo_variant(t, 0.0)
    # bounds at the take's end: a start past the last variant frame is capped, an end past it kept (clipped on use)
    u = LabelledFeatures("b", np.zeros((10, 3)), (Segment("hop/-/-", 0, 50, 9, 10),))
    assert (tempo_variant(u, 2.0).segments[0].pad_start, tempo_variant(u, 2.0).n_frames) == (4, 5)
    v = tempo_variant(u, 0.8)  # frames at 0, 0.8, .., 8.8: 12; the segment [9, 10) -> [11, 13)
    assert v.n_frames == 12 and (v.segments[0].pad_start, v.segments[0].pad_end) == (11, 13)
    assert v.pad_range(v.segments[0]) == (11, 12)


def test_tempo_variants_add_templates_but_keep_the_metric_and_quiet_model(database):
    m0 = build_model(database, RecognitionParams().with_(tempo_variants=()))
    m1 = build_model(database, RecognitionParams().with_(tempo_variants=(0.8, 1.25)))
    np.testing.assert_array_equal(m0.variance, m1.variance)
    np.testing.assert_array_equal(m0.quiet.mean, m1.quiet.mean)
    np.testing.assert_array_equal(m0.quiet.variance, m1.quiet.variance)
    assert m0.threshold == m1.threshold
    assert len(m1.templates) == 3 * len(m0.templates) and len(m1.takes) == 3 * len(database)
    assert m1.source_of("db1@x1.25") == ("db1", 1.25) and m1.source_of("db0") == ("db0", 1.0)
    assert m1.n_recorded == len(database) and m0.n_recorded == len(database)
    # every variant template belongs to its recorded action's group
    n0 = len(m0.templates)
    assert list(m1.group_labels) == [t.label for t in m0.templates]
    for n, t in enumerate(m1.templates):
        g = int(m1.template_groups[n])
        rec = m1.templates[g]  # the recorded templates come first, one group each, in order
        assert g < n0 and (t.label, t.segment_index) == (rec.label, rec.segment_index)
        assert m1.take_sources[t.take_index][0] == rec.take_index
    with pytest.raises(ValidationError, match="unique"):
        build_model([database[0], LabelledFeatures("db0@x0.8", database[1].features, database[1].segments)],
                    RecognitionParams().with_(tempo_variants=(0.8,)))
    for bad in ((1.0,), (0.8, 0.8), (-1.2,)):
        with pytest.raises(ValidationError, match="tempo_variants"):
            RecognitionParams().with_(tempo_variants=bad)
    with pytest.raises(ValidationError, match="tempo_variants"):
        initial_state(m1, RecognitionParams().with_(tempo_variants=()))  # a template-defining setting


def test_a_faster_user_is_matched_to_the_variant_and_told_in_the_recorded_clock(database):
    m1 = build_model(database, RecognitionParams().with_(tempo_variants=(0.8, 1.25)))
    user = tempo_variant(database[0], 1.25)  # the first database take performed 1.25x as fast
    events = recognize(m1, user.features)
    assert not [e for e in events if e.take_id is not None and "@" in e.take_id]
    onsets = {(t.take_id, t.segment_index): t for t in m1.templates}
    exact = 0
    for k, seg in enumerate(user.segments):
        if seg.is_quiet:
            continue
        e = _first_decision(events, seg)
        assert e is not None and e.kind == "start" and e.label == seg.label
        assert e.take_id in ("db0", "db1") and e.warp_rate == 1.25  # a 1.25x variant, told in the recorded clock
        tmpl = onsets[("db0@x1.25", k)]
        if e.frame == tmpl.onset:  # triggered at the variant's own onset: its window, distance 0
            exact += 1
            assert e.take_id == "db0" and e.distance == pytest.approx(0.0, abs=1e-9)
            assert e.take_frame == pytest.approx(tmpl.onset * 1.25)
            src = database[0].segments[k]
            assert src.pad_start - 0.5 * 1.25 <= e.take_frame < src.pad_end  # bounds rounded in the variant clock
    assert exact >= 6
    # every event about an action is in the recorded clock: its take's frames, the user's tempo
    for e in events:
        if e.take_id is None:
            continue
        seg = next(sg for sg in database[int(e.take_id[2:])].segments if sg.label == e.label)
        assert seg.pad_start - 1.25 <= e.take_frame <= seg.pad_end, e
        assert 0.8 * 1.25 * 0.5 <= e.warp_rate <= 1.25 * 2.0


# ---------------------------------------------------------------------------------------
# the paper's preset against an independent re-implementation of eqs. 1-2 (hand-built case)
# ---------------------------------------------------------------------------------------
_QUIET_CYCLE = ([0.0, 0.0], [0.1, -0.1], [-0.1, 0.1])
_KICK = [[1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [2.0, 0.0], [1.0, 0.0], [0.5, 0.0]]
_STEP = [[0.0, 1.0], [0.0, 2.0], [0.0, 3.0], [0.0, 2.0], [0.0, 1.0], [0.0, 0.5]]


def _quiet_frames(n):
    return [list(_QUIET_CYCLE[i % 3]) for i in range(n)]


def _hand_take():
    parts = [(QUIET, _quiet_frames(21)), ("kick/left/high", _KICK), (QUIET, _quiet_frames(21)),
             ("step/right/forward", _STEP), (QUIET, _quiet_frames(21))]
    rows, segs, n = [], [], 0
    for lab, fr in parts:
        segs.append(Segment(lab, 5 * n, 5 * (n + len(fr)), n, n + len(fr)))
        rows += fr
        n += len(fr)
    return LabelledFeatures("hand", np.array(rows), tuple(segs)), rows, segs


def _d1(a, b, var):
    """eq. 1, written out: sum over used dimensions of the squared difference over the variance."""
    return sum((a[k] - b[k]) ** 2 / var[k] for k in range(len(a)) if var[k] > 0)


def _moments(rows):
    n = len(rows)
    mean = [sum(r[k] for r in rows) / n for k in range(len(rows[0]))]
    return mean, [sum((r[k] - mean[k]) ** 2 for r in rows) / n for k in range(len(rows[0]))]


def test_paper_preset_matches_eqs_1_and_2_written_out():
    take, rows, segs = _hand_take()
    l, k = 1, 2
    params = PAPER.with_(look_back=l, look_ahead=k)
    model = build_model([take], params)
    # eq. 1's covariance, quiet standing, the threshold (chi-square 0.999 of 2 dof), by hand
    _, var = _moments(rows)
    qrows = [r for s in segs if s.label == QUIET for r in rows[s.pad_start:s.pad_end]]
    mu, qvar = _moments(qrows)
    qvar = [max(q, 1e-4 * v) for q, v in zip(qvar, var)]
    thr = chi2.ppf(0.999, 2)
    assert model.threshold == pytest.approx(thr)
    # the hat for l = 1, k = 2: 1 - |j| / 3 for j = -1..2, normalized: (2/3, 1, 2/3, 1/3) / (8/3)
    w = [0.25, 0.375, 0.25, 0.125]
    np.testing.assert_allclose(model.weights, w)

    def window(x, i):
        return [x[min(max(i + j, 0), len(x) - 1)] for j in range(-l, k + 1)]

    def D(a, b):  # eq. 2
        return sum(wj * _d1(p, q, var) for wj, p, q in zip(w, a, b))

    onsets = {}
    for s in segs:
        if s.label != QUIET:
            onsets[s.label] = next(i for i in range(s.pad_start, s.pad_end) if _d1(rows[i], mu, qvar) > thr)
    templates = {lab: window(rows, on) for lab, on in onsets.items()}
    templates[QUIET] = [mu] * (l + k + 1)
    # the user: quiet, a one-frame disturbance, quiet, a step at 0.9 of the database's, quiet
    user = _quiet_frames(15) + [[0.6, 0.6]] + _quiet_frames(15) + [[0.9 * v for v in r] for r in _STEP] \
        + _quiet_frames(15)
    active = [i for i, x in enumerate(user) if _d1(x, mu, qvar) > thr]
    assert active[:2] == [15, 31]
    events = [e for e in recognize(model, np.array(user)) if e.kind in ("start", "rejected")]
    for e, i in zip(events[:2], active[:2]):
        d = {lab: D(window(user, i), t) for lab, t in templates.items()}
        best = min(d, key=d.get)
        assert (e.frame, e.label, e.decided_at) == (i, best, i + k)
        assert e.distance == pytest.approx(d[best], rel=1e-12)
        assert e.runner_up_distance == pytest.approx(min(v for lab, v in d.items() if lab != best), rel=1e-12)
    assert [e.kind for e in events[:2]] == ["rejected", "start"]
    assert events[1].label == "step/right/forward" and events[1].take_frame == onsets["step/right/forward"]


# ---------------------------------------------------------------------------------------
# the label-stage interface
# ---------------------------------------------------------------------------------------
class _Always(LabelStage):
    """A stub stage: always the same label, with a given confidence; keeps the queries it saw."""

    def __init__(self, label, confidence=float("inf")):
        self.label, self.confidence, self.queries = label, confidence, []

    def choose(self, query):
        self.queries.append(query)
        return LabelDecision(label=self.label, confidence=self.confidence, score=1.0)


def test_a_label_stage_chooses_and_the_nearest_template_of_its_label_plays(database, world):
    rng = np.random.default_rng(5)
    test = _compose(rng, world, ["kick/left/high"], "stage", gap=(12, 13))
    lab = "punch/right/high"
    model = dataclasses.replace(build_model(database, PAPER), label_stage=_Always(lab))
    first = next(e for e in recognize(model, test.features) if e.kind == "start")
    assert first.label == lab and first.distance == 1.0
    q = model.label_stage.queries[0]
    # the template played: the nearest of the chosen label by the query's distances
    n = min((n for n, t in enumerate(model.templates) if t.label == lab), key=lambda n: q.distances[n])
    assert (first.take_id, first.take_frame) == (model.templates[n].take_id, float(model.templates[n].onset))
    assert q.distances.shape == (len(model.templates) + 1,) and q.window.shape == (L_BACK + K_AHEAD + 1, 10)
    # quiet from the stage rejects
    quiet = dataclasses.replace(model, label_stage=_Always(QUIET))
    kinds = {e.kind for e in recognize(quiet, test.features)}
    assert "rejected" in kinds and "start" not in kinds


def test_a_label_stage_sees_the_window_grown_since_the_trigger(database, world):
    rng = np.random.default_rng(6)
    test = _compose(rng, world, ["step/left/backward"], "grow", gap=(20, 21))
    params = RecognitionParams()  # deferral up to 12 frames
    stage = _Always("step/left/backward", confidence=1.0)  # never clear: waits the whole deferral
    model = dataclasses.replace(build_model(database, params), label_stage=stage)
    start = next(e for e in recognize(model, test.features) if e.kind == "start")
    qs = stage.queries
    assert [q.frame - q.trigger for q in qs[:params.max_defer + 1]] == list(range(params.max_defer + 1))
    assert start.frame == qs[0].trigger + params.max_defer
    for q in qs[:params.max_defer + 1]:
        n = q.frame - q.trigger + L_BACK + K_AHEAD + 1
        np.testing.assert_array_equal(q.growing, test.features[q.trigger - L_BACK:q.frame + K_AHEAD + 1])
        assert q.growing.shape == (n, 10)
