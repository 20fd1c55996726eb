"""The procedural repertoire (footsee.synth.behaviours, legik, subject).

COM here is the whole-body centre of mass of Winter's segment table
(footsee.synth.anthropometry.center_of_mass on FK joint positions), not the
pelvis; COP is that COM's point-mass centre of pressure, p = x - h x''/(g + y'')
(the pad simulator's relation), measured from the generated motion.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.spatial import ConvexHull, Delaunay
from scipy.spatial.transform import Rotation

from footsee.angles import hip_angles, knee_flexion
from footsee.errors import ValidationError
from footsee.labels import QUIET, parse_class, procedural_classes
from footsee.pressure import PAPER_PAD
from footsee.synth.behaviours import (CONTACT_THRESHOLD, RATE, REPERTOIRE, SOLE_SITES, Behaviour,
                                      center_of_mass, foot_contacts, generate, hermite_track, kick, neutral_pose,
                                      neutral_stance, pendulum_com, quiet_standing, step, weight_transfer)
from footsee.quat import inv as quat_conj
from footsee.quat import mul as quat_mul
from footsee.quat import rotate as quat_apply
from footsee.synth.legik import hip_drop_for_reach, planar_leg, planar_leg_angles, reach_for_flexion, two_bone
from footsee.synth.subject import DATABASE_SUBJECT, TEST_SUBJECT

SIDES = ("left", "right")
SUBJECTS = {"db": DATABASE_SUBJECT, "test": TEST_SUBJECT}


@pytest.fixture(scope="module")
def library():
    """Every procedural class once for each subject preset, plus a second kick per height and side."""
    out = {}
    for name, subj in SUBJECTS.items():
        rng = np.random.default_rng(7)
        for key in procedural_classes():
            out[(name, key, 0)] = generate(key, subj, rng)
        for key in procedural_classes():
            if key.startswith("kick"):
                out[(name, key, 1)] = generate(key, subj, rng)
    return out


def _ang_vel(motion):
    """Per-joint angular velocity vectors (T-1, J, 3), rad/s, from consecutive local rotations."""
    q = motion.rotations
    return (q[:-1].inv() * q[1:]).as_rotvec() * motion.rate


def _runs(mask):
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return []
    return np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)


# --------------------------------------------------------------------------- legik
def test_two_bone_reaches_targets_with_a_pure_hinge():
    rng = np.random.default_rng(0)
    l1, l2 = 0.43, 0.41
    root = rng.normal(size=(200, 3))
    direction = rng.normal(size=(200, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    dist = rng.uniform(0.1, 0.83, size=200)
    target = root + dist[:, None] * direction
    hint = np.cross(direction, rng.normal(size=(200, 3)))
    for bend in (1.0, -1.0):
        sol = two_bone(root, target, l1, l2, hint, bend=bend)
        mid = root + quat_apply(sol.upper, np.array([0.0, -l1, 0.0]))
        end = mid + quat_apply(sol.lower, np.array([0.0, -l2, 0.0]))
        assert sol.reached.all()
        np.testing.assert_allclose(mid, sol.middle, atol=1e-12)
        np.testing.assert_allclose(end, target, atol=1e-12)
        # The middle joint's local rotation is about X only, by +-flexion (law of cosines).
        rv = Rotation.from_quat(quat_mul(quat_conj(sol.upper), sol.lower)).as_rotvec()
        np.testing.assert_allclose(rv[:, 1:], 0.0, atol=1e-9)
        expect = np.pi - np.arccos((l1 ** 2 + l2 ** 2 - dist ** 2) / (2 * l1 * l2))
        np.testing.assert_allclose(bend * rv[:, 0], expect, atol=1e-9)


def test_two_bone_straight_leg_and_out_of_reach():
    sol = two_bone(np.zeros(3), np.array([0.0, -1.0, 0.0]), 0.5, 0.5, np.array([1.0, 0.0, 0.0]))
    np.testing.assert_allclose(Rotation.from_quat(sol.upper).as_rotvec(), 0.0, atol=1e-7)
    far = two_bone(np.zeros(3), np.array([0.0, -2.0, 0.0]), 0.5, 0.5, np.array([1.0, 0.0, 0.0]))
    assert not far.reached
    np.testing.assert_allclose(far.end, [0.0, -1.0, 0.0], atol=1e-12)


def test_planar_leg_round_trip_and_reach():
    phi = np.radians(np.array([0.0, 30.0, 80.0, 100.0]))
    kap = np.radians(np.array([10.0, 60.0, 100.0, 12.0]))
    rel = planar_leg(phi, kap, 0.43, 0.43)
    p2, k2 = planar_leg_angles(rel[:, 1], rel[:, 2], 0.43, 0.43)
    np.testing.assert_allclose(p2, phi, atol=1e-9)
    np.testing.assert_allclose(k2, kap, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(rel, axis=1), [reach_for_flexion(0.43, 0.43, k) for k in kap])


def test_hip_drop_for_reach_known_answer():
    # Hip 0.9 above the ankle and 0.3 to the side, reach 0.8: may be sqrt(0.64 - 0.09) above.
    d = hip_drop_for_reach(np.array([0.3, 0.9, 0.0]), np.zeros(3), 0.8)
    assert d == pytest.approx(0.9 - np.sqrt(0.55))
    assert hip_drop_for_reach(np.array([0.0, 0.5, 0.0]), np.zeros(3), 0.8) == 0.0


def test_hermite_track_is_minimum_jerk_and_continuous():
    t = np.linspace(0, 1, 101)
    y = hermite_track(t, [0.0, 1.0], [0.0, 2.0])
    s = t
    np.testing.assert_allclose(y, 2.0 * (10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5), atol=1e-12)
    # A via key with a velocity: position and velocity continuous across it.
    t = np.linspace(0, 2, 2001)
    y = hermite_track(t, [0.0, 1.0, 2.0], [0.0, 1.0, 3.0], [0.0, 1.5, 0.0])
    v = np.gradient(y, t)
    i = 1000
    assert y[i] == pytest.approx(1.0)
    assert v[i] == pytest.approx(1.5, abs=1e-3)
    assert abs(v[i + 1] - v[i - 1]) < 1e-2
    assert y[0] == 0.0 and y[-1] == 3.0
    with pytest.raises(ValidationError):
        hermite_track(t, [0.0, 0.0], [0.0, 1.0])


# --------------------------------------------------------------------------- subjects
def test_subject_presets_differ_as_required():
    a, b = DATABASE_SUBJECT, TEST_SUBJECT
    assert abs(b.height - a.height) / a.height >= 0.08
    assert abs(b.tempo - a.tempo) / a.tempo >= 0.15
    style = ("amplitude", "stance_width", "toe_out", "knee_flexion", "trunk_lean", "arm_abduction",
             "elbow_flexion", "arm_swing", "guard_height", "sway_ap", "sway_ml", "hold_scale",
             "kick_chamber", "asymmetry", "dominant", "lateral_bias")
    assert sum(getattr(a, f) != getattr(b, f) for f in style) >= 10
    assert a.seed != b.seed
    assert a.skeleton.height() == pytest.approx(a.height)
    assert b.skeleton.height() == pytest.approx(b.height)


def test_subject_validation():
    with pytest.raises(ValidationError, match="tempo"):
        dataclasses.replace(DATABASE_SUBJECT, tempo=5.0)
    with pytest.raises(ValidationError, match="dominant"):
        dataclasses.replace(DATABASE_SUBJECT, dominant="both")
    with pytest.raises(ValidationError, match="overlapping"):
        dataclasses.replace(DATABASE_SUBJECT, stance_width=0.09)


def test_neutral_stance_geometry():
    for subj in SUBJECTS.values():
        st = neutral_stance(subj)
        sk = subj.skeleton
        m = neutral_pose(subj)
        sites = m.site_positions()[0]
        heel_l, heel_r = sites[sk.site_index("heel_l")], sites[sk.site_index("heel_r")]
        assert heel_l[0] - heel_r[0] == pytest.approx(subj.stance_width, abs=1e-9)  # McIlroy & Maki
        for side in SIDES:
            idx = [sk.site_index(n) for n in SOLE_SITES[side]]
            np.testing.assert_allclose(sites[idx, 1], 0.0, atol=1e-9)  # flat on the floor
        # soles centred on the pad, COM between the feet and ahead of the ankles
        np.testing.assert_allclose(st.foot_centres[:, 2], 0.0, atol=1e-9)
        com = center_of_mass(m)[0]
        assert com[0] == pytest.approx(subj.lateral_bias, abs=1e-6)
        assert 0.02 < com[2] - st.ankles[0, 2] < 0.07
        kf = np.mean([np.degrees(knee_flexion(m.positions(), sk, side))[0] for side in SIDES])
        assert kf == pytest.approx(np.degrees(subj.knee_flexion), abs=0.5)


# --------------------------------------------------------------------------- the repertoire
def test_every_procedural_class_generates(library):
    assert set(procedural_classes()) | {QUIET} == set(REPERTOIRE)
    for name, subj in SUBJECTS.items():
        neutral = neutral_pose(subj)
        for key in procedural_classes():
            b = library[(name, key, 0)]
            assert isinstance(b, Behaviour) and b.label == key
            m = b.motion
            assert m.rate == RATE and m.skeleton.n_joints == 21 and m.performer == subj.name
            assert 0 < b.onset < b.end < m.n_frames
            for frame in (0, m.n_frames - 1):  # starts and ends in the neutral stance
                d = (m.rotations[frame].inv() * neutral.rotations[0]).magnitude()
                assert np.max(d) < 1e-9, key
                np.testing.assert_allclose(m.root_positions[frame], neutral.root_positions[0], atol=1e-9)
            np.testing.assert_allclose(b.load.sum(axis=1), 1.0, atol=1e-9)
            assert np.array_equal(b.contacts, foot_contacts(m))  # internal sole sites agree with FK
            assert b.load.min() >= 0.0
            assert b.contacts[0].all() and b.contacts[-1].all()
            seg = b.segment(offset=100)
            assert seg.label == key and seg.start == b.onset + 100 and seg.end == b.end + 100


def test_generate_rejects_unknown_and_bad_parameters():
    rng = np.random.default_rng(0)
    with pytest.raises(KeyError, match="no procedural behaviour"):
        generate("hop/-/-", DATABASE_SUBJECT, rng)
    with pytest.raises(ValidationError):
        kick(DATABASE_SUBJECT, rng, "left", "very high")
    with pytest.raises(ValidationError):
        step(DATABASE_SUBJECT, rng, "left", "forward", distance=2.0)
    with pytest.raises(ValidationError):
        weight_transfer(DATABASE_SUBJECT, rng, "down", speed=0.0)


def test_determinism():
    for key in ("kick/right/middle", "step/left/backward", QUIET):
        a = generate(key, DATABASE_SUBJECT, np.random.default_rng(42))
        b = generate(key, DATABASE_SUBJECT, np.random.default_rng(42))
        c = generate(key, DATABASE_SUBJECT, np.random.default_rng(43))
        assert np.array_equal(a.motion.quats(), b.motion.quats())
        assert np.array_equal(a.motion.root_positions, b.motion.root_positions)
        assert (a.onset, a.end, a.meta) == (b.onset, b.end, b.meta)
        assert a.motion.n_frames != c.motion.n_frames or not np.array_equal(a.motion.quats(), c.motion.quats())


def test_kick_foot_heights_ordered(library):
    for name in SUBJECTS:
        for side in SIDES:
            peak = {}
            for h in ("low", "middle", "high"):
                peak[h] = [library[(name, f"kick/{side}/{h}", r)].motion.joint_positions("ankle", side)[:, 1].max()
                           for r in (0, 1)]
            assert max(peak["low"]) < min(peak["middle"]) - 0.1, (name, side, peak)
            assert max(peak["middle"]) < min(peak["high"]) - 0.1, (name, side, peak)
            # the stance foot never leaves the floor
            other = SIDES[1 - SIDES.index(side)]
            for h in ("low", "middle", "high"):
                assert library[(name, f"kick/{side}/{h}", 0)].contacts[:, SIDES.index(other)].all()


def test_kick_weight_shifts_before_the_foot_lifts(library):
    """Quasi-static: the COM is over the stance foot (within its sole) before the kicking foot leaves."""
    for name, subj in SUBJECTS.items():
        st = neutral_stance(subj)
        for side in SIDES:
            b = library[(name, f"kick/{side}/low", 0)]
            k = SIDES.index(side)
            lift = np.flatnonzero(~b.contacts[:, k])[0]
            com = center_of_mass(b.motion)[lift]
            stance = st.foot_centres[1 - k]
            assert abs(com[0] - stance[0]) < 0.5 * subj.skeleton.foot.width
            assert b.load[lift - 1, k] < 0.1  # nearly unloaded (postural sway aside)


def test_weight_transfers_move_the_com(library):
    axis = {"left": (0, 1.0), "right": (0, -1.0), "forward": (2, 1.0), "backward": (2, -1.0), "down": (1, -1.0)}
    for name in SUBJECTS:
        for d, (i, sgn) in axis.items():
            b = library[(name, f"weight-transfer/-/{d}", 0)]
            com = center_of_mass(b.motion)
            shift = sgn * (com[:, i] - com[0, i])
            assert shift.max() >= 0.03, (name, d, shift.max())
            assert b.contacts.all()  # both feet stay down
            np.testing.assert_allclose(com[-1], com[0], atol=1e-9)
            if d != "down":  # the other horizontal axis barely moves (postural sway aside)
                j = 2 if i == 0 else 0
                held = shift > 0.8 * shift.max()
                assert np.abs(com[held, j] - com[0, j]).max() < 0.02


def test_slow_transfers_take_longer():
    kw = dict(amount=0.12, hold=0.5)
    slow = weight_transfer(DATABASE_SUBJECT, np.random.default_rng(1), "down", speed=0.4, **kw)
    fast = weight_transfer(DATABASE_SUBJECT, np.random.default_rng(1), "down", speed=1.2, **kw)
    moving = lambda b: b.get("duration") - b.get("hold")  # noqa: E731
    assert moving(slow) == pytest.approx(3.0 * moving(fast), rel=1e-9)
    assert slow.get("speed") == 0.4


def test_steps_displace_the_stepping_ankle_and_return(library):
    direction = {"forward": np.array([0, 0, 1.0]), "backward": np.array([0, 0, -1.0]),
                 "left": np.array([1.0, 0, 0]), "right": np.array([-1.0, 0, 0])}
    for name in SUBJECTS:
        for side in SIDES:
            other = SIDES[1 - SIDES.index(side)]
            for d, u in direction.items():
                b = library[(name, f"step/{side}/{d}", 0)]
                a = b.motion.joint_positions("ankle", side)
                disp = a - a[0]
                # where the foot is flat on the floor (all its sole sites down): the landed displacement
                sk = b.motion.skeleton
                idx = [sk.site_index(n) for n in SOLE_SITES[side]]
                flat = (b.motion.site_positions()[:, idx, 1] < CONTACT_THRESHOLD).all(axis=1)
                disp = np.where(flat[:, None], disp, 0.0)
                along = disp @ u
                far = int(np.argmax(along))
                assert along[far] >= 0.1, (name, side, d, along[far])
                assert np.all(np.abs(disp[far]) <= along[far] + 1e-12)  # the named direction dominates
                if d in ("forward", "backward"):
                    assert along[far] <= 0.25 + 1e-9
                np.testing.assert_allclose(a[-1], a[0], atol=1e-9)  # back to stance
                o = b.motion.joint_positions("ankle", other)
                assert np.abs(o - o[0]).max() < 1e-9  # the stance foot stays put
                assert (~b.contacts[:, SIDES.index(side)]).sum() > 10  # it really lifts (twice)
                assert len(_runs(~b.contacts[:, SIDES.index(side)])) == 2


def test_planted_feet_do_not_slide(library):
    """Each sole site, during each stretch it touches the floor, stays within 5 mm of where it touched."""
    for (name, key, r), b in library.items():
        sites = b.motion.site_positions()
        sk = b.motion.skeleton
        for side in SIDES:
            for site in SOLE_SITES[side]:
                s = sk.site_index(site)
                for run in _runs(sites[:, s, 1] < CONTACT_THRESHOLD):
                    p = sites[run, s][:, [0, 2]]
                    slide = np.max(np.linalg.norm(p - p[0], axis=1))
                    assert slide < 0.005, (name, key, site, slide)


def test_swing_foot_clears_the_floor(library):
    for (name, key, r), b in library.items():
        sites = b.motion.site_positions()
        sk = b.motion.skeleton
        assert sites[:, :6, 1].min() > -0.001, (name, key)  # nothing goes through the floor
        for k, side in enumerate(SIDES):
            idx = [sk.site_index(n) for n in SOLE_SITES[side]]
            for run in _runs(~b.contacts[:, k]):
                mid = run[len(run) // 2]
                assert sites[mid, idx, 1].min() > 0.01, (name, key, side)


def test_kick_com_over_the_stance_foot_in_single_support(library):
    """A kick's long single stance is quasi-static: the COM stays over the stance sole throughout."""
    for (name, key, r), b in library.items():
        if not key.startswith("kick"):
            continue
        sk = b.motion.skeleton
        com = center_of_mass(b.motion)
        sites = b.motion.site_positions()
        half_w = 0.5 * sk.foot.width
        for k, side in enumerate(SIDES):
            single = b.contacts[:, k] & ~b.contacts[:, 1 - k]
            if not single.any():
                continue
            heel = sites[single, sk.site_index(SOLE_SITES[side][0])][:, [0, 2]]
            tip = sites[single, sk.site_index(SOLE_SITES[side][2])][:, [0, 2]]
            axis = (tip - heel) / np.linalg.norm(tip - heel, axis=1, keepdims=True)
            rel = com[single][:, [0, 2]] - heel
            along = np.sum(rel * axis, axis=1)
            across = np.abs(rel[:, 0] * axis[:, 1] - rel[:, 1] * axis[:, 0])
            length = np.linalg.norm(tip - heel, axis=1)
            assert np.all((along > 0) & (along < length) & (across < half_w)), (name, key, side)


