"""The reference's Pinocchio model: joint map, foot points, limits, body-frame derivatives."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from wbj import model as M
from wbj.reference import pinocchio_model as pm
from wbj.reference.sampling import random_q_a, random_rotation

RNG_SEED = 7
N = 100


def test_joint_map_by_name():
    robot = pm.default_model()
    for k, name in enumerate(M.JOINT_NAMES):
        jid = robot.model.getJointId(name)
        assert robot.model.names[jid] == name
        assert robot.model.joints[jid].idx_q == robot.q_index[k]
        assert robot.model.joints[jid].idx_v == robot.v_index[k]
    # Pinocchio's own order is not wbj's, so the map is not the identity
    assert list(robot.v_index) != list(range(6, 18))


def test_limits_and_mass_read_from_urdf_match_model():
    robot = pm.default_model()
    np.testing.assert_array_equal(robot.lower, M.JOINT_LOWER)
    np.testing.assert_array_equal(robot.upper, M.JOINT_UPPER)
    assert robot.total_mass == pytest.approx(M.TOTAL_MASS, abs=1e-12)


def test_foot_frames_from_collision_spheres():
    robot = pm.default_model()
    for leg, fid in zip(M.LEGS, robot.foot_frame_ids, strict=True):
        frame = robot.model.frames[fid]
        assert frame.name == f"{leg}_foot"
        assert robot.model.frames[frame.parentFrame].name == f"{leg}_lower_leg"
        np.testing.assert_allclose(frame.placement.translation, M.FOOT_POINT_LOWER[leg], atol=1e-15)
        assert robot.foot_radius[leg] == pytest.approx(M.FOOT_RADIUS)


def test_nominal_feet_are_symmetric_and_below_body():
    feet = pm.feet_body(M.Q_NOMINAL)
    assert feet.shape == (4, 3)
    np.testing.assert_allclose(feet[:, 2], feet[0, 2], atol=1e-15)
    assert -0.14 < feet[0, 2] < -0.13
    np.testing.assert_allclose(feet[0, :2] * [1, -1], feet[1, :2], atol=1e-15)  # FL/FR mirror
    np.testing.assert_allclose(feet[0, :2] * [-1, 1], feet[2, :2], atol=1e-15)  # FL/BL mirror


def test_body_derivatives_against_central_differences():
    rng = np.random.default_rng(RNG_SEED)
    h = 1e-6  # [rad]
    for _ in range(N):
        q = random_q_a(rng)
        kin = pm.default_model().body_kinematics(q)
        assert kin.feet.shape == (4, 3) and kin.leg_jacobians.shape == (4, 3, 3)
        assert kin.com.shape == (3,) and kin.com_jacobian.shape == (3, 12)
        for j in range(12):
            e = np.zeros(12)
            e[j] = h
            dfeet = (pm.feet_body(q + e) - pm.feet_body(q - e)) / (2 * h)
            dcom = (pm.com_body(q + e) - pm.com_body(q - e)) / (2 * h)
            leg = j // 3
            np.testing.assert_allclose(dfeet[leg], kin.leg_jacobians[leg][:, j % 3], atol=1e-8)
            others = [i for i in range(4) if i != leg]
            assert np.all(dfeet[others] == 0.0)  # FP_L,i depends on leg i's joints only
            np.testing.assert_allclose(dcom, kin.com_jacobian[:, j], atol=1e-8)


def test_world_feet_and_com_are_rigid_transforms_of_body_ones():
    """Eq. 1 and eq. 13 with Pinocchio's floating base."""
    robot = pm.default_model()
    rng = np.random.default_rng(RNG_SEED + 1)
    for _ in range(N):
        q = random_q_a(rng)
        R = random_rotation(rng)
        x = rng.uniform(-0.2, 0.2, 3)
        kin = robot.body_kinematics(q)
        np.testing.assert_allclose(robot.feet_world(x, R, q), x + kin.feet @ R.T, atol=1e-14)
        np.testing.assert_allclose(robot.com_world(x, R, q), x + R @ kin.com, atol=1e-14)


def test_configuration_and_velocity_round_trip():
    robot = pm.default_model()
    rng = np.random.default_rng(RNG_SEED + 2)
    R = random_rotation(rng)
    q_a = random_q_a(rng)
    q = robot.configuration(np.array([0.1, 0.2, 0.3]), R, q_a)
    np.testing.assert_allclose(pin.Quaternion(q[3:7]).toRotationMatrix(), R, atol=1e-15)
    np.testing.assert_array_equal(q[robot.q_index], q_a)
    xd, w, qd = rng.normal(size=3), rng.normal(size=3), rng.normal(size=12)
    out = robot.split_velocity(R, robot.velocity(R, xd, w, qd))
    for a, b in zip(out, (xd, w, qd), strict=True):
        np.testing.assert_allclose(a, b, atol=1e-15)


def test_urdf_path_is_the_installed_asset():
    assert pm.urdf_path().endswith("littledog.urdf")
