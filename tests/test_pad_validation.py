"""The pad simulator against real plantar pressure and the posturography literature.

Walking: the Bandai walk (retargeted, simulated on a virtual 5.08 mm plate
under each stance foot) against the real F-Scan left recording (5 stances)
and the MUN104 template, with the unit-free metrics of
``experiments/validate_pad.py``. Each metric's tolerance is computed there
from the *real* data (range +- 20 % of the real median) united with a
literature range -- never from the simulated values. Every metric's test
asserts the simulated value inside that range.

The footprint-shape metrics (Hu 1 and 2 of the binary contact image at
mid-stance and of the peak footprint) are checked against the *barefoot*
SpeedPP2DS plates (jiku-data; 10 subjects x 20 normal-speed trials; range of
the subject medians), not the in-shoe F-Scan, whose insole fills the arch
(see the module docstring of ``experiments/validate_pad.py``). So are the
arch rows -- the Cavanagh-Rodgers arch index and the Chippaux-Smirak index of
the peak footprint, toes cut by an automatic rule -- whose index function is
checked first on footprints of rectangles with known answers, and whose
literature ranges are a cross-check in the table, not a bound. Those tests
skip when jiku-data is not installed.

Quiet standing: the simulator's COP response to a given COM sway (ankle
strategy) against the inverted pendulum, and the pad's COP at 12.7 mm / 8 bit
against the model's, with a sway whose size and frequency are those of
Prieto et al. 1996 (IEEE TBME 43:956; young adults: AP RMS distance ~4-8 mm,
mean frequency ~0.2-0.6 Hz).
"""

from __future__ import annotations

import importlib.util
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from footsee.io.jiku import jiku_available
from footsee.motion import Motion
from footsee.paths import PROJECT_ROOT
from footsee.pressure import PAPER_PAD
from footsee.skeleton import common_skeleton
from footsee.synth.anthropometry import center_of_mass
from footsee.synth.pad_model import PadModelParams, PadPlacement, simulate_pad


