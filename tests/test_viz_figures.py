"""The paper's figures as library functions, on small data: axes, labels, legends, and the values drawn."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from footsee.evaluation import ActionOutcome
from footsee.reporting.recognition import moment_at, run_recognition, tiny_example
from footsee.synth.behaviours import generate
from footsee.synth.subject import DATABASE_SUBJECT
from footsee.viz.confusion import confusion_figure, confusion_table, plot_confusion
from footsee.viz.fig4 import database_occurrences, fig4
from footsee.viz.fig5 import fig5, fig5_solve
from footsee.viz.fig6 import fig6_grid, grid_moments
from footsee.viz.pressure import add_pressure_colorbar, display_range, draw_pressure
from footsee.viz.sweeps import plot_rate_latency, rate_latency_table

TINY = ("step/left/forward", "weight-transfer/-/left", "kick/right/middle")


@pytest.fixture(scope="module")
def rr():
    db, session = tiny_example(TINY, seed=1)
    return run_recognition(db, [session])


def _outcome(label, predicted):
    return ActionOutcome("s", label, 0, 10, predicted, None if predicted is None else 2, "start",
                         predicted == label, "" if predicted == label else "other")


# --------------------------------------------------------------------------- quantitative pressure
def test_colour_bar_in_levels_and_kpa():
    from footsee.pressure import PAPER_PAD

    fig, ax = plt.subplots()
    frame = np.zeros(PAPER_PAD.shape, np.uint8)
    frame[10:20, 10:20] = 60
    im = draw_pressure(ax, frame, spec=PAPER_PAD, top="auto", colorbar=True)
    cb = im.colorbar_
    assert im.pressure_top == 60 == display_range(frame)
    assert cb.ax.get_ylabel() == "pad level" and cb.kpa_axis.get_ylabel() == "kPa"
    assert cb.mappable.norm.vmin == 1 and cb.mappable.norm.vmax == 60
    # the kPa axis is the pad's calibration: level v at (v - 0.5) * 400 / 255 kPa
    fwd, _ = cb.kpa_axis._functions
    assert fwd(60.0) == pytest.approx(PAPER_PAD.to_kpa(np.array([60]))[0])
    assert cb.extend == "max"  # levels above the range are drawn in the top colour
    plt.close(fig)


# --------------------------------------------------------------------------- Fig. 4
def test_fig4_draws_the_mean_and_sd_of_every_class_and_leg():
    rng = np.random.default_rng(0)
    occ = {lab: [generate(lab, DATABASE_SUBJECT, rng).motion for _ in range(3)]
           for lab in ("step/left/forward", "step/left/backward")}
    fig = fig4(occ)
    assert len(fig.axes) == 6
    titles = [a.get_title() for a in fig.axes]
    assert titles[0].startswith("left leg: hip") and titles[1].startswith("right leg: hip")
    assert any("ankle" in t for t in titles)
    from footsee.viz.curves import step_angle_curves

    want = step_angle_curves(occ, side="right", angles=("knee flexion",))["step/left/forward"]["curves"]["knee flexion"]
    line = [ln for ln in fig.axes[3].get_lines() if ln.get_gid() == "mean:step/left/forward:right:knee flexion"]
    assert len(line) == 1 and np.allclose(line[0].get_ydata(), want.mean(axis=0))
    assert line[0].get_label() == "step/left/forward (n=3)"
    bands = [c for c in fig.axes[3].collections if c.get_gid() == "sd:step/left/forward:right:knee flexion"]
    assert len(bands) == 1
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "step/left/backward (n=3)" in legend and any("1 SD" in t for t in legend)
    plt.close(fig)


def test_database_occurrences_cut_the_labelled_segments():
    db, _ = tiny_example(TINY, seed=1)
    occ = database_occurrences(db, types=("step", "kick"))
    assert set(occ) == {"step/left/forward", "kick/right/middle"}
    seg = next(s for s in db.takes[0].actions if s.label == "kick/right/middle")
    assert occ["kick/right/middle"][0].n_frames == seg.end - seg.start


# --------------------------------------------------------------------------- Fig. 5
def test_fig5_draws_a_real_two_leg_solve():
    step = generate("step/left/forward", DATABASE_SUBJECT, np.random.default_rng(5))
    lands = np.flatnonzero(np.diff(step.contacts[:, 0].astype(int)) == 1) + 1
    g, sol = fig5_solve(step.motion, int(lands[0]), "left", (0.05, 0.10))
    assert 0.0 <= g.alpha <= 1.0 and g.alpha == sol.alpha
    # the leading ankle moves by c relative to the stance ankle; the legs keep their length
    assert np.allclose(g.new_ankle_lead - g.new_ankle_stance, g.ankle_lead - g.ankle_stance + g.c, atol=1e-6)
    assert np.linalg.norm(g.e) == pytest.approx(np.linalg.norm(g.a)) and np.linalg.norm(g.d) == pytest.approx(
        np.linalg.norm(g.b))
    fig = fig5(g)
    names = {c.get_gid() for ax in fig.axes for c in ax.texts if c.get_gid()}
    assert {"vector:a", "vector:b", "vector:c", "vector:e", "vector:d", r"vector:$\alpha c$",
            r"vector:$(\alpha-1)c$"} <= names
    arrow = next(c for c in fig.axes[1].texts if c.get_gid() == r"vector:$\alpha c$")
    assert np.allclose(np.array(arrow.xy) - np.array(arrow.xyann),
                       (g.alpha * g.c)[[0, 2]], atol=1e-9)  # from above: (x, z) of alpha c
    assert "alpha = " in fig.texts[0].get_text() or "alpha" in fig._suptitle.get_text()
    plt.close(fig)


# --------------------------------------------------------------------------- confusion
def test_confusion_by_class_type_and_kind():
    outs = [_outcome("step/left/forward", "step/left/forward"), _outcome("step/left/forward", "step/left/left"),
            _outcome("punch/left/high", "punch/left/middle"), _outcome("kick/right/middle", None)]
    cls = confusion_table(outs, "class")
    assert cls.loc["step/left/forward", "step/left/left"] == 1 and cls.loc["kick/right/middle", "missed"] == 1
    typ = confusion_table(outs, "type")
    assert typ.loc["step", "step"] == 2 and typ.loc["punch", "punch"] == 1 and typ.loc["kick", "missed"] == 1
    assert list(typ.columns)[-1] == "missed"
    fig = plot_confusion(outs, "type")
    ax = fig.axes[0]
    counts = {t.get_gid(): t.get_text() for t in ax.texts}
    assert counts == {"count:step|step": "2", "count:punch|punch": "1", "count:kick|missed": "1"}
    share = ax.images[0].get_array()
    assert np.allclose(share.sum(axis=1), 1.0)
    assert "3/4 on the diagonal" in ax.get_title()
    plt.close(fig)
    kind = confusion_table(outs, "kind")
    assert int(kind.to_numpy().sum()) == 4


def test_confusion_figure_on_a_run(rr):
    fig = confusion_figure(rr.evaluation)
    assert len([a for a in fig.axes if a.get_label() != "<colorbar>"]) == 2
    plt.close(fig)


# --------------------------------------------------------------------------- accuracy against latency
def test_rate_latency_from_a_tidy_table():
    t = pd.DataFrame({"protocol": ["same", "same", "same", "cross", "cross"], "matcher": ["hat"] * 5,
                      "k": [4, 10, 10, 4, 10], "rate": [0.5, 0.8, 0.6, 0.3, 0.4]})
    tidy = rate_latency_table(t)
    same10 = tidy[(tidy.protocol == "same") & (tidy.k == 10)].iloc[0]
    assert same10.rate == pytest.approx(0.7) and same10.n_rows == 2 and same10.latency_s == pytest.approx(1.0)
    fig = plot_rate_latency(t)
    ax = fig.axes[0]
    line = next(ln for ln in ax.get_lines() if ln.get_gid() == "rate-latency:same/hat")
    assert np.allclose(line.get_xdata(), [0.5, 1.0]) and np.allclose(line.get_ydata(), [50.0, 70.0])
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "same, hat" in labels and "cross, hat" in labels and any("paper: k = 10" in s for s in labels)
    assert ax.get_xlabel().startswith("latency") and ax.get_ylabel() == "recognition rate (%)"
    plt.close(fig)
    with pytest.raises(ValueError, match="lacks the column"):
        rate_latency_table(t.drop(columns=["matcher"]))
    with pytest.raises(ValueError, match="fraction"):
        rate_latency_table(t.assign(rate=t["rate"] * 100))


# --------------------------------------------------------------------------- Fig. 6
def test_moments_carry_their_verdict(rr):
    run = rr.runs[0]
    for seg in run.take.actions:
        mo = moment_at(rr, run, (seg.pad_start + seg.pad_end) // 2)
        out = next(o for o in rr.evaluation.outcomes if o.pad_start == seg.pad_start)
        assert mo.truth == seg.label and mo.outcome == out
        assert mo.verdict == ("correct" if out.correct else out.error)
    quiet = next(s for s in run.take.segments if s.is_quiet and s.pad_end - s.pad_start > 20)
    mo = moment_at(rr, run, quiet.pad_start + 2)
    assert mo.verdict in ("false alarm", "quiet standing, nothing recognized")


def test_fig6_grid_one_cell_per_moment(rr):
    mos = grid_moments(rr, n=12)
    assert 1 <= len(mos) <= len(TINY)
    assert len({m.truth for m in mos}) == len(mos)  # distinct classes first
    fig = fig6_grid(rr, mos)
    verdicts = [t for ax in fig.axes for t in ax.texts if (t.get_gid() or "").startswith("verdict:")]
    assert len(verdicts) == len(mos)
    assert len(fig.axes) == 4 * len(mos) + 1  # four panels per action and one colour bar
    plt.close(fig)


# --------------------------------------------------------------------------- on real HDM05 takes
def test_fig4_on_hdm05_footwork(hdm05_dir):
    from footsee.reporting.real import hdm05_takes
    from footsee.viz.fig4 import real_take_occurrences

    takes = hdm05_takes("bd", mirror=False)
    occ = real_take_occurrences(takes)
    assert occ and all(t.kind == "footwork" for t in takes)
    assert sum(len(v) for v in occ.values()) == len(takes)
    fig = fig4(occ)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    for label, motions in occ.items():
        assert f"{label} (n={len(motions)})" in labels
    plt.close(fig)


@pytest.mark.slow
def test_hdm05_recognition_feeds_the_recognition_figures(hdm05_dir):
    from footsee.reporting.real import hdm05_recognition

    rr = hdm05_recognition(max_test=2, mirror=False)
    assert rr is not None and rr.evaluation.n == 2
    db_labels = {s.label for t in rr.model.database.takes for s in t.actions}
    test_labels = {o.label for o in rr.evaluation.outcomes}
    assert test_labels <= db_labels  # every test class has its first recording in the database
    db_names = {t.name for t in rr.model.database.takes}
    assert not db_names & {r.take.name for r in rr.runs}  # no recording is both
    plt.close(confusion_figure(rr.evaluation))
