"""Foot contact through transitions (§6.2) and the footskate metric, on hand-made standing motions."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from footsee.editing import (
    blend_transition,
    contact_intervals,
    detect_contacts,
    fix_transition_contacts,
    footskate,
    footskate_per_contact,
    splice_contacts,
    transition_offsets,
)
from footsee.errors import ValidationError
from footsee.motion import Motion
from footsee.skeleton import common_skeleton

SK = common_skeleton(1.75)
J = SK.n_joints
LEG = -(SK.offsets[SK.role("knee", "left"), 1] + SK.offsets[SK.role("ankle", "left"), 1])
X = np.array([1.0, 0.0, 0.0])
AL, AR = SK.role("ankle", "left"), SK.role("ankle", "right")


def lean(T, shift, lifts=(), held=None, root_xz=(0.0, 0.0)):
    """Straight legs tilted so the pelvis sits ``shift`` (x, z) metres off the feet; feet flat on the floor.

    ``lifts``: (side, start, stop) — that foot lifts (hip and knee flex) and comes back down in place.
    ``held``: a side whose foot is held lifted throughout.
    """
    sx, sz = shift
    phi = np.arcsin(-sx / LEG)
    th = np.arcsin(sz / (LEG * np.cos(phi)))
    tilt = Rotation.from_rotvec([th, 0, 0]) * Rotation.from_rotvec([0, 0, phi])
    q = np.tile([0, 0, 0, 1.0], (T, J, 1))
    t = np.arange(T)
    for side in ("left", "right"):
        bump = np.zeros(T)
        for sd, a, b in lifts:
            if sd == side:
                bump = bump + np.sin(np.pi * np.clip((t - a) / (b - a), 0, 1))
        if held == side:
            bump = np.ones(T)
        hip = (tilt * Rotation.from_rotvec(np.outer(-0.5 * bump, X))).as_quat()
        knee = Rotation.from_rotvec(np.outer(0.9 * bump, X)).as_quat()
        q[:, SK.role("hip", side)] = hip
        q[:, SK.role("knee", side)] = knee
        q[:, SK.role("ankle", side)] = (Rotation.from_quat(hip) * Rotation.from_quat(knee)).inv().as_quat()
    rots = Rotation.from_quat(q)
    probe = Motion(SK, rots[:1], np.zeros((1, 3)), 60.0)
    low = probe.site_positions()[0, :6, 1].min()
    root = np.zeros((T, 3))
    root[:, 0], root[:, 1], root[:, 2] = root_xz[0], -low, root_xz[1]
    return Motion(SK, rots, root, 60.0, name=f"lean{shift}")


@pytest.fixture(scope="module")
def weight_shift():
    """Quiet stance, then a 20-frame blend into a stance with the pelvis 6 cm left and 4 cm ahead of the
    feet, which then lifts the left foot (output frames ~70-90) and the right foot (~100-120)."""
    A = lean(40, (0.0, 0.0))
    B = lean(130, (0.06, 0.04), lifts=[("left", 40, 60), ("right", 70, 90)])
    out = blend_transition(A, B, 30, 0, 20)
    c = splice_contacts(detect_contacts(A), detect_contacts(B), 30, 0, 20)
    return out, c


def test_detect_contacts_height_and_speed():
    B = lean(130, (0.06, 0.04), lifts=[("left", 40, 60), ("right", 70, 90)])
    c = detect_contacts(B)
    assert c[:40].all() and c[61:70].all() and c[91:].all()
    assert not c[45:56, 0].any() and c[45:56, 1].all()
    assert not c[75:86, 1].any() and c[75:86, 0].all()
    # Feet on the floor but sliding at 1 m/s are not in contact; at 0.1 m/s they are.
    for speed, want in ((1.0, False), (0.1, True)):
        m = lean(30, (0.0, 0.0))
        root = m.root_positions.copy()
        root[:, 2] = speed * np.arange(30) / 60.0
        assert detect_contacts(m.with_(root_positions=root))[2:-2].all() == want
        assert detect_contacts(m.with_(root_positions=root))[2:-2].any() == want


def test_footskate_known_answer():
    m = lean(31, (0.0, 0.0))
    root = m.root_positions.copy()
    root[:, 0] = 0.3 * np.arange(31) / 60.0  # sideways at 0.3 m/s for 0.5 s = 150 mm
    c = np.ones((31, 2), dtype=bool)
    c[10:13, 1] = False  # right contact split in two: 10 frames then 18 frames
    ivs, mm = footskate_per_contact(m.with_(root_positions=root), c)
    assert [(iv.foot, iv.start, iv.stop) for iv in ivs] == [(0, 0, 31), (1, 0, 10), (1, 13, 31)]
    assert mm == pytest.approx([150.0, 45.0, 85.0])
    assert footskate(m.with_(root_positions=root), c) == pytest.approx((150 + 45 + 85) / 3)
    assert footskate(m, c) == pytest.approx(0.0, abs=1e-9)
    assert np.isnan(footskate(m, np.zeros((31, 2), dtype=bool)))
    assert contact_intervals(np.zeros((0, 2), dtype=bool)) == []


def test_both_feet_planted_through_a_blend(weight_shift):
    out, c = weight_shift
    fixed = fix_transition_contacts(out, c, [(30, 50)])
    ivs, before = footskate_per_contact(out, c)
    _, after = footskate_per_contact(fixed, c)
    through = np.array([iv.start < 50 and iv.stop > 30 for iv in ivs])  # contacts spanning the transition
    print(f"\nfootskate through the transition (mm per contact): without contact handling "
          f"{before[through].round(1).tolist()}, with {after[through].round(3).tolist()}")
    assert through.sum() == 2
    assert np.all(before[through] > 20.0)
    assert np.all(after[through] < 5.0)
    # The Delta is the planar offset of the feet between the two stances (the pelvis shift), hand-computed.
    off = transition_offsets(out, c, [(30, 50)])
    assert np.allclose(off.delta[50:70], [0.06, 0.0, 0.04], atol=1e-9)
    assert np.all(off.delta[:30] == 0)
    # The planted feet are exactly where they were before the transition.
    p = fixed.positions()
    assert np.max(np.abs(p[:70, [AL, AR]][:, :, [0, 2]] - p[0, [AL, AR]][:, [0, 2]])) < 1e-9


def test_deltas_compose_over_successive_cuts():
    A, B, C = lean(30, (0.0, 0.0)), lean(30, (0.05, 0.0)), lean(30, (0.02, -0.06))
    ab = blend_transition(A, B, 30, 0, 0)  # hard cuts, root continuing
    abc = blend_transition(ab, C, 60, 0, 0)
    c = detect_contacts(A)
    c = np.concatenate([c, detect_contacts(B), detect_contacts(C)])
    off = transition_offsets(abc, c, [30, 60])
    assert np.allclose(off.delta[30:60], [0.05, 0, 0.0], atol=1e-9)  # Delta_AB
    assert np.allclose(off.delta[60:], [0.02, 0, -0.06], atol=1e-9)  # Delta_AB + Delta_BC
    fixed = abc.with_(root_positions=abc.root_positions + off.delta)
    assert footskate(fixed, c) < 1e-6
    assert footskate(abc, c) > 20.0


def test_one_foot_planted_roots_at_the_stance_ankle():
    A = lean(40, (0.0, 0.0), held="left")
    B = lean(60, (0.05, -0.03), held="left")
    out = blend_transition(A, B, 30, 0, 20)
    c = splice_contacts(detect_contacts(A), detect_contacts(B), 30, 0, 20)
    assert not c[:, 0].any() and c[:, 1].all()
    off = transition_offsets(out, c, [(30, 50)])
    assert not off.anchored[:, 0].any() and off.anchored[30:, 1].all()
    fixed = out.with_(root_positions=out.root_positions + off.delta)
    before, after = footskate(out, c), footskate(fixed, c)
    print(f"\nsingle support: stance-foot skate without {before:.1f} mm, with {after:.3f} mm")
    assert before > 20.0 and after < 5.0
    p = fixed.positions()
    assert np.max(np.abs(p[:, AR, [0, 2]] - p[0, AR, [0, 2]])) < 1e-9  # the stance ankle stays put
    # while the body is morphed into B's stance: the pelvis ends up B's shift away from the stance ankle.
    rel = p[:, 0, [0, 2]] - p[:, AR, [0, 2]]
    assert np.allclose(rel[-1] - rel[0], [0.05, -0.03], atol=1e-9)


def test_delta_reset_completes_within_stated_time(weight_shift):
    out, c = weight_shift
    for reset_time in (0.5, 0.25):
        off = transition_offsets(out, c, [(30, 50)], reset_time=reset_time)
        N = off.reset_frames
        assert N == round(reset_time * 60)
        assert len(off.resets) == 1
        b, done = off.resets[0]
        # The last anchored contact (right foot; the left lifted first) breaks at b.
        assert c[b - 1, 1] and not c[b, 1] and not off.anchored[b:].any()
        assert done == b + N - 1 and (done - b) / 60.0 <= reset_time
        mag = np.linalg.norm(off.delta, axis=1)
        assert np.all(mag[done:] == 0) and mag[done - 1] > 0
        assert np.all(np.diff(mag[b - 1:done + 1]) <= 1e-12)  # decays monotonically
        assert np.max(np.abs(np.diff(mag[b - 1:done + 1]))) <= 1.5 * mag[b - 1] / N + 1e-9  # smoothly
    # The price of resetting with a foot planted: it slides with the reset (reported, not hidden).
    fixed = fix_transition_contacts(out, c, [(30, 50)])
    ivs, mm = footskate_per_contact(fixed, c)
    later = [m for iv, m in zip(ivs, mm) if iv.start >= 50]
    carried = fix_transition_contacts(out, c, [(30, 50)], carry_to_planted=True)
    _, mm_carry = footskate_per_contact(carried, c)
    print(f"\nfootskate of contacts landing after the transition: paper reset {np.round(later, 1).tolist()} mm,"
          f" carry_to_planted {np.round(mm_carry, 3).tolist()} mm (all contacts)")
    assert max(later) > 20.0 and mm_carry.max() < 5.0


def test_validation():
    m = lean(10, (0.0, 0.0))
    with pytest.raises(ValidationError):
        transition_offsets(m, np.ones((9, 2), dtype=bool), [3])
    with pytest.raises(ValidationError):
        transition_offsets(m, np.ones((10, 2), dtype=bool), [(0, 4)])


# ---------------------------------------------------------------------------------------
# the per-frame rule, by hand
# ---------------------------------------------------------------------------------------
def test_contact_step_by_hand():
    """Anchors at a transition, the mean of both, a lift re-sets the other, then the eased reset."""
    from footsee.editing.blend import smoothstep
    from footsee.editing.contact import contact_state, contact_step

    both, left_only, none = (True, True), (True, False), (False, False)
    s = contact_state(both, [[0.10, 0.0], [-0.10, 0.0]], delta=(0.01, 0.0))
    # a transition frame: both feet planted before and now -> anchored where they were shown (raw + Delta)
    s, broke = contact_step(s, both, [[0.20, 0.05], [0.00, 0.03]], True, 4)
    assert not broke and s.anchored == (True, True)
    np.testing.assert_allclose(s.anchors, [[0.11, 0.0], [-0.09, 0.0]], atol=1e-15)
    np.testing.assert_allclose(s.delta, [((0.11 - 0.20) + (-0.09 - 0.00)) / 2, ((0 - 0.05) + (0 - 0.03)) / 2])
    # outside the transition the anchors hold: the Delta follows the raw ankles
    s, _ = contact_step(s, both, [[0.21, 0.05], [0.01, 0.03]], False, 4)
    np.testing.assert_allclose(s.delta, [-0.10, -0.04])
    # the right foot lifts: the left anchor is re-set at its shown position of the previous frame
    s, broke = contact_step(s, left_only, [[0.25, 0.05], [0.30, 0.30]], False, 4)
    assert not broke and s.anchored == (True, False)
    np.testing.assert_allclose(s.anchors[0], [0.21 - 0.10, 0.05 - 0.04])
    np.testing.assert_allclose(s.delta, [0.11 - 0.25, 0.01 - 0.05])
    d0 = np.array(s.delta)
    # the left foot lifts too: a reset over N = 4 frames, Delta (1 - smoothstep(n / 4)), zero at n = 4
    for n in range(1, 6):
        s, broke = contact_step(s, none, [[9.0, 9.0], [9.0, 9.0]], False, 4)
        assert broke == (n == 1) and s.anchored == (False, False)
        np.testing.assert_allclose(s.delta, d0 * (1 - float(smoothstep(min(n, 4) / 4))), atol=1e-15)
    assert s.delta == (0.0, 0.0) and s.reset is None
    # a foot planted outside a transition does not become an anchor
    s, _ = contact_step(s, left_only, [[0.0, 0.0], [0.0, 0.0]], False, 4)
    s, _ = contact_step(s, left_only, [[0.0, 0.0], [0.0, 0.0]], False, 4)
    assert s.anchored == (False, False)


def test_contact_step_transition_cancels_a_reset_and_carry_hands_over():
    from footsee.editing.contact import contact_state, contact_step

    s = contact_state((True, True), [[0.0, 0.0], [0.0, 0.0]])
    s, _ = contact_step(s, (True, True), [[0.0, 0.0], [0.0, 0.0]], True, 10)
    s, _ = contact_step(s, (False, True), [[0.0, 0.0], [0.05, 0.0]], False, 10)      # right still anchored
    s, broke = contact_step(s, (True, False), [[0.0, 0.0], [0.0, 0.0]], False, 10)   # right lifts: reset
    assert broke and s.reset is not None
    s, broke = contact_step(s, (True, False), [[0.0, 0.0], [0.0, 0.0]], True, 10)    # a new transition
    assert not broke and s.reset is None and s.anchored == (True, False)
    # carry_to_planted: the last anchor lifting hands over to a foot planted at both frames
    s2, broke = contact_step(s, (False, True), [[0.0, 0.0], [0.0, 0.0]], False, 10, carry_to_planted=True)
    assert broke and s2.anchored == (False, False) and s2.reset is not None  # right was not planted before
    s3 = contact_state((True, True), [[0.0, 0.0], [0.0, 0.0]])
    s3, _ = contact_step(s3, (True, True), [[0.0, 0.0], [0.0, 0.0]], True, 10)
    s3, _ = contact_step(s3, (False, True), [[0.0, 0.0], [0.0, 0.0]], False, 10)
    s3, broke = contact_step(s3, (True, True), [[0.0, 0.0], [0.1, 0.0]], False, 10, carry_to_planted=True)
    assert not broke and s3.anchored == (False, True)   # the right anchor holds, the left is not re-anchored
    s3, broke = contact_step(s3, (True, False), [[0.2, 0.0], [0.0, 0.0]], False, 10, carry_to_planted=True)
    assert not broke and s3.anchored == (True, False)   # handed over to the left foot, planted at both frames
    np.testing.assert_allclose(s3.anchors[0], [0.0 + (0.0 - 0.1), 0.0])  # where it was shown: raw + Delta
