"""Tests of footsee.features: feet, COP, areas, Hu moments, ankles (paper §4.2)."""

from __future__ import annotations

from decimal import Decimal, getcontext

import numpy as np
import pytest
from scipy import ndimage
from skimage.measure import moments_central, moments_hu, moments_normalized

from footsee.errors import ValidationError
from footsee.features import (
    HU_SOURCES,
    LOAD_NAMES,
    OFFSET_NAMES,
    VECTOR_NAMES,
    FeatureParams,
    FeatureSet,
    avatar_ankle_on_pad,
    batch_step,
    extract_features,
    hu_moments,
    initial_state,
    scale_hu,
    segment_frame,
    step,
)
from footsee.pressure import PadSpec, PressureSequence

SPEC = PadSpec()
ARRAYS = ("vector", "cop", "cop_valid", "labels", "foot_present", "foot_cop", "areas",
          "ankle", "ankle_cell", "ankle_valid", "hu_raw")


# -- synthetic footprints ------------------------------------------------------

def ellipse(shape, center, radii, peak=120.0, angle=0.0):
    """A smooth elliptical blob (levels as float): paraboloid cap, 0 outside the ellipse."""
    r, c = np.mgrid[:shape[0], :shape[1]].astype(float)
    ca, sa = np.cos(angle), np.sin(angle)
    dr, dc = r - center[0], c - center[1]
    u = (ca * dr + sa * dc) / radii[0]
    v = (-sa * dr + ca * dc) / radii[1]
    q = u * u + v * v
    return np.where(q < 1.0, 1.0 + (peak - 1.0) * (1.0 - q), 0.0)


def footprint(shape, heel, scale=1.0, angle=0.0):
    """A smooth, asymmetric foot-like pressure image (float), heel at ``heel`` (row, col), toes towards row 0.

    ``scale`` is in sensels per 12.7 mm (2.54 for a 5 mm pad); ``angle`` rotates it (radians).
    """
    r, c = np.mgrid[:shape[0], :shape[1]].astype(float)
    ca, sa = np.cos(angle), np.sin(angle)
    dr, dc = r - heel[0], c - heel[1]
    u = -(ca * dr + sa * dc) / scale  # forward (towards row 0), sensels of 12.7 mm
    v = (-sa * dr + ca * dc) / scale

    def g(cu, cv, su, sv, a):
        return a * np.exp(-0.5 * (((u - cu) / su) ** 2 + ((v - cv) / sv) ** 2))

    p = g(3.5, 0.0, 2.0, 1.2, 140) + g(8.5, 1.3, 3.2, 0.8, 45) + g(14.0, -0.3, 1.8, 1.6, 110) + g(17.8, -0.7, 1.0, 1.3, 55)
    return np.where(p > 2.0, p, 0.0)


def levels(img):
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


# -- Hu moments ----------------------------------------------------------------

def _skimage_hu(img):
    return moments_hu(moments_normalized(moments_central(img, order=3), 3))


@pytest.mark.parametrize("source", HU_SOURCES)
def test_hu_equals_skimage(source):
    rng = np.random.default_rng(7)
    for k in range(4):
        img = levels(footprint(SPEC.shape, (40 + k, 25 + 3 * k), angle=0.2 * k)
                     + ellipse(SPEC.shape, (35, 55), (9, 4), 90, 0.3 * k)).astype(float)
        img[img > 0] += rng.integers(0, 20, int((img > 0).sum()))
        if source == "contact":
            ref_img = (img > 0).astype(float)
        elif source == "relative":
            ref_img = img / ((img ** 2).sum() / img.sum())
        else:
            ref_img = img
        ref = _skimage_hu(ref_img)
        got = hu_moments(img, source)
        np.testing.assert_allclose(got[:6], ref[:6], rtol=1e-9)
        # Hu 7 is a difference of large terms: compare at the scale of those terms
        np.testing.assert_allclose(got[6], ref[6], rtol=1e-9, atol=1e-9 * ref[2] * ref[3])


