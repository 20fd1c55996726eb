"""The learned label stage: growing-window samples, classifiers, the streaming stage, the harness (known answers)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("sklearn")

from footsee.labels import QUIET
from footsee.learned import lopo
from footsee.learned.classifiers import fit_classifier, summarize
from footsee.learned.compiled import compile_estimator
from footsee.learned.corpus import Corpus, load_corpus, save_corpus
from footsee.learned.samples import WindowSpec, growing_window, onset_samples, training_samples
from footsee.learned.stage import LearnedParams, build_labeller, initial_state, recognize, step
from footsee.normalization import NormalizationParams
from footsee.recognition import DECISION_KINDS, RecognitionParams, activity_score, build_model, onset_frame
from footsee.recognition import recognize as hat_recognize
from footsee.synth.streams import synthetic_feature_stream

LABELS = ("kick/left/high", "step/right/forward", "punch/left/middle", "weight-transfer/-/left")
D = 6


def _bump(n: int, centre: float, width: float, d: int = D, sign=None) -> np.ndarray:
    t = np.arange(n, dtype=float)
    s = np.ones(d) if sign is None else np.asarray(sign, float)
    return np.exp(-0.5 * ((t - centre) / width) ** 2)[:, None] * s[None, :]


@pytest.fixture(scope="module")
def world():
    rng = np.random.default_rng(3)
    pats = {lab: sum(_bump(22, rng.uniform(3, 18), rng.uniform(1.5, 3), D, rng.normal(size=D)) for _ in range(2))
            for lab in LABELS}
    return np.zeros(D), np.full(D, 0.05), pats


def _stream(world, seed, n_rep=3, take_id="s"):
    mu, sigma, pats = world
    rng = np.random.default_rng(seed)
    order = [str(v) for _ in range(n_rep) for v in rng.permutation(LABELS)]
    return synthetic_feature_stream(rng, mu, sigma, pats, order, take_id, amplitude=(0.9, 1.1), gap=(25, 40))


@pytest.fixture(scope="module")
def database(world):
    return [_stream(world, 100 + n, take_id=f"db{n}") for n in range(2)]


@pytest.fixture(scope="module")
def model(database):
    return build_model(database, RecognitionParams().with_(tempo_variants=()))


@pytest.fixture(scope="module")
def labeller(model):
    return build_labeller(model, LearnedParams("extra", "both", n_trees=30, tempo_augment=()))


# ---------------------------------------------------------------------------------------------------
# growing windows and their samples
# ---------------------------------------------------------------------------------------------------
def test_growing_window_pads_with_the_newest_frame():
    x = np.arange(20.0)[:, None]
    spec = WindowSpec(2, 3, 4)
    w = growing_window(x, 10, 1, spec)[:, 0]
    assert w.shape == (spec.max_length,) == (10,)
    assert w.tolist() == [8, 9, 10, 11, 12, 13, 14, 14, 14, 14]  # 10-2 .. 10+1+3, then repeated
    assert growing_window(x, 1, 0, spec)[:, 0].tolist()[:3] == [0, 0, 1]  # edge frame before the take


def test_training_samples_carry_the_labels_of_their_segments(model, database):
    spec = WindowSpec(6, 10, 12)
    shifts = (-2, 0, 3)
    s = training_samples(database, model.quiet, spec, shifts)
    assert len(s) > 0 and set(np.unique(s.labels)) <= set(LABELS) | {QUIET}
    for take in database:
        mine = s.groups == take.take_id
        act = activity_score(take.features, model.quiet)
        for seg in take.segments:
            if seg.is_quiet:
                continue
            on = onset_frame(act, seg.pad_start, seg.pad_end, model.quiet.threshold)
            want = sorted((on + d, m) for d in shifts for m in range(spec.max_defer + 1) if on + d + m < seg.pad_end)
            inside = mine & (s.labels == seg.label) & (s.triggers >= on - 2) & (s.triggers <= on + 3)
            # every action: each shift at every decision length whose decision frame is inside its segment
            assert sorted(zip(s.triggers[inside].tolist(), s.m[inside].tolist())) == want
            assert len(want) >= len(shifts) * 10
    # the window a sample holds is the take's frames from trigger - l on
    n = int(np.flatnonzero(s.labels != QUIET)[5])
    take = next(t for t in database if t.take_id == s.groups[n])
    t0 = s.triggers[n] - spec.look_back
    np.testing.assert_array_equal(s.X[n, :spec.length(s.m[n])], take.features[t0:t0 + spec.length(s.m[n])])
    # rejections lie in quiet standing, at least l frames before the next action
    for n in np.flatnonzero(s.labels == QUIET):
        take = next(t for t in database if t.take_id == s.groups[n])
        seg = next(g for g in take.segments if g.pad_start <= s.triggers[n] < g.pad_end)
        assert seg.is_quiet


def test_rejection_samples_from_triggers_in_quiet_standing(model, database):
    take = database[0]
    x = np.array(take.features)
    q = next(g for g in take.segments if g.is_quiet and g.pad_end - g.pad_start > 20 and g.pad_start > 0)
    x[q.pad_start + 5] += 50 * np.sqrt(model.quiet.variance)  # a disturbance: one very active frame
    t = replace(take, features=x)
    spec = WindowSpec(6, 10, 4)
    s = training_samples([t], model.quiet, spec, (0,))
    rej = s.triggers[s.labels == QUIET]
    assert q.pad_start + 5 in rej.tolist()
    assert (rej == q.pad_start + 5).sum() == spec.max_defer + 1


# ---------------------------------------------------------------------------------------------------
# classifiers
# ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["extra", "forest"])
def test_classifier_separates_classes_differing_only_in_timing(name):
    """The same two bumps in both classes; the second comes 14 frames after the first in one, 18 in the other."""
    rng = np.random.default_rng(0)
    pats = {"kick/left/high": _bump(28, 4, 1.5) + 0.6 * _bump(28, 18, 1.5),
            "kick/left/low": _bump(28, 4, 1.5) + 0.6 * _bump(28, 22, 1.5)}
    mu, sigma = np.zeros(D), np.full(D, 0.05)

    def stream(seed, tid):
        r = np.random.default_rng(seed)
        order = [str(v) for v in r.permutation(list(pats) * 6)]
        return synthetic_feature_stream(r, mu, sigma, pats, order, tid, amplitude=(0.8, 1.2), gap=(20, 30))

    train, test = [stream(1, "a"), stream(2, "b")], [stream(3, "c")]
    model = build_model(train, RecognitionParams().with_(tempo_variants=()))
    spec = WindowSpec(6, 10, 12)
    clf = fit_classifier(training_samples(train, model.quiet, spec, (-1, 0, 1)), name, "both", seed=int(rng.integers(9)))
    ts = onset_samples(test, model.quiet, spec, 8)
    assert np.mean(np.array(clf.predict(ts.X, ts.m)) == ts.labels) >= 0.95


def test_compiled_predictors_match_scikit_learn(model, database):
    spec = WindowSpec(6, 10, 6)
    s = training_samples(database, model.quiet, spec, (0, 2))
    X = summarize(s.X, s.m, spec, "both")
    for name in ("extra", "forest", "logistic"):
        clf = fit_classifier(s, name, "both", n_trees=20) if name != "logistic" else fit_classifier(s, name, "both")
        fast = compile_estimator(clf.estimator)
        assert fast is not clf.estimator
        np.testing.assert_allclose(fast.predict_proba(X[:40]), clf.estimator.predict_proba(X[:40]), atol=1e-12)


# ---------------------------------------------------------------------------------------------------
# the streaming stage
# ---------------------------------------------------------------------------------------------------
def test_agreeing_classifier_leaves_the_recognizer_unchanged(model, labeller, world):
    """Where the classifier agrees with every decision of the paper's matcher, the events are the matcher's."""
    take = _stream(world, 7)
    hat = hat_recognize(model, take.features)
    learned = recognize(labeller, take.features)
    assert [e.label for e in hat if e.kind in DECISION_KINDS] == [e.label for e in learned if e.kind in DECISION_KINDS]
    assert hat == learned


def test_wrong_template_label_is_corrected_and_plays_that_label(model, labeller, world):
    take = _stream(world, 8)
    lab = replace(labeller, params=replace(labeller.params))
    ev = recognize(lab, take.features)
    starts = [e for e in ev if e.kind == "start"]
    acts = [s for s in take.segments if not s.is_quiet]
    assert len(starts) == len(acts)
    for e in starts:
        t = next(t for t in model.templates if t.take_id == e.take_id and t.segment_start <= e.take_frame < t.segment_end)
        assert t.label == e.label  # the take and frame to play belong to an action of the chosen label


def test_early_commit_rule_on_a_synthetic_stream(model, labeller, world):
    take = _stream(world, 9)
    p = model.params
    wait = replace(labeller.params, defer_until_confident=True, commit_probability=2.0)
    late = recognize(replace(labeller, params=wait), take.features)
    early_p = replace(wait, commit_probability=0.6)
    early = recognize(replace(labeller, params=early_p), take.features)
    s_late = [e for e in late if e.kind == "start"]
    s_early = [e for e in early if e.kind == "start"]
    assert len(s_late) == len(s_early) == len([s for s in take.segments if not s.is_quiet])
    # never early: every start waits the whole max_defer (the recognizer's margin rule is off)
    state = initial_state(replace(labeller, params=wait))
    triggers = []
    for x in take.features:
        state, evs = step(state, x)
        triggers += [state.inner.play.start for e in evs if e.kind == "start"]
    assert [e.frame - t for e, t in zip(s_late, triggers)] == [p.max_defer] * len(s_late)
    # early: the first frame whose top class probability reaches 0.6 (recomputed from the windows)
    for e, t in zip(s_early, triggers):
        probs = [labeller.proba(growing_window(take.features, t, m, labeller.spec), m).max()
                 for m in range(p.max_defer + 1)]
        first = next((m for m, v in enumerate(probs) if v >= 0.6), p.max_defer)
        assert e.frame - t == first
    assert np.mean([e.frame for e in s_early]) < np.mean([e.frame for e in s_late])
    assert [e.label for e in s_early] == [e.label for e in s_late]


def test_batch_equals_streaming(labeller, world):
    take = _stream(world, 10, n_rep=1)
    state = initial_state(labeller)
    out = []
    for x in take.features:
        state, ev = step(state, x)
        out.extend(ev)
    from footsee.learned.stage import finish

    state, ev = finish(state)
    out.extend(ev)
    assert out == recognize(labeller, take.features)


# ---------------------------------------------------------------------------------------------------
# corpus and harness
# ---------------------------------------------------------------------------------------------------
def test_corpus_round_trip(tmp_path, database):
    c = Corpus(tuple(database), ("p1", "p2"), ("g1", "g2"), (("kick/left/high", "footwork"),))
    back = load_corpus(save_corpus(c, tmp_path / "c.npz"))
    assert back.performers == c.performers and back.groups == c.groups and back.kinds == c.kinds
    for a, b in zip(back.takes, c.takes):
        np.testing.assert_array_equal(a.features, b.features)
        assert [(s.label, s.pad_start, s.pad_end) for s in a.segments] == [(s.label, s.pad_start, s.pad_end)
                                                                          for s in b.segments]


def test_corpus_file_errors_name_the_file(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    from footsee.errors import FormatError

    with pytest.raises(FormatError, match="bad.npz"):
        load_corpus(bad)


def test_leave_one_performer_out_never_fits_on_the_held_out_performer(monkeypatch, world):
    takes = tuple(_stream(world, 200 + n, n_rep=1, take_id=f"t{n}") for n in range(6))
    perf = ("a", "a", "b", "b", "c", "c")
    corpus = Corpus(takes, perf, tuple(t.take_id for t in takes))
    seen = []
    real_fit = lopo.fit

    def spy(train, *a, **k):
        seen.append(set(train.performers))
        return real_fit(train, *a, **k)

    monkeypatch.setattr(lopo, "fit", spy)
    cands = {"few": LearnedParams("extra", "stats", n_trees=5, tempo_augment=()),
             "more": LearnedParams("extra", "stats", n_trees=10, tempo_augment=())}
    rp = RecognitionParams().with_(tempo_variants=())
    folds = lopo.leave_one_performer_out(corpus, cands, rp, NormalizationParams(mode="none"))
    assert [f.held_out for f in folds] == ["a", "b", "c"]
    # per fold: 2 inner folds x 2 candidates, then the chosen one on both training performers
    assert len(seen) == 3 * (2 * 2 + 1)
    for f, calls in zip(folds, np.array_split(np.arange(len(seen)), 3)):
        assert all(f.held_out not in seen[c] for c in calls)
        assert f.chosen in cands
    s = lopo.spread(folds)
    assert s["min"] <= s["pooled"] <= s["max"] and set(s["per_performer"]) == {"a", "b", "c"}


def test_enrolment_of_a_user_identical_to_the_database_performer_changes_nothing_material(model, labeller, world):
    """An enrolment take by the database's own performer adds nothing new: the decisions stay (within one)."""
    enrol = _stream(world, 300, n_rep=1, take_id="enrol")
    enrolled = build_labeller(model, labeller.params, [enrol], 1.0, weighted={"enrol"}, weight=5.0)
    assert enrolled.n_samples > labeller.n_samples
    take = _stream(world, 11)
    before = [e for e in recognize(labeller, take.features) if e.kind in DECISION_KINDS]
    after = [e for e in recognize(enrolled, take.features) if e.kind in DECISION_KINDS]
    acts = [s for s in take.segments if not s.is_quiet]
    right = [sum(any(e.label == s.label and s.pad_start - 6 <= e.frame < s.pad_end for e in ev) for s in acts)
             for ev in (before, after)]
    assert right[0] >= len(acts) - 1 and abs(right[0] - right[1]) <= 1
    assert abs(len(before) - len(after)) <= 1


