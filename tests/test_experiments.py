"""Smoke and known-answer tests of the reporting helpers, the figure functions and the experiment scripts."""

from __future__ import annotations

import sys

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from footsee.database import covering_segments
from footsee.evaluation import evaluate
from footsee.labels import QUIET, Segment
from footsee.paths import PROJECT_ROOT
from footsee.pipeline import evaluate_sessions, model_from_database, take_features
from footsee.pressure import PAPER_PAD
from footsee.recognition import Event, RecognitionParams

if str(PROJECT_ROOT) not in sys.path:
    sys.path.insert(0, str(PROJECT_ROOT))

from experiments import fig_common, make_figures  # noqa: E402
from footsee.reporting import recognition as fig_recognition  # noqa: E402
from footsee.reporting import sweeps  # noqa: E402
from footsee.reporting import takes as fig_pressure  # noqa: E402
from footsee.viz import fig3 as viz_fig3  # noqa: E402
from footsee.viz import fig4 as fig_angles  # noqa: E402
from footsee.viz import fig6 as viz_fig6  # noqa: E402
from footsee.viz.timeline import timeline_figure  # noqa: E402

TINY = ("step/left/forward", "weight-transfer/-/left")


@pytest.fixture(scope="module")
def tiny():
    return fig_recognition.tiny_example(TINY, seed=1)


@pytest.fixture(scope="module")
def kick():
    return fig_pressure.procedural_take("kick/left/middle", seed=3)


@pytest.fixture(scope="module")
def tiny_run(tiny):
    db, session = tiny
    return fig_recognition.run_recognition(db, [session])


# --------------------------------------------------------------------------- pads and re-simulation
def test_pad_spec_keeps_the_area():
    s = sweeps.pad_spec(0.00635, 24.0)
    assert (s.rows, s.cols, s.rate) == (128, 160, 24.0)
    assert s.width == pytest.approx(PAPER_PAD.width) and s.depth == pytest.approx(PAPER_PAD.depth)
    assert sweeps.pad_spec(PAPER_PAD.pitch, PAPER_PAD.rate).shape == PAPER_PAD.shape


@pytest.mark.parametrize("pad_rate, motion_rate, expect", [(12, 60, 60), (24, 60, 72), (24, 120, 120), (7, 60, 63)])
def test_motion_rate_for(pad_rate, motion_rate, expect):
    assert sweeps.motion_rate_for(pad_rate, motion_rate) == expect


def test_resimulate_on_the_same_pad_reproduces_the_take(tiny):
    take = tiny[1].takes[0]
    again = sweeps.resimulate_take(take, take.pressure.spec)
    assert np.array_equal(again.pressure.frames, take.pressure.frames)
    assert again.segments == take.segments


def test_resimulate_at_24_hz_resamples_motion_and_segments(tiny):
    take = tiny[1].takes[0]
    fast = sweeps.resimulate_take(take, sweeps.pad_spec(0.0127, 24.0))
    assert fast.motion.rate == 72.0 and fast.ratio == 3
    assert len(fast.pressure) == fast.motion.n_frames // 3
    assert covering_segments(fast.segments, fast.motion.n_frames)
    assert [s.label for s in fast.segments] == [s.label for s in take.segments]
    for a, b in zip(take.segments, fast.segments):  # boundaries at the same times (to one 72 Hz frame)
        assert abs(b.start / 72.0 - a.start / 60.0) <= 1 / 72.0
    slow = sweeps.resimulate_take(take, sweeps.pad_spec(0.0127, 24.0), motion_rate=120.0)
    assert slow.ratio == 5


def test_chunked_features_equal_the_batch(tiny):
    take = tiny[1].takes[0]
    ref = take_features(take)
    for chunk in (7, 4096):
        got = sweeps.take_features_chunked(take, chunk=chunk)
        for name in ("vector", "labels", "cop", "ankle", "hu_raw", "areas"):
            assert np.array_equal(getattr(got, name), getattr(ref, name), equal_nan=True), (chunk, name)


