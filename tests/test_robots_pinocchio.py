"""``wbj.robots`` against Pinocchio on the vendor's own URDF (code no one here wrote).

For each example-robot-data quadruped (solo12 and a1 by default, the other seven ``slow``):
the total mass to 1e-9 kg; the feet, the COM, the leg Jacobians and ∂COM/∂q_a to 1e-12 at 200
seeded configurations drawn uniformly inside the joint limits, the placeholder limits (solo12's
±10 rad, ANYmal's ±9.42 rad) clipped to ±π.
"""

from __future__ import annotations

import numpy as np
import pytest

from wbj import robots
from wbj.reference.pinocchio_robot import PinocchioRobot

MASS_TOL = 1e-9  # [kg]
TOL = 1e-12  # [m] and [m/rad]
N_SAMPLES = 200
SANE_RANGE = np.pi  # [rad] placeholder limits are clipped to ±SANE_RANGE
MARGIN = 1e-3  # [rad] samples stay this far inside the limits

DEFAULT = ("solo12", "a1")
SLOW = ("go1", "go2", "laikago", "b1", "anymal_b", "anymal_c", "hyq")
ALL = (*DEFAULT, *(pytest.param(n, marks=pytest.mark.slow) for n in SLOW))


def samples(robot: robots.Robot, n: int = N_SAMPLES, seed: int = 2007) -> np.ndarray:
    """(n, 12) [rad] uniform inside the limits, clipped to ±SANE_RANGE, MARGIN inside."""
    lo = np.maximum(robot.lower, -SANE_RANGE) + MARGIN
    hi = np.minimum(robot.upper, SANE_RANGE) - MARGIN
    return np.random.default_rng(seed).uniform(lo, hi, size=(n, 12))


def reference(robot: robots.Robot) -> PinocchioRobot:
    return PinocchioRobot.from_urdf(robot.urdf_path, robot.joint_names, robot.foot_links)


@pytest.mark.parametrize("name", ALL)
def test_mass_matches_pinocchio(name):
    robot = robots.load(name)
    assert abs(robot.mass - reference(robot).total_mass) <= MASS_TOL


@pytest.mark.parametrize("name", ALL)
def test_kinematics_match_pinocchio(name):
    robot = robots.load(name)
    pin_robot = reference(robot)
    kin = robot.kinematics
    worst = dict.fromkeys(("feet", "com", "leg_jacobians", "com_jacobian"), 0.0)
    for q in samples(robot):
        ref = pin_robot.body_kinematics(q)
        got = {
            "feet": kin.feet_body(q),
            "com": kin.com_body(q),
            "leg_jacobians": kin.leg_jacobians(q),
            "com_jacobian": kin.com_jacobian(q),
        }
        want = {
            "feet": ref.feet,
            "com": ref.com,
            "leg_jacobians": ref.leg_jacobians,
            "com_jacobian": ref.com_jacobian,
        }
        for key in worst:
            worst[key] = max(worst[key], float(np.abs(got[key] - want[key]).max()))
    print(name, {k: f"{v:.1e}" for k, v in worst.items()})
    for key, err in worst.items():
        assert err <= TOL, f"{name} {key}: {err:.2e}"


def test_world_points_and_input_checks():
    robot = robots.load("solo12")
    q = robot.q_nominal
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    x = np.array([0.1, 0.2, 0.3])
    points = robot.kinematics.world_points(x, R, q)
    np.testing.assert_allclose(points.feet_world, x + robot.kinematics.feet_body(q) @ R.T)
    np.testing.assert_allclose(points.com_world, x + R @ robot.kinematics.com_body(q))
    with pytest.raises(ValueError, match="q_a must have shape"):
        robot.kinematics.feet_body(np.zeros(11))
    with pytest.raises(ValueError, match="finite"):
        robot.kinematics.com_body(np.full(12, np.nan))
    with pytest.raises(ValueError, match="rotation"):
        robot.kinematics.world_points(x, 2 * R, q)