@pytest.fixture(scope="module")
def small_files(tmp_path_factory):
    from footsee.synth.sessions import small_example

    db, session = small_example(seed=1, n_session_actions=4)
    d = tmp_path_factory.mktemp("small")
    return db, session, db.save(d / "db.fsdb"), session.save(d / "s.fsdb")


def test_cli_evaluate_with_the_learned_stage_and_an_enrolment(tmp_path, capsys, monkeypatch, small_files):
    import json

    monkeypatch.setenv("FOOTSEE_DATA", str(tmp_path / "data"))  # the labeller cache
    from footsee.cli import main

    _, _, db_path, s_path = small_files
    out = tmp_path / "e.json"
    args = ["evaluate", "--db", str(db_path), "--sessions", str(s_path), "--matcher", "learned", "--virtual", "0",
            "--json", str(out)]
    assert main(args) == 0
    assert list((tmp_path / "data" / "cache" / "labellers").glob("labeller-*.pkl"))
    d = json.loads(out.read_text())
    assert set(d) >= {"overall", "by_kind", "by_class", "confusion", "false_alarms", "params"}
    assert d["overall"]["n"] == 4 and d["params"]["matcher"] == "learned"
    assert d["params"]["label_stage"]["classifier"] == "extra"
    assert main(args + ["--enrol", str(s_path)]) == 0  # the session itself as a (labelled) enrolment
    assert json.loads(out.read_text())["overall"]["n"] == 4
    capsys.readouterr()
    assert main(args[:-2] + ["--enrol", str(tmp_path / "missing.fsdb")]) == 2
    err = capsys.readouterr().err
    assert "missing.fsdb" in err and "Traceback" not in err