def _sole_polygon(sites, sk, side, frame, half_w):
    """The four corners (xz) of a foot's sole at a frame: heel and toe tip +- half the foot width."""
    heel = sites[frame, sk.site_index(SOLE_SITES[side][0])][[0, 2]]
    tip = sites[frame, sk.site_index(SOLE_SITES[side][2])][[0, 2]]
    a = (tip - heel) / np.linalg.norm(tip - heel)
    n = np.array([-a[1], a[0]]) * half_w
    return np.array([heel + n, heel - n, tip + n, tip - n])


def test_step_single_support_is_dynamically_stable(library):
    """A step's single support is dynamic; the body falls toward the foot's landing and is caught.

    With the APA and toe-off times of real steps (~0.5 s) the COP can only
    push the COM part of the way toward the stance foot before the swing
    foot leaves (linear inverted pendulum, ``p = x - h x''/g``); the body
    then falls toward the side of the step while the foot is in the air
    (Lyon & Day, Exp. Brain Res. 115, 1997). So instead of the quasi-static
    condition (COM over the stance sole) the checks are: the COM stays
    within the area spanned by the stance sole and the swing sole where it
    left and where it lands, and at landing the extrapolated COM
    (``x + x'/omega``, Hof, Gazendam & Sinke, J. Biomech. 38, 2005) is
    inside the new base of support, so the COM can be stopped there.
    """
    for (name, key, r), b in library.items():
        if not key.startswith("step"):
            continue
        m = b.motion
        sk = m.skeleton
        sites = m.site_positions()
        com = center_of_mass(m)
        vel = np.gradient(com, 1.0 / m.rate, axis=0)
        xcom = com[:, [0, 2]] + vel[:, [0, 2]] / np.sqrt(9.81 / com[:, 1:2])
        half_w = 0.5 * sk.foot.width
        k = SIDES.index(parse_class(key)[1])
        for run in _runs(~b.contacts[:, k]):
            lift, land = run[0], run[-1] + 1
            stance = _sole_polygon(sites, sk, SIDES[1 - k], lift, half_w)
            before = _sole_polygon(sites, sk, SIDES[k], lift - 1, half_w)
            after = _sole_polygon(sites, sk, SIDES[k], min(land + 10, m.n_frames - 1), half_w)
            spanned = Delaunay(np.vstack([stance, before, after]))
            assert (spanned.find_simplex(com[run][:, [0, 2]]) >= 0).all(), (name, key)
            new_base = Delaunay(np.vstack([stance, after]))
            assert new_base.find_simplex(xcom[land:land + 1])[0] >= 0, (name, key)


