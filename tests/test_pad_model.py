"""The pressure-pad simulator: known answers on its forces, contact, geometry and timing.

Motions are procedural poses on the common skeleton: standing is identity
rotations with the root at the standing pelvis height; squats, bounces and
foot lifts rotate hips, knees and ankles and put the root where the planted
foot stays put.
"""

from __future__ import annotations


import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from footsee.errors import ValidationError
from footsee.motion import Motion
from footsee.pressure import PAPER_PAD, PressureSequence
from footsee.skeleton import common_skeleton
from footsee.synth.anthropometry import (
    WINTER_SEGMENTS,
    body_height,
    body_mass_from_height,
    center_of_mass,
)
from footsee.synth.pad_model import (
    DEFAULT_PLANTAR_REGIONS,
    PadModelParams,
    PadPlacement,
    PadSimulation,
    clip_to_hull,
    com_dynamics,
    contact_weight,
    estimate_floor,
    estimate_placement,
    load_split,
    parameter_table,
    plantar_shape,
    simulate_pad,
    tilt_to_cop,
)

SK = common_skeleton(1.75)
J = SK.n_joints
G = 9.81
MASS = body_mass_from_height(1.75)  # 70 kg
BW = MASS * G
QUIET = PadModelParams(gain_sd=0.0, noise_mult_sd=0.0, noise_add_kpa=0.0)


def _ix(name):
    return SK.index(name)


def _site(name):
    return SK.site_index(name)


def pose_motion(rotvecs: np.ndarray, anchor: str | tuple = ("ball_l", "ball_r"), rate: float = 60.0,
                name: str = "pose") -> Motion:
    """Rotations (T, J, 3) rotvecs; the root is placed so the anchor site(s) keep their rest position."""
    T = rotvecs.shape[0]
    rot = Rotation.from_rotvec(rotvecs)  # (T, J) batch
    root0 = np.tile(SK.offsets[0], (T, 1))
    m0 = Motion(SK, rot, root0, rate)
    rest = Motion(SK, Rotation.identity(shape=(1, J)), SK.offsets[0][None], rate).site_positions()[0]
    sites = m0.site_positions()
    names = (anchor,) if isinstance(anchor, str) else anchor
    idx = [_site(n) for n in names]
    shift = (rest[idx][None] - sites[:, idx]).mean(axis=1)
    return Motion(SK, rot, root0 + shift, rate, name=name)


def standing(T: int = 60) -> Motion:
    return pose_motion(np.zeros((T, J, 3)), name="standing")


def squat(T: int = 120, depth: float = 1.0, heel_rise: float = 0.0) -> Motion:
    """Knees to 2*depth rad and back (feet flat), or with the heels raised (pivot on the balls)."""
    t = np.arange(T) / T
    b = 2.0 * depth * 0.5 * (1 - np.cos(2 * np.pi * t))  # knee flexion
    a = b / 2  # hip flexion
    phi = heel_rise * 0.5 * (1 - np.cos(2 * np.pi * t))  # foot pitch, toes down
    rv = np.zeros((T, J, 3))
    for s in ("l", "r"):
        rv[:, _ix(f"hip_{s}"), 0] = -a
        rv[:, _ix(f"knee_{s}"), 0] = b
        rv[:, _ix(f"ankle_{s}"), 0] = a - b + phi
        rv[:, _ix(f"toe_{s}"), 0] = -phi
    return pose_motion(rv, name="squat")


def lift_right_foot(T: int = 60, height: float = 0.10) -> Motion:
    """The right foot raised by ``height`` (hip and knee flexed, foot level), the left planted."""
    def rise(a):
        rv = np.zeros((1, J, 3))
        rv[0, _ix("hip_r"), 0] = -a
        rv[0, _ix("knee_r"), 0] = 2 * a
        rv[0, _ix("ankle_r"), 0] = -a
        m = pose_motion(rv, anchor="ball_l")
        return m.site_positions()[0, _site("heel_r"), 1], rv

    lo, hi = 0.0, 1.2
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        h, _ = rise(mid)
        lo, hi = (mid, hi) if h < height else (lo, mid)
    _, rv = rise(0.5 * (lo + hi))
    return pose_motion(np.repeat(rv, T, axis=0), anchor="ball_l", name="lift right")