def test_hu_exact_reference():
    """Against 60-digit Decimal arithmetic of the textbook definitions (hand-checkable)."""
    getcontext().prec = 60
    img = np.zeros((9, 11))
    img[1:7, 2:5] = [[3, 9, 1], [4, 8, 2], [7, 7, 7], [1, 5, 9], [2, 2, 0], [6, 1, 3]]
    img[4:8, 7:10] = [[5, 1, 1], [2, 8, 0], [0, 4, 4], [1, 0, 9]]
    r, c = np.nonzero(img)
    v = [Decimal(int(x)) for x in img[r, c]]
    N = sum(v)
    rb = sum(x * int(a) for x, a in zip(v, r)) / N
    cb = sum(x * int(b) for x, b in zip(v, c)) / N

    def nu(p, q):
        mu = sum(x * (int(a) - rb) ** p * (int(b) - cb) ** q for x, a, b in zip(v, r, c))
        return mu / (N ** (1 + (p + q) // 2) * (N.sqrt() if (p + q) % 2 else 1))

    n20, n02, n11, n30, n03, n21, n12 = (nu(*k) for k in ((2, 0), (0, 2), (1, 1), (3, 0), (0, 3), (2, 1), (1, 2)))
    A, B, S, T = n30 - 3 * n12, 3 * n21 - n03, n30 + n12, n21 + n03
    exact = [n20 + n02, (n20 - n02) ** 2 + 4 * n11 ** 2, A ** 2 + B ** 2, S ** 2 + T ** 2,
             A * S * (S ** 2 - 3 * T ** 2) + B * T * (3 * S ** 2 - T ** 2),
             (n20 - n02) * (S ** 2 - T ** 2) + 4 * n11 * S * T,
             B * S * (S ** 2 - 3 * T ** 2) - A * T * (3 * S ** 2 - T ** 2)]
    np.testing.assert_allclose(hu_moments(img, "pressure"), [float(x) for x in exact], rtol=1e-12)


def _pad_frame(img):
    f = np.zeros(SPEC.shape, dtype=np.uint8)
    f[: img.shape[0], : img.shape[1]] = img
    return f


@pytest.mark.parametrize("source", HU_SOURCES)
def test_hu_exactly_invariant_to_integer_shifts(source):
    base = levels(footprint(SPEC.shape, (45, 30), angle=0.15) + ellipse(SPEC.shape, (38, 52), (10, 4), 80, 0.2))
    shifted = [base] + [np.roll(np.roll(base, dr, 0), dc, 1) for dr, dc in ((-7, 3), (5, -12), (-13, 17))]
    assert all(s.sum() == base.sum() for s in shifted)  # nothing wrapped around
    # independent stances, not a stream (a stream would carry the labels over)
    fs = [extract_features(f[None], SPEC, FeatureParams(hu_source=source)) for f in shifted]
    for t in range(1, len(shifted)):
        np.testing.assert_array_equal(fs[t].hu_raw, fs[0].hu_raw)
        np.testing.assert_array_equal(fs[t].vector[:, 2:], fs[0].vector[:, 2:])


@pytest.mark.parametrize("source", HU_SOURCES)
def test_hu_exactly_invariant_to_rot90(source):
    foot = levels(footprint((40, 40), (30, 18), angle=0.25))
    foot[10:14, 28:31] += 30  # an off-axis island keeps the blob asymmetric
    frames = []
    for k in range(4):
        f = np.zeros(SPEC.shape, dtype=np.uint8)
        f[12:52, 20:60] = np.rot90(foot, k)
        frames.append(f)
    # a box larger than the blob in every orientation: one foot holds it all
    params = FeatureParams(hu_source=source, box_length=0.6, box_width=0.6)
    fs = extract_features(np.stack(frames), SPEC, params)
    assert np.all(fs.labels.astype(bool) == (np.stack(frames) > 0))  # the whole blob is used
    for k in range(1, 4):
        np.testing.assert_array_equal(fs.hu_raw[k, :6], fs.hu_raw[0, :6])
        np.testing.assert_allclose(fs.hu_raw[k, 6], fs.hu_raw[0, 6], rtol=1e-12)
    # hu_moments on arbitrary (non-pad) shapes too
    np.testing.assert_array_equal(hu_moments(np.rot90(frames[0]), source)[:6], fs.hu_raw[0, :6])


def _check_close(h, h0):
    """5 % for Hu 1-3; same sign and within 0.1 decades (factor 1.26) for Hu 4-6."""
    np.testing.assert_allclose(h[:3], h0[:3], rtol=0.05)
    assert np.all(np.sign(h[3:6]) == np.sign(h0[3:6]))
    np.testing.assert_allclose(np.log10(np.abs(h[3:6])), np.log10(np.abs(h0[3:6])), atol=0.1)


@pytest.mark.parametrize("source", ["pressure", "relative"])
def test_hu_nearly_invariant_to_rotation_and_zoom(source):
    """A smooth footprint on a 5 mm pad (~50 x 20 sensels).

    At the paper's 12.7 mm a foot spans only ~20 x 8 sensels and resampling
    moves Hu 3 by up to ~5-17 % and Hu 5 by up to a factor ~3; the binary
    contact image converges more slowly (Hu 3 within ~9 % at 5 mm).
    """
    pitch = 0.005
    n = int(round(0.81 / pitch))
    shape = (n, n)
    s = 0.0127 / pitch
    base = footprint(shape, (0.7 * n, 0.5 * n), scale=s, angle=0.2)
    h0 = hu_moments(base, source)
    for ang in (17, 45, 71, 128, 200):
        r = ndimage.rotate(base, ang, reshape=False, order=1)
        r[r < 2] = 0
        _check_close(hu_moments(r, source), h0)
    for z in (0.8, 1.3, 1.6):
        r = ndimage.zoom(base, z, order=1)
        r[r < 2] = 0
        _check_close(hu_moments(r, source), h0)


def test_hu_pressure_unit_dependence():
    """Raw-level Hu 1..6 scale as c^-1, -2, -3, -3, -6, -4 (MANIFEST.md); the other sources are unit-free."""
    img = levels(footprint(SPEC.shape, (40, 30), angle=0.3) + ellipse(SPEC.shape, (36, 52), (9, 4), 70)).astype(float)
    c = 3.0
    np.testing.assert_allclose(hu_moments(c * img, "pressure")[:6],
                               hu_moments(img, "pressure")[:6] * c ** -np.array([1.0, 2, 3, 3, 6, 4]), rtol=1e-10)
    for src in ("relative", "contact"):
        np.testing.assert_allclose(hu_moments(c * img, src), hu_moments(img, src), rtol=1e-10)


def test_scale_hu():
    h = np.array([0.0, 1e-26, -1e-26, 0.5, -3e-3, 2.0])
    s = scale_hu(h, "signed-log", eps=1e-2)
    np.testing.assert_allclose(s, np.sign(h) * np.log10(1 + np.abs(h) / 1e-2))
    assert s[0] == 0 and abs(s[1]) < 1e-20 and s[1] == -s[2]  # continuous and odd through 0
    assert np.all(np.diff(scale_hu(np.linspace(-1, 1, 101))) > 0)  # monotonic
    np.testing.assert_array_equal(scale_hu(h, "raw"), h)
    with pytest.raises(ValidationError):
        scale_hu(h, "log")


def test_raw_hu_kept_and_scaling_parameter():
    f = levels(footprint(SPEC.shape, (45, 25)) + footprint(SPEC.shape, (44, 55)))[None]
    raw = extract_features(f, SPEC, FeatureParams(hu_scaling="raw"))
    lg = extract_features(f, SPEC, FeatureParams(hu_scaling="signed-log", hu_log_eps=1e-3))
    np.testing.assert_array_equal(raw.hu_raw, lg.hu_raw)
    np.testing.assert_array_equal(raw.hu, raw.hu_raw[:, :6])
    np.testing.assert_allclose(lg.hu, scale_hu(lg.hu_raw[:, :6], "signed-log", 1e-3))
    assert lg.hu.shape == (1, 6) and lg.vector.shape == (1, len(VECTOR_NAMES) + len(LOAD_NAMES) + len(OFFSET_NAMES))


# -- segmentation and labels ---------------------------------------------------

def test_two_feet_labelled_left_right_and_noise_ignored():
    left = levels(ellipse(SPEC.shape, (35, 25), (10, 4), 150))
    right = levels(ellipse(SPEC.shape, (30, 56), (10, 4), 120))
    f = left + right
    f[5, 75] = 200  # an isolated noise spike, the highest sensel of the frame
    f[60, 2:4] = 9  # a small noise patch
    fs = extract_features(f[None], SPEC)
    lab = fs.labels[0]
    np.testing.assert_array_equal(lab == 1, left > 0)
    np.testing.assert_array_equal(lab == 2, right > 0)
    np.testing.assert_allclose(fs.areas[0], [(left > 0).sum() * SPEC.sensel_area, (right > 0).sum() * SPEC.sensel_area])
    np.testing.assert_array_equal(fs.vector[0, 2:4], fs.areas[0])
    for k, img in enumerate((left, right)):
        r, c = np.nonzero(img)
        w = img[r, c].astype(float)
        x, z = SPEC.cell_to_world((w * r).sum() / w.sum(), (w * c).sum() / w.sum())
        np.testing.assert_allclose(fs.foot_cop[0, k], [x, z], rtol=1e-12)
    both = (left + right).astype(float)
    r, c = np.nonzero(both)
    x, z = SPEC.cell_to_world((both[r, c] * r).sum() / both.sum(), (both[r, c] * c).sum() / both.sum())
    np.testing.assert_allclose(fs.cop[0], [x, z], rtol=1e-12)
    np.testing.assert_array_equal(fs.hu_raw[0], hu_moments(both, "relative"))  # noise takes no part


def test_box_placement_keeps_toes_when_peak_is_at_the_heel():
    """A long foot whose peak is at the heel: a box centred on the peak would cut the toes off."""
    foot = levels(footprint(SPEC.shape, (50, 30)))
    fs = extract_features(foot[None], SPEC, FeatureParams(min_foot_sensels=1))
    rows = np.nonzero(foot.any(axis=1))[0]
    assert 12 < np.ptp(rows) + 1 <= 24  # longer than half the box
    np.testing.assert_array_equal(fs.labels[0] > 0, foot > 0)


def test_foot_in_pieces_is_one_foot():
    """Heel and forefoot apart at the pad's resolution (peak at the heel): one foot, and the light
    other foot is still found (not the heavy foot's forefoot as a second foot)."""
    f = np.zeros(SPEC.shape, dtype=np.uint8)
    f[21:35, 46:52] = 60   # right forefoot, rows 21..34
    f[36:43, 45:50] = 90   # right heel, rows 36..42 (row 35 empty): the peak
    f[22:43, 28:34] = 20   # a lightly loaded left foot
    lab, _ = segment_frame(f, SPEC)
    np.testing.assert_array_equal(lab == 2, (f > 0) & (np.arange(SPEC.cols) >= 40)[None, :])
    np.testing.assert_array_equal(lab == 1, (f > 0) & (np.arange(SPEC.cols) < 40)[None, :])


def _two_blocks(b_c0):
    f = np.zeros(SPEC.shape, dtype=np.uint8)
    f[22:40, 30:38] = 100  # foot A, 18 x 8 sensels
    f[22:40, 37] = 120     # its peak column (first peak sensel: row 22, col 37)
    f[17:20, 31:34] = 40   # A's detached toes (rows 20-21 empty)
    f[28:50, b_c0:b_c0 + 8] = 60  # foot B, lighter
    return f


def test_box_does_not_swallow_other_foot_and_keeps_detached_toes():
    """Box rule: A's box is rows 16..39 x cols 30..39 (the max-mass box containing the seed
    nearest centred on it). B (cols 39..46) pokes into it with 12 of its 176 sensels."""
    f = _two_blocks(39)
    lab, _ = segment_frame(f, SPEC)
    a = np.zeros(SPEC.shape, bool)
    a[22:40, 30:38] = True
    a[17:20, 31:34] = True
    np.testing.assert_array_equal(lab == 1, a)  # A has the smaller mean column: left
    np.testing.assert_array_equal(lab == 2, (f > 0) & ~a)


def _touching_blocks():
    f = _two_blocks(38)
    f[28:50, 38:46] = 0
    f[22:40, 38:46] = 60  # B touches A side by side: one component
    return f


def test_box_rule_alone_cuts_touching_feet():
    """segmentation="box": the part of B inside A's box goes to A (the paper's rule alone)."""
    f = _touching_blocks()
    lab, _ = segment_frame(f, SPEC, FeatureParams(segmentation="box"))
    box = np.zeros(SPEC.shape, bool)
    box[16:40, 30:40] = True  # most mass of the merged blob, nearest centred on the seed (22, 37)
    np.testing.assert_array_equal(lab == 1, (f > 0) & box)
    np.testing.assert_array_equal(lab == 2, (f > 0) & ~box)


def test_touching_feet_are_split_by_the_nearer_foot():
    """The default re-split: after the box, A = cols 30..39 (+ toes), B = cols 40..45 (one blob, too
    wide for one foot: split sensel by sensel). Converged, by hand: A (the block + 9 toe sensels)
    has its centroid at (29.76, 33.41), B at (30.5, 41.5); col 37 is A's (column terms
    (3.59 / 10)**2 = 0.129 vs (4.5 / 10)**2 = 0.203), col 38 B's (0.211 vs 0.123), and the row
    terms (/ 24**2) differ by less than 0.03 on rows 22..39: each block is its own foot."""
    f = _touching_blocks()
    lab, _ = segment_frame(f, SPEC)
    a = np.zeros(SPEC.shape, bool)
    a[22:40, 30:38] = True
    a[17:20, 31:34] = True
    np.testing.assert_array_equal(lab == 1, a)
    np.testing.assert_array_equal(lab == 2, (f > 0) & ~a)


def test_pieces_of_a_foot_in_the_other_foot_box_go_to_their_foot():
    """Crossed feet close beside each other (as in a cross-over step): A heavy and compact; B light
    and in pieces, its forefoot and midfoot inside A's box. The box rule gives them to A; the
    re-split gives them back to B (B's pieces are nearer B's centroid once the strip moves)."""
    f = np.zeros(SPEC.shape, dtype=np.uint8)
    f[15:35, 54:59] = 100  # foot A, rows 15..34 x cols 54..58
    f[31, 56] = 160        # its peak: the first seed
    f[24:29, 47:52] = 15   # B's forefoot, cols 47..51: 3 of its 5 columns in A's box (cols 49..58)
    f[30:35, 49] = 10      # B's midfoot strip
    f[36:41, 44:48] = 20   # B's heel
    a = np.zeros(SPEC.shape, bool)
    a[15:35, 54:59] = True
    lab_box, _ = segment_frame(f, SPEC, FeatureParams(segmentation="box"))
    assert np.count_nonzero((lab_box == 2) & ~a) == 3 * 5 + 5  # cols 49..51 of the forefoot, the strip
    lab, _ = segment_frame(f, SPEC)
    np.testing.assert_array_equal(lab == 2, a)  # A is right of B: right
    np.testing.assert_array_equal(lab == 1, (f > 0) & ~a)


def test_split_leaves_feet_apart_as_the_box_found_them():
    """Feet apart: the re-split keeps every sensel the box gave a foot, and only adds to a foot the
    sensels of its own component that its box left out (a turned foot wider than the box)."""
    frames = _random_sequence(40, seed=5)
    box = extract_features(frames, SPEC, FeatureParams(segmentation="box", left_right="facing"))
    near = extract_features(frames, SPEC, FeatureParams(left_right="facing"))
    kept = box.labels > 0
    np.testing.assert_array_equal(near.labels[kept], box.labels[kept])
    added = (near.labels > 0) & ~kept
    assert 0 < added.sum() < 0.01 * kept.sum()
    for t in np.flatnonzero(added.any(axis=(1, 2))):
        comp, _ = ndimage.label(frames[t] > 0)
        for side in (1, 2):
            new = added[t] & (near.labels[t] == side)
            assert set(comp[new]) <= set(comp[box.labels[t] == side])  # its own component


def test_split_does_not_halve_a_turned_foot():
    """A foot turned 0.5 rad spans 15 columns, more than the box's 10: the box cuts its edge off and
    the peak of the rest makes that edge a second "foot" (the paper's rule). The component fits a
    foot box along its principal axes and the edge is all there is of that second foot, so the
    re-split leaves it as the box found it (two-means would otherwise halve the foot)."""
    f = levels(footprint(SPEC.shape, (45, 30), angle=0.5))
    assert np.ptp(np.nonzero(f.any(axis=0))[0]) + 1 == 15
    box, _ = segment_frame(f, SPEC, FeatureParams(segmentation="box"))
    assert 0 < (box == 1).sum() < 0.2 * (f > 0).sum()  # the cut edge
    lab, _ = segment_frame(f, SPEC)
    np.testing.assert_array_equal(lab, box)


def test_single_foot_keeps_label_of_nearest_foot():
    """Both feet on the right half of the pad; the right foot lifts: the remaining foot stays left."""
    left = levels(ellipse(SPEC.shape, (34, 47), (10, 4), 150))
    right = levels(ellipse(SPEC.shape, (31, 66), (10, 4), 120))
    seq = np.stack([left + right, left + right, left, left, np.zeros_like(left), left, left + right, right])
    fs = extract_features(seq, SPEC)
    lab = fs.labels
    for t in (0, 1, 6):
        assert (lab[t] == 1).sum() == (left > 0).sum() and (lab[t] == 2).sum() == (right > 0).sum()
    for t in (2, 3, 5):  # left alone, on the pad's right half
        assert np.all((lab[t] == 1) == (left > 0)) and not np.any(lab[t] == 2)
        assert fs.foot_present[t].tolist() == [True, False]
    assert not lab[4].any() and not fs.cop_valid[4]
    assert np.all((lab[7] == 2) == (right > 0))  # right alone: nearest the last right foot
    np.testing.assert_array_equal(fs.areas[2], [(left > 0).sum() * SPEC.sensel_area, 0.0])
    # with no history, a single foot is labelled by the half of the pad it is on
    lab0, _ = segment_frame(left, SPEC)
    assert set(np.unique(lab0)) == {0, 2}
    lab1, _ = segment_frame(np.roll(left, -30, axis=1), SPEC)
    assert set(np.unique(lab1)) == {0, 1}


def test_no_contact_frames_have_defined_features():
    z = np.zeros(SPEC.shape, dtype=np.uint8)
    noise = z.copy()
    noise.flat[np.arange(0, 12 * 421, 421)] = 30  # 12 isolated single sensels: more than MAX_SEEDS
    foot = levels(ellipse(SPEC.shape, (30, 30), (10, 4)))
    seq = np.stack([z, noise, foot, z, foot, foot])
    for source in HU_SOURCES:
        fs = extract_features(seq, SPEC, FeatureParams(hu_source=source))
        assert np.all(np.isfinite(fs.vector))
        for t in (0, 1, 3):
            assert not fs.cop_valid[t] and np.all(np.isnan(fs.cop[t])) and np.all(np.isnan(fs.foot_cop[t]))
            # the paper's 10 are 0; the load share is 0.5 (no side), the total load 0; the COP offset holds
            # the last loaded frame's (0 before any contact, and frame 2's foot is its own reference)
            np.testing.assert_array_equal(fs.vector[t], np.r_[np.zeros(10), 0.5, 0.0, 0.0, 0.0])
            np.testing.assert_array_equal(fs.hu_raw[t], np.zeros(7))
            assert not fs.labels[t].any() and not fs.ankle_valid[t].any()
        np.testing.assert_array_equal(fs.foot_force[[0, 1, 3]], 0.0)
        # velocity 0 when a frame or its predecessor has no contact
        np.testing.assert_array_equal(fs.vector[[2, 4], :2], 0.0)
        assert fs.cop_valid[5] and np.all(fs.vector[5, :2] == 0.0)  # static foot


# -- COP velocity ----------------------------------------------------------------

@pytest.mark.parametrize("spec", [SPEC, PadSpec(pitch=0.00635, rows=128, cols=160, rate=24.0)])
def test_cop_velocity_of_blob_moving_at_known_speed(spec):
    blob = levels(ellipse((21, 11), (10, 5), (9, 4), 140))
    T = 9
    frames = np.zeros((T,) + spec.shape, dtype=np.uint8)
    dr, dc = 2, -1  # sensels per frame: towards the back (-z) and to the user's left (+x)
    for t in range(T):
        r0, c0 = 10 + dr * t, 40 + dc * t
        frames[t, r0:r0 + 21, c0:c0 + 11] = blob
    fs = extract_features(frames, spec)
    v = fs.cop_velocity
    np.testing.assert_array_equal(v[0], [0.0, 0.0])
    vx, vz = -dc * spec.pitch * spec.rate, -dr * spec.pitch * spec.rate
    np.testing.assert_allclose(v[1:], np.tile([vx, vz], (T - 1, 1)), rtol=1e-9)
    # the same through the COP itself: finite differences at the pad rate
    np.testing.assert_allclose(np.diff(fs.cop, axis=0) * spec.rate, v[1:], rtol=1e-12)


# -- ankle ---------------------------------------------------------------------

def test_ankle_is_rounded_centroid_of_rear_three_rows():
    f = np.zeros(SPEC.shape, dtype=np.uint8)
    f[20:39, 29:37] = 80   # rows 20..38
    f[39, 30:36] = 50      # rear rows: 39 (cols 30..35), 40 (31..34), 41 (32..34)
    f[40, 31:35] = 50
    f[41, 32:35] = 50
    # by hand: 6 + 4 + 3 = 13 sensels; rows (39*6 + 40*4 + 41*3) / 13 = 517 / 13 = 39.77 -> 40;
    # cols (195 + 130 + 99) / 13 = 424 / 13 = 32.6 -> 33
    fs = extract_features(f[None], SPEC)
    k = int(fs.labels[0][f > 0][0]) - 1
    assert fs.ankle_valid[0, k] and not fs.ankle_valid[0, 1 - k]
    np.testing.assert_array_equal(fs.ankle_cell[0, k], [40.0, 33.0])
    np.testing.assert_allclose(fs.ankle[0, k], SPEC.cell_to_world(40.0, 33.0))
    assert np.all(np.isnan(fs.ankle_cell[0, 1 - k])) and np.all(np.isnan(fs.ankle[0, 1 - k]))
    # avatar ankle projected back onto the pad lands on the same sensel
    x, z = fs.ankle[0, k]
    np.testing.assert_allclose(avatar_ankle_on_pad([x, z], SPEC), (40.0, 33.0), atol=1e-9)
    np.testing.assert_allclose(avatar_ankle_on_pad([[x, 0.08, z]], SPEC, rounded=True), ([40.0], [33.0]))


def test_ankle_ignores_a_noise_island_behind_the_heel():
    """The foot of the test above plus one noise sensel two rows behind its heel, inside the foot's
    box (rows 20..43): the sensel is an island of the foot (area, COP, Hu) but not part of its body,
    so the rear rows and the ankle stay (40, 33); counted, it would make row 43 the rear-most row
    and the ankle (42, 33) (rows 41..43: (41*3 + 43) / 4 = 41.5 -> 42)."""
    f = np.zeros(SPEC.shape, dtype=np.uint8)
    f[20:39, 29:37] = 80
    f[39, 30:36] = 50
    f[40, 31:35] = 50
    f[41, 32:35] = 50
    f[43, 33] = 7
    fs = extract_features(f[None], SPEC)
    k = int(fs.labels[0][20, 30]) - 1
    assert fs.labels[0][43, 33] == k + 1  # swallowed by the box: part of the foot
    np.testing.assert_allclose(fs.areas[0, k], (f > 0).sum() * SPEC.sensel_area)
    np.testing.assert_array_equal(fs.ankle_cell[0, k], [40.0, 33.0])
    # an island of min_foot_sensels sensels is body
    fs1 = extract_features(f[None], SPEC, FeatureParams(min_foot_sensels=1))
    np.testing.assert_array_equal(fs1.ankle_cell[0, k], [42.0, 33.0])


def test_ankle_of_elliptical_feet_and_full_contact_rule():
    left = levels(ellipse(SPEC.shape, (32, 24), (10.6, 4.2), 150, 0.1))
    right = levels(ellipse(SPEC.shape, (30, 55), (5, 4), 150))  # 10 rows < 0.7 * 24: not in full contact
    fs = extract_features((left + right)[None], SPEC)
    m = left > 0
    rows = np.nonzero(m.any(axis=1))[0]
    assert np.ptp(rows) + 1 >= 0.7 * 24
    rr, cc = np.nonzero(m & (np.arange(SPEC.rows)[:, None] >= rows.max() - 2))
    expected = np.floor(np.array([rr.mean(), cc.mean()]) + 0.5)
    np.testing.assert_array_equal(fs.ankle_cell[0, 0], expected)
    assert fs.ankle_valid[0].tolist() == [True, False]
    # a lower threshold makes the short foot count as full contact
    fs2 = extract_features((left + right)[None], SPEC, FeatureParams(full_contact_fraction=0.3))
    assert fs2.ankle_valid[0].tolist() == [True, True]


# -- streaming == batch ----------------------------------------------------------

def _random_sequence(T=100, seed=3):
    rng = np.random.default_rng(seed)
    out = np.zeros((T,) + SPEC.shape, dtype=np.uint8)
    lon, ron = True, True
    for t in range(T):
        if rng.random() < 0.15:
            lon = not lon
        if rng.random() < 0.15:
            ron = not ron
        img = np.zeros(SPEC.shape)
        if lon:
            img += footprint(SPEC.shape, (44 + 3 * np.sin(t / 6), 22 + 4 * np.sin(t / 9)), angle=0.1 + 0.1 * np.sin(t / 4))
        if ron:
            img += footprint(SPEC.shape, (40 + 4 * np.cos(t / 5), 50 + 6 * np.sin(t / 11)), angle=-0.2)
        img *= rng.uniform(0.7, 1.3)
        noise = rng.random(SPEC.shape) < 0.002
        img[noise] += rng.uniform(1, 60, noise.sum())
        out[t] = levels(img)
    return out


@pytest.mark.parametrize("source,seq,left_right", [(s, "random", "continuity") for s in HU_SOURCES]
                         + [("relative", "random", "facing"), ("relative", "crossing", "continuity")])
def test_streaming_equals_batch(source, seq, left_right):
    if seq == "random":
        frames = _random_sequence()
    else:  # the touching cross-over, three times, with a frame off the pad between
        cross = _crossing_touching()[0]
        frames = np.concatenate([cross, np.zeros_like(cross[:1])] * 3)
    params = FeatureParams(hu_source=source, left_right=left_right)
    fs = extract_features(frames, SPEC, params)
    assert fs.foot_present.any(axis=0).all() and (~fs.cop_valid).any()  # feet appear and disappear
    assert (fs.foot_present.sum(axis=1) == 1).any()
    state = initial_state(SPEC, params)
    outs = []
    for f in frames:
        state, o = step(state, f)
        outs.append(o)
    assert state.n_frames == len(frames)
    if left_right == "continuity" and outs[-1].labels.any():  # the memory of the last frame's labels
        np.testing.assert_array_equal(state.previous_labels, outs[-1].labels)
    else:  # none kept by the facing rule or after a frame with no foot
        assert state.prev_labels is None
    streamed = FeatureSet.from_frames(outs, SPEC, params)
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(streamed, name), getattr(fs, name), err_msg=name)
    # batch_step threads the state: two chunks == one batch (crossing: cut in the crossed stance)
    s1, a = batch_step(initial_state(SPEC, params), frames[:37])
    s2, b = batch_step(s1, frames[37:])
    assert s2 == state
    for name in ARRAYS:
        np.testing.assert_array_equal(np.concatenate([getattr(a, name), getattr(b, name)]), getattr(fs, name),
                                      err_msg=name)
    m = len(frames) // 2
    assert fs.frame(m).cop_valid == bool(fs.cop_valid[m])
    np.testing.assert_array_equal(fs.frame(m).vector, outs[m].vector)


def test_step_is_pure():
    frames = _random_sequence(6)
    s0 = initial_state(SPEC)
    s1, o1 = step(s0, frames[0])
    s1b, o1b = step(s0, frames[0])
    assert s0 == initial_state(SPEC) and s1 == s1b
    np.testing.assert_array_equal(o1.vector, o1b.vector)
    with pytest.raises(ValueError):
        o1.vector[0] = 1.0  # read-only


# -- other pads, inputs, parameters ------------------------------------------------

def test_other_pad_spec():
    spec = PadSpec(rows=160, cols=200, pitch=0.005, rate=50.0)
    params = FeatureParams()
    assert params.box_cells(spec) == (60, 26) and params.box_cells(SPEC) == (24, 10)
    s = 0.0127 / 0.005
    img = footprint(spec.shape, (120, 60), scale=s) + footprint(spec.shape, (110, 140), scale=s)
    fs = extract_features(levels(img)[None], spec, params)
    assert fs.foot_present[0].all() and fs.ankle_valid[0].all()
    np.testing.assert_allclose(fs.areas[0].sum(), (img >= 0.5).sum() * spec.sensel_area)
    assert fs.labels.shape == (1, 160, 200)


def test_inputs_and_validation():
    frames = _random_sequence(5)
    seq = PressureSequence.from_array(frames, SPEC)
    a, b = extract_features(seq), extract_features(frames.astype(float), SPEC)
    np.testing.assert_array_equal(a.vector, b.vector)
    with pytest.raises(ValidationError):
        extract_features(frames[:, :10], SPEC)
    with pytest.raises(ValidationError):
        extract_features(frames.astype(float) + 0.5, SPEC)
    with pytest.raises(ValidationError):
        step(initial_state(SPEC), frames[0, :, :20])
    for bad in (dict(box_length=0), dict(full_contact_fraction=1.5), dict(hu_source="binary"),
                dict(hu_scaling="log"), dict(connectivity=3), dict(min_foot_sensels=0), dict(hu_log_eps=-1.0),
                dict(segmentation="watershed"), dict(left_right="track"), dict(max_cross_width=0.0)):
        with pytest.raises(ValidationError):
            FeatureParams(**bad)
    assert FeatureParams().log_eps == 1e-2 and FeatureParams(hu_source="pressure").log_eps == 1e-7
    assert FeatureParams(hu_log_eps=1e-5).log_eps == 1e-5
    with pytest.raises(ValidationError):
        avatar_ankle_on_pad(np.zeros(4), SPEC)
    with pytest.raises(ValidationError):
        segment_frame(frames[0], SPEC, prev_labels=np.zeros((3, 3), dtype=np.int8))


def _cross_over(across_heel):
    """Both feet down, the right foot lifts and lands across, left of the left foot (a cross-over
    step, as in step/right/left), then the left foot lifts and the right one stays."""
    left = levels(footprint(SPEC.shape, heel=(44, 34)))
    right_home = footprint(SPEC.shape, heel=(44, 48))
    right_across = levels(footprint(SPEC.shape, heel=across_heel))
    frames = [levels(footprint(SPEC.shape, heel=(44, 34)) + right_home)] * 3 + [left] * 4 \
        + [left + right_across] * 3 + [right_across] * 2
    return np.stack(frames), left > 0, right_across > 0


def test_cross_over_step_keeps_foot_labels():
    # landing 9 columns (0.114 m) left of the left foot, not touching it
    frames, left, right = _cross_over((30, 25))
    assert ndimage.label(frames[8] > 0)[1] == 2
    fs = extract_features(frames, SPEC)
    for t in (3, 7, 8, 9):
        np.testing.assert_array_equal(fs.labels[t] == 1, left)
    for t in (7, 8, 9, 10, 11):  # the crossed right foot, also alone once the left has lifted
        np.testing.assert_array_equal(fs.labels[t] == 2, right)
    assert fs.foot_present[10].tolist() == [False, True]
    # the paper's facing rule labels the crossed feet by column instead
    facing = extract_features(frames, SPEC, FeatureParams(left_right="facing"))
    np.testing.assert_array_equal(facing.labels[7] == 1, right)
    np.testing.assert_array_equal(facing.labels[:7], fs.labels[:7])


def test_cross_over_wider_than_max_cross_width():
    """Crossed 14 columns (0.178 m) apart: taken for a wrong labelling from the second frame on
    (the way back, as the facing rule would), unless max_cross_width allows that wide a crossing."""
    frames, left, right = _cross_over((30, 20))
    fs = extract_features(frames, SPEC)
    np.testing.assert_array_equal(fs.labels[7] == 2, right)  # the landing frame: continuity
    np.testing.assert_array_equal(fs.labels[8] == 1, right)  # then facing order
    wide = extract_features(frames, SPEC, FeatureParams(max_cross_width=0.2))
    for t in (7, 8, 9):
        np.testing.assert_array_equal(wide.labels[t] == 2, right)
        np.testing.assert_array_equal(wide.labels[t] == 1, left)


def _crossing_touching(gap_col=58):
    """A cross-over step whose feet touch: the left foot lands in front of and beside the right one
    (heels 7 rows and ``gap_col - 50`` columns apart, one component). Returns frames and truth
    (the foot whose own footprint is the larger at each loaded sensel)."""
    lh, rh = footprint(SPEC.shape, heel=(44, 30)), footprint(SPEC.shape, heel=(44, 50))
    lx = footprint(SPEC.shape, heel=(37, gap_col))
    z = np.zeros(SPEC.shape)
    pairs = [(lh, rh)] * 2 + [(z, rh)] * 2 + [(lx, rh)] * 3 + [(lx, z)] * 2 + [(lx, rh)] * 2 + [(z, rh)] * 2 \
        + [(lh, rh)] * 2
    frames = np.stack([levels(a + b) for a, b in pairs])
    truth = np.stack([np.where(f > 0, np.where(a >= b, 1, 2), 0) for f, (a, b) in zip(frames, pairs)])
    return frames, truth


def _agreement(labels, truth):
    return np.array([(lab[t > 0] == t[t > 0]).mean() for lab, t in zip(labels, truth)])


def test_cross_over_step_with_touching_feet():
    frames, truth = _crossing_touching()
    assert ndimage.label(frames[5] > 0)[1] == 1  # the crossed feet are one blob
    fs = extract_features(frames, SPEC)
    agree = _agreement(fs.labels, truth)
    assert agree.min() >= 0.97, agree
    np.testing.assert_array_equal(agree[:4], 1.0)
    # each ingredient alone fails: the box cuts the blob, the facing rule swaps the crossed feet
    box = _agreement(extract_features(frames, SPEC, FeatureParams(segmentation="box")).labels, truth)
    facing = _agreement(extract_features(frames, SPEC, FeatureParams(left_right="facing")).labels, truth)
    assert box[4:7].max() < 0.8 and facing[4:7].max() < 0.1


def test_wrong_first_guess_is_undone_once_the_feet_stand_apart():
    """With no history a single foot is labelled by the half of the pad it is on: the left foot
    standing on the right half is taken for the right one, and the right foot, landing beside it,
    for the left one (continuity: the foot that stayed keeps its label). Once both continue more
    than max_cross_width apart, the facing order takes over."""
    left = levels(ellipse(SPEC.shape, (32, 45), (10, 4), 150))
    right = levels(ellipse(SPEC.shape, (32, 68), (10, 4), 120))
    frames = np.stack([left, left, left + right, left + right, left + right])
    fs = extract_features(frames, SPEC)
    assert (fs.labels[0][left > 0] == 2).all()          # the wrong first guess ...
    assert (fs.labels[2][left > 0] == 2).all()          # ... kept by the landing frame,
    for t in (3, 4):                                    # then undone
        np.testing.assert_array_equal(fs.labels[t] == 1, left > 0)
        np.testing.assert_array_equal(fs.labels[t] == 2, right > 0)
    # without the way back (a limit wider than the stance) the error stays
    stuck = extract_features(frames, SPEC, FeatureParams(max_cross_width=0.5))
    assert (stuck.labels[4][left > 0] == 2).all()


# -- load features (beyond the paper) ------------------------------------------------

def _two_feet(left_level, right_level):
    f = np.zeros(SPEC.shape, dtype=np.uint8)
    f[20:44, 20:28] = left_level   # left foot: smaller columns (the user's left)
    f[20:44, 52:60] = right_level
    return f


def test_foot_force_is_the_calibrated_pressure_times_the_sensel_area():
    fs = extract_features(_two_feet(100, 40)[None], SPEC)
    n = 24 * 8  # sensels per foot
    expect = [n * (lv - 0.5) * SPEC.kpa_per_level * 1000.0 * SPEC.sensel_area for lv in (100, 40)]
    np.testing.assert_allclose(fs.foot_force[0], expect, rtol=1e-12)
    kpa = SPEC.to_kpa(_two_feet(100, 40))
    np.testing.assert_allclose(fs.foot_force[0].sum(), kpa.sum() * 1000.0 * SPEC.sensel_area, rtol=1e-12)


def test_load_share_and_total_follow_the_weight():
    p = FeatureParams(load_calibration_frames=2)
    stand = _two_feet(60, 60)
    seq = np.stack([np.zeros(SPEC.shape, np.uint8), stand, stand,   # empty pad, then two frames of standing
                    _two_feet(120, 0),                             # all weight on the left foot, doubled
                    _two_feet(0, 60),                              # the right foot alone, half the weight
                    _two_feet(90, 30), np.zeros(SPEC.shape, np.uint8)])
    fs = extract_features(seq, SPEC, p)
    share, total = fs.vector[:, 10], fs.vector[:, 11]
    assert fs.vector.shape == (7, 14) and p.vector_names[10:12] == LOAD_NAMES
    np.testing.assert_allclose(share, [0.5, 0.5, 0.5, 1.0, 0.0, (89.5 / 119.0), 0.5])
    # the reference is the standing load of the first two loaded frames (the empty first frame does not count)
    w = 2 * 192 * 59.5  # in level units, (level - 0.5) per sensel
    np.testing.assert_allclose(total, [0.0, 1.0, 1.0, 192 * 119.5 / w, 192 * 59.5 / w,
                                       192 * (89.5 + 29.5) / w, 0.0])
    paper = extract_features(seq, SPEC, p.with_(load_features=False, offset_features=False))
    assert paper.vector.shape == (7, 10) and paper.params.vector_names == VECTOR_NAMES
    np.testing.assert_array_equal(paper.vector, fs.vector[:, :10])
    no_offset = extract_features(seq, SPEC, p.with_(offset_features=False))
    np.testing.assert_array_equal(no_offset.vector, fs.vector[:, :12])


def test_load_reference_is_the_running_mean_until_calibrated_and_streams_exactly():
    p = FeatureParams(load_calibration_frames=3)
    seq = np.stack([_two_feet(40, 40), _two_feet(80, 80), _two_feet(60, 60), _two_feet(200, 200)])
    fs = extract_features(seq, SPEC, p)
    m = np.array([39.5, 79.5, 59.5, 199.5])
    np.testing.assert_allclose(fs.vector[:, 11], [1.0, m[1] / m[:2].mean(), m[2] / m[:3].mean(), m[3] / m[:3].mean()])
    state, rows = initial_state(SPEC, p), []
    for f in seq:
        state, ff = step(state, f)
        rows.append(ff.vector)
    np.testing.assert_array_equal(np.stack(rows), fs.vector)
    assert state.load_ref_n == 3
    # a batch continued from a streaming state gives the same rows
    s2, first = batch_step(initial_state(SPEC, p), seq[:2])
    _, rest = batch_step(s2, seq[2:])
    np.testing.assert_array_equal(np.concatenate([first.vector, rest.vector]), fs.vector)


def _foot_at(col: int, lvl: int = 60) -> np.ndarray:
    f = np.zeros(SPEC.shape, np.uint8)
    f[20:40, col:col + 8] = lvl
    return f


def test_cop_offset_is_the_cop_against_an_exponential_mean_hand_computed():
    # one foot-sized block moved sideways by whole sensels: the COP moves by the pitch per column
    rate, tau = SPEC.rate, 0.5
    a = 1.0 / (tau * rate)
    p = FeatureParams(offset_time=tau)
    cols = [None, 30, 30, 34, 34, None, 30]
    seq = np.stack([np.zeros(SPEC.shape, np.uint8) if c is None else _foot_at(c) for c in cols])
    fs = extract_features(seq, SPEC, p)
    assert p.vector_names[12:] == OFFSET_NAMES and fs.vector.shape == (7, 14)
    x = fs.cop[:, 0]
    d = x[3] - x[1]
    assert d == pytest.approx(4 * SPEC.pitch) or d == pytest.approx(-4 * SPEC.pitch)
    # hand-computed recurrence: offset = cop - ref (before the frame); ref += a (cop - ref) on loaded frames
    ref, last = None, None
    want = []
    for t, c in enumerate(cols):
        if c is None:  # no contact: 0 before any, else the last loaded COP against the reference as it stands
            want.append(0.0 if last is None else last - ref)
            continue
        if ref is None:
            ref = x[t]
        last = x[t]
        want.append(x[t] - ref)
        ref += a * (x[t] - ref)
    np.testing.assert_allclose(fs.vector[:, 12], want, rtol=0, atol=1e-12)
    assert want[3] == pytest.approx(d) and abs(want[4]) < abs(want[3])  # the step shows, then decays
    assert want[0] == 0.0 and want[5] != 0.0
    np.testing.assert_allclose(fs.vector[:, 13], 0.0, atol=1e-12)        # no front-back motion
    # streaming gives the same bits; so does a batch continued from a streaming state, and the other way
    state, rows = initial_state(SPEC, p), []
    for n, f in enumerate(seq):
        state, ff = step(state, f)
        rows.append(ff.vector)
        if n == 3:
            mid = state
    np.testing.assert_array_equal(np.stack(rows), fs.vector)
    _, rest = batch_step(mid, seq[4:])
    np.testing.assert_array_equal(rest.vector, fs.vector[4:])
    s2, first = batch_step(initial_state(SPEC, p), seq[:3])
    tail = []
    for f in seq[3:]:
        s2, ff = step(s2, f)
        tail.append(ff.vector)
    np.testing.assert_array_equal(np.concatenate([first.vector, np.stack(tail)]), fs.vector)
    # an infinite time constant keeps the first loaded frame as the reference
    fixed = extract_features(seq, SPEC, p.with_(offset_time=float("inf")))
    np.testing.assert_allclose(fixed.vector[:, 12], [0, 0, 0, d, d, d, 0], atol=1e-12)
    # a time constant below one frame is clamped: the offset is the COP minus the previous loaded COP
    fast = extract_features(seq, SPEC, p.with_(offset_time=0.5 / rate))
    np.testing.assert_allclose(fast.vector[:, 12], [0, 0, 0, d, 0, 0, -d], atol=1e-12)


def test_offset_parameters_are_validated():
    for bad in (0.0, -1.0, float("nan"), -float("inf"), True, np.True_, "4", None, np.array([4.0])):
        with pytest.raises(ValidationError, match="offset_time"):
            FeatureParams(offset_time=bad)
    assert FeatureParams(offset_time=np.float64(2.0)).offset_time == 2.0
    with pytest.raises(ValidationError, match="offset_features"):
        FeatureParams(offset_features=1)


def test_load_parameters_are_validated():
    with pytest.raises(ValidationError, match="load_calibration_frames"):
        FeatureParams(load_calibration_frames=0)
    with pytest.raises(ValidationError, match="load_features"):
        FeatureParams(load_features="yes")
