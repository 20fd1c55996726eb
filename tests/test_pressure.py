"""PadSpec geometry and calibration, PressureSequence and PressureField validation."""

from __future__ import annotations

import numpy as np
import pytest

from footsee.errors import ValidationError
from footsee.pressure import PAPER_PAD, PadSpec, PressureField, PressureSequence, pad_frame_times


# -- PadSpec geometry ---------------------------------------------------------------


def test_paper_pad_dimensions():
    spec = PAPER_PAD
    assert spec.shape == (64, 80)
    assert spec.width == pytest.approx(80 * 0.0127) == pytest.approx(1.016)
    assert spec.depth == pytest.approx(64 * 0.0127)
    assert spec.sensel_area == pytest.approx(0.0127**2)
    assert spec.rate == 12.0 and spec.levels == 255


def test_sensel_zero_is_front_left():
    spec = PadSpec(x0=0.3, z0=-0.2)
    x, z = spec.cell_to_world(0, 0)
    # front = +Z (the user faces +Z), the user's left = +X
    assert x == pytest.approx(0.3 + 39.5 * spec.pitch)
    assert z == pytest.approx(-0.2 + 31.5 * spec.pitch)
    x_last, z_last = spec.cell_to_world(spec.rows - 1, spec.cols - 1)
    assert x > spec.x0 > x_last  # column 0 on the left (+X), last column on the right
    assert z > spec.z0 > z_last  # row 0 at the front (+Z), last row at the back
    # the centre of the grid is the pad centre
    xc, zc = spec.cell_to_world((spec.rows - 1) / 2, (spec.cols - 1) / 2)
    assert (xc, zc) == (pytest.approx(0.3), pytest.approx(-0.2))


def test_cell_world_inverse():
    spec = PadSpec(rows=40, cols=50, pitch=0.01, x0=0.12, z0=0.5)
    rng = np.random.default_rng(0)
    r = rng.uniform(-5, 45, 200)
    c = rng.uniform(-5, 55, 200)
    x, z = spec.cell_to_world(r, c)
    r2, c2 = spec.world_to_cell(x, z)
    np.testing.assert_allclose(r2, r, atol=1e-9)
    np.testing.assert_allclose(c2, c, atol=1e-9)
    xs = rng.uniform(-1, 1, 50)
    zs = rng.uniform(-1, 1, 50)
    x3, z3 = spec.cell_to_world(*spec.world_to_cell(xs, zs))
    np.testing.assert_allclose(x3, xs, atol=1e-12)
    np.testing.assert_allclose(z3, zs, atol=1e-12)


def test_sensel_centres_match_cell_to_world():
    spec = PadSpec(rows=6, cols=9, pitch=0.02, x0=1.0, z0=2.0)
    x, _ = spec.cell_to_world(0, np.arange(9))
    _, z = spec.cell_to_world(np.arange(6), 0)
    np.testing.assert_allclose(spec.sensel_x(), x)
    np.testing.assert_allclose(spec.sensel_z(), z)
    assert np.all(np.diff(spec.sensel_x()) == pytest.approx(-0.02))  # x decreases to the right
    assert np.all(np.diff(spec.sensel_z()) == pytest.approx(-0.02))  # z decreases to the back


@pytest.mark.parametrize(
    "kw", [dict(rows=0), dict(cols=-1), dict(pitch=0.0), dict(pitch=float("nan")), dict(rate=0.0),
           dict(levels=256), dict(levels=0), dict(saturation_kpa=0.0), dict(threshold_kpa=-1.0)]
)
def test_padspec_rejects_bad_fields(kw):
    with pytest.raises(ValidationError):
        PadSpec(**kw)


def test_with_changes_copy():
    s = PAPER_PAD.with_(pitch=0.00635, rate=24.0)
    assert s.pitch == 0.00635 and s.rate == 24.0 and s.rows == PAPER_PAD.rows
    assert PAPER_PAD.pitch == 0.0127


# -- calibration ----------------------------------------------------------------------


def test_calibration_threshold_and_saturation():
    spec = PadSpec(saturation_kpa=400.0, threshold_kpa=2.0)
    lv = spec.to_levels(np.array([0.0, 1.999, 2.0, 50.0, 400.0, 400.1, 1e6, np.nan]))
    assert lv.dtype == np.uint8
    assert lv[0] == 0 and lv[1] == 0  # below the contact threshold
    assert lv[2] >= 1
    assert lv[3] == int(np.ceil(50.0 / (400.0 / 255)))
    assert lv[4] == 255 and lv[5] == 255 and lv[6] == 255  # saturation
    assert lv[7] == 0  # NaN (outside the sensor) reads as no contact


def test_calibration_monotone_and_within_one_level():
    spec = PadSpec()
    k = np.linspace(0, 600, 5001)
    lv = spec.to_levels(k)
    assert np.all(np.diff(lv.astype(int)) >= 0)
    inside = (k >= spec.threshold_kpa) & (k <= spec.saturation_kpa)
    err = np.abs(spec.to_kpa(lv[inside]) - k[inside])
    assert err.max() <= spec.kpa_per_level / 2 + 1e-9  # a level's mid pressure