# -- anthropometry ------------------------------------------------------------------


def test_segment_table_sums_to_one_and_com_height():
    assert sum(s.mass_fraction for s in WINTER_SEGMENTS) == pytest.approx(1.0, abs=1e-9)
    p = standing(1).positions()[0]
    com = center_of_mass(p, SK)
    assert com[0] == pytest.approx(0.0, abs=1e-9)  # left-right symmetric
    assert 0.55 * 1.75 < com[1] < 0.59 * 1.75  # Winter: whole-body COM ~0.55-0.57 H
    assert body_height(SK) == pytest.approx(1.75, rel=1e-9)


def test_com_is_mass_weighted_and_moves_with_a_segment():
    m = lift_right_foot(1)
    com_up = center_of_mass(m.positions()[0], SK)
    com_st = center_of_mass(standing(1).positions()[0], SK)
    assert com_up[1] > com_st[1]  # raising a leg raises the COM


# -- forces --------------------------------------------------------------------------


def test_force_and_cop_on_a_vertical_bounce_com():
    rate, f, A = 60.0, 1.0, 0.02
    t = np.arange(600) / rate
    com = np.column_stack([np.full_like(t, 0.03), 0.95 + A * np.sin(2 * np.pi * f * t), np.full_like(t, -0.05)])
    F, cop, cf = com_dynamics(com, rate, MASS, PadModelParams())
    w = 2 * np.pi * f
    expect = MASS * (G - A * w * w * np.sin(w * t))
    inner = slice(60, -60)
    assert np.max(np.abs(F[inner] - expect[inner])) < 0.01 * BW
    assert np.ptp(F[inner]) > 0.15 * BW  # the force changes ...
    np.testing.assert_allclose(cop[inner, 0], 0.03, atol=1e-6)  # ... the COP does not
    np.testing.assert_allclose(cop[inner, 1], -0.05, atol=1e-6)


def test_pendulum_cop_leads_a_horizontal_sway():
    rate, f, A = 60.0, 0.4, 0.005
    t = np.arange(900) / rate
    w = 2 * np.pi * f
    com = np.column_stack([np.zeros_like(t), np.full_like(t, 0.95), A * np.sin(w * t)])
    F, cop, _ = com_dynamics(com, rate, MASS, PadModelParams())
    inner = slice(90, -90)
    # p = x - h a / g = x (1 + h w^2 / g) for a sinusoid
    np.testing.assert_allclose(cop[inner, 1], A * np.sin(w * t[inner]) * (1 + 0.95 * w * w / G), atol=2e-4)
    np.testing.assert_allclose(F[inner], BW, rtol=1e-3)


def test_force_is_zero_in_free_fall():
    rate = 60.0
    t = np.arange(120) / rate
    com = np.column_stack([np.zeros_like(t), 2.0 - 0.5 * G * t ** 2, np.zeros_like(t)])
    F, cop, _ = com_dynamics(com, rate, MASS, PadModelParams())
    assert np.all(F[20:-20] < 0.01 * BW)  # (filter edge effects fade within ~0.3 s)
    assert np.all(np.isfinite(cop))


# -- whole simulator: statics ------------------------------------------------------------


@pytest.fixture(scope="module")
def stand_sim() -> PadSimulation:
    return simulate_pad(standing(60), params=QUIET)


