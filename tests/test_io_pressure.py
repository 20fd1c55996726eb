"""Pressure recording readers and writers: Tekscan ASCII, MUN104, SpeedPP2DS (jiku-data), pad NPZ."""

from __future__ import annotations

import os

import numpy as np
import pytest

from footsee.errors import FootSeeError, FormatError, ValidationError
from footsee.io import padfile
from footsee.io.jiku import jiku_available, read_speedpp2ds, speedpp2ds_dir, speedpp2ds_trials
from footsee.io.padfile import FORMAT_NAME, FORMAT_VERSION, load_pad_recording, save_pad_recording
from footsee.io.plantar import MUN104_PITCH, read_mun104
from footsee.io.tekscan import (
    line_artefact_mask,
    read_tekscan,
    read_tekscan_header,
    write_tekscan,
    zero_line_artefacts,
)
from footsee.pressure import PadSpec, PressureField, PressureSequence

G = 9.80665


def _widest_row(mask2d: np.ndarray) -> int:
    return int(np.argmax(mask2d.sum(axis=1)))


# -- Tekscan: the real recording ---------------------------------------------------------


@pytest.fixture(scope="module")
def fscan_left(fscan_dir):
    return read_tekscan(fscan_dir / "FrasP01L.asf")


@pytest.fixture(scope="module")
def fscan_right(fscan_dir):
    return read_tekscan(fscan_dir / "FrasP01R.asf")


def test_tekscan_left_geometry_and_header(fscan_left, fscan_dir):
    f = fscan_left
    assert len(f) == 205 and f.shape == (60, 21)
    assert f.row_pitch == pytest.approx(0.00508) and f.col_pitch == pytest.approx(0.00508)
    assert f.rate == pytest.approx(1 / 0.032) and f.unit == "kPa"
    np.testing.assert_allclose(f.timestamps, np.arange(205) * 0.032)
    assert f.source == "FrasP01L.asf"
    assert f.get("SENSOR_TYPE") == "FSCAN" and f.get("COMMENTS") == "overground walk p10"
    assert f.get("CALIBRATION_POINT_1").startswith("75.0001 (Kgs)")
    hd = read_tekscan_header(fscan_dir / "FrasP01L.asf")
    assert (hd.rows, hd.cols, hd.start_frame, hd.end_frame) == (60, 21, 1, 205)
    assert hd.kpa_per_unit == 1.0 and hd.data_line == 29


def test_tekscan_left_outline_and_orientation(fscan_left):
    outline = ~np.isnan(fscan_left.values[0])
    assert np.array_equal(outline, ~np.isnan(fscan_left.values[-1]))  # B marks a fixed insole outline
    assert 0.5 < outline.mean() < 0.95
    # the insole is widest across the forefoot: in the front half when row 0 is the toe end
    assert _widest_row(outline) < 30
    # heel strike loads the rear rows first, toe-off the front rows last
    loaded = fscan_left.loaded()
    force = loaded.sum(axis=(1, 2))
    rows = np.arange(60)
    onsets = np.flatnonzero((force[1:] > 0.05 * force.max()) & (force[:-1] <= 0.05 * force.max())) + 1
    assert len(onsets) >= 4
    for t in onsets:
        centroid = (loaded[t].sum(axis=1) * rows).sum() / loaded[t].sum()
        assert centroid > 40


def test_tekscan_left_force_is_body_weight_range(fscan_left):
    bw = 75.0 * G  # the file's calibration point: 75 kg
    force = fscan_left.total_force()
    assert 0.9 * bw < force.max() < 1.5 * bw
    stance = force > 0.1 * bw
    assert 0.3 < stance.mean() < 0.8
    assert 0.6 * bw < np.median(force[stance]) < 1.3 * bw
    assert np.all(force[~stance] < 0.1 * bw)


