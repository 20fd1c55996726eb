"""Virtual performers: the sampler's ranges and exclusions, the re-simulation's labels, mirror and clocks."""

from dataclasses import replace

import numpy as np
import pytest

from footsee.database import covering_segments
from footsee.errors import ValidationError
from footsee.labels import kind_of
from footsee.synth.anthropometry import body_height
from footsee.synth.augment import augment, database_key, virtual_databases
from footsee.synth.performers import (PERFORMER_RANGES, REFERENCE_HEIGHT, excluded_intervals, in_neighbourhood,
                                      parameter_table, performer_values, sample_performer, sample_performers)
from footsee.synth.resimulate import (mirror_label, perturbed_placement, resimulate, scale_body, scale_feet,
                                      take_kind, time_warp)
from footsee.synth.pad_model import PadPlacement
from footsee.synth.sessions import RATIO, build_session
from footsee.synth.subject import DATABASE_SUBJECT, TEST_SUBJECT


@pytest.fixture(scope="module")
def many():
    return sample_performers(300, seed=11)


@pytest.fixture(scope="module")
def mini():
    """A short procedural session: a left kick and a right step to the left, by the database performer."""
    return build_session("mini", DATABASE_SUBJECT, ["kick/left/high", "step/right/left"], 14.0, seed=5)


def _with(p, pad_params=None, **values):
    v = dict(p.values)
    v.update({k: float(x) for k, x in values.items()})
    return replace(p, values=tuple(sorted(v.items())), pad_params=pad_params or p.pad_params)


def test_reproducible_from_the_seed_and_independent_of_n():
    a = sample_performers(4, seed=3)
    assert a == sample_performers(4, seed=3)
    assert a == sample_performers(9, seed=3)[:4]
    assert sample_performer(2, seed=3) == a[2]
    assert a[0].values != sample_performers(1, seed=4)[0].values
    assert len({p.name for p in a}) == 4 and len({p.seed for p in a}) == 4


def test_every_value_inside_its_stated_range(many):
    for r in PERFORMER_RANGES:
        v = np.array([p.value(r.name) for p in many])
        assert v.min() >= r.low and v.max() <= r.high, r.name
        if r.name not in ("mirrored", "left_dominant"):
            assert v.max() - v.min() > 0.7 * r.width, r.name  # the range is used, not a point
    mirrored = np.mean([p.mirrored for p in many])
    assert 0.4 < mirrored < 0.6
    rows = parameter_table()
    assert {r["name"] for r in rows} == {r.name for r in PERFORMER_RANGES}
    assert all(r["source"] and r["unit"] for r in rows)


def test_no_sample_inside_the_test_performers_neighbourhood(many):
    ref = performer_values(TEST_SUBJECT)
    for p in many:
        assert in_neighbourhood(p, TEST_SUBJECT) == [], p.name
        # the same check written out: every excluded value at least 10 % of its range away
        for r in PERFORMER_RANGES:
            if r.excluded:
                assert abs(p.value(r.name) - ref[r.name]) >= 0.1 * r.width, (p.name, r.name)
    # the check can fail: without the exclusion, samples do land there
    free = sample_performers(300, seed=11, exclusion=0.0)
    assert sum(bool(in_neighbourhood(p, TEST_SUBJECT)) for p in free) > 200


def test_the_subject_and_the_pad_receive_the_sampled_values(many):
    for p in many[:50]:
        s = p.subject
        assert s.height == pytest.approx(REFERENCE_HEIGHT * p.value("stature_scale"))
        assert p.pad_params.body_mass == pytest.approx(s.mass)  # mass reaches the simulator
        assert s.tempo == p.tempo and s.kick_chamber == p.value("kick_chamber")
        assert p.pad_params.gain_sd == p.value("gain_sd")
        seen = performer_values(s, mirrored=p.mirrored)
        assert seen["lateral_bias"] == pytest.approx(p.value("lateral_bias"))
        assert seen["left_dominant"] == p.value("left_dominant")
        assert s.stance_width >= 0.055 * s.height * p.value("foot_width_ratio") + 0.03