def test_standing_weight_cop_and_shares(stand_sim):
    sim = stand_sim
    np.testing.assert_allclose(sim.total_force, BW, rtol=0.02)
    # force read by the pad (calibrated levels) matches within quantisation
    read = sim.pressure.kpa().sum(axis=(1, 2)) * PAPER_PAD.sensel_area * 1000
    np.testing.assert_allclose(read, BW, rtol=0.05)
    ank = sim.ankle_xz[0]  # (2, 2): left, right (x, z)
    cop = sim.cop
    # between the ankles: on the segment joining them, within 1 cm
    assert np.all((cop[:, 0] < ank[0, 0]) & (cop[:, 0] > ank[1, 0]))
    assert np.all(np.abs(cop[:, 1] - ank[:, 1].mean()) < 0.01)
    np.testing.assert_allclose(sim.load_share, 0.5, atol=0.02)
    assert sim.heel_contact.all() and sim.forefoot_contact.all()


def test_standing_placement_is_nearly_identity(stand_sim):
    pl = stand_sim.placement
    L = SK.foot.length
    assert pl.yaw == pytest.approx(0.0, abs=1e-9)
    assert pl.floor == pytest.approx(0.0, abs=1e-6)
    # the feet's centre (a quarter foot length in front of the ankles) goes to the pad centre
    assert pl.origin == pytest.approx((0.0, 0.25 * L), abs=1e-6)
    pts = np.array([[0.1, 0.5, 0.3]])
    np.testing.assert_allclose(pl.inverse(pl.apply(pts)), pts, atol=1e-12)


def test_standing_image_orientation_and_labels(stand_sim):
    f = stand_sim.pressure.frames[0]
    lab = stand_sim.foot_labels[0]
    assert lab.dtype == np.int8
    np.testing.assert_array_equal(lab > 0, f > 0)
    rows, cols = np.nonzero(lab == 1)
    rows_r, cols_r = np.nonzero(lab == 2)
    # left foot on the user's left (low columns), right foot on the right
    assert cols.max() < 39.5 < cols_r.min()
    # toes towards the front edge (row 0): the front of the footprint is
    # a foot length ahead of its back
    assert (rows.max() - rows.min() + 1) * PAPER_PAD.pitch == pytest.approx(SK.foot.length, abs=2 * PAPER_PAD.pitch)
    # midfoot lower than heel and forefoot (the plantar shape)
    kpa = stand_sim.pressure.kpa()[0] * (lab == 1)
    prof = kpa.max(axis=1)[rows.min():rows.max() + 1]
    n = prof.size
    heel, mid = prof[int(0.75 * n):].max(), prof[int(0.45 * n):int(0.6 * n)].max()
    assert mid < 0.5 * heel


def test_lifting_one_foot_moves_all_load_to_the_other():
    m = lift_right_foot(60, 0.10)
    heel_r = m.site_positions()[:, _site("heel_r"), 1]
    assert heel_r == pytest.approx(0.10, abs=1e-3)
    sim = simulate_pad(m, params=QUIET)
    np.testing.assert_allclose(sim.load_share[:, 0], 1.0, atol=1e-9)
    np.testing.assert_allclose(sim.total_force, BW, rtol=0.02)
    assert not sim.heel_contact[:, 1].any() and not sim.forefoot_contact[:, 1].any()
    assert not (sim.foot_labels == 2).any() and (sim.foot_labels == 1).any()


def test_vertical_bounce_changes_the_force_not_the_cop():
    # the whole body bobs 4 mm up and down at 3 Hz: the soles stay within the
    # full-contact band, the COM moves only vertically
    T, rate, A, f = 240, 60.0, 0.004, 3.0
    t = np.arange(T) / rate
    m = standing(T)
    m = Motion(SK, m.rotations, m.root_positions + np.outer(A * np.sin(2 * np.pi * f * t), [0, 1, 0]), rate)
    sim = simulate_pad(m, params=QUIET)
    w = 2 * np.pi * f
    gain = 1 / np.sqrt(1 + (f / 6.0) ** 4)  # the 6 Hz zero-phase Butterworth at 3 Hz
    inner = slice(6, -6)
    tc = (np.arange(len(sim)) * 5 + 2) / rate  # pad-frame instants
    expect = MASS * (G - gain * A * w * w * np.sin(w * tc))
    np.testing.assert_allclose(sim.total_force[inner], expect[inner], rtol=0.02)
    assert np.ptp(sim.total_force[inner]) > 0.2 * BW  # the force changes ...
    assert np.ptp(sim.cop[inner], axis=0).max() < 1e-3  # ... the COP does not
    np.testing.assert_allclose(sim.load_share, 0.5, atol=1e-6)


