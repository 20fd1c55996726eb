"""footsee.quat: known answers, agreement with scipy's Rotation, inverses, broadcasting."""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from footsee import quat as Q

X, Y, Z = np.eye(3)
H = np.sqrt(0.5)


def _random_quats(rng, shape):
    q = rng.normal(size=shape + (4,))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _same_rotation(a, b, tol=1e-12):
    """q and -q are the same rotation: compare up to the sign of each quaternion."""
    a, b = np.asarray(a), np.asarray(b)
    sign = np.where(np.sum(a * b, axis=-1, keepdims=True) < 0, -1.0, 1.0)
    np.testing.assert_allclose(a, sign * b, atol=tol, rtol=0)


def test_doctests():
    res = doctest.testmod(Q)
    assert res.attempted > 0 and res.failed == 0


def test_identity_is_neutral_and_fixes_vectors():
    rng = np.random.default_rng(1)
    q = _random_quats(rng, (7,))
    np.testing.assert_array_equal(Q.mul(Q.IDENTITY, q), q)
    np.testing.assert_array_equal(Q.mul(q, Q.IDENTITY), q)
    v = rng.normal(size=(7, 3))
    np.testing.assert_array_equal(Q.rotate(Q.IDENTITY, v), v)
    np.testing.assert_array_equal(Q.inv(Q.IDENTITY), Q.IDENTITY)


@pytest.mark.parametrize("axis, v, expected", [
    (X, Y, Z), (X, Z, -Y),   # right-handed: +90 deg about X takes Y to Z
    (Y, Z, X), (Y, X, -Z),
    (Z, X, Y), (Z, Y, -X),
])
def test_quarter_turns_about_each_axis(axis, v, expected):
    q = Q.from_axis_angle(axis, np.pi / 2)
    np.testing.assert_allclose(q, np.append(H * axis, H), atol=1e-15)
    np.testing.assert_allclose(Q.rotate(q, v), expected, atol=1e-15)
    # two quarter turns: the half turn (axis, 0); four: -identity, i.e. the identity rotation
    np.testing.assert_allclose(Q.mul(q, q), np.append(axis, 0.0), atol=1e-15)
    q4 = Q.mul(Q.mul(q, q), Q.mul(q, q))
    np.testing.assert_allclose(q4, -Q.IDENTITY, atol=1e-15)


def test_quarter_turns_compose_in_order():
    """mul(ry, rx) applies Rx(90) first, then Ry(90); worked by hand on the basis vectors.

    Rx(90): X -> X, Y -> Z, Z -> -Y.  Ry(90): X -> -Z, Y -> Y, Z -> X.
    """
    rx = Q.from_axis_angle(X, np.pi / 2)
    ry = Q.from_axis_angle(Y, np.pi / 2)
    ry_after_rx = Q.mul(ry, rx)
    np.testing.assert_allclose(Q.rotate(ry_after_rx, X), -Z, atol=1e-15)   # X -> X -> -Z
    np.testing.assert_allclose(Q.rotate(ry_after_rx, Y), X, atol=1e-15)    # Y -> Z -> X
    np.testing.assert_allclose(Q.rotate(ry_after_rx, Z), -Y, atol=1e-15)   # Z -> -Y -> -Y
    rx_after_ry = Q.mul(rx, ry)
    np.testing.assert_allclose(Q.rotate(rx_after_ry, Z), X, atol=1e-15)    # Z -> X -> X
    np.testing.assert_allclose(Q.rotate(rx_after_ry, X), Y, atol=1e-15)    # X -> -Z -> Y
    # the product of quarter turns about X then Y is the 120 degree turn about (1, 1, -1)/sqrt(3)
    np.testing.assert_allclose(ry_after_rx, [0.5, 0.5, -0.5, 0.5], atol=1e-15)


def test_rotate_of_product_is_composition():
    rng = np.random.default_rng(2)
    a, b = _random_quats(rng, (50,)), _random_quats(rng, (50,))
    v = rng.normal(size=(50, 3))
    np.testing.assert_allclose(Q.rotate(Q.mul(a, b), v), Q.rotate(a, Q.rotate(b, v)), atol=1e-12)


