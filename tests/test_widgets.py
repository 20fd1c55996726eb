"""The explorer and the labelling tool: pure logic, and the widget callbacks driven from code."""

import doctest
import io

import matplotlib

matplotlib.use("Agg")
import numpy as np
import pytest
from matplotlib.image import imread
from scipy.spatial.transform import Rotation

from footsee.database import Database, Take, covering_segments, load_database
from footsee.errors import ValidationError
from footsee.features import FeatureParams
from footsee.labels import QUIET, Segment
from footsee.motion import Motion
from footsee.pipeline import model_from_database
from footsee.pressure import PAPER_PAD, PressureSequence
from footsee.recognition import Event
from footsee.skeleton import common_skeleton
from footsee.synth.sessions import small_example
from footsee.viz import widgets
from footsee.viz.scrub import RasterTimeline
from footsee.viz.widgets import (Explorer, Labeller, Mark, active_runs, label_options, recognized_at, tile_segments,
                                 truth_at)

# --------------------------------------------------------------------------- fixtures
A, B = 30, 40  # the synthetic take's active stretch: pad frames [A, B) stand on the left foot only
T_PAD = 72


def _synthetic_take(name="synthetic") -> Take:
    """Quiet standing on two feet (identical frames) except pad frames [A, B), on the left foot."""
    sk = common_skeleton(1.75)
    n = T_PAD * 5
    rot = Rotation.from_quat(np.tile([0.0, 0.0, 0.0, 1.0], (n, sk.n_joints, 1)))
    motion = Motion(sk, rot, np.tile([0.0, 0.95, 0.0], (n, 1)), 60.0, name=name)
    frames = np.zeros((T_PAD,) + PAPER_PAD.shape, np.uint8)
    frames[:, 20:44, 30:36] = 90   # left foot (column 0 is the user's left)
    frames[:, 20:44, 44:50] = 90   # right foot
    frames[A:B, 20:44, 44:50] = 0  # right foot lifted...
    frames[A:B, 20:44, 30:36] = 180  # ...all the weight on the left
    pressure = PressureSequence(frames, np.arange(T_PAD) / 12.0, PAPER_PAD)
    return Take(name, motion, pressure, (), "nobody")


@pytest.fixture(scope="module")
def small():
    return small_example(1)


@pytest.fixture(scope="module")
def explorer(small):
    db, session = small
    return Explorer(db, session)


@pytest.fixture(scope="module")
def synthetic():
    return _synthetic_take()


def _decisions(result):
    return [(e.frame, e.kind, e.label) for e in result.events]


def _event(frame, kind, label="kick/left/low"):
    return Event(frame=frame, kind=kind, label=label, take_id="t", take_frame=0.0, warp_rate=1.0, distance=0.0,
                 normalized=0.0, activity=0.0, decided_at=frame)


# --------------------------------------------------------------------------- pure helpers
def test_docstring_examples():
    from footsee import runs
    from footsee.viz import labeller

    res = doctest.testmod(runs)
    assert res.attempted > 0 and res.failed == 0
    res = doctest.testmod(labeller)
    assert res.attempted >= 1 and res.failed == 0
def test_active_runs_hand_computed():
    s = np.array([9, 0, 5, 6, 0, 0, 0, 9, 0, 0, 4])
    assert active_runs(s, 1.0) == [(0, 1), (2, 4), (7, 8), (10, 11)]
    assert active_runs(s, 1.0, min_length=2) == [(2, 4)]
    # padding 1 widens every run and merges (0,2)+(1,5), clips at both ends
    # padding 1: (0,2) (1,5) (6,9) (9,11); the first two overlap, the last two touch: both merged; clipped
    assert active_runs(s, 1.0, padding=1) == [(0, 5), (6, 11)]
    assert active_runs(s, 10.0) == []
    assert active_runs(s, 4.0) == [(0, 1), (2, 4), (7, 8)]  # strictly above the threshold
    with pytest.raises(ValidationError):
        active_runs(s, 1.0, padding=-1)


