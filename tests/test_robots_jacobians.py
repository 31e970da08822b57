"""``robot.jacobians`` (eq. 10, 12, 14, 16 on a robot's own generated code) for every
example-robot-data quadruped (solo12 and a1 by default, the other seven ``slow``), at 100 seeded
states (:func:`wbj.reference.robot_checks.robot_states`: joints uniform inside the limits, the
placeholder limits clipped to ±π, body rotated up to 30°) × the five stance sets, against

- Pinocchio's floating base on the vendor's URDF, on the contact-consistent velocities
  (:func:`wbj.reference.checks.floating_base_errors`, never wbj's code): ≤ 1e-9;
- the paper's equations in numpy on Pinocchio's body kinematics
  (:func:`wbj.reference.control_law.whole_body_jacobians`): ≤ 1e-9;
- finite differences of trilateration (:mod:`wbj.constrained`): ≤ 1e-6 relative;

and, for LittleDog, against its committed generated code.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from wbj import constrained, jacobians, model, robots
from wbj.reference import robot_checks
from wbj.reference.checks import floating_base_errors
from wbj.reference.pinocchio_robot import PinocchioRobot
from wbj.reference.sampling import random_rotation

N_STATES = 100  # issue 27: 100 seeded states × 5 stance sets per robot
# Measured worst over the nine robots, 100 states × 5 stances each:
# Pinocchio 2.7e-13 (a1's swing foot; per unit contact-consistent velocity, [m/s], [rad/s]), the
# numpy equations 1.1e-11 [m/rad] (anymal_b's swing foot), finite differences 1.2e-8 relative
# (solo12's COB, a state of stance condition 91). Rounding grows up to the stance condition
# squared (robot_checks.MAX_CONDITION = 100); 1e-9 as LittleDog's reference tests.
PINOCCHIO_TOL = 1e-9
EQUATIONS_TOL = 1e-9
# Finite differences: max |J − J_fd| / max |J_fd| per state, step robot_checks.FD_STEP; the
# stencil's truncation (~h⁴ f⁽⁵⁾, large near a singular stance) and rounding (~ε cond / h) both
# stay below (1.5e-6 was measured at h = 1e-5, 7e-2 at h = 1e-4).
FD_REL_TOL = 1e-6
MAX_REDRAWN = 0.5  # at most this fraction of the joint draws refused as ill-conditioned

SLOW = ("go1", "go2", "laikago", "b1", "anymal_b", "anymal_c", "hyq")
ROBOTS = ("solo12", "a1", *(pytest.param(n, marks=pytest.mark.slow) for n in SLOW))
STANCES = pytest.mark.parametrize("stance", model.STANCE_SETS, ids="-".join)
CHECKS = ("cob", "angular", "com", "swing")


@functools.cache
def _checked(
    name: str,
) -> tuple[robot_checks.SampledStates, dict[tuple[str, ...], robot_checks.WholeBodyErrors]]:
    """The robot's states and :func:`robot_checks.whole_body_errors` for every stance set
    (computed once per robot and shared by the tests below)."""
    robot = robots.load(name)
    sampled = robot_checks.robot_states(robot, N_STATES)
    errors = robot_checks.whole_body_errors(robot, sampled.states)
    print(name, "redrawn", sampled.redrawn)
    for legs, by_check in errors.items():
        for check, worst in by_check._asdict().items():
            values = " ".join(f"{v:.1e}" for v in worst if v is not None)
            print(f"  {'-'.join(legs)} {check}: {values}")
    return sampled, errors


def _assert_within(name: str, stance, check: str, tol: float) -> None:
    _, errors = _checked(name)
    worst = getattr(errors[tuple(stance)], check)
    assert (worst.swing is None) == (len(stance) == 4)
    for key, err in zip(CHECKS, worst, strict=True):
        if err is not None:
            assert err <= tol, f"{name} {'-'.join(stance)} {key} vs {check}: {err:.2e} > {tol:g}"


@pytest.mark.parametrize("name", ROBOTS)
def test_states_are_inside_the_limits_and_tilted_up_to_30_degrees(name):
    robot = robots.load(name)
    sampled, _ = _checked(name)
    assert len(sampled.states) == N_STATES
    assert sampled.redrawn <= MAX_REDRAWN * (N_STATES + sampled.redrawn)
    q = np.array([s.q_a for s in sampled.states])
    assert np.all(q >= np.maximum(robot.lower, -np.pi)) and np.all(
        q <= np.minimum(robot.upper, np.pi)
    )
    tilt = [np.arccos(np.clip((np.trace(s.R_b) - 1.0) / 2.0, -1.0, 1.0)) for s in sampled.states]
    assert max(tilt) <= np.deg2rad(30.0) + 1e-12
    assert max(robot_checks.stance_condition(robot, s.q_a) for s in sampled.states) <= 100.0


@pytest.mark.parametrize("name", ROBOTS)
@STANCES
def test_jacobians_match_pinocchio_floating_base(name, stance):
    _assert_within(name, stance, "pinocchio", PINOCCHIO_TOL)


@pytest.mark.parametrize("name", ROBOTS)
@STANCES
def test_jacobians_match_the_equations_on_pinocchio_kinematics(name, stance):
    _assert_within(name, stance, "equations", EQUATIONS_TOL)


@pytest.mark.parametrize("name", ROBOTS)
@STANCES
def test_jacobians_match_finite_differences_of_trilateration(name, stance):
    _assert_within(name, stance, "finite_differences", FD_REL_TOL)


def test_batched_finite_differences_equal_the_scalar_ones():
    """``finite_difference_jacobians_many`` (the checks above) against the scalar
    ``finite_difference_jacobians`` state by state: the same stencil on the same trilateration,
    so they differ by rounding only (measured ~1e-11 relative at step 1e-4)."""
    robot = robots.load("a1")
    states = robot_checks.robot_states(robot, 2, seed=11).states
    x, R, q = (np.array([getattr(s, f) for s in states]) for f in ("x_b", "R_b", "q_a"))
    many = constrained.finite_difference_jacobians_many(
        x, R, q, model.STANCE_SETS, step=1e-4, kin=robot.kinematics
    )
    for stance in model.STANCE_SETS:
        for k, s in enumerate(states):
            one = constrained.finite_difference_jacobians(
                s.x_b, s.R_b, s.q_a, stance, step=1e-4, kin=robot.kinematics
            )
            assert set(one) == set(many[stance])
            for key, J in one.items():
                err = np.abs(many[stance][key][k] - J).max() / np.abs(J).max()
                assert err <= 1e-9, f"{stance} {key}: {err:.2e}"


def test_pinocchio_contact_basis_keeps_the_stance_feet_fixed():
    """The robot-general reference's floating base: ``nv − 3|S|`` orthonormal velocities that
    move no stance foot, and feet and COM where the body-frame kinematics put them."""
    robot = robots.load("a1")
    reference = PinocchioRobot.from_robot(robot)
    rng = np.random.default_rng(5)
    q, R, x = robot.q_nominal + 0.1, random_rotation(rng), np.array([0.1, -0.2, 0.3])
    body = reference.body_kinematics(q)
    np.testing.assert_allclose(reference.feet_world(x, R, q), x + body.feet @ R.T, atol=1e-14)
    np.testing.assert_allclose(reference.com_world(x, R, q), x + R @ body.com, atol=1e-14)
    for stance in model.STANCE_SETS:
        V = reference.contact_motion_basis(x, R, q, stance)
        assert V.shape == (18, 18 - 3 * len(stance))
        np.testing.assert_allclose(V.T @ V, np.eye(V.shape[1]), atol=1e-12)
        assert np.abs(reference.contact_jacobian(x, R, q, stance) @ V).max() <= 1e-12


class _Perturbed:
    """``robot.jacobians`` with one Jacobian scaled by ``1 + scale`` (a negative control)."""

    def __init__(self, jacobians, key: str, scale: float) -> None:
        self._jacobians, self._key, self._scale = jacobians, key, scale

    def all_jacobians(self, R_b, q_a, stance):
        J = self._jacobians.all_jacobians(R_b, q_a, stance)
        return J._replace(**{self._key: getattr(J, self._key) * (1.0 + self._scale)})


@pytest.mark.parametrize("key", CHECKS)
def test_the_pinocchio_check_sees_a_relative_error_of_1e_7(key):
    """The floating-base check is not blind: a Jacobian off by 1e-7 of itself is reported above
    PINOCCHIO_TOL (measured: 8.8e-9 for the COM, 9.3e-9 for the COB, whose entries are ~0.1 m/rad
    on a1), the others stay below."""
    robot = robots.load("a1")
    reference = PinocchioRobot.from_robot(robot)
    (state,) = robot_checks.robot_states(robot, 1, seed=3).states
    stance = ("FR", "BL", "BR")
    wrong = _Perturbed(robot.jacobians, key, 1e-7)
    errors = floating_base_errors(state.x_b, state.R_b, state.q_a, stance, reference, wrong)
    by_key = {name.split()[0]: err for name, err in errors.items()}
    assert by_key[key] > PINOCCHIO_TOL
    assert all(err <= PINOCCHIO_TOL for name, err in by_key.items() if name != key)


def test_littledog_jacobians_equal_the_generated_code():
    robot = robots.load("littledog")
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = np.clip(
            model.Q_NOMINAL + rng.uniform(-0.3, 0.3, 12), model.JOINT_LOWER, model.JOINT_UPPER
        )
        R = random_rotation(rng)
        for stance in model.STANCE_SETS:
            got = robot.jacobians.all_jacobians(R, q, stance)
            want = jacobians.all_jacobians(R, q, stance)
            for a, b in zip(got, want, strict=True):
                if b is None:
                    assert a is None
                else:
                    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)


def test_swing_foot_and_input_checks():
    robot = robots.load("a1")
    R, q = np.eye(3), robot.q_nominal
    stance = ("FR", "BL", "BR")
    J = robot.jacobians.swing_foot(R, q, stance, "FL")
    np.testing.assert_array_equal(J, robot.jacobians.all_jacobians(R, q, stance).swing)
    assert robot.jacobians.all_jacobians(R, q, model.LEGS).swing is None
    with pytest.raises(ValueError, match="at least three stance feet"):
        robot.jacobians.cob(R, q, ("FL", "FR"))
    with pytest.raises(ValueError, match="is a stance leg"):
        robot.jacobians.swing_foot(R, q, stance, "BR")
    with pytest.raises(ValueError, match="unknown leg"):
        robot.jacobians.com(R, q, ("FL", "FR", "XX"))


def test_a_robots_functions_compile_once_into_the_cache(monkeypatch, tmp_path):
    from wbj import codegen_runtime
    from wbj.robots.kinematics import kinematics_function

    if codegen_runtime.backend() != "compiled":
        pytest.skip("the pure CasADi backend compiles nothing")
    monkeypatch.setenv("WBJ_CACHE_DIR", str(tmp_path))
    robot = robots.load("solo12")
    f = kinematics_function(robot)
    built = codegen_runtime.compiled(f)
    (library,) = tmp_path.glob("wbj_rt_kinematics_solo12_*.so")
    stamp = library.stat().st_mtime_ns
    codegen_runtime.compiled(kinematics_function(robot))
    assert library.stat().st_mtime_ns == stamp  # the same source: the cached library
    q = robot.q_nominal + 0.1
    for a, b in zip(built(q), f(q), strict=True):
        np.testing.assert_allclose(np.array(a), np.array(b), rtol=0, atol=1e-15)