def test_excluded_intervals_are_holes_around_the_value():
    r = [x for x in PERFORMER_RANGES if x.name == "stature_scale"][0]
    (a, b), = excluded_intervals(r, [TEST_SUBJECT])
    centre = TEST_SUBJECT.height / REFERENCE_HEIGHT
    assert a == pytest.approx(centre - 0.024) and b == pytest.approx(centre + 0.024)
    with pytest.raises(ValidationError):
        sample_performers(1, exclusion=0.6)


def test_mirror_label_swaps_sides_and_keeps_the_kind():
    assert mirror_label("kick/left/low") == "kick/right/low"
    assert mirror_label("step/left/right") == "step/right/left"
    assert mirror_label("weight-transfer/-/left") == "weight-transfer/-/right"
    assert mirror_label("punch/right/high") == "punch/left/high"
    assert mirror_label("quiet/-/-") == "quiet/-/-"
    assert kind_of(mirror_label("punch/right/high")) == "upper-body"


def test_mirrored_left_kick_is_a_right_kick_with_the_mirror_image_pad(mini):
    p = sample_performer(0, seed=1)
    quiet = p.pad_params.with_(gain_sd=0.0, noise_mult_sd=0.0, noise_add_kpa=0.0)
    a = resimulate(mini, _with(p, quiet, mirrored=0)).takes[0]
    b = resimulate(mini, _with(p, quiet, mirrored=1)).takes[0]
    assert [s.label for s in a.actions] == ["kick/left/high", "step/right/left"]
    assert [s.label for s in b.actions] == ["kick/right/high", "step/left/right"]
    assert [(s.start, s.end) for s in a.segments] == [(s.start, s.end) for s in b.segments]
    np.testing.assert_array_equal(b.pressure.frames, a.pressure.frames[:, :, ::-1])
    assert a.pressure.frames.max() > 0
    # with sensor noise the contact is still the mirror image almost everywhere
    an = resimulate(mini, _with(p, mirrored=0)).takes[0]
    bn = resimulate(mini, _with(p, mirrored=1)).takes[0]
    assert np.mean((an.pressure.frames[:, :, ::-1] > 0) != (bn.pressure.frames > 0)) < 0.002


def test_regenerated_take_keeps_actions_and_quiet_durations(mini):
    p = sample_performer(1, seed=2)
    assert take_kind(mini.takes[0]) == "procedural"
    v = resimulate(mini, _with(p, mirrored=0)).takes[0]
    assert [s.label for s in v.actions] == [s.label for s in mini.takes[0].actions]
    assert v.get("quiet_durations") == mini.takes[0].get("quiet_durations")
    assert v.performer == p.name and v.name == f"mini@{p.name}"
    assert covering_segments(v.segments, v.motion.n_frames)
    assert body_height(v.motion.skeleton) == pytest.approx(p.subject.height, rel=1e-6)
    assert v.get("body_mass") == pytest.approx(p.subject.mass)
    # another performer moves differently: the motion differs, not only the pad noise
    w = resimulate(mini, _with(sample_performer(2, seed=2), mirrored=0)).takes[0]
    assert v.motion.n_frames != w.motion.n_frames or not np.allclose(v.motion.root_positions,
                                                                     w.motion.root_positions)


def test_real_path_scales_and_time_warps(mini):
    p = _with(sample_performer(0, seed=5), mirrored=0, stature_scale=1.1, tempo=1.3, foot_length_ratio=1.0,
              foot_width_ratio=1.0)
    src = mini.takes[0]
    v = resimulate(mini, p, mode="real").takes[0]
    assert body_height(v.motion.skeleton) == pytest.approx(1.1 * body_height(src.motion.skeleton), rel=1e-9)
    assert v.motion.n_frames == pytest.approx(1.3 * src.motion.n_frames, abs=RATIO + 1)
    assert v.motion.n_frames % RATIO == 0 and covering_segments(v.segments, v.motion.n_frames)
    for a, b in zip(src.actions, v.actions):
        assert a.label == b.label
        assert b.start == pytest.approx(1.3 * a.start, abs=RATIO) and b.end == pytest.approx(1.3 * a.end, abs=RATIO)