def test_tile_segments_fills_quiet_and_converts_clocks():
    segs = tile_segments([Mark("kick/left/low", 2, 4), ("step/right/forward", 6, 8)], 10, 53)
    got = [(s.label, s.start, s.end, s.pad_start, s.pad_end) for s in segs]
    assert got == [(QUIET, 0, 10, 0, 2), ("kick/left/low", 10, 20, 2, 4), (QUIET, 20, 30, 4, 6),
                   ("step/right/forward", 30, 40, 6, 8), (QUIET, 40, 53, 8, 11)]
    assert covering_segments(segs, 53)
    # marks at both ends: no empty quiet stretch; adjacent quiet marks are merged with the gaps
    segs = tile_segments([("kick/left/low", 0, 3), (QUIET, 3, 5), ("kick/left/high", 7, 10)], 10)
    assert [(s.label, s.start, s.end) for s in segs] == [("kick/left/low", 0, 15), (QUIET, 15, 35),
                                                         ("kick/left/high", 35, 50)]
    with pytest.raises(ValidationError, match="overlaps"):
        tile_segments([("kick/left/low", 0, 4), ("kick/left/high", 3, 6)], 10)
    with pytest.raises(ValidationError, match="past"):
        tile_segments([("kick/left/low", 8, 12)], 10)


def test_label_options_follow_the_registered_classes():
    from footsee.labels import procedural_classes, register_class

    # the procedural repertoire (other tests may have registered real-take classes, e.g. kick/left/-)
    opts = label_options(procedural_classes())
    assert opts["kick"] == {"left": ("high", "low", "middle"), "right": ("high", "low", "middle")}
    assert opts["weight-transfer"] == {"-": ("backward", "down", "forward", "left", "right")}
    # all registered classes by default, a newly registered one included
    register_class("kick/left/-", "footwork", "test: a kick of unknown height (as Bandai's)")
    assert "-" in label_options()["kick"]["left"] and label_options()["quiet"] == {"-": ("-",)}
    assert label_options(["hop/-/-", "kick/left/low"]) == {"hop": {"-": ("-",)}, "kick": {"left": ("low",)}}


def test_truth_and_recognized_at():
    segs = [Segment.from_motion_frames(QUIET, 0, 52), Segment.from_motion_frames("kick/left/low", 52, 100),
            Segment.from_motion_frames(QUIET, 100, 150)]
    # pad frame 10 belongs to both the quiet stretch (pad_end 11) and the action: the action wins
    assert truth_at(segs, 9) == QUIET and truth_at(segs, 10) == "kick/left/low" and truth_at(segs, 25) == QUIET
    ev = [_event(5, "start"), _event(8, "warp"), _event(12, "end"), _event(20, "rejected", QUIET),
          _event(25, "start", "step/left/left"), _event(30, "switch", "step/left/forward")]
    assert recognized_at(ev, 4) is None
    assert recognized_at(ev, 5).label == "kick/left/low" and recognized_at(ev, 11).label == "kick/left/low"
    assert recognized_at(ev, 12) is None and recognized_at(ev, 22) is None
    assert recognized_at(ev, 27).label == "step/left/left" and recognized_at(ev, 99).label == "step/left/forward"