def test_scale_frames():
    p = RecognitionParams()
    assert sweeps.scale_frames(p, 1.0) == p
    q = sweeps.scale_frames(p, 2.0)
    assert (q.look_back, q.look_ahead, q.end_hold) == (12, 20, 20)
    assert fig_recognition.latency_seconds(q, 24.0) == pytest.approx(22 / 24)


# --------------------------------------------------------------------------- recognition
def test_latency_is_k_plus_two_pad_frames():
    assert fig_recognition.latency_seconds(RecognitionParams()) == pytest.approx(1.0)
    assert fig_recognition.latency_seconds(RecognitionParams().with_(look_ahead=4)) == pytest.approx(0.5)


def _ev(frame, label):
    return Event(frame=frame, kind="start", label=label, take_id="db", take_frame=0.0, warp_rate=1.0, distance=0.0,
                 normalized=0.0, activity=0.0, decided_at=frame + 10)


def test_rate_table_counts_the_error_kinds():
    segs = (Segment(QUIET, 0, 50, 0, 10), Segment("punch/left/middle", 50, 100, 10, 20),
            Segment(QUIET, 100, 150, 20, 30), Segment("kick/right/low", 150, 200, 30, 40),
            Segment(QUIET, 200, 250, 40, 50), Segment("weight-transfer/-/down", 250, 300, 50, 60),
            Segment("kick/left/high", 300, 350, 60, 70))
    events = [_ev(12, "punch/left/high"), _ev(31, "step/right/forward"), _ev(62, "kick/left/high")]
    ev = evaluate([("s", events, segs)])
    t = fig_recognition.rate_table(ev)
    assert t.loc["all", "n"] == 4 and t.loc["all", "correct"] == 1 and t.loc["all", "rate"] == pytest.approx(0.25)
    assert t.loc["punch/left/middle", "upper-body variation"] == 1
    assert t.loc["kick/right/low", "small kick vs small step"] == 1
    assert t.loc["weight-transfer/-/down", "missed slow weight transfer"] == 1
    assert t.loc["kick/left/high", "rate"] == 1.0 and t.loc["punch/left/middle", "kind"] == "upper-body"
    s = fig_recognition.summary(ev, RecognitionParams())
    assert (s["n"], s["correct"], s["false_alarms"], s["latency_s"]) == (4, 1, 0, 1.0)
    assert s["mean_decision_offset_s"] == pytest.approx(2 / 12)


def test_playback_alignment_follows_the_events():
    def e(frame, kind, take_frame, rate=1.0):
        return Event(frame=frame, kind=kind, label="step/left/forward", take_id="db", take_frame=take_frame,
                     warp_rate=rate, distance=0.0, normalized=0.0, activity=0.0, decided_at=frame + 10)

    evs = [e(3, "rejected", None), e(10, "start", 100.0), e(15, "warp", 105.5, 0.8), e(30, "end", 118.0)]
    assert fig_recognition.playback_at(evs, 5) is None
    assert fig_recognition.playback_at(evs, 12).take_frame == 100.0
    assert fig_recognition.playback_at(evs, 20).warp_rate == 0.8
    assert fig_recognition.playback_at(evs, 31) is None


def test_run_recognition_agrees_with_the_pipeline(tiny, tiny_run):
    db, session = tiny
    ref = evaluate_sessions(model_from_database(db), [session])
    assert tiny_run.evaluation.outcomes == ref.outcomes
    run = tiny_run.runs[0]
    assert len(run.activity) == len(run.take.pressure) and np.all(run.activity >= 0)


def test_comparison_table_has_every_matcher_and_normalization(tiny):
    db, session = tiny
    t = fig_recognition.comparison_table(db, [session], matchers=("hat", "frame"))
    assert set(t.index) == {("quiet", "hat"), ("quiet", "frame"), ("none", "hat"), ("none", "frame")}
    assert t["rate"].between(0, 1).all() and (t["n"] == len(TINY)).all()