def test_cli_matcher_hat_is_the_paper_recognizer_unchanged(tmp_path, capsys, small_files):
    """``--matcher hat`` (and no --matcher) gives exactly the library's paper-matcher evaluation."""
    import json

    from footsee.cli import main
    from footsee.pipeline import evaluate_sessions, model_from_database

    db, session, db_path, s_path = small_files
    want = json.loads(json.dumps(evaluate_sessions(model_from_database(db), [session]).to_dict()))
    for extra in ([], ["--matcher", "hat"]):
        out = tmp_path / "e.json"
        assert main(["evaluate", "--db", str(db_path), "--sessions", str(s_path), "--json", str(out)] + extra) == 0
        assert json.loads(out.read_text()) == want
    capsys.readouterr()


@pytest.mark.parametrize("extra, says", [
    (["--matcher", "hat", "--enrol", "{s}"], "belong to --matcher learned"),
    (["--matcher", "frame", "--virtual", "2"], "belong to --matcher learned"),
    (["--matcher", "learned", "--virtual", "65"], "--virtual"),
    (["--matcher", "learned", "--virtual", "nan"], "--virtual"),
    (["--matcher", "nearest"], "--matcher"),
    (["--matcher", "learned", "--enrol", "{json}"], "is also"),
])
def test_cli_learned_options_refused_in_one_line(tmp_path, capsys, small_files, extra, says):
    """The learned stage's options: out of range, with another matcher or overwriting an enrolment: one line, exit 2."""
    from footsee.cli import main

    _, _, db_path, s_path = small_files
    out = tmp_path / "e.json"
    out.write_bytes(s_path.read_bytes())
    extra = [a.format(s=s_path, json=out) for a in extra]
    code = main(["evaluate", "--db", str(db_path), "--sessions", str(s_path), "--json", str(out)] + extra)
    err = capsys.readouterr().err
    assert code == 2 and says in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1 and err.startswith("footsee evaluate: ")