def test_squat_heels_rising_shows_heel_off_and_flat_squat_does_not():
    flat = simulate_pad(squat(120, depth=0.9), params=QUIET)
    rise = simulate_pad(squat(120, depth=0.9, heel_rise=np.radians(17)), params=QUIET)
    m = squat(120, depth=0.9, heel_rise=np.radians(17))
    h = m.site_positions()[:, _site("heel_l"), 1]
    assert 0.04 < h.max() < 0.07  # the heel rises 4-7 cm
    assert flat.heel_contact.all() and flat.forefoot_contact.all()
    off = rise.forefoot_contact & ~rise.heel_contact
    assert off[:, 0].sum() >= 3 and off[:, 1].sum() >= 3
    assert rise.heel_contact[0].all()  # starts flat


# -- timing, shapes, determinism -------------------------------------------------------------


def test_frame_count_timestamps_and_dtypes():
    m = standing(63)  # 12 full groups of 5 and a partial one
    sim = simulate_pad(m)
    assert isinstance(sim.pressure, PressureSequence)
    assert sim.pressure.frames.shape == (12, 64, 80) and sim.pressure.frames.dtype == np.uint8
    np.testing.assert_allclose(sim.pressure.timestamps, np.arange(12) / 12.0)
    assert sim.frames_per_pad == 5 and sim.motion_rate == 60.0
    for a, shape in ((sim.total_force, (12,)), (sim.cop, (12, 2)), (sim.load_share, (12, 2)),
                     (sim.heel_contact, (12, 2)), (sim.forefoot_contact, (12, 2)),
                     (sim.ankle_xz, (12, 2, 2)), (sim.foot_labels, (12, 64, 80)), (sim.com, (12, 3))):
        assert a.shape == shape
    assert sim.heel_contact.dtype == bool


def test_pad_frame_is_the_interval_centre():
    # a take sliding slowly sideways: pad frame i shows motion frame 5 i + 2,
    # the centre of the motion frames 5i..5i+4 it covers
    m = standing(60)
    m = Motion(SK, m.rotations, m.root_positions + np.outer(np.arange(60) / 60.0, [0.05, 0.0, 0.0]), 60.0)
    sim = simulate_pad(m, params=QUIET, placement=PadPlacement.identity(PAPER_PAD))
    np.testing.assert_allclose(sim.ankle_xz[:, 0, 0], m.joint_positions("ankle", "left")[2::5, 0], atol=1e-12)


def test_non_integer_rate_ratio_resamples_with_a_warning():
    m = standing(61).resample(30.0)
    with pytest.warns(UserWarning, match="resampling"):
        sim = simulate_pad(m)
    assert sim.motion_rate == 36.0 and sim.frames_per_pad == 3
    np.testing.assert_allclose(sim.pressure.timestamps, np.arange(len(sim)) / 12.0)


def test_too_short_and_bad_inputs():
    with pytest.raises(ValidationError, match="fewer than one pad frame"):
        simulate_pad(standing(4))
    with pytest.raises(ValidationError):
        PadModelParams(contact_full_height=0.03, contact_zero_height=0.02)
    with pytest.raises(ValidationError):
        simulate_pad("not a motion")


def test_deterministic_given_the_seed():
    m = squat(60, depth=0.5)
    a = simulate_pad(m, rng=7)
    b = simulate_pad(m, rng=7)
    c = simulate_pad(m, rng=8)
    np.testing.assert_array_equal(a.pressure.frames, b.pressure.frames)
    assert not np.array_equal(a.pressure.frames, c.pressure.frames)
    np.testing.assert_array_equal(a.total_force, c.total_force)  # ground truth has no noise