def test_time_warp_resamples_at_the_same_rate(mini):
    m, segs = mini.takes[0].motion, mini.takes[0].segments
    w, ws = time_warp(m, segs, 2.0)
    assert w.rate == m.rate and abs(w.n_frames - 2 * m.n_frames) <= RATIO + 1
    np.testing.assert_allclose(w.root_positions[::2][:50], m.root_positions[:50], atol=1e-9)
    assert covering_segments(ws, w.n_frames) and len(ws) == len(segs)


def test_scale_body_scales_every_position(mini):
    m = mini.takes[0].motion[:30]
    np.testing.assert_allclose(scale_body(m, 0.9).positions(), 0.9 * m.positions(), atol=1e-12)


def test_scale_feet_changes_length_and_width_only_at_the_heel_and_toe_tip(mini):
    m = mini.takes[0].motion[:10]
    f = scale_feet(m, 1.06, 0.9)
    assert f.skeleton.foot.length == pytest.approx(1.06 * m.skeleton.foot.length)
    assert f.skeleton.foot.width == pytest.approx(0.9 * m.skeleton.foot.width)
    s0, s1 = m.site_positions()[0], f.site_positions()[0]
    sk = m.skeleton
    for side in ("l", "r"):
        h, b, t = (sk.site_index(f"{n}_{side}") for n in ("heel", "ball", "toetip"))
        assert np.linalg.norm(s1[t] - s1[h]) == pytest.approx(1.06 * np.linalg.norm(s0[t] - s0[h]), rel=0.01)
        np.testing.assert_allclose(s1[b], s0[b])  # the ball stays
        assert s1[h][1] == pytest.approx(s0[h][1]) and s1[t][1] == pytest.approx(s0[t][1])  # still on the floor
    np.testing.assert_allclose(f.positions(), m.positions())  # joints do not move


def test_perturbed_placement_moves_the_origin_on_the_pad():
    base = PadPlacement(0.3, (0.2, -0.1), 0.01, (0.0, 0.0))
    p = perturbed_placement(base, 0.04, -0.02, 0.1)
    np.testing.assert_allclose(p.apply(np.array([0.2, 0.01, -0.1])), [0.04, 0.0, -0.02], atol=1e-12)
    assert p.yaw == pytest.approx(0.4)


def test_augment_caches_and_keys_on_the_content(mini, tmp_path):
    a = augment(mini, n=2, seed=4, cache_dir=tmp_path)
    assert len(a) == 3 and a.takes[0] is mini.takes[0]
    assert {t.performer for t in a.takes[1:]} == {p.name for p in sample_performers(2, seed=4)}
    files = sorted(tmp_path.glob("*.fsdb"))
    assert len(files) == 2
    b = augment(mini, n=3, seed=4, cache_dir=tmp_path)  # re-uses the two, builds one
    assert len(sorted(tmp_path.glob("*.fsdb"))) == 3
    for x, y in zip(a.takes[1:], b.takes[1:3]):
        np.testing.assert_array_equal(x.pressure.frames, y.pressure.frames)
    virtual = virtual_databases(mini, n=1, seed=5, cache_dir=tmp_path)
    assert len(sorted(tmp_path.glob("*.fsdb"))) == 4 and len(virtual) == 1
    assert database_key(mini) != database_key(virtual[0])


def test_doctests():
    import doctest

    import footsee.synth.performers as performers
    import footsee.synth.resimulate as resim

    for module in (performers, resim):
        res = doctest.testmod(module)
        assert res.attempted > 0 and res.failed == 0, module.__name__