def _load_validate():
    spec = importlib.util.spec_from_file_location("validate_pad", PROJECT_ROOT / "experiments" / "validate_pad.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("validate_pad", mod)  # dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


V = _load_validate()

# Every metric is asserted inside its range; none is a known miss. Measured
# (figures/pad_validation.csv) against the barefoot SpeedPP2DS reference: hu1
# 1.13 (subject medians 0.25..1.23, tolerance 0.11..1.37), hu2 1.01
# (0.017..1.13; 0..1.20), hu1_peak 0.55 (0.45..0.94; 0.32..1.07), hu2_peak
# 0.23 (0.15..0.72; 0.08..0.79), arch_index 0.198 (0.005..0.258; 0..0.286)
# and chippaux_smirak 0.184 (0..0.404; 0..0.404) -- the arch rows below the
# literature's normal bands (0.21-0.26, 0.25-0.45), as 9 of the 10 barefoot
# subjects' arch indices are.

NEEDS_JIKU = "optional package jiku-data (pip install jiku-data) not installed: no barefoot SpeedPP2DS reference"


@pytest.fixture(scope="module")
def sources(fscan_dir, mun104_dir, bandai_dir):
    real = V.fscan_stances(fscan_dir / "FrasP01L.asf")
    mun = V.mun104_peak(mun104_dir / "MUN104L.csv")
    sim = V.simulated_stances(V.walk_motion(bandai_dir / "dataset-1_walk_normal_001.bvh"))
    assert len(real.stances) == 5
    assert len(sim.stances) >= 6  # both feet, several steps
    return real, mun, sim


@pytest.fixture(scope="module")
def barefoot():
    if not jiku_available():
        pytest.skip(NEEDS_JIKU)
    return V.speedpp2ds_stances()


@pytest.fixture(scope="module")
def table(sources):
    real, mun, sim = sources
    return {r["metric"]: r for r in V.validation_rows(real, sim, mun)}


@pytest.fixture(scope="module")
def table_barefoot(sources, barefoot):
    real, mun, sim = sources
    return {r["metric"]: r for r in V.validation_rows(real, sim, mun, barefoot)}


def _check_row(row):
    lo, hi = (float(x) for x in row["tolerance"].split(".."))
    assert lo <= row["simulated"] <= hi, (
        f"{row['metric']}: simulated {row['simulated']} (range {row['sim_range']}) outside {row['tolerance']} "
        f"from {row['reference']}: F-Scan {row['fscan']} ({row['fscan_range']}), MUN104 {row['mun104']}, "
        f"SpeedPP2DS {row['barefoot']} ({row['barefoot_range']}); basis: {row['basis']}")


@pytest.mark.shared
@pytest.mark.parametrize("metric", [m for m, _ in V.METRICS if m not in V.BAREFOOT_METRICS])
def test_walking_metric_within_real_range(table, metric):
    _check_row(table[metric])


@pytest.mark.shared
@pytest.mark.parametrize("metric", list(V.BAREFOOT_METRICS))
def test_footprint_shape_within_barefoot_range(table_barefoot, barefoot, metric):
    row = table_barefoot[metric]
    assert row["reference"].split(" (")[0] == "SpeedPP2DS barefoot"
    # the range is the tolerance rule applied to the subject medians, nothing else
    med = V.subject_medians(barefoot.metrics(), barefoot.groups, metric)
    assert sorted(med) == list(range(10))
    lo, hi, _ = V.tolerance(metric, list(med.values()))
    assert row["tolerance"] == f"{lo:.3g}..{hi:.3g}"
    _check_row(row)


@pytest.mark.shared
def test_barefoot_reference_replaces_only_the_footprint_rows(table, table_barefoot):
    assert list(table) == list(table_barefoot) == [m for m, _ in V.METRICS]
    for k, row in table.items():
        if k in V.BAREFOOT_METRICS:
            # without SpeedPP2DS no tolerance at all -- never a silent fall-back to the in-shoe one
            assert row["tolerance"] == "" and row["pass"] == ""
            # the in-shoe values stay in the table for comparison
            assert row["fscan"] == table_barefoot[k]["fscan"] and row["fscan_range"]
        else:
            assert {c: row[c] for c in ("reference", "tolerance", "pass", "fscan")} == {
                c: table_barefoot[k][c] for c in ("reference", "tolerance", "pass", "fscan")}
            assert "SpeedPP2DS" not in row["reference"]


@pytest.mark.shared
def test_tolerances_come_from_real_data_only(table):
    # the tolerance of a metric without literature range is the real range
    # widened by the stated margin, whatever the simulated value
    real = [0.4, 0.5, 0.6]
    lo, hi, _ = V.tolerance("area_ratio", real)
    assert (lo, hi) == pytest.approx((0.4 - 0.1, 0.6 + 0.1))
    lo, hi, _ = V.tolerance("stance_s", [0.7])
    assert lo <= 0.55 and hi >= 0.85  # literature range included


@pytest.mark.shared
def test_real_fscan_reference_is_what_the_literature_says(fscan_dir):
    # guards the reference itself: F-Scan stances last 0.6-0.8 s, have two force
    # peaks and a valley, and roll from the heel to the forefoot
    real = V.fscan_stances(fscan_dir / "FrasP01L.asf")
    for m in real.metrics():
        assert 0.6 < m["stance_s"] < 0.8
        assert m["peak1_time"] < m["valley_time"] < m["peak2_time"]
        assert m["valley_peak_ratio"] < 0.9
        assert m["cop_start"] < 0.2 < 0.7 < m["cop_end"]


def _plate_trial():
    """A plate trial, loaded from its first to its last frame (as SpeedPP2DS), 41 frames.

    A 40 x 10 sensel rectangle (load 1) during loading, then a heel and a
    forefoot block of 10 x 10 sensels with centres 30 rows apart (load 2:
    the arch unloaded) around mid-stance, then the forefoot block (load 3).
    """
    v = np.zeros((41, 60, 24))
    v[:14, 10:50, 7:17] = 1.0
    v[14:27, 40:50, 7:17] = 2.0
    v[14:27, 10:20, 7:17] = 2.0
    v[27:, 10:20, 7:17] = 3.0
    return v


def _hu12(var_r, var_c, area):
    """Hu 1 and 2 of an axis-aligned binary shape from its pixel variances and area."""
    return (var_r + var_c) / area, ((var_r - var_c) / area) ** 2


def test_barefoot_reference_on_a_known_footprint():
    v = _plate_trial()
    assert V.stance_runs(v.sum(axis=(1, 2))) == []  # a continuous-recording rule would drop the trial
    st = V.plate_stance(v)
    assert st.shape[0] == 41 and np.array_equal(st, v)  # framing keeps the first and the last frame
    m = V.stance_metrics(st, (0.00508, 0.00508), 500.0)
    assert m["stance_s"] == pytest.approx(41 / 500)
    # discrete variance of n pixels in a row: (n^2 - 1) / 12; two blocks 30 apart add (30/2)^2
    block = (10 ** 2 - 1) / 12
    hu1, hu2 = _hu12(block + 15 ** 2, block, 200)  # mid-stance: heel + forefoot, arch unloaded
    assert (m["hu1"], m["hu2"]) == pytest.approx((hu1, hu2), rel=1e-9)
    hu1p, hu2p = _hu12((40 ** 2 - 1) / 12, block, 400)  # peak: the whole 40 x 10 rectangle
    assert (m["hu1_peak"], m["hu2_peak"]) == pytest.approx((hu1p, hu2p), rel=1e-9)
    # per subject, then over subjects: subject 0's median is its two split stances' value
    mid_only = V.stance_metrics(V.plate_stance(np.repeat(v[:1], 9, axis=0)), (0.00508, 0.00508), 500.0)
    assert mid_only["hu1"] == pytest.approx(hu1p, rel=1e-9)
    med = V.subject_medians([m, mid_only, m, mid_only], [0, 1, 0, 0], "hu1")
    assert med == pytest.approx({0: hu1, 1: hu1p})
    lo, hi, _ = V.tolerance("hu1", list(med.values()))
    half = V.REAL_MARGIN * 0.5 * (hu1 + hu1p)
    assert (lo, hi) == pytest.approx((hu1p - half, hu1 + half))


def test_speedpp2ds_pitch_is_regridded_to_the_plate():
    # a footprint on 10.16 mm sensels regridded to 5.08 mm: every sensel splits in four,
    # the binary image doubles in size and its Hu moments barely move (scale invariance)
    v = np.zeros((30, 30, 12))
    v[:, 5:25, 3:8] = 1.0
    from footsee.resample import resample_grid
    fine = resample_grid(v, 0.01016, 0.00508)
    assert fine.shape == (30, 60, 24)
    a = V.stance_metrics(V.plate_stance(v), (0.01016, 0.01016), 500.0)
    b = V.stance_metrics(V.plate_stance(fine), (0.00508, 0.00508), 500.0)
    assert b["length"] == pytest.approx(a["length"]) and b["width"] == pytest.approx(a["width"])
    assert b["hu1"] == pytest.approx(a["hu1"], rel=0.01)


def test_speedpp2ds_barefoot_stances_are_sensible(barefoot):
    # the reference itself: one stance in each of the 20 normal-speed trials of the 10 subjects,
    # lasting as a stance at 1.2-1.6 m/s does (~0.5-0.75 s), rolling from the heel to the forefoot
    from footsee.io.jiku import read_speedpp2ds, speedpp2ds_trials
    assert barefoot.rate == 500.0 and barefoot.pitch == (V.SIM_PITCH, V.SIM_PITCH)
    assert np.bincount(barefoot.groups).tolist() == [20] * 10
    # at the assumed 5.08 mm the regridding onto the 5.08 mm plate is an identity
    first = next(t["trial"] for t in speedpp2ds_trials(0) if t["condition"] == V.SPEEDPP2DS_CONDITION)
    assert np.allclose(barefoot.stances[0], V.plate_stance(read_speedpp2ds(0, first).values))
    for m in barefoot.metrics():
        assert 0.45 < m["stance_s"] < 0.8
        assert m["cop_start"] < 0.2 and m["cop_end"] > 0.7
        assert m["peak1_time"] < m["valley_time"] < m["peak2_time"]
        assert 0.2 < m["length"] < 0.32  # a foot, at the assumed 5.08 mm


def test_metrics_on_a_hand_made_footprint():
    # a rectangle 40 x 10 sensels: area ratio 1, heel/forefoot/midfoot equal
    img = np.zeros((50, 20))
    img[5:45, 5:15] = 1.0
    fm = V.footprint_metrics(img, (0.005, 0.005))
    assert fm["length"] == pytest.approx(0.2) and fm["width"] == pytest.approx(0.05)
    assert fm["area_ratio"] == pytest.approx(1.0)
    assert fm["midfoot_heel_ratio"] == pytest.approx(1.0) and fm["rank_ok"] == 0.0
    # Hu 1 of a filled 4:1 rectangle: (a^2 + b^2) / (12 a b) = 17 / 48
    assert fm["hu1_peak"] == pytest.approx(17 / 48, rel=0.01)
    # a stance whose COP walks from the last row to the first at constant load
    T = 20
    v = np.zeros((T, 50, 20))
    for t in range(T):
        r = int(round(44 - t * 39 / (T - 1)))
        v[t, r - 1:r + 1, 5:15] = 1.0
    m = V.stance_metrics(v, (0.005, 0.005), 20.0)
    assert m["stance_s"] == pytest.approx(1.0)
    assert m["cop_start"] < 0.05 and m["cop_end"] > 0.95
    assert m["cop_mid_time"] == pytest.approx(0.5, abs=0.06)


# -- the arch: arch index and Chippaux-Smirak index ------------------------------------

P5 = (0.005, 0.005)
#: Heel to toe along -rows (the project's pads: row 0 at the front), for arch_indices.
TOWARD_ROW_0 = np.array([-1.0, 0.0])


def _rect_foot(mid_width=5, mid_cols=None, toes="gap"):
    """A footprint of rectangles on 64 x 21 sensels, toes toward row 0.

    Heel rows 40-54 x cols 6-14 (15 x 9 = 135 sensels), midfoot rows 25-39 x
    ``mid_width`` columns (default the lateral cols 3..; 15 rows), forefoot
    rows 10-24 x cols 3-17 (15 x 15 = 225). The foot without toes is 45 rows
    long, so its thirds are exactly the three blocks. Toes: ``"gap"`` rows
    2-7 x cols 6-14 after an empty band (rows 8-9); ``"neck"`` rows 3-8 x
    cols 6-14 joined to the forefoot by a 3-sensel neck at row 9; ``"taper"``
    rows 5-9 narrowing from 13 to 5 sensels (no sulcus); ``None`` no toes.
    """
    m = np.zeros((64, 21), dtype=bool)
    m[40:55, 6:15] = True
    cols = mid_cols if mid_cols is not None else slice(3, 3 + mid_width)
    m[25:40, cols] = True
    m[10:25, 3:18] = True
    if toes == "gap":
        m[2:8, 6:15] = True
    elif toes == "neck":
        m[3:9, 6:15] = True
        m[9, 9:12] = True
    elif toes == "taper":
        for i, r in enumerate(range(9, 4, -1)):
            m[r, 4 + i:17 - i] = True
    return m


def _arch(mask, pitch=P5, axis=TOWARD_ROW_0):
    return V.arch_indices(mask, pitch, np.zeros(2), axis)


@pytest.mark.parametrize("toes", ["gap", "neck", None])
def test_arch_index_of_a_foot_of_rectangles(toes):
    # AI = midfoot / (heel + midfoot + forefoot) = 75 / (135 + 75 + 225); CSI = 5 / 15
    mask = _rect_foot(toes=toes)
    a = _arch(mask)
    assert a["arch_index"] == pytest.approx(75 / 435, rel=1e-12)
    assert a["chippaux_smirak"] == pytest.approx(5 / 15, rel=1e-12)
    assert a["length_no_toes"] == pytest.approx(45 * 0.005)
    n_toes = {"gap": 54, "neck": 57, None: 0}[toes]  # the neck (toes' base) goes with the toes
    assert a["toes_found"] == (toes is not None)
    assert a["toe_fraction"] == pytest.approx(n_toes / mask.sum(), rel=1e-12)


def test_arch_index_of_flat_high_and_toe_tapering_feet():
    flat = _arch(_rect_foot(mid_cols=slice(3, 18)))  # midfoot as wide as the forefoot
    assert flat["arch_index"] == pytest.approx(225 / 585) and flat["chippaux_smirak"] == pytest.approx(1.0)
    gap = _arch(_rect_foot(mid_width=0))  # print interrupted at the arch
    assert gap["arch_index"] == 0.0 and gap["chippaux_smirak"] == 0.0
    # the midfoot's narrowest band sets CSI, not its mean width
    m = _rect_foot()
    m[32, 5:8] = False  # one row of the band down to 2 sensels
    assert _arch(m)["chippaux_smirak"] == pytest.approx(2 / 15)
    assert _arch(m)["arch_index"] == pytest.approx(72 / 432)
    # toes that only taper to the tip (no sulcus) are not cut: the thirds span the whole print
    tap = _arch(_rect_foot(toes="taper"))
    assert not tap["toes_found"] and tap["toe_fraction"] == 0.0
    assert tap["length_no_toes"] == pytest.approx(50 * 0.005)


def test_arch_index_is_invariant_to_scale_pitch_and_orientation():
    mask = _rect_foot(toes="neck")
    ref = _arch(mask)
    keys = ("arch_index", "chippaux_smirak", "toe_fraction")
    # twice the resolution, and sensels half as wide across (another pitch)
    fine = _arch(np.kron(mask, np.ones((2, 2), dtype=bool)), (0.0025, 0.0025))
    wide = _arch(np.repeat(mask, 3, axis=1), (0.005, 0.005 / 3))
    # the foot turned by 90 degrees (toes toward the last column) and mirrored
    turned = _arch(np.rot90(mask, k=-1), axis=np.array([0.0, 1.0]))
    mirrored = _arch(mask[:, ::-1])
    for other in (fine, wide, turned, mirrored):
        assert {k: other[k] for k in keys} == pytest.approx({k: ref[k] for k in keys}, rel=1e-9)


def _rotated_foot(deg, res=4):
    """The symmetric rectangle foot (cols centred on 10) rasterised on a grid turned by ``deg``.

    Sensel centres of a 140 x 140 grid at 5 mm are mapped into the foot's
    frame (along a from the heel's back at sensel (70, 70), across u from the
    axis) and tested against the blocks; returns the mask (sensel-centre
    sampling of the rotated rectangles).
    """
    t = np.deg2rad(deg)
    r, c = np.mgrid[0:140, 0:140].astype(float)
    dr, dc = r - 70.0, c - 70.0
    along = -dr * np.cos(t) + dc * np.sin(t)  # toward row 0 at 0 deg
    across = dr * np.sin(t) + dc * np.cos(t)
    blocks = [(0, 15, 4.5), (15, 30, 2.5), (30, 45, 7.5), (47, 53, 4.5)]  # heel, mid, fore, toes (a0, a1, half-width)
    m = np.zeros(r.shape, dtype=bool)
    for a0, a1, hw in blocks:
        m |= (along >= a0) & (along < a1) & (np.abs(across) < hw)
    return m


@pytest.mark.parametrize("deg", [0.0, 17.0, -33.0, 45.0, 160.0])
def test_arch_index_of_a_turned_foot_through_footprint_metrics(deg):
    # continuous answer: 15 x 5 / (15 x 9 + 15 x 5 + 15 x 15); the principal axis of
    # the (symmetric) print is the foot axis, found whatever the turn
    t = np.deg2rad(deg)
    hint = np.array([70.0 - 7 * np.cos(t), 70.0 + 7 * np.sin(t)]) * 0.005  # in the heel
    fm = V.footprint_metrics(_rotated_foot(deg).astype(float), P5, heel_hint=hint)
    exact = deg % 90 == 0
    # a turned grid samples the rectangles' edges: each tangent may sit up to
    # ~half a sensel outside the true edge, which moves the thirds' lines
    assert fm["arch_index"] == pytest.approx(75 / 435, abs=1e-12 if exact else 0.015)
    assert fm["chippaux_smirak"] == pytest.approx(5 / 15, abs=1e-12 if exact else 0.08)
    assert fm["toes_found"]
    assert fm["toe_fraction"] == pytest.approx(54 / 489, abs=1e-12 if exact else 0.01)


def test_arch_index_is_the_same_function_for_every_stance():
    # a plate-style stance (heel first, then the whole foot, then the forefoot and toes) and
    # the same stance flipped front-back: stance_metrics' peak footprint gives arch_indices' answer
    mask = _rect_foot(toes="gap", mid_cols=slice(8, 13))  # symmetric: the principal axis is the rows
    v = np.zeros((30,) + mask.shape)
    v[:8, 40:55] = mask[40:55] * 2.0
    v[8:22] = mask * 1.0
    v[22:, :25] = mask[:25] * 3.0
    expect = _arch(mask)
    for st in (v, v[:, ::-1]):
        m = V.stance_metrics(V.plate_stance(st), P5, 100.0)
        for k in ("arch_index", "chippaux_smirak", "toe_fraction"):
            assert m[k] == pytest.approx(expect[k], rel=1e-12), k
    assert expect["arch_index"] == pytest.approx(75 / 435)


def test_arch_index_rejects_an_empty_footprint():
    with pytest.raises(ValueError, match="empty|non-empty"):
        _arch(np.zeros((10, 10), dtype=bool))


def _check_toe_rule(src, min_found):
    # the automatic toe line finds the toes of real prints and cuts a toe-sized share
    # (toes and their pads are roughly 10-25 % of a footprint's area)
    ms = src.metrics()
    found = np.array([m["toes_found"] for m in ms])
    assert found.mean() >= min_found, src.name
    frac = np.array([m["toe_fraction"] for m in ms])[found]
    assert np.all((frac > 0.05) & (frac < 0.35)), (src.name, frac.min(), frac.max())
    ai = np.array([m["arch_index"] for m in ms])
    assert np.all((ai >= 0) & (ai < 0.4)), src.name


@pytest.mark.shared
def test_toe_rule_on_real_in_shoe_prints(fscan_dir):
    _check_toe_rule(V.fscan_stances(fscan_dir / "FrasP01L.asf"), 1.0)


def test_toe_rule_on_real_barefoot_prints(barefoot):
    _check_toe_rule(barefoot, 0.95)


@pytest.mark.shared
@pytest.mark.parametrize("metric", V.ARCH_METRICS)
def test_arch_rows_can_fail_and_report_the_literature(table_barefoot, barefoot, metric):
    row = table_barefoot[metric]
    lo, hi = (float(x) for x in row["tolerance"].split(".."))
    med = V.subject_medians(barefoot.metrics(), barefoot.groups, metric)
    v = np.array(list(med.values()))
    m = V.REAL_MARGIN * np.median(v)
    # the module's rule, clipped to the index's floor 0 only
    assert (lo, hi) == pytest.approx((max(0.0, v.min() - m), v.max() + m), abs=6e-4)
    # a print as full at the arch as at the forefoot (a flat foot) fails the row
    flat = _arch(_rect_foot(mid_cols=slice(3, 18)))
    assert flat[metric] > hi
    # the literature range is shown beside the bound, never merged into it
    a, b, src = V.ARCH_LITERATURE[metric]
    assert row["literature"] == f"{a:.3g}..{b:.3g}"
    assert row["in_literature"] == (a <= row["simulated"] <= b)
    assert src.split(" (")[0] in row["reference"] and src.split(" (")[0] in row["basis"]
    if lo == 0.0:
        assert "only a too full arch can fail" in row["basis"]


# -- quiet standing --------------------------------------------------------------------

def _sway_motion(seconds=60.0, rate=60.0):
    """Ankle-strategy sway: the body above the ankles tilts, the feet stay flat."""
    sk = common_skeleton(1.75)
    T = int(seconds * rate)
    t = np.arange(T) / rate
    # two components in the band of quiet standing (Prieto 1996): 0.2 and 0.45 Hz
    theta = 0.0045 * np.sin(2 * np.pi * 0.2 * t) + 0.003 * np.sin(2 * np.pi * 0.45 * t + 1.0)
    R = Rotation.from_rotvec(np.outer(theta, [1.0, 0.0, 0.0]))
    rv = np.zeros((T, sk.n_joints, 3))
    rv[:, 0, 0] = theta
    for s in ("l", "r"):
        rv[:, sk.index(f"ankle_{s}"), 0] = -theta
    rest = sk.rest_positions()
    pelvis = sk.offsets[0]
    ankle_mid = np.array([0.0, pelvis[1] + rest[sk.index("ankle_l"), 1], 0.0])
    root = ankle_mid + R.apply(np.tile(pelvis - ankle_mid, (T, 1)))
    return Motion(sk, Rotation.from_rotvec(rv), root, rate, name="quiet sway"), t


def _prieto_mfreq_ap(x, rate):
    """Prieto et al. 1996 mean frequency (AP): TOTEX / (4 sqrt(2) MDIST T)."""
    x = x - x.mean()
    totex = np.abs(np.diff(x)).sum()
    mdist = np.abs(x).mean()
    return totex / (4 * np.sqrt(2) * mdist * (x.size / rate))


def test_quiet_standing_cop_follows_the_pendulum_and_the_pad_resolves_it():
    m, t = _sway_motion()
    sim = simulate_pad(m, PAPER_PAD, PadModelParams(), rng=3, placement=PadPlacement.identity(PAPER_PAD))
    # expected: inverted pendulum on the COM of the segment table (independent of the simulator's stages)
    com = center_of_mass(m.positions(), m.skeleton)
    acc = np.gradient(np.gradient(com[:, 2], 1 / 60.0), 1 / 60.0)
    expect = com[:, 2] - com[:, 1] * acc / 9.81
    idx = np.arange(len(sim)) * 5 + 2
    inner = slice(12, -12)
    gt = sim.cop[inner, 1]
    ex = expect[idx][inner]
    assert np.sqrt(np.mean((gt - ex) ** 2)) < 0.3e-3  # model COP = pendulum within 0.3 mm RMS
    # realistic size and frequency (Prieto 1996: AP RMS ~4-8 mm, mean frequency ~0.2-0.6 Hz)
    rms = np.sqrt(np.mean((gt - gt.mean()) ** 2))
    assert 0.004 < rms < 0.008
    assert 0.2 < _prieto_mfreq_ap(gt, 12.0) < 0.6
    # the COP amplifies the COM sway (the pendulum's h w^2 / g), more at 0.45 than at 0.2 Hz
    com_rms = np.std(com[idx][inner, 2])
    assert rms > 1.1 * com_rms
    # the pad (12.7 mm sensels, 8-bit levels, noise) resolves it: centroid of the read image
    kpa = sim.pressure.kpa()
    Z = np.broadcast_to(PAPER_PAD.sensel_z()[:, None], PAPER_PAD.shape)
    pad_cop = (kpa * Z).sum(axis=(1, 2)) / kpa.sum(axis=(1, 2))
    pc = pad_cop[inner]
    assert np.corrcoef(pc, gt)[0, 1] > 0.98
    assert np.std(pc) == pytest.approx(np.std(gt), rel=0.1)