def test_the_com_moves_only_as_the_feet_can_push_it(library):
    """The COP that the COM's horizontal acceleration implies, ``p = x - h x''/g``, stays under the feet.

    The pad simulator renders this relation; a COM path needing a COP outside
    the soles in contact could not be produced by the floor (it would be
    clipped). Checked against the convex hull of the full soles in contact
    (heel to toe tip, the foot's width), 5 mm slack. Vertical acceleration is
    left out: a high kick's leg swing makes ``g + y''`` small for an instant,
    which the pad simulator's 6 Hz COM filter smooths away.
    """
    for (name, key, r), b in library.items():
        m = b.motion
        sk = m.skeleton
        sites = m.site_positions()
        com = center_of_mass(m)
        acc = np.gradient(np.gradient(com, 1.0 / m.rate, axis=0), 1.0 / m.rate, axis=0)
        cop = com[:, [0, 2]] - (com[:, 1] / 9.81)[:, None] * acc[:, [0, 2]]
        half_w = 0.5 * sk.foot.width
        worst = 0.0
        for i in range(0, m.n_frames, 2):
            soles = np.vstack([_sole_polygon(sites, sk, side, i, half_w) for k, side in enumerate(SIDES)
                               if b.contacts[i, k]])
            eq = ConvexHull(soles).equations  # a x + b z + c <= 0 inside, (a, b) unit
            worst = max(worst, float(np.max(eq[:, :2] @ cop[i] + eq[:, 2])))
        assert worst < 0.005, (name, key, worst)