def test_tekscan_write_read_round_trip(fscan_left, tmp_path):
    out = write_tekscan(fscan_left, tmp_path / "copy.asf")
    g = read_tekscan(out)
    np.testing.assert_array_equal(np.isnan(g.values), np.isnan(fscan_left.values))
    np.testing.assert_array_equal(g.loaded(), fscan_left.loaded())
    np.testing.assert_array_equal(g.timestamps, fscan_left.timestamps)
    assert g.row_pitch == pytest.approx(fscan_left.row_pitch, rel=1e-12)
    assert g.rate == pytest.approx(fscan_left.rate, rel=1e-12)
    for key in ("SENSOR_TYPE", "CALIBRATION_POINT_1", "COMMENTS", "TIME", "UNITS"):
        assert g.get(key) == fscan_left.get(key)
    assert [p.name for p in tmp_path.iterdir()] == ["copy.asf"]


def test_tekscan_round_trip_fractional_values_and_time_offset(tmp_path):
    rng = np.random.default_rng(3)
    v = rng.uniform(0, 500, (4, 3, 5))
    v[:, 0, 0] = np.nan
    f = PressureField(v, 0.004, 0.006, 50.0, timestamps=0.06 + np.arange(4) / 50.0)
    g = read_tekscan(write_tekscan(f, tmp_path / "r.asf"))
    np.testing.assert_array_equal(np.nan_to_num(g.values, nan=-1), np.nan_to_num(v, nan=-1))
    np.testing.assert_allclose(g.timestamps, f.timestamps, rtol=0, atol=1e-12)
    assert (g.row_pitch, g.col_pitch) == (pytest.approx(0.004), pytest.approx(0.006))
    uneven = PressureField(v, 0.004, 0.006, 50.0, timestamps=np.array([0.0, 0.02, 0.05, 0.06]))
    with pytest.raises(ValidationError, match="evenly"):
        write_tekscan(uneven, tmp_path / "u.asf")


# -- Tekscan: malformed files ---------------------------------------------------------------

GOOD = [
    "DATA_TYPE MOVIE",         # 1
    "ROWS 2",                  # 2
    "COLS 3",                  # 3
    "ROW_SPACING 5.08 mm",     # 4
    "COL_SPACING 0.2 in",      # 5
    "SECONDS_PER_FRAME 0.032", # 6
    "COMMENTS:",               # 7
    "a free note",             # 8
    "START_FRAME 1",           # 9
    "END_FRAME 2",             # 10
    "UNITS KPa",               # 11
    "ASCII_DATA @@",           # 12
    "",                        # 13
    "Frame 1",                 # 14
    "B,1,2",                   # 15
    "3,4,5",                   # 16
    "",                        # 17
    "Frame 2",                 # 18
    "0,0,7.5",                 # 19
    "B,B,1",                   # 20
    "",                        # 21
    "@@",                      # 22
]


def _write(tmp_path, lines, name="t.asf"):
    p = tmp_path / name
    p.write_bytes(("\r\n".join(lines) + "\r\n").encode())
    return p


def test_tekscan_small_good_file(tmp_path):
    f = read_tekscan(_write(tmp_path, GOOD))
    assert len(f) == 2 and f.shape == (2, 3)
    assert np.isnan(f.values[0, 0, 0]) and f.values[1, 0, 2] == 7.5 and f.values[0, 1, 2] == 5.0
    assert f.col_pitch == pytest.approx(0.00508)  # 0.2 in
    assert f.get("COMMENTS") == "a free note"


def _error(tmp_path, lines) -> FormatError:
    p = _write(tmp_path, lines)
    with pytest.raises(FormatError) as exc:
        read_tekscan(p)
    assert str(p) in str(exc.value)
    return exc.value


def _replace(i, text):
    lines = list(GOOD)
    lines[i - 1] = text
    return lines


def test_tekscan_missing_header_key(tmp_path):
    lines = [l for l in GOOD if not l.startswith("ROWS")]
    e = _error(tmp_path, lines)
    assert e.line == 11 and "ROWS" in e.message  # reported at the ASCII_DATA line
    e = _error(tmp_path, [l for l in GOOD if not l.startswith(("UNITS", "SECONDS"))])
    assert "SECONDS_PER_FRAME" in e.message and "UNITS" in e.message


def test_tekscan_bad_header_value(tmp_path):
    e = _error(tmp_path, _replace(3, "COLS three"))
    assert e.line == 3 and "COLS" in e.message
    e = _error(tmp_path, _replace(4, "ROW_SPACING 5.08 furlongs"))
    assert e.line == 4 and "unit" in e.message


