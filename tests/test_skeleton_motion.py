"""Skeleton, forward kinematics and Motion operations against known answers."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

from footsee.errors import ValidationError
from footsee.motion import Motion, concatenate, decode_relative_root, encode_relative_root
from footsee.skeleton import COMMON_JOINTS, Skeleton, common_skeleton, fk_arrays, forward_kinematics, mirror_name


def random_motion(T=40, rate=60.0, seed=0, scale=0.4, height=1.75):
    rng = np.random.default_rng(seed)
    sk = common_skeleton(height)
    # smooth random rotations: cumulative small steps
    rv = np.cumsum(rng.normal(scale=scale / 10, size=(T, sk.n_joints, 3)), axis=0)
    root = np.cumsum(rng.normal(scale=0.01, size=(T, 3)), axis=0) + [0.0, 0.98, 0.0]
    return Motion(sk, Rotation.from_rotvec(rv), root, rate, name="rand")


def test_common_skeleton_has_the_papers_21_joints():
    sk = common_skeleton(1.80)
    assert sk.n_joints == 21 and sk.names == COMMON_JOINTS
    assert sk.names[0] == "pelvis" and sk.parents[0] == -1
    assert sk.height() == pytest.approx(1.80, abs=1e-9)
    for side in ("left", "right"):
        for role in ("hip", "knee", "ankle", "toe", "clavicle", "shoulder", "elbow", "wrist"):
            assert sk.has_role(role, side)
    # standing rest pose: with the root at 0.56 H the soles touch the floor
    rest = Motion(sk, Rotation.identity(shape=(1, 21)), np.array([[0, 0.56 * 1.80, 0.0]]), 60)
    soles = rest.site_positions()[0, [sk.site_index(n) for n in ("heel_l", "ball_l", "toetip_r")], 1]
    np.testing.assert_allclose(soles, 0.0, atol=1e-12)
    assert rest.joint_positions("ankle", "left")[0, 0] > 0  # the avatar's left is +X
    # toes point forward (+Z)
    assert rest.joint_positions("toe", "left")[0, 2] > rest.joint_positions("ankle", "left")[0, 2]


def test_fk_known_answer_two_links():
    sk = Skeleton(("a", "b", "c"), (-1, 0, 1), np.array([[0, 0, 0], [1.0, 0, 0], [0, 2.0, 0]]))
    q = np.zeros((1, 3, 4)); q[..., 3] = 1
    q[0, 0] = Rotation.from_euler("z", 90, degrees=True).as_quat()
    pos, wr = forward_kinematics(sk, Rotation.from_quat(q), np.array([[1.0, 0, 0]]))
    # a at (1,0,0); b = a + Rz90 (1,0,0) = (1,1,0); c = b + Rz90 (0,2,0) = (-1,1,0)
    np.testing.assert_allclose(pos[0], [[1, 0, 0], [1, 1, 0], [-1, 1, 0]], atol=1e-12)


def test_fk_batched_over_leading_shape_matches_per_frame():
    m = random_motion(T=12)
    pos = m.positions()
    q = m.quats().reshape(3, 4, 21, 4)
    pos2, _ = forward_kinematics(m.skeleton, Rotation.from_quat(q), m.root_positions.reshape(3, 4, 3))
    np.testing.assert_allclose(pos2.reshape(12, 21, 3), pos, atol=1e-12)


def _fk_by_rotation(sk, rot, root):
    """FK written joint by joint with scipy's Rotation: the definition the array FK must match."""
    q = rot.as_quat()
    pos = np.empty((q.shape[0], sk.n_joints, 3))
    world = [None] * sk.n_joints
    pos[:, 0] = root
    world[0] = Rotation.from_quat(q[:, 0])
    for j in range(1, sk.n_joints):
        p = sk.parents[j]
        pos[:, j] = pos[:, p] + world[p].apply(np.array(sk.offsets[j]))
        world[j] = world[p] * Rotation.from_quat(q[:, j])
    return pos, np.stack([w.as_quat() for w in world], axis=1)