def _point_mass_cop(motion):
    """COM ``(T, 3)`` and its point-mass COP ``(T, 2)`` (xz): ``p = x - h x'' / (g + y'')`` (the pad simulator's)."""
    com = center_of_mass(motion)
    dt = 1.0 / motion.rate
    acc = np.gradient(np.gradient(com, dt, axis=0), dt, axis=0)
    return com, com[:, [0, 2]] - (com[:, 1] / (9.81 + acc[:, 1]))[:, None] * acc[:, [0, 2]]


def _lift_and_land(b, k):
    """First frame the foot ``k`` is off the floor, and the first frame it is back."""
    lift = int(np.flatnonzero(~b.contacts[:, k])[0])
    return lift, lift + int(np.flatnonzero(b.contacts[lift:, k])[0])


def test_pendulum_com_obeys_the_pendulum_and_starts_and_stops_at_rest():
    t = np.arange(0.0, 4.0, 1.0 / 60.0)
    times = [0.5, 0.8, 1.3, 1.8, 2.4, 3.0]
    cop = np.array([[0.0, 0.0], [0.0, 0.0], [0.08, 0.02], [0.08, 0.06], [0.15, 0.10], [0.15, 0.10]])
    h = 0.95
    com, p, keys = pendulum_com(t, times, cop, (1, 4), h)
    # the discrete pendulum x - h/g x'' = p holds everywhere (outside the keys at rest)
    lam = h / (9.81 * (1.0 / 60.0) ** 2)
    resid = com[1:-1] - lam * (com[2:] - 2.0 * com[1:-1] + com[:-2]) - p[1:-1]
    assert np.abs(resid).max() < 1e-6
    np.testing.assert_array_equal(com[t <= 0.5], np.zeros((np.sum(t <= 0.5), 2)))
    np.testing.assert_allclose(com[t >= 3.0], np.tile(cop[-1], (np.sum(t >= 3.0), 1)), atol=1e-12)
    # only the free keys change: the COP moves away from the goal first (APA) and past it to stop
    np.testing.assert_array_equal(np.delete(keys, [1, 4], axis=0), np.delete(cop, [1, 4], axis=0))
    assert np.all(keys[1] < 0.0) and np.all(keys[4] > cop[-1])
    # linear: mirrored and scaled keys give the mirrored, scaled COM
    com2, _, _ = pendulum_com(t, times, cop * [-2.0, 1.0], (1, 4), h)
    np.testing.assert_allclose(com2, com * [-2.0, 1.0], atol=1e-12)
    with pytest.raises(ValidationError):
        pendulum_com(t, times, cop, (0, 4), h)
    # continuing a motion: re-solving the tail from the COM's state there reproduces the tail
    i = int(np.searchsorted(t, times[2] - 1e-9))
    tail, _, tkeys = pendulum_com(t, times[2:], keys[2:], (1, 2), h, start=com[i - 1:i + 1])
    np.testing.assert_allclose(tail[i:], com[i:], atol=1e-9)
    np.testing.assert_allclose(tkeys, keys[2:], atol=1e-9)
    assert np.isnan(tail[:i]).all()