def test_window_and_threshold_sweeps(tiny):
    db, session = tiny
    w = sweeps.window_sweep(db, [session], ks=(4, 10), ls=(6,))
    assert w["latency_s"].tolist() == pytest.approx([0.5, 1.0]) and w["rate"].between(0, 1).all()
    th = sweeps.threshold_sweep(db, [session], thresholds=(10.0, None))
    assert th["threshold"].iloc[0] == 10.0 and th["default"].tolist() == [False, True]
    # the chi-square 0.999 quantile with one degree of freedom per feature: 10 (the paper's vector, 29.59)
    # plus the two load and the two COP-offset features -> 14 dof, 36.12
    assert th["threshold"].iloc[1] == pytest.approx(36.123, abs=1e-3)


def test_pad_sweep_rows(tiny):
    db, session = tiny
    df = sweeps.pad_sweep(db, [session], (sweeps.PAD_CONFIGS[0], sweeps.PAD_CONFIGS[2]))
    assert df[["window", "k"]].values.tolist() == [["frames", 10], ["frames", 10], ["time", 20]]
    assert df["latency_s"].tolist() == pytest.approx([1.0, 0.5, 22 / 24])
    assert df["motion_rate"].tolist() == [60.0, 72.0, 72.0]


def test_timeline_and_fig6(tiny_run, tmp_path):
    import matplotlib.pyplot as plt

    run = tiny_run.runs[0]
    thr = tiny_run.model.recognition.quiet.threshold
    fig = timeline_figure(run, thr, 2.0, 10.0)
    assert fig.axes[0].get_xlim() == pytest.approx((0.0, 8.0))
    plt.close(fig)
    seg = run.take.actions[0]
    mo = fig_recognition.moment_at(tiny_run, run, seg.pad_start + 3)
    assert mo.truth == seg.label and mo.segment == seg
    if mo.db_take is None:  # nothing plays there: fig6 says so
        with pytest.raises(ValueError, match="nothing plays"):
            viz_fig6.fig6(tiny_run, mo)
        return
    fig = viz_fig6.fig6(tiny_run, mo)
    verdict = [t for t in fig.texts if t.get_gid() == "verdict"]
    assert len(verdict) == 1 and mo.verdict.split(":")[0] in verdict[0].get_text()
    p = fig_common.save_figure(fig, tmp_path / "fig6.png")
    assert p.stat().st_size <= fig_common.MAX_BYTES


# --------------------------------------------------------------------------- figures
def test_pick_frames_and_fig3(kick, tmp_path):
    _, take = kick
    frames = fig_pressure.pick_frames(take.sim)
    assert frames == sorted(frames) and len(frames) == 3 and 0 <= frames[0] and frames[-1] < len(take.sim)
    down = take.sim.heel_contact | take.sim.forefoot_contact
    assert down[frames[0]].all() and down[frames[-1]].sum() == 1  # double, then single support
    fig = viz_fig3.fig3(take, frames)
    assert len(fig.axes) == 6 + 3  # each row's pressure has a colour bar (its kPa axis is a child of it)
    marks = viz_fig3.frame_marks(take, frames[0])
    assert marks["labels"].shape == PAPER_PAD.shape and len(marks["ankle_avatar"]) == 2
    p = fig_common.save_figure(fig, tmp_path / "fig3.png")
    assert 0 < p.stat().st_size <= fig_common.MAX_BYTES


def test_pose_at_is_the_simulators_instant(kick):
    _, take = kick
    i = 7
    pos = fig_pressure.pose_at(take, i)
    sk = take.motion.skeleton
    ank = pos[[sk.role("ankle", "left"), sk.role("ankle", "right")]][:, [0, 2]]
    assert np.allclose(ank, take.sim.ankle_xz[i], atol=1e-6)


def test_fig4_curves():
    occ = fig_angles.step_occurrences(("step/left/forward", "step/left/left"), per_class=2, seed=0)
    assert [len(v) for v in occ.values()] == [2, 2]
    fig = fig_angles.fig4(occ)
    assert len(fig.axes) == 6  # hip, knee, ankle x left, right
    spread = fig_angles.angle_spread(occ)
    assert len(spread) == 8 and (spread["mean_sd_deg"] >= 0).all() and (spread["range_deg"] > 0).all()