def test_dead_sensels_read_zero():
    sim = simulate_pad(standing(30), params=QUIET.with_(dead_fraction=1.0))
    assert not sim.pressure.frames.any()
    assert np.all(sim.force_on_pad > 0.99 * BW)  # the model still loads them


def test_unloaded_sensels_read_zero_with_the_default_noise():
    """The sensor's default noise stays below the contact threshold: every sensel read non-zero carries
    load from a foot (no noise sensels elsewhere on the pad)."""
    sim = simulate_pad(squat(60, depth=0.5), rng=5)
    loaded = sim.pressure.frames > 0
    assert loaded.any()
    np.testing.assert_array_equal(sim.foot_labels > 0, loaded)
    # a noisier sensor (additive sd above a seventh of the threshold) reads noise off the feet
    noisy = simulate_pad(squat(60, depth=0.5), params=PadModelParams(noise_add_kpa=0.4), rng=5)
    assert ((noisy.pressure.frames > 0) & (noisy.foot_labels == 0)).sum() > len(noisy)


def test_saturation_at_the_top_level():
    spec = PAPER_PAD.with_(saturation_kpa=20.0)
    sim = simulate_pad(standing(30), spec, params=QUIET)
    assert sim.pressure.frames.max() == 255


# -- placement ------------------------------------------------------------------------------


def test_placement_turns_and_centres_a_rotated_shifted_take():
    base = standing(30)
    yaw = np.radians(70.0)
    Ry = Rotation.from_rotvec([0.0, yaw, 0.0])
    q = base.quats().copy()
    q[:, 0] = (Ry * Rotation.from_quat(q[:, 0])).as_quat()
    root = Ry.apply(np.array(base.root_positions)) + np.array([1.5, 0.3, -2.0])  # also raise the floor by 0.3
    moved = Motion(SK, Rotation.from_quat(q), root, 60.0)
    pl = estimate_placement(moved)
    assert pl.yaw == pytest.approx(yaw, abs=1e-6)
    assert pl.floor == pytest.approx(0.3, abs=1e-6)
    a = simulate_pad(base, params=QUIET)
    b = simulate_pad(moved, params=QUIET)
    np.testing.assert_allclose(b.cop, a.cop, atol=1e-9)
    np.testing.assert_allclose(b.ankle_xz, a.ankle_xz, atol=1e-9)
    np.testing.assert_allclose(b.total_force, a.total_force, rtol=1e-9)
    # the same image up to samples that sit exactly on a sensel edge (round-off)
    d = np.abs(a.pressure.frames.astype(int) - b.pressure.frames.astype(int))
    assert d.sum() < 0.02 * a.pressure.frames.astype(int).sum() and d.max() <= 6


def test_what_leaves_the_pad_is_lost():
    pl = PadPlacement.identity(PAPER_PAD)
    far = standing(30)
    far = Motion(SK, far.rotations, far.root_positions + [2.0, 0.0, 0.0], 60.0)
    sim = simulate_pad(far, params=QUIET, placement=pl)
    assert not sim.pressure.frames.any() and np.all(sim.force_on_pad == 0)
    np.testing.assert_allclose(sim.total_force, BW, rtol=0.02)


def test_floor_estimate_is_robust_to_dips_and_steps():
    rng = np.random.default_rng(1)
    T = 600
    h = np.zeros((T, 6)) + rng.normal(0, 0.001, (T, 6))
    v = np.zeros((T, 6))
    h[100:320, :3] -= 0.03  # 37 % of the take: sites dipping 3 cm (a squat)
    h[400:460, 3:] += 0.2  # a step: the right foot in the air, fast
    v[400:460, 3:] = 1.0
    h[:30] += 0.1  # starts mid-step, everything up
    v[:30] = 0.8
    assert estimate_floor(h, v) == pytest.approx(0.0, abs=0.003)
    assert np.min(h) < -0.025  # a raw minimum would be 3 cm off


# -- stages --------------------------------------------------------------------------------------