def test_step_apas_point_the_way():
    """Measured from the generated motion's COM: the step-initiation APAs of the literature.

    Every step first loads the swing foot (the COP moves toward it) while the
    COM starts toward the stance foot (Brenière & Do 1986; Jian et al.,
    Gait & Posture 1, 1993; Yiou et al. 2017 review). Forward the COP first
    moves backward and the COM forward before toe-off; backward the reverse.
    An open side step needs a smaller sideways APA, and the body falls toward
    the step side during the swing (Lyon & Day 1997: the wider the step, the
    less the COM is first moved toward the stance foot); a cross-over step
    carries it over the stance foot toward the crossing foot, a little
    forward. Quiet-standing sway
    (COP range ~2-3 cm) can hide a slow performer's small AP APA, so this
    checks sway-free variants of both presets, two repetitions each.
    """
    for subj0 in SUBJECTS.values():
        subj = dataclasses.replace(subj0, sway_ap=0.0, sway_ml=0.0)
        rng = np.random.default_rng(5)
        for _ in range(2):
            for side in SIDES:
                k = SIDES.index(side)
                sg = 1.0 if side == "left" else -1.0  # +X is the subject's left
                for d in ("forward", "backward", "left", "right"):
                    b = step(subj, rng, side, d)
                    com, cop = _point_mass_cop(b.motion)
                    on = b.onset
                    lift, land = _lift_and_land(b, k)
                    ml = sg * (cop[on:lift, 0] - cop[0, 0])  # toward the swing foot
                    ap = cop[on:lift, 1] - cop[0, 1]
                    tag = (subj.name, side, d)
                    wide = d == side  # the sideways APA is smaller before an open side step (Lyon & Day)
                    assert ml.max() > (0.01 if wide else 0.02), tag
                    to_stance = int(np.argmax(ml < -0.02))
                    assert to_stance > np.argmax(ml), tag  # swing side first, then the stance side
                    assert sg * (com[lift, 0] - com[on, 0]) < -0.003, tag  # the COM heads for the stance foot
                    assert b.load[on:lift, k].max() > (0.55 if wide else 0.6) and b.load[lift - 1, k] < 0.1, tag
                    v = np.gradient(com, 1.0 / b.motion.rate, axis=0)[land]
                    if d == "forward":
                        assert ap.min() < -0.003 and np.argmin(ap) < to_stance, tag
                        assert com[lift, 2] - com[on, 2] > 0.005 and v[2] > 0.05, tag
                    elif d == "backward":
                        assert ap.max() > 0.003 and np.argmax(ap) < to_stance, tag
                        assert com[lift, 2] - com[on, 2] < -0.005 and v[2] < -0.05, tag
                    elif d == side:  # open side step: falls toward the step side
                        assert sg * v[0] > 0.03, tag
                    else:  # cross-over: travels over the stance foot, a little forward
                        assert -sg * v[0] > 0.05 and v[2] > 0.0, tag