def test_plantar_box_keeps_the_footprints_within_the_real_feet_spread():
    """The sampled plantar shape stays validated: at every corner of the box, its centre and random points
    inside it, the calibration's footprint statistics lie within 2 SD (between real feet, in quadrature with
    a subject's step-to-step spread) of the MUN104 template's."""
    import itertools

    from footsee import calibration as C

    box = {r.name: (r.low, r.high) for r in PERFORMER_RANGES if r.name in C.PARAMETER_NAMES}
    lo = np.array([box[n][0] for n in C.PARAMETER_NAMES])
    hi = np.array([box[n][1] for n in C.PARAMETER_NAMES])
    assert np.all(lo < C.DEFAULT_THETA) and np.all(C.DEFAULT_THETA < hi)
    corners = np.array([np.where(bits, hi, lo) for bits in itertools.product([False, True], repeat=len(lo))])
    inside = np.random.default_rng(0).uniform(lo, hi, size=(32, len(lo)))
    thetas = np.vstack([corners, 0.5 * (lo + hi), inside])
    stats = C.load_stats()
    z = (C.forward_model().statistics(thetas) - stats.values) / stats.sigma
    assert np.abs(z).max() < 2.0
    # a wider box (the calibration's whole prior) does leave that spread
    wide = np.array([np.where(b, [p.high for p in C.PARAMETERS], [p.low for p in C.PARAMETERS])
                     for b in itertools.product([False, True], repeat=len(lo))])
    assert np.abs((C.forward_model().statistics(wide) - stats.values) / stats.sigma).max() > 2.0


def test_the_sampled_mass_reaches_the_pad(mini):
    """The pad's standing load (read back by footsee.body_size) is the virtual performer's sampled mass."""
    from footsee.body_size import estimate_body_size
    from footsee.pipeline import take_features

    masses = []
    for k in (3, 4):
        p = _with(sample_performer(k, seed=8), mirrored=0)
        take = resimulate(mini, p).takes[0]
        assert estimate_body_size(take_features(take)).mass == pytest.approx(p.subject.mass, rel=0.03)
        masses.append(p.subject.mass)
    assert abs(masses[0] - masses[1]) > 5.0  # two different bodies, told apart


@pytest.mark.shared
def test_a_real_hdm05_take_is_re_simulated_with_its_label_and_mirror(hdm05_dir):
    from footsee.io.loader import find_takes
    from footsee.synth.mocap_labels import load_label_rules
    from footsee.synth.real_sessions import load_real_takes, real_session

    refs = [r for r in find_takes(hdm05_dir) if "kickLFront" in r.name][:1]
    if not refs:
        pytest.skip("the shared HDM05 folder has no kickLFront take")
    real = [t for t in load_real_takes(None, load_label_rules(), mirror=False, refs=refs)][0]
    session = real_session(real)
    src = session.takes[0]
    assert take_kind(src) == "real"
    p = sample_performer(0, seed=9)
    for mirrored, label in ((0, "kick/left/high"), (1, "kick/right/high")):
        q = _with(p, mirrored=mirrored, tempo=1.25, stature_scale=0.9)
        v = resimulate(session, q).takes[0]
        assert [s.label for s in v.actions] == [label]
        assert v.get("label") == label and v.get("resimulation") == "real"
        assert body_height(v.motion.skeleton) == pytest.approx(0.9 * body_height(src.motion.skeleton), rel=1e-9)
        assert abs(v.motion.n_frames - 1.25 * src.motion.n_frames) <= RATIO + 1
        assert covering_segments(v.segments, v.motion.n_frames)
        assert v.pressure.frames.max() > 0


def test_a_block_of_performers_is_a_latin_hypercube():
    """Within a block of 8, every parameter's 8 values fall one in each eighth of its distribution."""
    ps = sample_performers(16, seed=21)
    for block in (ps[:8], ps[8:]):
        for r in PERFORMER_RANGES:
            v = np.array([p.value(r.name) for p in block])
            if r.probability is not None:
                assert v.sum() == pytest.approx(r.probability * 8, abs=1), r.name
                continue
            holes = excluded_intervals(r, [TEST_SUBJECT])
            grid = np.linspace(r.low, r.high, 20001)
            allowed = np.ones_like(grid, dtype=bool)
            for a, b in holes:
                allowed &= ~((grid > a) & (grid < b))
            cdf = np.cumsum(allowed) / allowed.sum()
            strata = np.minimum((np.interp(v, grid, cdf) * 8).astype(int), 7)
            if r.name == "stance_width":  # may be redrawn where the feet would overlap
                continue
            assert sorted(strata) == list(range(8)), (r.name, strata)
