"""Body size read off the pad: known statures and masses, a scaled performer's features, streaming = batch."""

from dataclasses import replace

import numpy as np
import pytest

from footsee import features as F
from footsee.body_size import (AREA_NAMES, LENGTH_X_NAMES, LENGTH_Z_NAMES, NO_SIZE, BodySizeParams,
                               estimate_body_size, initial_state, normalize_size, reference_size, size_factors,
                               size_features, step)
from footsee.errors import ValidationError
from footsee.synth.pad_model import PadModelParams, simulate_pad
from footsee.synth.resimulate import scale_body
from footsee.synth.sessions import build_session, default_session
from footsee.synth.subject import DATABASE_SUBJECT, TEST_SUBJECT

SIZE_NAMES = LENGTH_X_NAMES + LENGTH_Z_NAMES + AREA_NAMES


ACTIONS = ["step/left/forward", "kick/right/middle", "weight-transfer/-/left", "step/right/backward",
           "weight-transfer/-/forward", "kick/left/high", "step/left/right", "punch/right/high"]


@pytest.fixture(scope="module")
def take():
    """Half a minute of the database performer: steps, kicks, weight transfers, a punch; quiet standing first."""
    return build_session("sized", DATABASE_SUBJECT, ACTIONS, 36.0, seed=4242).takes[0]


def _features(motion, seed=1, params=None):
    return F.extract_features(simulate_pad(motion, params=params, rng=seed).pressure)


@pytest.fixture(scope="module")
def scaled(take):
    """The same motion by bodies 0.88, 1 and 1.12 times as large (mass at the same BMI), same pad noise seed."""
    return {s: _features(scale_body(take.motion, s)) for s in (0.88, 1.0, 1.12)}


def _rms(a):
    return float(np.sqrt(np.mean(np.square(a))))


@pytest.mark.parametrize("subject", [DATABASE_SUBJECT, TEST_SUBJECT], ids=["database", "test"])
def test_stature_and_foot_from_quiet_stance(subject):
    take = build_session("q", subject, ACTIONS[:2], 8.0, seed=77).takes[0]
    size = estimate_body_size(F.extract_features(take.pressure))
    foot = take.motion.skeleton.foot
    assert size.n_frames == 24
    assert size.stature == pytest.approx(subject.height, rel=0.02)
    assert size.foot_length == pytest.approx(foot.length, rel=0.02)
    assert size.foot_width == pytest.approx(foot.width, rel=0.05)
    # stance width: the feet's centroids, a little wider than the heels with toe-out
    assert subject.stance_width < size.stance_width < subject.stance_width + 0.07


def test_weight_follows_the_simulated_body_mass(take):
    m = take.motion[:240]
    for mass in (55.0, 90.0):
        size = estimate_body_size(_features(m, params=PadModelParams(body_mass=mass)))
        assert size.mass == pytest.approx(mass, rel=0.03)


@pytest.mark.parametrize("s", [0.88, 1.12])
def test_a_scaled_performer_matches_the_unscaled_one_after_normalization(scaled, s):
    """Tolerance: each size-dependent feature's RMS over the take within 7 % of the unscaled performer's
    after normalization (raw: more than 12 % off); frame by frame the COP offsets within 6 % (relative RMS
    of the difference; raw more than 10 %)."""
    base, other = scaled[1.0], scaled[s]
    names = base.params.vector_names
    est = estimate_body_size(other)
    assert est.stature == pytest.approx(s * DATABASE_SUBJECT.height, rel=0.02)
    nb, no = normalize_size(base), normalize_size(other)
    for name in SIZE_NAMES:
        j = names.index(name)
        raw = _rms(other.vector[:, j]) / _rms(base.vector[:, j])
        norm = _rms(no[:, j]) / _rms(nb[:, j])
        assert abs(norm - 1) < 0.07, (name, norm)
        assert abs(raw - 1) > 0.12, (name, raw)
    for name in ("cop_offset_x", "cop_offset_z"):
        j = names.index(name)
        assert _rms(no[:, j] - nb[:, j]) / _rms(nb[:, j]) < 0.06, name
        assert _rms(other.vector[:, j] - base.vector[:, j]) / _rms(base.vector[:, j]) > 0.10, name
    # the other columns (Hu moments, loads) are not touched
    keep = [j for j, n in enumerate(names) if n not in SIZE_NAMES]
    np.testing.assert_array_equal(no[:, keep], other.vector[:, keep])


def test_support_lengths_use_stance_width_and_foot_length(scaled):
    p = BodySizeParams(lengths="support")
    base, other = scaled[1.0], scaled[0.88]
    j = base.params.vector_names.index("cop_offset_z")
    ratio = _rms(normalize_size(other, p)[:, j]) / _rms(normalize_size(base, p)[:, j])
    assert abs(ratio - 1) < 0.07
    size = estimate_body_size(other)
    f = size_factors(size, p)
    assert f["x"] == pytest.approx(p.reference.stance_width / size.stance_width)
    assert f["z"] == pytest.approx(p.reference.foot_length / size.foot_length)


def test_streaming_equals_batch(scaled):
    fs = scaled[0.88]
    frames = [fs.frame(i) for i in range(len(fs))]
    state = initial_state(fs.params.vector_names, fs.spec.pitch)
    rows = []
    for fr in frames:
        state, x = step(state, fr)
        rows.append(x)
    np.testing.assert_array_equal(np.array(rows), normalize_size(fs))
    assert state.size == estimate_body_size(fs)


def test_reference_body_and_no_size_leave_the_features(scaled):
    fs = scaled[1.0]
    assert size_factors(reference_size()) == {"x": 1.0, "z": 1.0, "area": 1.0}
    np.testing.assert_array_equal(normalize_size(fs, NO_SIZE), fs.vector)
    assert size_features(fs).labels is fs.labels
    # frames before the first two-footed frame use the reference body: an empty pad first
    empty = replace(fs, vector=fs.vector[:5], labels=np.zeros_like(fs.labels[:5]), foot_force=fs.foot_force[:5] * 0,
                    cop=fs.cop[:5], cop_valid=fs.cop_valid[:5], foot_present=fs.foot_present[:5] * False,
                    foot_cop=fs.foot_cop[:5], areas=fs.areas[:5], ankle=fs.ankle[:5], ankle_cell=fs.ankle_cell[:5],
                    ankle_valid=fs.ankle_valid[:5], hu_raw=fs.hu_raw[:5])
    np.testing.assert_array_equal(normalize_size(empty), fs.vector[:5])
    assert estimate_body_size(empty) is None


def test_bad_parameters_are_one_line_errors():
    with pytest.raises(ValidationError, match="mode"):
        BodySizeParams(mode="height")
    with pytest.raises(ValidationError, match="calibration_frames"):
        BodySizeParams(calibration_frames=0)


def test_doctests():
    import doctest

    import footsee.body_size as module

    res = doctest.testmod(module)
    assert res.attempted > 0 and res.failed == 0


def test_protocols_switch_it_on_as_a_feature_transform(scaled):
    from footsee.protocols import FeatureTransform

    t = FeatureTransform.parse("quiet+size+coplog")
    assert t.size and t.cop == "log" and t.name == "quiet+size+coplog" and t.to_dict()["size"]
    assert not FeatureTransform.parse("quiet").size
    fs = scaled[0.88]
    np.testing.assert_array_equal(FeatureTransform.parse("none+size")(fs).vector, normalize_size(fs))
    np.testing.assert_array_equal(FeatureTransform.parse("none")(fs).vector, fs.vector)