# --------------------------------------------------------------------------- labeller logic
def test_labeller_marks_cut_older_ones_and_tile_the_take(synthetic):
    lab = Labeller(synthetic)
    assert lab.marks() == ()
    assert lab.mark(10, 20, "kick/left/low") == 0
    assert lab.mark(15, 25, "kick/right/high") == 1
    assert lab.marks() == (Mark("kick/left/low", 10, 15), Mark("kick/right/high", 15, 25))
    lab.mark(17, 19, QUIET)  # splits the right kick
    assert lab.marks() == (Mark("kick/left/low", 10, 15), Mark("kick/right/high", 15, 17), Mark(QUIET, 17, 19),
                           Mark("kick/right/high", 19, 25))
    assert lab.remove(1) == Mark("kick/right/high", 15, 17)
    segs = lab.segments()
    assert covering_segments(segs, synthetic.motion.n_frames)
    assert [(s.label, s.pad_start, s.pad_end) for s in segs] == [
        (QUIET, 0, 10), ("kick/left/low", 10, 15), (QUIET, 15, 19), ("kick/right/high", 19, 25), (QUIET, 25, T_PAD)]
    assert [(s.start, s.end) for s in segs][1] == (50, 75)
    with pytest.raises(ValidationError):
        lab.mark(5, 5, "kick/left/low")
    with pytest.raises(ValidationError):
        lab.mark(0, T_PAD + 1, "kick/left/low")
    with pytest.raises(ValidationError):
        lab.mark(0, 3, "Kick")
    with pytest.raises(IndexError):
        lab.remove(10)


#: without the COP-offset features, whose slow reference lets a stance's offset linger after it (tested below)
NO_OFFSET = FeatureParams(offset_features=False)


def test_labeller_suggests_the_known_active_stretch(synthetic):
    lab = Labeller(synthetic, padding=2, features=NO_OFFSET)
    # quiet frames are identical (their activity is floating-point rounding only, far below the threshold);
    # the stretch on one foot, and frame B where the COP jumps back (a COP velocity), are active
    quiet = np.r_[lab.activity[:A], lab.activity[B + 1:]]
    assert np.all(quiet < lab.threshold / 10)
    assert np.all(lab.activity[A:B + 1] > 100 * lab.threshold)
    assert lab.suggest() == ((A - 2, B + 1 + 2),)
    assert lab.suggest(padding=0) == ((A, B + 1),)
    assert lab.suggest(threshold=float(lab.activity.max()) * 2) == ()
    lab.suggest()
    assert lab.accept(0, "weight-transfer/-/left") == 0
    assert lab.marks() == (Mark("weight-transfer/-/left", A - 2, B + 3),)


def test_labeller_with_the_cop_offsets_sees_them_decay(synthetic, explorer):
    # without a model the Labeller leaves the COP offsets out (their tails would join the suggestions)
    assert Labeller(synthetic).features.params == NO_OFFSET == widgets.LABELLER_FEATURES
    lab = Labeller(synthetic, padding=0, features=FeatureParams())
    plain = Labeller(synthetic, padding=0, features=NO_OFFSET)
    assert lab.features.params.offset_features and lab.features.vector.shape[1] == 14
    # before the stance nothing moves; during it everything is active
    assert np.all(lab.activity[:A] < lab.threshold / 10)
    assert np.all(lab.activity[A:B + 1] > 10 * lab.threshold)
    # after it the COP is back but its slow reference is not: the offset decays, and with it the activity,
    # which stays above the threshold for a while; without the offsets the frames after B are flat and quiet
    after, flat = lab.activity[B + 1:], plain.activity[B + 1:]
    assert after[0] > lab.threshold and np.all(np.diff(after) <= 1e-9) and after[0] > 2 * after[-1]
    assert np.ptp(flat) < 1e-9 * max(1.0, float(flat.max())) and flat.max() < plain.threshold
    (start, end), = lab.suggest()
    assert plain.suggest() == ((A, B + 1),)
    assert start == A and B + 1 < end < T_PAD
    with pytest.raises(ValidationError, match="either a model or feature parameters"):
        Labeller(synthetic, model=explorer.model(), features=NO_OFFSET)


def test_labeller_starts_from_existing_segments(small):
    take = small[1].takes[0]
    lab = Labeller(take)
    assert [m.label for m in lab.marks()] == [s.label for s in take.actions]
    assert [m.start for m in lab.marks()] == [s.pad_start for s in take.actions]
    assert covering_segments(lab.segments(), take.motion.n_frames)