def test_step_timing_as_in_step_initiation(library):
    """Toe-off ~0.4-0.6 s after the first COP change, swing ~0.3-0.45 s (at tempo 1, speed 1).

    Jian et al. 1993; Caderby et al., J. Biomech. 47, 2014; with the
    per-repetition jitter of the subject (``variability``) as slack.
    """
    for name, subj in SUBJECTS.items():
        slack = 2.5 * subj.variability
        for side in SIDES:
            for d in ("forward", "backward", "left", "right"):
                b = library[(name, f"step/{side}/{d}", 0)]
                scale = b.get("speed") / subj.tempo  # to tempo 1, speed 1
                lift, land = _lift_and_land(b, SIDES.index(side))
                toe_off = (lift - b.onset) / RATE * scale
                swing = (land - lift) / RATE * scale
                assert 0.4 * (1 - slack) - 0.03 < toe_off < 0.6 * (1 + slack), (name, side, d, toe_off)
                if not b.get("crossover"):  # foot-off to foot-contact; contact is sole sites below 5 mm,
                    # so the measured swing misses the first and last few mm of the foot's path
                    assert 0.3 * (1 - slack) - 0.05 < swing < 0.45 * (1 + slack), (name, side, d, swing)


def test_kick_height_shows_in_the_weight_shift():
    """A higher kick shifts the weight faster and further and works the stance foot's COP harder.

    Controlled comparison (both presets and sides, without the per-repetition
    jitter and the sway, at speed 1 and amplitude 1): from low to middle to
    high the APA toward the kicking foot grows and peaks sooner, the COM ends
    nearer the stance sole's middle, and the COP runs further along the
    stance foot while the leg is up. A low kick's onset stays close to a
    small step's (the paper's small kick / small step confusion, §7): lift-off
    within 0.2 s (x tempo) of a small forward step's.
    """
    for subj0 in SUBJECTS.values():
        subj = dataclasses.replace(subj0, variability=0.0, sway_ap=0.0, sway_ml=0.0)
        st = neutral_stance(subj)
        for side in SIDES:
            k = SIDES.index(side)
            sg = 1.0 if side == "left" else -1.0
            rows = []
            for h in ("low", "middle", "high"):
                b = kick(subj, np.random.default_rng(1), side, h, speed=1.0, amplitude=1.0)
                com, cop = _point_mass_cop(b.motion)
                lift, land = _lift_and_land(b, k)
                inner = slice(lift + 6, land - 6)
                ml = sg * (cop[b.onset:lift, 0] - cop[0, 0])
                rows.append([ml.max(), -np.argmax(ml), -abs(com[inner, 0].mean() - st.foot_centres[1 - k, 0]),
                             np.std(cop[inner, 1])])
            rows = np.array(rows)
            steps = np.diff(rows, axis=0)
            assert np.all(steps[:, [0, 2, 3]] > 0) and np.all(steps[:, 1] >= 0), (subj.name, side, rows)
            assert rows[2, 1] > rows[0, 1], (subj.name, side, rows)  # the high kick's APA peaks sooner
            low = kick(subj, np.random.default_rng(1), side, "low", speed=1.0, amplitude=1.0)
            small = step(subj, np.random.default_rng(1), side, "forward", distance=0.15, speed=1.0)
            gap = (_lift_and_land(low, k)[0] - low.onset - _lift_and_land(small, k)[0] + small.onset) / RATE
            assert 0.0 <= gap < 0.2 * subj.tempo, (subj.name, side, gap)