def test_agrees_with_scipy_on_random_batches():
    rng = np.random.default_rng(3)
    a, b = _random_quats(rng, (40, 6)), _random_quats(rng, (40, 6))
    v = rng.normal(size=(40, 6, 3))
    ra, rb = Rotation.from_quat(a), Rotation.from_quat(b)
    _same_rotation(Q.mul(a, b), (ra * rb).as_quat())
    _same_rotation(Q.inv(a), ra.inv().as_quat())
    np.testing.assert_allclose(Q.rotate(a, v), ra.apply(v), atol=1e-12, rtol=0)
    rv = ra.as_rotvec()
    _same_rotation(Q.from_rotvec(rv), a)
    np.testing.assert_allclose(Q.as_rotvec(a), rv, atol=1e-12, rtol=0)
    np.testing.assert_allclose(Q.as_rotvec(-a), rv, atol=1e-12, rtol=0)   # q and -q: one rotation
    _same_rotation(Q.from_matrix(ra.as_matrix()), a)
    assert np.all(Q.from_matrix(ra.as_matrix())[..., 3] >= 0)
    axis = rng.normal(size=(40, 6, 3))
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    angle = rng.uniform(-np.pi, np.pi, size=(40, 6))
    _same_rotation(Q.from_axis_angle(axis, angle), Rotation.from_rotvec(axis * angle[..., None]).as_quat())
    np.testing.assert_allclose(Q.cross(v, axis), np.cross(v, axis), atol=1e-12, rtol=0)


def test_from_matrix_near_half_turns():
    """Shepperd's branches: half turns (w = 0) about each axis and a generic axis."""
    for axis in (X, Y, Z, np.array([1.0, 2.0, -2.0]) / 3.0):
        r = Rotation.from_rotvec(np.pi * axis)
        _same_rotation(Q.from_matrix(r.as_matrix()), r.as_quat())


def test_inverse():
    rng = np.random.default_rng(4)
    q = _random_quats(rng, (3, 5))
    v = rng.normal(size=(3, 5, 3))
    np.testing.assert_allclose(Q.mul(q, Q.inv(q)), np.broadcast_to(Q.IDENTITY, q.shape), atol=1e-15)
    np.testing.assert_allclose(Q.mul(Q.inv(q), q), np.broadcast_to(Q.IDENTITY, q.shape), atol=1e-15)
    np.testing.assert_allclose(Q.rotate(Q.inv(q), Q.rotate(q, v)), v, atol=1e-12)
    np.testing.assert_array_equal(Q.inv(Q.inv(q)), q)
    before = q.copy()
    Q.inv(q)
    np.testing.assert_array_equal(q, before)   # a new array, the input untouched


def test_rotvec_round_trip_and_small_angles():
    rng = np.random.default_rng(5)
    rv = rng.normal(size=(100, 3))
    rv *= (rng.uniform(0, np.pi - 1e-6, size=100) / np.linalg.norm(rv, axis=-1))[:, None]
    np.testing.assert_allclose(Q.as_rotvec(Q.from_rotvec(rv)), rv, atol=1e-12, rtol=0)
    np.testing.assert_array_equal(Q.from_rotvec(np.zeros(3)), Q.IDENTITY)
    np.testing.assert_array_equal(Q.as_rotvec(Q.IDENTITY), np.zeros(3))
    tiny = np.array([1e-9, -2e-9, 3e-9])
    np.testing.assert_allclose(Q.as_rotvec(Q.from_rotvec(tiny)), tiny, rtol=1e-9, atol=0)


def test_sqrt_is_the_half_rotation():
    rng = np.random.default_rng(6)
    q = _random_quats(rng, (30,))
    h = Q.sqrt(q)
    _same_rotation(Q.mul(h, h), q)
    assert np.all(h[..., 3] >= 0)
    np.testing.assert_allclose(np.linalg.norm(Q.as_rotvec(h), axis=-1),
                               0.5 * np.linalg.norm(Q.as_rotvec(q), axis=-1), atol=1e-12)
    np.testing.assert_allclose(Q.sqrt(Q.from_axis_angle(Z, np.pi / 2)), Q.from_axis_angle(Z, np.pi / 4), atol=1e-15)


def test_broadcasting_shapes():
    rng = np.random.default_rng(7)
    a = _random_quats(rng, (5, 1, 4))
    b = _random_quats(rng, (3, 1))
    assert Q.mul(a, b).shape == (5, 3, 4, 4)
    assert Q.mul(a, Q.IDENTITY).shape == (5, 1, 4, 4)
    assert Q.inv(a).shape == a.shape
    assert Q.rotate(a, X).shape == (5, 1, 4, 3)
    assert Q.rotate(Q.IDENTITY, rng.normal(size=(2, 3, 3))).shape == (2, 3, 3)
    assert Q.from_axis_angle(Y, np.zeros((2, 3))).shape == (2, 3, 4)
    assert Q.from_rotvec(np.zeros((4, 3))).shape == (4, 4)
    assert Q.as_rotvec(a).shape == (5, 1, 4, 3)
    assert Q.from_matrix(np.broadcast_to(np.eye(3), (6, 2, 3, 3))).shape == (6, 2, 4)
    assert Q.mul(Q.IDENTITY, Q.IDENTITY).shape == (4,)
    # broadcast result equals the explicit per-pair products
    full = Q.mul(a, b)
    np.testing.assert_array_equal(full[2, 1, 3], Q.mul(a[2, 0, 3], b[1, 0]))
    # plain lists are accepted
    np.testing.assert_array_equal(Q.mul([0, 0, 0, 1], [0, 0, 0, 1]), Q.IDENTITY)