def test_tekscan_no_data_marker(tmp_path):
    e = _error(tmp_path, GOOD[:11])
    assert "ASCII_DATA" in e.message


def test_tekscan_wrong_number_of_columns(tmp_path):
    e = _error(tmp_path, _replace(16, "3,4"))
    assert e.line == 16 and "expected 3" in e.message and "got 2" in e.message


def test_tekscan_too_few_rows(tmp_path):
    lines = GOOD[:15] + GOOD[16:]  # frame 1 loses its second row
    e = _error(tmp_path, lines)
    assert e.line == 16 and "frame 1 has 1 rows, expected 2" in e.message


def test_tekscan_too_many_rows(tmp_path):
    lines = GOOD[:16] + ["9,9,9"] + GOOD[16:]
    e = _error(tmp_path, lines)
    assert e.line == 17 and "more than 2 rows" in e.message


@pytest.mark.parametrize("bad, word", [("0,x,7.5", "'x' is not a number"), ("0,-3,7.5", "must be finite, >= 0"),
                                       ("0,nan,7.5", "finite"), ("0,1e6,7.5", "at most 100000")])
def test_tekscan_bad_value(tmp_path, bad, word):
    e = _error(tmp_path, _replace(19, bad))
    assert e.line == 19 and word in e.message and "column 2" in e.message


def test_tekscan_truncated(tmp_path):
    e = _error(tmp_path, GOOD[:19])  # ends inside frame 2
    assert e.line == 19 and "truncated" in e.message
    e = _error(tmp_path, GOOD[:21])  # no closing @@
    assert e.line == 21 and "@@" in e.message
    e = _error(tmp_path, GOOD[:17] + ["@@"])  # END_FRAME says 2 frames, holds 1
    assert "1..2" in e.message and "holds 1" in e.message


def test_tekscan_frames_out_of_order(tmp_path):
    e = _error(tmp_path, _replace(18, "Frame 3"))
    assert e.line == 18 and "Frame 3 where Frame 2" in e.message
    e = _error(tmp_path, _replace(14, "Frame 2"))  # must start at START_FRAME
    assert e.line == 14
    e = _error(tmp_path, _replace(18, "Frame two"))
    assert e.line == 18


def test_tekscan_units_convert_to_kpa(tmp_path):
    f = read_tekscan(_write(tmp_path, _replace(11, "UNITS MPa")))
    assert f.unit == "kPa" and f.values[1, 0, 2] == pytest.approx(7500.0)
    f = read_tekscan(_write(tmp_path, _replace(11, "UNITS PSI"), "psi.asf"))
    assert f.values[1, 0, 2] == pytest.approx(7.5 * 6.894757, rel=1e-6)
    f = read_tekscan(_write(tmp_path, _replace(11, "UNITS Raw"), "raw.asf"))
    assert f.unit == "unknown" and f.values[1, 0, 2] == 7.5


# -- Tekscan: line artefacts ---------------------------------------------------------------


def _blob_field():
    v = np.zeros((2, 12, 8))
    v[:, 2:8, 1:4] = 50.0  # a foot-like blob, 3 columns wide
    v[:, 0:3, 3] = 50.0  # a 1-column toe edge of 3 rows touching the blob
    v[0, 1:6, 6] = 20.0  # a stripe: 5 rows, both neighbours empty -> artefact
    v[1, 8:11, 6] = 20.0  # 3 rows only -> not an artefact at min_run=4
    v[:, 11, :] = np.nan
    return PressureField(v, 0.00508, 0.00508, 31.25)


def test_line_artefact_rule_on_hand_made_frames():
    f = _blob_field()
    m = line_artefact_mask(f)
    expect = np.zeros_like(m)
    expect[0, 1:6, 6] = True
    np.testing.assert_array_equal(m, expect)
    m3 = line_artefact_mask(f, min_run=3)
    assert m3[1, 8:11, 6].all() and m3.sum() == 5 + 3
    z = zero_line_artefacts(f)
    assert z.get("line_artefacts_zeroed") == 5
    assert np.all(z.values[0, 1:6, 6] == 0) and np.all(np.isnan(z.values[:, 11]))
    np.testing.assert_array_equal(z.values[1], f.values[1])  # the short run is kept