def test_labeller_uses_a_given_models_quiet_standing(small, explorer):
    take = small[1].takes[0]
    lab = Labeller(take, model=explorer.model(), existing=False)
    assert lab.threshold == pytest.approx(explorer.model().recognition.threshold)
    # the same quiet model and features as the recognizer: the same activity score
    np.testing.assert_allclose(lab.activity, explorer.result.activity)
    # plausibility: the suggestions overlap most of the session's true actions
    runs = lab.suggest()
    hit = [any(a < s.pad_end and s.pad_start < b for a, b in runs) for s in take.actions]
    assert sum(hit) >= 6, (runs, [(s.label, s.pad_start, s.pad_end) for s in take.actions])


# --------------------------------------------------------------------------- labeller widget
def test_labeller_widget_mark_save_and_read_back(synthetic, tmp_path):
    lab = Labeller(synthetic)
    lab.widget(path=tmp_path / "unused.fsdb")
    c = lab.controls
    c.type.value = "step"
    assert set(c.side.options) == {"left", "right"}
    c.side.value = "right"
    assert set(c.extent.options) == {"forward", "backward", "left", "right"}
    c.extent.value = "backward"
    c.span.value = (12, 27)
    before = c.timeline.value
    c.mark.click()
    assert lab.marks() == (Mark("step/right/backward", 12, 27),)
    assert c.timeline.value != before  # redrawn with the new mark
    assert c.marks.value == 0 and "step/right/backward" in c.marks.label
    out = tmp_path / "labels" / "take.fsdb"
    c.path.value = str(out)
    c.save.click()
    assert out.exists() and str(out) in c.status.value
    assert not list(out.parent.glob("*.tmp"))  # the atomic save left no temporary file
    back = load_database(out)
    assert len(back.takes) == 1
    t = back.takes[0]
    assert t.name == synthetic.name
    assert [(s.label, s.start, s.end, s.pad_start, s.pad_end) for s in t.segments] == [
        (QUIET, 0, 60, 0, 12), ("step/right/backward", 60, 135, 12, 27), (QUIET, 135, T_PAD * 5, 27, T_PAD)]
    np.testing.assert_array_equal(t.pressure.frames, synthetic.pressure.frames)
    assert t.motion.n_frames == synthetic.motion.n_frames


def test_labeller_widget_suggest_and_remove(synthetic):
    lab = Labeller(synthetic, padding=1, features=NO_OFFSET)
    lab.widget()
    c = lab.controls
    view0 = c.view.value
    c.suggest.click()
    assert lab.suggestions == ((A - 1, B + 2),)
    assert c.span.value == (A - 1, B + 2) and lab.selection == (A - 1, B + 2)
    assert c.scrub.value == A - 1 and lab.frame == A - 1
    assert c.view.value != view0  # the scrub moved the view
    c.type.value = "weight-transfer"
    assert c.side.options == ("-",)
    c.extent.value = "left"
    c.mark.click()
    c.type.value = "quiet"
    c.span.value = (0, 5)
    c.mark.click()
    assert lab.marks() == (Mark(QUIET, 0, 5), Mark("weight-transfer/-/left", A - 1, B + 2))
    c.marks.value = 1
    c.remove.click()
    assert lab.marks() == (Mark(QUIET, 0, 5),)
    assert [s.label for s in lab.segments()] == [QUIET]


# --------------------------------------------------------------------------- explorer
def test_explorer_threshold_slider_changes_recognition(explorer):
    explorer.widget()
    c = explorer.controls
    c.look_ahead.value, c.look_back.value = 10, 6
    c.threshold.value = explorer.model(6, 10).recognition.threshold
    r0 = explorer.result
    assert len(r0.decisions) > 0 and r0.n_actions == 8
    top = float(r0.activity.max())
    c.threshold.value = 2 * top  # no frame is active any more: nothing is ever searched
    r1 = explorer.result
    assert r1.threshold == pytest.approx(2 * top)
    assert r1.decisions == () and r1.rate == 0.0 and r1.n_actions == r0.n_actions
    assert r1.summary() == c.status.value and r1.summary() != r0.summary()
    c.threshold.value = r0.threshold
    assert _decisions(explorer.result) == _decisions(r0)  # back to the first setting, same events


