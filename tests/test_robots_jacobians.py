"""``robot.jacobians`` (eq. 10, 12, 14, 16 on a robot's own kinematics) against finite
differences of the constrained kinematics (trilateration, ``wbj/constrained.py``), and, for
LittleDog, against its committed generated code."""

from __future__ import annotations

import numpy as np
import pytest

from wbj import constrained, jacobians, model, robots
from wbj.reference.sampling import random_rotation

REL_TOL = 1e-6  # max |J − J_fd| / max |J_fd|, per Jacobian
FD_STEP = 1e-4  # [rad] five-point stencil: truncation ~step⁴
N_STATES = 12
SPREAD = 0.3  # [rad] joints drawn within ±SPREAD of q_nominal, inside the limits
MAX_CONDITION = 100.0  # the leg directions of every 3-foot stance (as wbj.reference.sampling)


def _states(robot: robots.Robot, n: int = N_STATES, seed: int = 2007):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q = np.clip(
            robot.q_nominal + rng.uniform(-SPREAD, SPREAD, 12),
            robot.lower + 1e-3,
            robot.upper - 1e-3,
        )
        feet = robot.kinematics.feet_body(q)
        directions = feet / np.linalg.norm(feet, axis=1)[:, None]
        worst = max(np.linalg.cond(np.delete(directions, i, axis=0)) for i in range(4))
        if worst > MAX_CONDITION:
            continue
        x_b = np.array([0.0, 0.0, robot.standing_height]) + rng.uniform(-0.05, 0.05, 3)
        out.append((x_b, random_rotation(rng), q))
    return out


SLOW = ("go1", "go2", "laikago", "b1", "anymal_b", "anymal_c", "hyq")
ROBOTS = ("solo12", "a1", *(pytest.param(n, marks=pytest.mark.slow) for n in SLOW))


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("stance", model.STANCE_SETS, ids="-".join)
def test_jacobians_match_finite_differences_of_trilateration(name, stance):
    robot = robots.load(name)
    worst: dict[str, float] = {}
    for x_b, R_b, q in _states(robot):
        got = robot.jacobians.all_jacobians(R_b, q, stance)._asdict()
        fd = constrained.finite_difference_jacobians(
            x_b, R_b, q, stance, step=FD_STEP, kin=robot.kinematics
        )
        for key, J_fd in fd.items():
            err = float(np.abs(got[key] - J_fd).max() / np.abs(J_fd).max())
            worst[key] = max(worst.get(key, 0.0), err)
    print(name, stance, {k: f"{v:.1e}" for k, v in worst.items()})
    assert set(worst) == ({"cob", "angular", "com"} | ({"swing"} if len(stance) == 3 else set()))
    for key, err in worst.items():
        assert err <= REL_TOL, f"{name} {stance} {key}: {err:.2e}"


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