def test_line_artefact_superimposed_needs_ratio():
    v = np.zeros((1, 10, 5))
    v[0, :, 1:4] = 10.0
    v[0, 2:8, 2] = 40.0  # a stripe on top of real load, 4x its neighbours
    f = PressureField(v, 0.005, 0.005, 10.0)
    assert not line_artefact_mask(f).any()
    m = line_artefact_mask(f, max_neighbour_fraction=0.5)
    assert m[0, 2:8, 2].all() and m.sum() == 6


def test_line_artefacts_real_data(fscan_left, fscan_right):
    assert not line_artefact_mask(fscan_left).any()  # the clean reference is untouched
    m = line_artefact_mask(fscan_right)
    force = fscan_right.total_force()
    stance = force > 100.0
    starts = np.flatnonzero(stance[1:] & ~stance[:-1]) + 1
    ends = np.flatnonzero(~stance[1:] & stance[:-1]) + 1
    steps = [(s, e) for s, e in zip(starts, ends[ends > starts[0]])]
    assert len(steps) >= 4
    for s, e in steps:  # artefacts in every step
        assert m[s:e].any()
    cleaned = zero_line_artefacts(fscan_right)
    assert np.all(cleaned.total_force() <= force + 1e-9)
    assert cleaned.total_force().sum() < force.sum()


# -- MUN104 -----------------------------------------------------------------------------------


def test_mun104_read(mun104_dir):
    left = read_mun104(mun104_dir / "MUN104L.csv")
    assert len(left) == 1 and left.shape == (63, 27) and left.unit == "unknown"
    assert left.row_pitch == MUN104_PITCH == left.get("assumed_pitch_m") and left.get("foot") == "left"
    stored = read_mun104(mun104_dir / "MUN104L.csv", as_stored=True)
    np.testing.assert_array_equal(stored.values[0], left.values[0, ::-1])
    raw = np.loadtxt(mun104_dir / "MUN104L.csv", delimiter=",")
    np.testing.assert_array_equal(stored.values[0], raw)
    other = read_mun104(mun104_dir / "MUN104L.csv", pitch=0.007)
    assert other.row_pitch == 0.007


def _centroid_col(img):
    cols = np.arange(img.shape[1])
    return (img.sum(axis=0) * cols).sum() / img.sum()


def test_mun104_orientation(mun104_dir):
    for side, sign in (("L", -1), ("R", +1)):
        img = read_mun104(mun104_dir / f"MUN104{side}.csv").values[0]
        loaded = np.flatnonzero(img.sum(axis=1) > 0)
        front, back = loaded.min(), loaded.max()
        length = back - front + 1
        # the forefoot (widest part) is in the front half: row 0 is the toe end
        assert _widest_row(img > 0.1 * img.max()) < front + length / 2
        # the midfoot carries load on its lateral border: the foot's outer side is the
        # user's left (low columns) for a left foot, the right for a right foot
        mid = img[front + int(0.45 * length): front + int(0.6 * length)]
        heel = img[back - int(0.25 * length): back + 1]
        assert sign * (_centroid_col(mid) - _centroid_col(heel)) > 1.0


def test_mun104_malformed(tmp_path):
    p = tmp_path / "MUN104L.csv"
    p.write_text("1,2,3\n4,x,6\n")
    with pytest.raises(FormatError) as e:
        read_mun104(p, expected_shape=None)
    assert e.value.line == 2 and "'x'" in e.value.message
    p.write_text("1,2,3\n4,5\n")
    with pytest.raises(FormatError) as e:
        read_mun104(p, expected_shape=None)
    assert e.value.line == 2
    p.write_text("1,2,3\n4,5,6\n")
    with pytest.raises(FormatError, match="63 x 27"):
        read_mun104(p)
    p.write_text("1,-2,3\n")
    with pytest.raises(FormatError) as e:
        read_mun104(p, expected_shape=None)
    assert e.value.line == 1 and "column 2" in e.value.message