def test_explorer_k_slider_rebuilds_the_model(explorer):
    explorer.widget()
    c = explorer.controls
    c.look_ahead.value, c.look_back.value = 10, 6
    explorer.set_params(threshold=c.threshold.value)  # the slider's (rounded) value, whatever ran before
    r10 = explorer.result
    m10 = explorer.model()
    c.look_ahead.value = 5
    r5 = explorer.result
    m5 = explorer.model()
    assert r5.look_ahead == 5 and m5.params.look_ahead == 5 and m5 is not m10
    assert m5.recognition.templates[0].window.shape[0] == 6 + 5 + 1  # the templates follow l and k
    assert _decisions(r5) != _decisions(r10)
    assert all(e.decided_at == e.frame + 5 for e in r5.events if e.is_decision)
    c.look_ahead.value = 10
    assert explorer.model() is m10  # cached per (l, k, threshold)
    assert explorer.result is r10


def test_explorer_scrub_moves_the_view_and_the_cursor(explorer):
    explorer.widget()
    c = explorer.controls
    c.scrub.value = 0
    view0, tl0 = c.view.value, c.timeline.value
    c.scrub.value = 123
    assert explorer.frame == 123
    info = explorer.view_info
    assert (info.pad_frame, info.motion_frame) == (123, 615)
    assert info.time == pytest.approx(123 / 12.0)
    assert info.truth == truth_at(explorer.take.segments, 123)
    assert "pad frame 123" in info.title
    assert c.view.value != view0 and c.timeline.value != tl0
    img = imread(io.BytesIO(c.timeline.value))
    col = explorer._raster.cursor_column(123)
    r0, r1 = explorer._raster.rows
    cursor = np.round(img[r0:r1, col, :3] * 255).astype(int)
    assert np.all(cursor == RasterTimeline.CURSOR_RGB)
    assert explorer.set_frame(-5).pad_frame == 0
    assert explorer.set_frame(10 ** 6).pad_frame == explorer.n_frames - 1


def test_explorer_figures(explorer):
    explorer.set_frame(60)
    fig = explorer.figure_timeline()
    ax = fig.axes[0]
    cur = [a for a in ax.get_lines() if a.get_gid() == "cursor"]
    assert len(cur) == 1 and cur[0].get_xdata()[0] == pytest.approx(60 / 12.0)
    assert any(a.get_gid() == "threshold" for a in ax.get_lines())
    view = explorer.figure_view()
    assert len(view.axes) == 3 and view.axes[2].get_ylabel() == "pad level" and "pad frame 60" in view.get_suptitle()
    assert explorer.view_info.pad_frame == 60


def test_explorer_model_factory_called_once_per_setting(small, explorer):
    db, session = small
    feats = explorer._database_features()
    calls = []

    def factory(db_, rp):
        calls.append((rp.look_back, rp.look_ahead, rp.activity_threshold))
        return model_from_database(db_, rp, features=feats)

    thr = 1e5  # above every activity: recognition has nothing to search, so this test stays quick
    ex = Explorer(db, session.takes[0], model_factory=factory, threshold=thr)
    ex.set_params(threshold=thr)
    ex.set_params(look_back=4)
    ex.set_params(look_back=4)
    assert calls == [(6, 10, thr), (4, 10, thr)]
    assert ex.result.threshold == thr and ex.result.look_back == 4 and ex.result.decisions == ()
    with pytest.raises(ValidationError):
        ex.set_params(threshold=0.0)

def test_explorer_and_labeller_want_one_take(small):
    two = Database((_synthetic_take("a"), _synthetic_take("b")))
    with pytest.raises(ValidationError, match="one-take"):
        Explorer(small[0], two)
    with pytest.raises(ValidationError, match="one-take"):
        Labeller(two)