def test_contact_weight_ramps():
    p = PadModelParams()
    hs = np.linspace(-0.01, 0.04, 51)
    c = contact_weight(hs, np.zeros_like(hs), p)
    assert np.all(np.diff(c) <= 1e-12)
    assert np.all(c[hs <= p.contact_full_height] == 1) and np.all(c[hs >= p.contact_zero_height] == 0)
    assert contact_weight(0.0, 2.0, p) == 0.0  # a fast foot does not load


def test_plantar_shape_regions():
    s = np.linspace(0, 1, 201)
    prof = np.array([plantar_shape(np.full(41, si), np.linspace(-0.5, 0.5, 41))[0].max() for si in s])
    heel = prof[s < 0.3].max()
    mid = prof[(s > 0.35) & (s < 0.55)].max()
    fore = prof[(s > 0.6) & (s < 0.85)].max()
    assert mid < 0.5 * min(heel, fore)
    names = {r.name for r in DEFAULT_PLANTAR_REGIONS}
    assert {"heel", "midfoot_lateral", "hallux"} <= names


def test_clip_to_hull_known_answers():
    tri = np.array([[[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [5.0, 5.0]]])
    act = np.array([[True, True, True, False]])
    pts = np.array([[2.0, 2.0], [0.5, 0.5], [-1.0, -1.0], [3.0, -1.0]])
    out = clip_to_hull(pts, np.repeat(tri, 4, 0), np.repeat(act, 4, 0))
    np.testing.assert_allclose(out, [[1.0, 1.0], [0.5, 0.5], [0.0, 0.0], [2.0, 0.0]], atol=1e-12)


def test_load_split_known_answers():
    c = np.array([[[0.1, 0.0], [-0.1, 0.0]]] * 4)
    p = np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.0], [0.05, 0.3]])
    s = np.array([[1.0, 1.0], [1.0, 1.0], [1.0, 0.0], [1.0, 1.0]])
    out = load_split(p, c, s)
    np.testing.assert_allclose(out, [[0.5, 0.5], [1.0, 0.0], [1.0, 0.0], [0.75, 0.25]], atol=1e-12)
    np.testing.assert_allclose(out.sum(axis=1), 1.0)


def test_tilt_reaches_the_target_and_is_exact_without_lift_off():
    g = np.linspace(-0.05, 0.05, 21)
    X, Z = np.meshgrid(g, 2 * g, indexing="ij")
    xz = np.stack([X.ravel(), Z.ravel()], -1)[None].repeat(3, 0)
    w = np.ones((3, xz.shape[1]))
    targets = np.array([[0.0, 0.0], [0.005, -0.01], [0.03, 0.07]])
    q, cen = tilt_to_cop(w, xz, targets)
    np.testing.assert_allclose(q.sum(axis=1), 1.0)
    np.testing.assert_allclose(cen, targets, atol=1e-4)
    assert np.all(q[1] > 0)  # a small shift: linear, no lift-off
    assert np.any(q[2] == 0)  # a far one lifts the opposite edge off
    np.testing.assert_allclose(q[0], 1.0 / xz.shape[1])


def test_parameter_table_documents_every_parameter():
    rows = parameter_table()
    assert len(rows) == len(PadModelParams.__dataclass_fields__)
    assert all(r["source"] and r["unit"] for r in rows)


def test_ground_truth_cop_matches_the_pad_image():
    m = squat(120, depth=0.6)
    sim = simulate_pad(m, params=QUIET)
    kpa = sim.pressure.kpa()
    spec = sim.spec
    X, Z = np.meshgrid(spec.sensel_x(), spec.sensel_z())
    F = kpa.sum(axis=(1, 2))
    cx = (kpa * X).sum(axis=(1, 2)) / F
    cz = (kpa * Z).sum(axis=(1, 2)) / F
    np.testing.assert_allclose(cx, sim.cop[:, 0], atol=0.003)
    np.testing.assert_allclose(cz, sim.cop[:, 1], atol=0.003)