# -- SpeedPP2DS (optional jiku-data) ------------------------------------------------------------

needs_jiku = pytest.mark.skipif(not jiku_available(), reason="optional package jiku-data (pip install jiku-data) not installed")


@needs_jiku
def test_speedpp2ds_trial():
    import tables

    f = read_speedpp2ds(0, 0)
    assert f.shape == (63, 33) and f.rate == 500.0 and f.unit == "unknown"
    assert f.get("subject") == 0 and f.get("trial") == 0
    with tables.open_file(str(speedpp2ds_dir() / "data_y" / "subj000.h5")) as h5:
        raw = h5.get_node("/img000").read()
    assert raw.shape == (63, 33, 500)
    last = np.flatnonzero(raw.reshape(-1, 500).any(axis=0)).max()
    assert len(f) == last + 1 and f.values[-1].any()  # keeps the last loaded frame
    np.testing.assert_array_equal(f.values, np.moveaxis(raw, -1, 0)[: last + 1, ::-1, :])
    stored = read_speedpp2ds(0, 0, as_stored=True, unpad=False)
    assert len(stored) == 500
    np.testing.assert_array_equal(stored.values[: len(f)], f.values[:, ::-1, :])
    peak = f.values.max(axis=0)
    assert _widest_row(peak > 0.1 * peak.max()) < 32  # forefoot in the front half after the flip


@needs_jiku
def test_speedpp2ds_conditions_and_errors():
    import csv

    trials = speedpp2ds_trials(3)
    assert len(trials) == 60
    with open(speedpp2ds_dir() / "data_x" / "conditions.csv") as fh:
        rows = list(csv.reader(fh))
    assert [t["condition"] for t in trials] == [int(r[4]) for r in rows[1:]]
    assert {t["speed_name"] for t in trials} == {"slow", "normal", "fast"}
    f = read_speedpp2ds(3, 7)
    assert f.get("condition") == trials[7]["condition"] and f.get("speed") == trials[7]["speed"]
    for bad in ((10, 0), (-1, 0), (0, 60), (0, 1.5)):
        with pytest.raises(ValidationError):
            read_speedpp2ds(*bad)


def test_jiku_missing_is_a_clear_error(monkeypatch):
    from footsee.io import jiku

    monkeypatch.setattr(jiku, "_dataset_dir", lambda: None)
    assert not jiku.jiku_available()
    with pytest.raises(FootSeeError, match="jiku-data"):
        jiku.read_speedpp2ds(0, 0)


# -- pad recordings (NPZ) -------------------------------------------------------------------------

SPEC = PadSpec(rows=6, cols=7, pitch=0.01, rate=24.0, levels=200, saturation_kpa=300.0, threshold_kpa=1.0,
               x0=0.25, z0=-0.5, name="test-pad")


def _seq(T=5, seed=0):
    rng = np.random.default_rng(seed)
    frames = rng.integers(0, 201, (T, 6, 7))
    ts = np.cumsum(rng.uniform(0.03, 0.05, T))
    return PressureSequence.from_array(frames, SPEC, timestamps=ts)


def test_pad_npz_round_trip_exact(tmp_path):
    seq = _seq()
    path = save_pad_recording(seq, tmp_path / "rec.fspad.npz")
    back = load_pad_recording(path)
    assert back.spec == seq.spec
    np.testing.assert_array_equal(back.frames, seq.frames)
    assert back.frames.dtype == np.uint8
    np.testing.assert_array_equal(back.timestamps, seq.timestamps)
    with np.load(path) as z:  # the schema is plain arrays
        assert str(z["format"]) == FORMAT_NAME and int(z["version"]) == FORMAT_VERSION
        assert z["frames"].dtype == np.uint8 and z["timestamps"].dtype == np.float64
        assert float(z["spec_pitch"]) == 0.01 and str(z["spec_name"]) == "test-pad"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rec.fspad.npz"]


def _arrays(seq):
    d = {"format": np.array(FORMAT_NAME), "version": np.array(FORMAT_VERSION), "frames": seq.frames.copy(),
         "timestamps": seq.timestamps.copy()}
    for k in ("rows", "cols", "pitch", "rate", "levels", "saturation_kpa", "threshold_kpa", "x0", "z0", "name"):
        d["spec_" + k] = np.array(getattr(seq.spec, k))
    return d