def test_levels_kpa_levels_round_trip():
    spec = PadSpec()
    levels = np.arange(2, 256)  # level 1 reads 0.8 kPa, below the default 1 kPa threshold (1 level = 1.57 kPa)
    np.testing.assert_array_equal(spec.to_levels(spec.to_kpa(levels)), levels)
    assert spec.to_kpa(np.array([0]))[0] == 0.0


# -- PressureSequence ------------------------------------------------------------------

SMALL = PadSpec(rows=4, cols=5, rate=10.0, name="small")


def test_sequence_from_array_and_times():
    a = np.arange(3 * 4 * 5).reshape(3, 4, 5) % 256
    seq = PressureSequence.from_array(a, SMALL, t0=1.0)
    assert seq.frames.dtype == np.uint8 and len(seq) == 3
    np.testing.assert_allclose(seq.timestamps, [1.0, 1.1, 1.2])
    np.testing.assert_allclose(pad_frame_times(3, 10.0, 1.0), seq.timestamps)
    assert seq.duration == pytest.approx(0.3)
    with pytest.raises(ValueError):
        seq.frames[0, 0, 0] = 7  # frames are read-only


def test_sequence_rejects_wrong_shape_and_dtype():
    with pytest.raises(ValidationError, match=r"shape \(T, 4, 5\)"):
        PressureSequence(np.zeros((2, 4, 6), np.uint8), np.arange(2.0), SMALL)
    with pytest.raises(ValidationError, match="uint8"):
        PressureSequence(np.zeros((2, 4, 5), np.int16), np.arange(2.0), SMALL)
    with pytest.raises(ValidationError, match=r"shape"):
        PressureSequence.from_array(np.zeros((2, 5, 4)), SMALL)
    with pytest.raises(ValidationError, match="numeric"):
        PressureSequence.from_array(np.full((1, 4, 5), "a"), SMALL)


@pytest.mark.parametrize(
    "value, words",
    [(np.nan, "not finite"), (-1.0, "negative"), (256.0, "above the top level 255"), (2.5, "not a whole level")],
)
def test_sequence_names_bad_frame_and_sensel(value, words):
    a = np.zeros((4, 4, 5))
    a[2, 3, 1] = value
    with pytest.raises(ValidationError, match=r"frame 2, sensel \(3, 1\)") as exc:
        PressureSequence.from_array(a, SMALL)
    assert words in str(exc.value)


def test_sequence_levels_above_spec_top_level():
    spec = SMALL.with_(levels=100)
    f = np.zeros((2, 4, 5), np.uint8)
    f[1, 0, 4] = 101
    with pytest.raises(ValidationError, match=r"frame 1, sensel \(0, 4\) has level 101"):
        PressureSequence(f, np.arange(2.0), spec)


def test_sequence_timestamps_must_increase():
    f = np.zeros((4, 4, 5), np.uint8)
    with pytest.raises(ValidationError, match="frame 2"):
        PressureSequence(f, np.array([0.0, 0.1, 0.05, 0.3]), SMALL)
    with pytest.raises(ValidationError, match="frame 1"):
        PressureSequence(f, np.array([0.0, 0.0, 0.2, 0.3]), SMALL)
    with pytest.raises(ValidationError, match=r"shape \(4,\)"):
        PressureSequence(f, np.arange(3.0), SMALL)
    with pytest.raises(ValidationError, match="not finite"):
        PressureSequence(f, np.array([0.0, np.inf, 0.2, 0.3]), SMALL)


def test_sequence_slicing_and_kpa():
    seq = PressureSequence.from_array(np.full((5, 4, 5), 10), SMALL)
    part = seq[1:3]
    assert len(part) == 2 and part.timestamps[0] == pytest.approx(0.1)
    assert len(seq[-1]) == 1
    np.testing.assert_allclose(seq.kpa(), SMALL.to_kpa(10))


# -- PressureField ----------------------------------------------------------------------


def test_field_defaults_meta_and_force():
    v = np.full((3, 2, 2), 50.0)
    f = PressureField(v, 0.01, 0.02, 20.0, meta={"b": 1, "a": "x"})
    assert f.meta == (("a", "x"), ("b", 1))
    assert f.get("b") == 1 and f.get("zz", 5) == 5
    np.testing.assert_allclose(f.timestamps, [0.0, 0.05, 0.1])
    np.testing.assert_allclose(f.total_force(), 50.0 * 4 * 0.01 * 0.02 * 1000.0)  # kPa * m^2 * 1000 = N
    assert f[1:].get("a") == "x" and len(f[1:]) == 2


def test_field_rejects_bad_values():
    v = np.zeros((2, 3, 3))
    v[1, 2, 0] = -0.5
    with pytest.raises(ValidationError, match=r"frame 1, sensel \(2, 0\)"):
        PressureField(v, 0.01, 0.01, 10.0)
    with pytest.raises(ValidationError, match="infinit"):
        PressureField(np.full((1, 2, 2), np.inf), 0.01, 0.01, 10.0)
    with pytest.raises(ValidationError, match="row_pitch"):
        PressureField(np.zeros((1, 2, 2)), 0.0, 0.01, 10.0)
    with pytest.raises(ValidationError, match="increase"):
        PressureField(np.zeros((2, 2, 2)), 0.01, 0.01, 10.0, timestamps=np.array([1.0, 0.5]))
    nan_ok = PressureField(np.full((1, 2, 2), np.nan), 0.01, 0.01, 10.0)
    assert nan_ok.total_force()[0] == 0.0
