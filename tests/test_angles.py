"""Leg joint angles on poses with known answers."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from footsee.angles import leg_angles
from footsee.motion import Motion
from footsee.skeleton import common_skeleton


def pose(**rotvecs):
    sk = common_skeleton(1.75)
    rv = np.zeros((1, 21, 3))
    for name, v in rotvecs.items():
        rv[0, sk.index(name)] = v
    return Motion(sk, Rotation.from_rotvec(rv), np.array([[0.0, 0.98, 0.0]]), 60.0)


def test_rest_pose_all_zero():
    for side in ("left", "right"):
        for k, v in leg_angles(pose(), side).items():
            assert abs(v[0]) < 1e-9, k


@pytest.mark.parametrize("deg", [10.0, 35.0, 70.0])
def test_known_angles(deg):
    a = np.radians(deg)
    # hip flexion: rotate the thigh forward (about -X moves -Y toward +Z)
    ang = leg_angles(pose(hip_l=[-a, 0, 0]), "left")
    assert ang["hip flexion"][0] == pytest.approx(deg, abs=1e-6)
    assert abs(ang["hip abduction"][0]) < 1e-6 and abs(ang["knee flexion"][0]) < 1e-6
    # knee flexion: shank rotates backward
    assert leg_angles(pose(knee_r=[a, 0, 0]), "right")["knee flexion"][0] == pytest.approx(deg, abs=1e-6)
    # abduction: left thigh out toward +X (rotation about +Z moves -Y toward +X)
    assert leg_angles(pose(hip_l=[0, 0, a]), "left")["hip abduction"][0] == pytest.approx(deg, abs=1e-6)
    assert leg_angles(pose(hip_r=[0, 0, -a]), "right")["hip abduction"][0] == pytest.approx(deg, abs=1e-6)
    # internal rotation of the left leg turns the toes toward -X: rotation about -Y
    assert leg_angles(pose(hip_l=[0, -a, 0]), "left")["hip rotation"][0] == pytest.approx(deg, abs=1e-6)
    assert leg_angles(pose(hip_r=[0, a, 0]), "right")["hip rotation"][0] == pytest.approx(deg, abs=1e-6)


def test_angles_invariant_to_whole_body_turn():
    m = pose(hip_l=[-0.5, 0.2, 0.1], knee_l=[0.7, 0, 0])
    q = m.quats()
    q[0, 0] = Rotation.from_euler("y", 73, degrees=True).as_quat()
    turned = m.with_(rotations=Rotation.from_quat(q))
    a, b = leg_angles(m, "left"), leg_angles(turned, "left")
    for k in a:
        assert a[k][0] == pytest.approx(b[k][0], abs=1e-9), k


@pytest.mark.parametrize("deg", [-20.0, 15.0, 30.0])
def test_ankle_flexion_is_the_rotation_of_the_foot_and_positive_toes_up(deg):
    a = np.radians(deg)
    m = pose(ankle_l=[a, 0, 0])
    flex = leg_angles(m, "left")["ankle flexion"][0]
    assert abs(flex) == pytest.approx(abs(deg), abs=1e-6)
    sk = m.skeleton
    toe_up = m.positions()[0, sk.role("toe", "left"), 1] - pose().positions()[0, sk.role("toe", "left"), 1]
    assert np.sign(flex) == np.sign(toe_up)  # dorsiflexion lifts the toes
    assert leg_angles(m, "right")["ankle flexion"][0] == pytest.approx(0.0, abs=1e-9)