def _load_error(tmp_path, arrays, name="bad.npz") -> FormatError:
    p = tmp_path / name
    with open(p, "wb") as fh:
        np.savez(fh, **arrays)
    with pytest.raises(FormatError) as exc:
        load_pad_recording(p)
    assert str(p) in str(exc.value)
    return exc.value


def test_pad_npz_validation_errors(tmp_path):
    seq = _seq()
    good = _arrays(seq)
    assert load_pad_recording(_save_raw(tmp_path, good)).spec == SPEC

    cases = []
    d = dict(good, version=np.array(2)); cases.append((d, "version 2"))
    d = dict(good, format=np.array("something-else")); cases.append((d, "something-else"))
    d = {k: v for k, v in good.items() if k != "frames"}; cases.append((d, "'frames'"))
    d = {k: v for k, v in good.items() if k != "spec_pitch"}; cases.append((d, "spec_pitch"))
    d = dict(good, frames=good["frames"][:, :5]); cases.append((d, "shape"))
    d = dict(good, frames=good["frames"].astype(np.int16)); cases.append((d, "must be uint8, got dtype int16"))
    f = good["frames"].astype(float); f[3, 2, 1] = np.nan
    cases.append((dict(good, frames=f), "frame 3, sensel (2, 1)"))
    f = good["frames"].astype(np.int16); f[1, 0, 0] = -4
    cases.append((dict(good, frames=f), "negative"))
    f = good["frames"].astype(np.int16); f[4, 5, 6] = 300
    cases.append((dict(good, frames=f), "frame 4, sensel (5, 6)"))
    f = good["frames"].copy(); f[2, 1, 1] = 250  # uint8 but above the spec's 200 levels
    cases.append((dict(good, frames=f), "above the pad's top level 200"))
    t = good["timestamps"].copy(); t[3] = t[1]
    cases.append((dict(good, timestamps=t), "frame 3"))
    cases.append((dict(good, timestamps=t[:4]), "timestamps"))
    cases.append((dict(good, spec_levels=np.array(300)), "invalid pad spec"))
    cases.append((dict(good, spec_rows=np.array(2.5)), "spec_rows"))
    for i, (arrays, words) in enumerate(cases):
        e = _load_error(tmp_path, arrays, f"bad{i}.npz")
        assert words in e.message, (i, e.message)

    p = tmp_path / "text.npz"
    p.write_text("not a zip")
    with pytest.raises(FormatError, match="NPZ"):
        load_pad_recording(p)
    with pytest.raises(FormatError, match="no such file"):
        load_pad_recording(tmp_path / "absent.npz")


def _save_raw(tmp_path, arrays):
    p = tmp_path / "raw.npz"
    with open(p, "wb") as fh:
        np.savez(fh, **arrays)
    return p


def test_pad_save_is_atomic(tmp_path, monkeypatch):
    seq = _seq()
    target = tmp_path / "rec.fspad.npz"
    save_pad_recording(seq, target)
    before = target.read_bytes()

    def broken(fh, arrays, **kw):
        fh.write(b"PK\x03\x04 half an archive")
        raise OSError("disk full (simulated)")

    monkeypatch.setattr(padfile, "write_archive", broken)
    with pytest.raises(OSError, match="simulated"):
        save_pad_recording(_seq(seed=1), target)
    assert target.read_bytes() == before  # the old file is untouched
    with pytest.raises(OSError):
        save_pad_recording(seq, tmp_path / "new.fspad.npz")
    assert not (tmp_path / "new.fspad.npz").exists()
    assert sorted(os.listdir(tmp_path)) == ["rec.fspad.npz"]  # no temporary files left behind
    monkeypatch.undo()
    np.testing.assert_array_equal(load_pad_recording(target).frames, seq.frames)


def test_pad_save_rejects_non_sequence(tmp_path):
    with pytest.raises(ValidationError):
        save_pad_recording(np.zeros((1, 6, 7), np.uint8), tmp_path / "x.npz")