def test_save_figure_shrinks_large_pngs(tmp_path):
    import matplotlib.pyplot as plt

    def noisy():
        fig, ax = plt.subplots(figsize=(4, 4))
        ax.imshow(np.random.default_rng(0).random((400, 400)), interpolation="nearest")
        return fig

    big = fig_common.save_figure(noisy(), tmp_path / "big.png", max_bytes=10**9).stat().st_size
    small = fig_common.save_figure(noisy(), tmp_path / "small.png", max_bytes=big // 3).stat().st_size
    assert small <= big // 3


def test_fscan_comparison(fscan_dir, kick):
    _, take = kick
    field = fig_pressure.fscan_left()
    i = fig_pressure.fscan_stance_frame(field)
    area = (field.loaded() > 0).sum(axis=(1, 2))
    assert area[i] == area.max()
    frame = fig_pressure.pick_frames(take.sim)[-1]
    fig = viz_fig3.fscan_comparison(field, take, frame, int(np.argmax(take.sim.load_share[frame])))
    assert len(fig.axes) == 3 + 1  # and a colour bar


def test_hdm05_kick_is_retargeted(hdm05_dir):
    m = fig_pressure.hdm05_kick()
    assert m is not None and m.rate == 60.0 and m.skeleton.n_joints == 21 and "kickLFront" in m.name


def test_make_figures_writes_and_rejects(tmp_path, capsys):
    assert make_figures.main(["--only", "fig4", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "fig4_step_angles.png").exists() and (tmp_path / "fig4_step_angles.csv").exists()
    assert "wrote" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        make_figures.main(["--only", "nope", "--out", str(tmp_path)])


# --------------------------------------------------------------------------- ceilings


def test_ceiling_classifiers_leave_each_recording_out():
    """Same subject, the classifier ceilings are fitted once per held-out recording: a stub records
    every fit, none may see the recording it predicts, and the predictions come back in sample order."""
    from experiments import recognition_ceiling as rc
    from footsee.ceiling import ActionSample

    X = np.zeros((40, 2))
    labels = ["a/-/-", "b/-/-", "a/-/-", "b/-/-", "a/-/-", "b/-/-"]
    samples = [ActionSample(lab, f"take{n}", 2 + 6 * n, 2 + 6 * n, 6 + 6 * n, X) for n, lab in enumerate(labels)]
    groups = np.array([0, 0, 1, 1, 2, 3])  # a take and its mirror share a group; group 3 is alone
    fits = []

    def stub(train, test, name):
        fits.append((name, {s.take_id for s in train}, [s.take_id for s in test]))
        return [f"{s.take_id}@{name}" for s in test]

    allowed = groups[:, None] != groups[None, :]
    preds = rc._predict(samples, samples, np.ones(2), allowed, groups=groups, classify=stub)
    for name, train_ids, test_ids in fits:
        held = {groups[int(t[4:])] for t in test_ids}
        assert len(held) == 1 and not any(groups[int(t[4:])] in held for t in train_ids)
    assert len(fits) == 2 * 4  # two classifiers x four groups
    for clf in ("forest", "logistic"):
        assert preds[f"segment summary, {clf}"] == [f"take{n}@{clf}" for n in range(6)]
    # nothing to train on: no prediction rather than a failed fit
    two = samples[:2]
    alone = rc._predict(two, two, np.ones(2), groups=np.array([0, 0]), classify=stub)
    assert alone["segment summary, forest"] == [None, None]
    with pytest.raises(ValueError, match="groups need train to be test"):
        rc._predict(samples, list(samples), np.ones(2), groups=groups, classify=stub)
    # without a classifier the distance methods alone
    assert not any(k.startswith("segment summary") for k in rc._predict(samples, samples, np.ones(2)))
