"""Analytical stepping IK (§6.1, appendix A): hand-made poses and steps on the common skeleton."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from footsee.editing import (
    Step,
    alpha_quadratic,
    alpha_roots,
    correct_step,
    correct_steps,
    knee_angles,
    leg_hip_rotation,
    select_alpha,
    solve_two_leg,
    support_margin,
    two_leg_residual,
)
from footsee.editing.blend import smoothstep
from footsee.motion import Motion
from footsee.skeleton import common_skeleton

SK = common_skeleton(1.75)
J = SK.n_joints
L1 = -SK.offsets[SK.role("knee", "left"), 1]  # thigh
L2 = -SK.offsets[SK.role("ankle", "left"), 1]  # shank
HIP_Y = SK.offsets[SK.role("hip", "left"), 1]
ANKLE_H = SK.foot.ankle_height
IL, IR = SK.role("ankle", "left"), SK.role("ankle", "right")
HL, HR = SK.role("hip", "left"), SK.role("hip", "right")
KL, KR = SK.role("knee", "left"), SK.role("knee", "right")


# --------------------------------------------------------------------------- procedural motions
def _sagittal_ik(z, y):
    """Hip pitch and knee flexion (rotations about +X) putting the ankle at (z fwd, y up) from the hip."""
    D = np.hypot(z, y)
    assert np.all(D <= L1 + L2 + 1e-12)
    knee = np.pi - np.arccos(np.clip((L1**2 + L2**2 - D**2) / (2 * L1 * L2), -1, 1))
    beta = np.arctan2(-z, -y)
    gamma = np.arctan2(L2 * np.sin(knee), L1 + L2 * np.cos(knee))
    return beta - gamma, knee


def _set_leg(q, side, z, y):
    hp, kn = _sagittal_ik(np.asarray(z, float), np.asarray(y, float))
    x = np.array([1.0, 0.0, 0.0])
    q[:, SK.role("hip", side)] = Rotation.from_rotvec(np.outer(hp, x)).as_quat()
    q[:, SK.role("knee", side)] = Rotation.from_rotvec(np.outer(kn, x)).as_quat()
    q[:, SK.role("ankle", side)] = Rotation.from_rotvec(np.outer(-(hp + kn), x)).as_quat()  # foot flat


def walk(steps, T, drop=0.03, clear=0.02, half=0.15, lag=0.0):
    """A sagittal walk: each (side, takeoff, touchdown) moves that foot 4*half forward, the pelvis 2*half.

    The left foot starts at z = -2 half, the right at 0, the pelvis at -half
    (midway at every double support, or ``lag`` behind that). The swing foot
    rises ``clear`` at mid swing (negative: it scuffs through the floor).
    """
    t = np.arange(T)
    foot = {"left": np.full(T, -2 * half), "right": np.zeros(T)}
    lift = {"left": np.zeros(T), "right": np.zeros(T)}
    pel = np.full(T, -half - lag)
    for side, a, b in steps:
        s = np.clip((t - a) / (b - a), 0, 1)
        e = smoothstep(s)
        foot[side] = foot[side] + 4 * half * e
        pel = pel + 2 * half * e
        lift[side] = lift[side] + clear * np.sin(np.pi * s)
    root_y = SK.offsets[0, 1] - drop
    ya = ANKLE_H - (root_y + HIP_Y)
    q = np.tile([0.0, 0.0, 0.0, 1.0], (T, J, 1))
    for side in ("left", "right"):
        _set_leg(q, side, foot[side] - pel, ya + lift[side])
    root = np.stack([np.zeros(T), np.full(T, root_y), pel], axis=1)
    return Motion(SK, Rotation.from_quat(q), root, 60.0, name="walk")


def _sole_min(motion, side):
    sfx = "_l" if side == "left" else "_r"
    idx = [SK.site_index(n + sfx) for n in ("heel", "ball", "toetip")]
    return motion.site_positions()[:, idx, 1].min(axis=1)


# --------------------------------------------------------------------------- one leg
def test_leg_hip_rotation_identity_when_parallel():
    a = np.array([0.1, -0.8, 0.05])
    q = leg_hip_rotation(a, 2.5 * a)
    assert q.magnitude() == pytest.approx(0.0, abs=1e-15)
    q = leg_hip_rotation(a, a)
    assert np.allclose(q.as_quat(), [0, 0, 0, 1], atol=1e-15)


def test_leg_hip_rotation_exact_on_random_vectors():
    rng = np.random.default_rng(7)
    a = rng.normal(size=(500, 3))
    e = rng.normal(size=(500, 3)) * rng.uniform(0.1, 3, size=(500, 1))
    q = leg_hip_rotation(a, e)
    assert q.shape == (500,)
    got = q.apply(a)
    # Lands on e's direction, keeps |a| (knee angle kept), minimal rotation.
    assert np.allclose(got / np.linalg.norm(a, axis=1, keepdims=True),
                       e / np.linalg.norm(e, axis=1, keepdims=True), atol=1e-12)
    cosang = np.sum(a * e, axis=1) / np.linalg.norm(a, axis=1) / np.linalg.norm(e, axis=1)
    assert np.allclose(q.magnitude(), np.arccos(np.clip(cosang, -1, 1)), atol=1e-7)
    axis = q.as_rotvec() / q.magnitude()[:, None]
    assert np.allclose(np.sum(axis * a, axis=1), 0, atol=1e-9)  # eq. 3: axis ⟂ a and e
    assert np.allclose(np.sum(axis * e, axis=1), 0, atol=1e-9)


def test_leg_hip_rotation_antiparallel():
    a = np.array([0.0, -0.86, 0.0])
    q = leg_hip_rotation(a, -a)
    assert q.magnitude() == pytest.approx(np.pi)
    assert np.allclose(q.apply(a), -a, atol=1e-12)


# --------------------------------------------------------------------------- two legs
def _dy_geom(a, shift):
    """Hip rise keeping |a| after moving the ankle by a horizontal shift (independent of the library)."""
    h = np.hypot(a[0] + shift[0], a[2] + shift[2])
    return a[1] + shift[1] + np.sqrt(a @ a - h * h)


def _brute_roots(aL, aS, c, lo=-4.0, hi=4.0):
    """Roots in [lo, hi] of dy_lead(alpha) = dy_stance(alpha), by a fine scan and bisection."""
    aL, aS, c = (np.asarray(v, float) for v in (aL, aS, c))

    def f(al):
        al = np.asarray(al, float)
        hl2 = (aL[0] + al * c[0]) ** 2 + (aL[2] + al * c[2]) ** 2
        hs2 = (aS[0] + (al - 1) * c[0]) ** 2 + (aS[2] + (al - 1) * c[2]) ** 2
        with np.errstate(invalid="ignore"):
            dl = aL[1] + al * c[1] + np.sqrt(aL @ aL - hl2)
            ds = aS[1] + (al - 1) * c[1] + np.sqrt(aS @ aS - hs2)
        return dl - ds  # nan where a leg cannot reach

    grid = np.linspace(lo, hi, 40001)
    v = f(grid)
    out = []
    for i in np.flatnonzero(np.isfinite(v[:-1]) & np.isfinite(v[1:]) & (v[:-1] * v[1:] <= 0)):
        a, b = grid[i], grid[i + 1]
        for _ in range(60):
            mid = 0.5 * (a + b)
            if f(a) * f(mid) <= 0:
                b = mid
            else:
                a = mid
        r = 0.5 * (a + b)
        if not out or abs(r - out[-1]) > 1e-6:
            out.append(r)
    return np.array(out)


@pytest.mark.parametrize("c", [(0, 0, 0.1), (0, 0, -0.2), (0.12, 0, 0), (-0.08, 0, 0), (0.05, 0, 0.15)])
def test_alpha_half_for_symmetric_stance(c):
    L = L1 + L2
    sol = solve_two_leg([0.0875, 0.9, 0], [0.0875, 0.9 - L, 0], [-0.0875, 0.9, 0], [-0.0875, 0.9 - L, 0], "left", c)
    assert sol.alpha == pytest.approx(0.5, abs=1e-12)
    half = 0.5 * np.linalg.norm(c)
    assert sol.hip_dy == pytest.approx(np.sqrt(L * L - half * half) - L, abs=1e-12)  # hand-computed
    assert not sol.reduced and np.allclose(sol.applied_c, c)
    # Also with splayed legs (ankles wider than hips), mirror-symmetric.
    a_l, a_r = np.array([0.1, -0.8, 0.0]), np.array([-0.1, -0.8, 0.0])
    sol = solve_two_leg([0.09, 0.9, 0], [0.09, 0.9, 0] + a_l, [-0.09, 0.9, 0], [-0.09, 0.9, 0] + a_r, "right", c)
    assert sol.alpha == pytest.approx(0.5, abs=1e-9)


def test_alpha_quadratic_matches_geometry_on_random_configurations():
    rng = np.random.default_rng(11)
    checked = 0
    for _ in range(300):
        aL = np.array([rng.uniform(-.3, .3), -rng.uniform(.6, .86), rng.uniform(-.4, .4)])
        aS = np.array([rng.uniform(-.3, .3), -rng.uniform(.6, .86), rng.uniform(-.4, .4)])
        c = np.array([rng.uniform(-.4, .4), 0.0, rng.uniform(-.4, .4)])
        roots = alpha_roots(aL, aS, c)
        roots = roots[np.abs(roots) <= 3.9]  # inside the scanned range, away from its ends
        brute = _brute_roots(aL, aS, c)
        brute = brute[np.abs(brute) <= 3.9]
        assert len(roots) == len(brute), (aL, aS, c, roots, brute)
        assert np.allclose(roots, brute, atol=1e-6)
        coeffs, k0, k1, D = alpha_quadratic(aL, aS, c)
        for r in roots:
            dy = _dy_geom(aL, r * c)
            assert _dy_geom(aS, (r - 1) * c) == pytest.approx(dy, abs=1e-9)
            # The squared system: both leg lengths kept, dy from the linear relation, quadratic zero.
            assert np.linalg.norm(aL + r * c - dy * np.array([0, 1, 0])) == pytest.approx(np.linalg.norm(aL), abs=1e-9)
            assert np.linalg.norm(aS + (r - 1) * c - dy * np.array([0, 1, 0])) == pytest.approx(np.linalg.norm(aS), abs=1e-9)
            assert (k0 + k1 * r) / D == pytest.approx(dy, abs=1e-7)
            assert np.polyval(coeffs, r) == pytest.approx(0.0, abs=1e-9 * np.abs(coeffs).max())
            checked += 1
    assert checked > 100


def test_select_alpha_rule():
    assert select_alpha([0.1, 0.7]) == pytest.approx(0.7)
    assert select_alpha([0.44, 0.53]) == pytest.approx(0.53)
    assert select_alpha([-0.4, 0.05, 1.5]) == pytest.approx(0.05)
    assert select_alpha([0.2, 0.8]) == pytest.approx(0.2)  # tie -> the smaller
    assert select_alpha([-0.1, 1.2]) is None
    assert select_alpha([]) is None
    assert select_alpha([0.0]) == 0.0 and select_alpha([1.0]) == 1.0


def test_two_roots_in_unit_interval_picks_nearest_half():
    # Crossed stance: leading ankle behind its hip, stance ankle ahead of its own, legs of different extents.
    hip_l, hip_r = np.array([0.09, 0.9, 0.0]), np.array([-0.09, 0.85, 0.0])
    a_l, a_r = np.array([0.0, -0.8, -0.23]), np.array([0.0, -0.6, 0.2])
    c = np.array([0.0, 0.0, 0.41])
    sol = solve_two_leg(hip_l, hip_l + a_l, hip_r, hip_r + a_r, "left", c)
    assert len(sol.roots) == 2 and np.all((sol.roots > 0) & (sol.roots < 1))
    for r in sol.roots:  # both genuine: same hip rise for both legs
        assert _dy_geom(a_l, r * c) == pytest.approx(_dy_geom(a_r, (r - 1) * c), abs=1e-9)
    nearest = sol.roots[np.argmin(np.abs(sol.roots - 0.5))]
    assert sol.alpha == pytest.approx(nearest) and not sol.reduced
    assert abs(sol.alpha - 0.5) < abs(sol.roots[np.argmax(np.abs(sol.roots - 0.5))] - 0.5)


@pytest.mark.parametrize("scale", [0.25, 0.5, 1.0, 2.0, 3.0, 4.0])
@pytest.mark.parametrize("config", range(4))
def test_reduction_triggers_exactly_when_no_root_in_unit_interval(config, scale):
    configs = [  # (a_lead, a_stance, c direction)
        ((0.0, -0.829, 0.15), (0.0, -0.829, -0.15), (0.0, 0.0, 0.3)),     # symmetric walk stance
        ((0.0, -0.829, 0.15), (0.0, -0.829, 0.0), (0.0, 0.0, -0.3)),      # pelvis over the stance foot
        ((-0.2196, -0.7048, -0.2372), (-0.1426, -0.7951, -0.1757), (-0.0118, 0.0, 0.3846)),
        ((0.0, -0.86, 0.0), (0.0, -0.86, 0.0), (0.5, 0.0, 0.0)),          # reach-limited
    ]
    aL, aS, cdir = (np.array(v) for v in configs[config])
    hip_l, hip_r = np.array([0.09, 0.9, 0.0]), np.array([-0.09, 0.9, 0.0])
    c = scale * cdir
    sol = solve_two_leg(hip_l, hip_l + aL, hip_r, hip_r + aS, "left", c)
    fits = select_alpha(alpha_roots(aL, aS, c)) is not None
    assert sol.reduced == (not fits)
    assert np.allclose(sol.applied_c + sol.remainder_c, c)
    if sol.reduced and np.any(sol.applied_c):
        k = sol.halvings
        assert np.allclose(sol.applied_c, c / 2**k)
        assert select_alpha(alpha_roots(aL, aS, c / 2 ** (k - 1))) is None  # the previous size did not fit
        assert 0 <= sol.alpha <= 1


# --------------------------------------------------------------------------- the real step
@pytest.fixture(scope="module")
def one_step():
    return walk([("left", 10, 40)], T=56)


@pytest.mark.parametrize("c", [(0.0, 0.0, 0.1), (0.0, 0.0, -0.12), (0.08, 0.0, 0.0), (0.06, 0.0, 0.1)])
def test_step_lands_on_target_and_keeps_stance(one_step, c):
    m = one_step
    res = correct_step(m, c, "left", 10, 40)
    out = res.motion
    p0, p1 = m.positions(), out.positions()
    sol = res.solution
    assert not sol.reduced and np.allclose(sol.applied_c, c)
    # Symmetric double stance at touchdown and a straight shift: alpha = 0.5.
    if c[0] == 0.0 or c[2] == 0.0:
        assert sol.alpha == pytest.approx(0.5, abs=1e-9)
    # The leading ankle lands on target (stance ankle fixed) within 1 mm, and stays.
    target = p0[40:, IL] + np.asarray(c)
    assert np.max(np.linalg.norm(p1[40:, IL] - target, axis=1)) < 1e-3
    # The stance ankle and foot never move (root re-expressed at the stance ankle, foot counter-rotated).
    assert np.max(np.abs(p1[:, IR] - p0[:, IR])) < 1e-9
    sfx = [SK.site_index(n) for n in ("heel_r", "ball_r", "toetip_r")]
    assert np.max(np.abs(out.site_positions()[:, sfx] - m.site_positions()[:, sfx])) < 1e-9
    # Both hips translate equally in height, by hip_dy at touchdown.
    dyl, dyr = p1[40, HL, 1] - p0[40, HL, 1], p1[40, HR, 1] - p0[40, HR, 1]
    assert dyl == pytest.approx(dyr, abs=1e-9)
    assert dyl == pytest.approx(sol.hip_dy, abs=1e-9)
    # Hand-computed hip rise: both ankles 0.15 m from their hips in z, shifted by +-c/2.
    if c[0] == 0.0:
        L = np.linalg.norm(p0[40, IL] - p0[40, HL])
        assert sol.hip_dy == pytest.approx(np.sqrt(L**2 - (0.15 + c[2] / 2) ** 2) - np.sqrt(L**2 - 0.15**2), abs=1e-9)
    # Knee angles unchanged: the stance knee throughout, both knees from touchdown on.
    assert np.allclose(knee_angles(out, "right"), knee_angles(m, "right"), atol=1e-9)
    assert np.allclose(knee_angles(out, "left")[40:], knee_angles(m, "left")[40:], atol=1e-9)
    assert np.all(res.knee_flexion == 0)  # this swing clears the floor by itself
    assert np.all(_sole_min(out, "left")[11:40] >= -1e-4)
    # Nothing changes before take-off.
    assert np.allclose(p1[:11], p0[:11], atol=1e-12)


def test_swing_knee_flexed_only_where_the_foot_would_hit_the_floor():
    m = walk([("left", 10, 40)], T=56, clear=-0.01)  # the source swing scuffs 1 cm into the floor
    res = correct_step(m, (0.0, 0.0, 0.08), "left", 10, 40)
    h_plain = _sole_min(correct_step(m, (0.0, 0.0, 0.08), "left", 10, 40, max_knee_flexion=0.0).motion, "left")
    flexed = res.knee_flexion > 0
    assert np.array_equal(np.flatnonzero(flexed), np.flatnonzero(h_plain < -1e-4))
    assert flexed.sum() > 10
    assert np.all(_sole_min(res.motion, "left") >= -1e-4 - 1e-9)
    added = knee_angles(res.motion, "left") - knee_angles(m, "left")
    assert np.all(added[flexed] > 0)
    assert np.allclose(added[~flexed & (np.arange(56) >= 40)], 0, atol=1e-9)  # none at touchdown
    assert np.allclose(knee_angles(res.motion, "right"), knee_angles(m, "right"), atol=1e-9)
    assert res.clearance_unmet.size == 0


def test_com_support_check_known_answers():
    rest = Motion(SK, Rotation.identity(shape=(1, J)), np.array([[0.0, SK.offsets[0, 1], 0.0]]), 60.0)
    heel_back = 0.25 * SK.foot.length
    both = support_margin(rest, np.array([[True, True]]))[0]
    # COM on the midline just ahead of the ankles: the nearest edge is the heels' line.
    assert heel_back <= both <= heel_back + 0.005
    left_only = support_margin(rest, np.array([[True, False]]))[0]
    assert left_only == pytest.approx(-(0.05 * 1.75 - SK.foot.width / 2), abs=1e-9)  # outside, medial edge
    res = correct_step(walk([("left", 10, 40)], T=56), (0, 0, 0.1), "left", 10, 40)
    assert np.all(res.com_inside[:10]) and np.all(res.com_inside[40:])  # double support
    assert np.all(np.isfinite(res.com_margin))


def test_remainder_carried_into_next_step():
    T = 96
    # The pelvis lags 0.1 m behind midway: at touchdown a_lead = (0, y, 0.25), a_stance = (0, y, -0.05),
    # and alpha = (cz + 0.1) / (2 (cz + 0.3)) (D = 0): shortening the step by 0.15 m needs alpha < 0.
    m = walk([("left", 10, 40), ("right", 50, 80)], T=T, drop=0.05, lag=0.1)
    steps = [Step("left", 10, 40), Step("right", 50, 80)]
    first = np.array([0.0, 0.0, -0.15])
    second = np.array([0.0, 0.0, 0.05])
    p0 = m.positions()
    assert alpha_roots(p0[40, IL] - p0[40, HL], p0[40, IR] - p0[40, HR], first) == pytest.approx([(-0.05) / 0.3])
    out, res = correct_steps(m, steps, [first, second])
    s1, s2 = res[0].solution, res[1].solution
    assert s1.reduced and s1.halvings == 1 and np.allclose(s1.applied_c, first / 2)
    assert s1.alpha == pytest.approx(0.025 / 0.45, abs=1e-9)
    assert np.allclose(s1.remainder_c, first / 2)
    # The remainder is asked of the next step, which can apply it.
    assert np.allclose(s2.requested_c, second + s1.remainder_c)
    assert not s2.reduced and np.allclose(s2.applied_c, second + first / 2)
    mid = res[0].motion.positions()  # after step 1 only
    p1 = out.positions()
    # Step 1 holds: the left foot stays where it landed (source + applied) through step 2.
    assert np.max(np.linalg.norm(p1[40:, IL] - (p0[40:, IL] + s1.applied_c), axis=1)) < 1e-3
    # Step 2 composes on it: the right foot lands at step 1's placement moved by step 2's applied part.
    assert np.allclose((p1[80:, IR] - p1[80:, IL]) - (mid[80:, IR] - mid[80:, IL]), s2.applied_c, atol=1e-3)
    # Step 1's stance hip rotation is blended out over step 2's swing (release): back to the source's.
    r1 = res[0]
    assert np.all(r1.stance_weights[80:] == 0) and np.all(r1.stance_weights[40:51] == 1)
    d = (Rotation.from_quat(r1.motion.quats()[80:, HR]).inv() * Rotation.from_quat(m.quats()[80:, HR])).magnitude()
    assert d.max() < 1e-12
    # Knees: untouched on the stance legs and at touchdowns.
    assert np.allclose(knee_angles(out, "left")[40:], knee_angles(m, "left")[40:], atol=1e-9)
    assert np.allclose(knee_angles(out, "right")[80:], knee_angles(m, "right")[80:], atol=1e-9)


def test_zero_correction_is_identity(one_step):
    res = correct_step(one_step, (0.0, 0.0, 0.0), "left", 10, 40)
    assert np.allclose(res.motion.positions(), one_step.positions(), atol=1e-12)
    assert two_leg_residual([0, -0.8, 0], [0, -0.8, 0], (0, 0, 0.1), 0.5) == pytest.approx(0.0, abs=1e-15)


def test_com_check_off_skips_the_margins_only(one_step):
    with_check = correct_step(one_step, (0.05, 0.0, 0.1), "left", 10, 40)
    without = correct_step(one_step, (0.05, 0.0, 0.1), "left", 10, 40, com_check=False)
    assert without.com_margin is None and without.com_margin_original is None
    assert with_check.com_margin.shape == (56,)
    np.testing.assert_array_equal(without.motion.quats(), with_check.motion.quats())
    np.testing.assert_array_equal(without.motion.root_positions, with_check.motion.root_positions)
    np.testing.assert_array_equal(without.knee_flexion, with_check.knee_flexion)
    with pytest.raises(Exception, match="com_check"):
        without.com_inside