def test_feet_touch_only_the_pad(library):
    """Wherever a sole site touches the floor it is on the pad (1.016 m wide, 0.813 m front to back)."""
    hx, hz = 0.5 * PAPER_PAD.width, 0.5 * PAPER_PAD.depth
    for (name, key, r), b in library.items():
        s = b.motion.site_positions()[:, :6]
        down = s[..., 1] < CONTACT_THRESHOLD
        assert down.any(axis=1).all()
        assert np.abs(s[..., 0][down]).max() < hx and np.abs(s[..., 2][down]).max() < hz, (name, key)


# Peak joint angular speed bounds (deg/s), per kind of behaviour. Kicks: the
# knee extends at up to ~1000 deg/s in our sub-maximal kicks; trained
# maximal front kicks reach more (Vagner et al., Sports 11(8):141, 2023,
# review of front/roundhouse kick kinematics), so 1500 deg/s is a human
# bound. Punches: elbow extension of a straight punch, same order. Steps:
# knee angular velocity in walking peaks at about 300-450 deg/s (Winter,
# Biomechanics and Motor Control of Human Movement, 2009, gait data); a
# quasi-static step should not exceed 600. Weight transfers and quiet
# standing are slow postural movements.
_SPEED_BOUND = {"kick": 1500.0, "punch": 1500.0, "step": 600.0, "weight-transfer": 200.0, "quiet": 30.0}
# Angular acceleration bounds (deg/s^2): a minimum-jerk move of 90 deg in
# 0.15 s peaks at 5.77 * 90 / 0.15^2 = 23000 deg/s^2; any jump of angular
# velocity by w within a frame is an acceleration of 60 w, so these bounds
# also rule out velocity jumps above bound / 60 deg/s.
_ACCEL_BOUND = {"kick": 35000.0, "punch": 25000.0, "step": 20000.0, "weight-transfer": 3000.0, "quiet": 300.0}