# ---------------------------------------------------------------------------------------
# matrices and the one slerp
# ---------------------------------------------------------------------------------------
def test_to_matrix_agrees_with_scipy_and_rotate():
    rng = np.random.default_rng(8)
    q = _random_quats(rng, (30, 7))
    v = rng.normal(size=(30, 7, 3))
    np.testing.assert_allclose(Q.to_matrix(q), Rotation.from_quat(q).as_matrix(), atol=1e-14, rtol=0)
    np.testing.assert_allclose(Q.to_matrix(-q), Q.to_matrix(q), atol=1e-15, rtol=0)   # q and -q: one matrix
    np.testing.assert_allclose((Q.to_matrix(q) @ v[..., None])[..., 0], Q.rotate(q, v), atol=1e-14, rtol=0)
    np.testing.assert_allclose(Q.from_matrix(Q.to_matrix(q)), np.where(q[..., 3:] < 0, -q, q), atol=1e-13)
    np.testing.assert_array_equal(Q.to_matrix(Q.IDENTITY), np.eye(3))
    assert Q.to_matrix(q[0, 0]).shape == (3, 3)


def _slerp_scipy(q0, q1, w):
    """The definition, through Rotation: q0 exp(w log(q0^-1 q1)) along the shortest arc."""
    r0, r1 = Rotation.from_quat(q0), Rotation.from_quat(q1)
    return (r0 * Rotation.from_rotvec((r0.inv() * r1).as_rotvec() * np.asarray(w)[..., None])).as_quat()


def test_slerp_agrees_with_the_exponential_form():
    rng = np.random.default_rng(9)
    q0, q1 = _random_quats(rng, (200,)), _random_quats(rng, (200,))
    w = rng.uniform(0.0, 1.0, size=200)
    _same_rotation(Q.slerp(q0, q1, w), _slerp_scipy(q0, q1, w))
    _same_rotation(Q.slerp(q0, -q1, w), _slerp_scipy(q0, q1, w))   # the shortest arc whatever the sign
    np.testing.assert_allclose(np.linalg.norm(Q.slerp(q0, q1, w), axis=-1), 1.0, atol=1e-15)
    # end points, and the arc is travelled at a constant angular rate
    _same_rotation(Q.slerp(q0, q1, 0.0), q0)
    _same_rotation(Q.slerp(q0, q1, 1.0), q1)
    full = np.linalg.norm(Q.as_rotvec(Q.mul(Q.inv(q0), q1)), axis=-1)
    part = np.linalg.norm(Q.as_rotvec(Q.mul(Q.inv(q0), Q.slerp(q0, q1, w))), axis=-1)
    np.testing.assert_allclose(part, w * full, atol=1e-12)


def test_slerp_near_equal_quaternions_and_scipy_slerp():
    from scipy.spatial.transform import Slerp

    q0 = Q.from_axis_angle(X, 0.3)
    for gap in (1e-14, 1e-10, 1e-7, 1e-3):     # the linear branch and just above it
        q1 = Q.mul(q0, Q.from_axis_angle(Y, gap))
        for w in (0.0, 0.25, 0.5, 1.0):
            _same_rotation(Q.slerp(q0, q1, w), _slerp_scipy(q0, q1, w), tol=1e-15)
    key = _random_quats(np.random.default_rng(10), (2,))
    s = Slerp([0.0, 1.0], Rotation.from_quat(key))
    w = np.linspace(0.0, 1.0, 11)
    _same_rotation(Q.slerp(key[0], key[1], w), s(w).as_quat())


def test_interpolate_frames_samples_and_clamps():
    rng = np.random.default_rng(11)
    frames = _random_quats(rng, (6, 4))
    u = np.array([-1.0, 0.0, 0.4, 2.0, 2.75, 5.0, 7.5])
    out = Q.interpolate_frames(frames, u)
    assert out.shape == (7, 4, 4)
    for n, x in enumerate(np.clip(u, 0, 5)):
        i = min(int(np.floor(x)), 4)
        _same_rotation(out[n], _slerp_scipy(frames[i], frames[i + 1], np.full(4, x - i)))
    _same_rotation(out[3], frames[2])
    _same_rotation(out[-1], frames[5])
    one = Q.interpolate_frames(frames[:1], [0.0, 0.7])           # a single frame holds
    _same_rotation(one, np.broadcast_to(frames[0], (2, 4, 4)))