@pytest.mark.parametrize("T", [1, 5, 300])
def test_array_fk_matches_rotation_fk(T):
    m = random_motion(T=T, seed=T, scale=3.0)     # large angles: every joint turns a lot
    want_pos, want_q = _fk_by_rotation(m.skeleton, m.rotations, m.root_positions)
    q = m.quats()
    pos = fk_arrays(m.skeleton, q, m.root_positions)
    np.testing.assert_allclose(pos, want_pos, atol=1e-12, rtol=0)
    pos2, qw = fk_arrays(m.skeleton, q, m.root_positions, world_rotations=True)
    np.testing.assert_allclose(pos2, want_pos, atol=1e-12, rtol=0)
    np.testing.assert_allclose(qw, want_q, atol=1e-12, rtol=0)   # the same quaternion, sign included
    p3, r3 = forward_kinematics(m.skeleton, m.rotations, m.root_positions)
    np.testing.assert_allclose(p3, want_pos, atol=1e-12, rtol=0)
    np.testing.assert_allclose(r3.as_quat(), want_q, atol=1e-12, rtol=0)


def test_array_fk_of_a_few_joints_visits_their_chains_only():
    m = random_motion(T=9, seed=4, scale=2.0)
    sk = m.skeleton
    want, _ = _fk_by_rotation(sk, m.rotations, m.root_positions)
    legs = [sk.role("ankle", "left"), sk.role("ankle", "right")]
    np.testing.assert_allclose(fk_arrays(sk, m.quats(), m.root_positions, legs), want[:, legs], atol=1e-12, rtol=0)
    some = [sk.index("wrist_r"), 0, sk.index("head"), sk.index("toe_l")]   # any order, the root included
    pos, qw = fk_arrays(sk, m.quats(), m.root_positions, some, world_rotations=True)
    np.testing.assert_allclose(pos, want[:, some], atol=1e-12, rtol=0)
    # positions only: each chain from its leaf up, chains of different lengths (the root's has one joint)
    np.testing.assert_allclose(fk_arrays(sk, m.quats(), m.root_positions, tuple(some)), want[:, some], atol=1e-12, rtol=0)
    np.testing.assert_allclose(fk_arrays(sk, m.quats(), m.root_positions, (0,)), want[:, :1], atol=0, rtol=0)
    assert qw.shape == (9, 4, 4)
    # the chain's result does not depend on joints outside it: scramble the arms, the legs stay
    q = m.quats().copy()
    q[:, sk.index("shoulder_l")] = q[::-1, sk.index("shoulder_l")]
    np.testing.assert_array_equal(fk_arrays(sk, q, m.root_positions, legs),
                                  fk_arrays(sk, m.quats(), m.root_positions, legs))
    # batched over any leading shape
    qb = m.quats()[:8].reshape(2, 4, 21, 4)
    rb = m.root_positions[:8].reshape(2, 4, 3)
    np.testing.assert_allclose(fk_arrays(sk, qb, rb, legs).reshape(8, 2, 3), want[:8, legs], atol=1e-12)
    with pytest.raises(ValidationError):
        fk_arrays(sk, q[:, :20], m.root_positions)
    with pytest.raises(ValidationError):
        fk_arrays(sk, q, m.root_positions[:3])


def test_mirror_fk_equals_reflected_fk():
    m = random_motion(T=30, seed=3)
    pos = m.positions()
    mm = m.mirror()
    swap = m.skeleton.mirror_map()
    np.testing.assert_allclose(mm.positions(), pos[:, swap] * [-1, 1, 1], atol=1e-12)
    # sites too
    sites = m.site_positions()
    names = [s.name for s in m.skeleton.sites]
    sswap = [names.index(mirror_name(n, set(names))) for n in names]
    np.testing.assert_allclose(mm.site_positions(), sites[:, sswap] * [-1, 1, 1], atol=1e-12)
    # mirroring twice is the identity
    np.testing.assert_allclose(mm.mirror().positions(), pos, atol=1e-12)