def test_joint_angular_velocity_bounds(library):
    for (name, key, r), b in library.items():
        w = np.degrees(np.linalg.norm(_ang_vel(b.motion), axis=-1))
        assert w.max() < _SPEED_BOUND[parse_class(key)[0]], (name, key, w.max())


def test_smoothness(library):
    for (name, key, r), b in library.items():
        w = np.degrees(_ang_vel(b.motion))
        acc = np.linalg.norm(np.diff(w, axis=0), axis=-1) * RATE
        assert acc.max() < _ACCEL_BOUND[parse_class(key)[0]], (name, key, acc.max())
        # at rest at both ends, so behaviours concatenate with quiet standing without a kink
        assert np.linalg.norm(w[0], axis=-1).max() < 1.0 and np.linalg.norm(w[-1], axis=-1).max() < 1.0


def test_joint_angle_ranges(library):
    for (name, key, r), b in library.items():
        m = b.motion
        sk = m.skeleton
        pos = m.positions()
        rv = np.degrees(m.rotations.as_rotvec())
        for side in SIDES:
            kf = np.degrees(knee_flexion(pos, sk, side))
            assert kf.min() >= 0.0 and kf.max() <= 150.0
            assert rv[:, sk.role("knee", side), 0].min() > -5.0  # no hyperextension
            hf = np.degrees(hip_angles(pos, sk, side)[0])
            assert -30.0 < hf.min() and hf.max() < 125.0, (name, key, hf.min(), hf.max())
            ank = rv[:, sk.role("ankle", side), 0]  # + plantarflexion, - dorsiflexion
            assert -35.0 < ank.min() and ank.max() < 50.0, (name, key, ank.min(), ank.max())
            elbow = rv[:, sk.role("elbow", side), 0]  # elbow flexion is negative about X
            assert -150.0 < elbow.min() and elbow.max() < 5.0


def test_punches_keep_the_feet_planted_and_reach_their_heights(library):
    for name, subj in SUBJECTS.items():
        for side in SIDES:
            top = {}
            for h in ("low", "middle", "high"):
                b = library[(name, f"punch/{side}/{h}", 0)]
                assert b.contacts.all()
                sites = b.motion.site_positions()[:, :6]
                assert np.ptp(sites, axis=0).max() < 1e-9  # feet fixed and flat
                wrist = b.motion.joint_positions("wrist", side)
                far = np.argmax(wrist[:, 2])
                top[h] = wrist[far, 1]
                com = center_of_mass(b.motion)
                assert np.linalg.norm(com - com[0], axis=1).max() < 0.07  # only a slight weight shift
            assert top["low"] < top["middle"] < top["high"], (name, side, top)


def test_quiet_standing_sway_in_published_range():
    """COM sway of quiet standing: AP RMS 4-8 mm, ML 2-5 mm, power below 1 Hz.

    Order of healthy young adults' quiet-stance sway (Prieto et al., IEEE TBME
    43(9), 1996, for the COP; the COM sways somewhat less, Winter 1995).
    """
    b = quiet_standing(DATABASE_SUBJECT, np.random.default_rng(3), duration=30.0)
    assert b.label == QUIET and b.contacts.all()
    com = center_of_mass(b.motion)
    inner = slice(int(RATE), -int(RATE))  # away from the tapered ends
    ml = com[inner, 0] - com[inner, 0].mean()
    ap = com[inner, 2] - com[inner, 2].mean()
    assert 0.004 <= np.sqrt(np.mean(ap ** 2)) <= 0.008
    assert 0.002 <= np.sqrt(np.mean(ml ** 2)) <= 0.005
    for x in (ap, ml):
        power = np.abs(np.fft.rfft(x)) ** 2
        f = np.fft.rfftfreq(x.size, 1.0 / RATE)
        assert power[f < 1.0].sum() / power.sum() > 0.95
    sites = b.motion.site_positions()[:, :6]
    assert np.ptp(sites, axis=0).max() < 1e-9