def test_mirror_name_patterns():
    assert mirror_name("hip_l") == "hip_r"
    assert mirror_name("UpperLeg_L") == "UpperLeg_R"
    assert mirror_name("LeftFoot") == "RightFoot"
    assert mirror_name("lfemur", {"lfemur", "rfemur"}) == "rfemur"
    assert mirror_name("lowerback", {"lowerback"}) == "lowerback"


def test_resample_matches_interpolated_fk():
    # 120 Hz -> 50 Hz: FK of the resampled motion matches the original FK
    # interpolated at the same instants within 5 mm.
    m = random_motion(T=241, rate=120.0, seed=5, scale=0.3)
    r = m.resample(50.0)
    assert r.rate == 50.0 and r.n_frames == int(np.floor(m.duration * 50 + 1e-9)) + 1
    pos = m.positions()
    t_new = np.arange(r.n_frames) / 50.0
    u = t_new * 120.0
    i0 = np.minimum(np.floor(u).astype(int), m.n_frames - 2)
    w = (u - i0)[:, None, None]
    interp = (1 - w) * pos[i0] + w * pos[i0 + 1]
    err = np.linalg.norm(r.positions() - interp, axis=-1).max()
    assert err < 0.005, err
    # at instants that coincide with original frames (every 0.1 s) the match is exact
    np.testing.assert_allclose(r.positions()[::5], pos[::12], atol=1e-9)


@settings(max_examples=50, deadline=None)
@given(st.integers(1, 60), st.integers(0, 2**31 - 1))
def test_relative_root_roundtrip(T, seed):
    p = np.random.default_rng(seed).normal(scale=3.0, size=(T, 3))
    enc = encode_relative_root(p)
    np.testing.assert_array_equal(enc[:, 1], p[:, 1])
    np.testing.assert_allclose(decode_relative_root(enc), p, rtol=0, atol=1e-12)
    np.testing.assert_allclose(encode_relative_root(decode_relative_root(enc)), enc, rtol=0, atol=1e-12)


def test_slicing_and_concatenation():
    m = random_motion(T=50)
    a, b = m[:20], m[20:]
    assert len(a) == 20 and len(b) == 30
    c = concatenate([a, b])
    np.testing.assert_allclose(c.positions(), m.positions(), atol=1e-12)
    with pytest.raises(ValidationError):
        concatenate([a, a.resample(30.0)])


def test_role_lookup_positions():
    m = random_motion(T=5)
    np.testing.assert_allclose(m.joint_positions("ankle", "left"), m.positions()[:, COMMON_JOINTS.index("ankle_l")])
    assert m.joint("knee", "R") == COMMON_JOINTS.index("knee_r")
    with pytest.raises(KeyError):
        m.joint("tail")


@pytest.mark.parametrize("bad", ["nan_root", "shape", "rate"])
def test_motion_validation(bad):
    sk = common_skeleton()
    rots = Rotation.identity(shape=(3, 21))
    root = np.zeros((3, 3))
    if bad == "nan_root":
        root[1, 2] = np.nan
        with pytest.raises(ValidationError, match="frame 1"):
            Motion(sk, rots, root, 60)
    elif bad == "shape":
        with pytest.raises(ValidationError, match="root_positions"):
            Motion(sk, rots, np.zeros((2, 3)), 60)
    else:
        with pytest.raises(ValidationError, match="rate"):
            Motion(sk, rots, root, 0)


def test_skeleton_validation():
    with pytest.raises(ValidationError, match="parents must come before"):
        Skeleton(("a", "b"), (-1, 1), np.zeros((2, 3)))
    with pytest.raises(ValidationError, match="duplicate"):
        Skeleton(("a", "a"), (-1, 0), np.zeros((2, 3)))
