"""The servo drive's compiled command (``wbj/native/drive.c``) against its Python form
(``Drive._command_python``): the same command bitwise, period after period, through stance
changes, unloading feet, far fit rotations (the SVD fallback), without the window or the
re-anchoring, for LittleDog's kinematics and another robot's; and whole runs (cases, controllers,
both engines, a walk) bitwise the same with and without it.

Bitwise between two code paths on purpose, as in tests/test_native_world.py: the same IEEE-754
double operations in the same order, no fused multiply-add (:data:`wbj.native.FLAGS`), ``sin``,
``cos`` and ``sqrt`` the same libm calls Python makes; the committed tables depend on it."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from drive_fakes import FakeTick, FakeWorld
from scipy.spatial.transform import Rotation

from wbj import kinematics, native
from wbj.cases import paper_case
from wbj.model import JOINT_LOWER, JOINT_UPPER, LEGS, Q_NOMINAL, STANCE_SETS
from wbj.robots import load
from wbj.sim.robot_model import sim_robot
from wbj.sim.state import MeasuredState
from wbj.simulation import ANCHOR_FORCE, Drive, run

pytestmark = pytest.mark.skipif(native.drive() is None, reason="no C compiler")

STANCES = [tuple(LEGS.index(leg) for leg in s) for s in STANCE_SETS]


def _state(rng, q_a, feet_body, far: bool) -> MeasuredState:
    """A measured state about ``q_a``: a tilted body, feet moved by up to 3 mm, one foot often
    unloading; ``far``: the feet turned by ~2.6 rad (a fit the Newton search cannot certify)."""
    tilt = Rotation.from_rotvec(rng.normal(size=3) * 0.2).as_matrix()
    x_b = np.array([0.05, -0.02, 0.2]) + rng.uniform(-0.02, 0.02, 3)
    feet = x_b + feet_body @ tilt.T + rng.uniform(-3e-3, 3e-3, (4, 3))
    if far:
        turn = Rotation.from_rotvec([0.0, 0.3, 2.6]).as_matrix()
        feet = x_b + (feet - x_b) @ turn.T
    forces = np.tile([0.0, 0.0, 6.7], (4, 1))
    if rng.random() < 0.6:
        forces[rng.integers(4), 2] = rng.uniform(0.0, 2.0 * ANCHOR_FORCE)
    z3, z12 = np.zeros(3), np.zeros(12)
    return MeasuredState(
        t=0.0, x_b=x_b, R_b=tilt, v_b=z3, omega_b=z3, q_a=np.asarray(q_a, float), qd_a=z12,
        tau=z12, foot_world=feet, contact_force=forces, contact_point=feet,
        in_contact=np.ones(4, bool), non_foot_contact=False, body_height=0.2,
    )  # fmt: skip


@pytest.mark.parametrize(
    ("robot", "anti_windup", "reanchor", "seed"),
    [(None, True, True, 0), (None, True, True, 1), (None, False, True, 2),
     (None, True, False, 3), ("solo12", True, True, 4)],
    ids=["littledog", "littledog-2", "no-window", "no-reanchor", "solo12"],
)  # fmt: skip
def test_the_compiled_command_is_bitwise_the_python_command(robot, anti_windup, reanchor, seed):
    rob = load(robot) if robot else None
    q_nominal = sim_robot(rob).q_nominal
    rng = np.random.default_rng(seed)
    fast_world, slow_world = FakeWorld(rob), FakeWorld(rob)
    fast = Drive(fast_world, q_nominal, anti_windup, reanchor)
    with native.disabled():
        slow = Drive(slow_world, q_nominal, anti_windup, reanchor)
    assert fast._native is not None and slow._native is None
    feet_of = rob.kinematics.feet_body if rob else kinematics.feet_body
    fallbacks = 0
    for k in range(300):
        stance = STANCES[(k // 40) % len(STANCES)]  # a new stance every 40 periods
        q_a = fast.q_cmd + rng.uniform(-0.02, 0.02, 12)
        far = k % 97 == 50
        state = _state(rng, q_a, feet_of(q_a), far)
        qd = rng.uniform(-2.0, 2.0, 12)
        fast.step(FakeTick(stance, qd), state, None, None)
        slow.step(FakeTick(stance, qd), state, None, None)
        a, b = fast_world.sent[-1], slow_world.sent[-1]
        assert np.array_equal(a, b), (k, np.abs(a - b).max())
        assert np.array_equal(fast.q_cmd, slow.q_cmd)
        fallbacks += far and reanchor
    assert fallbacks == (3 if reanchor else 0)
    lower, upper = (JOINT_LOWER, JOINT_UPPER) if rob is None else (fast._lower, fast._upper)
    assert np.all(fast.q_cmd >= lower) and np.all(fast.q_cmd <= upper)
    if rob is None:
        assert not np.array_equal(fast.q_cmd, Q_NOMINAL)


def test_q_cmd_is_written_in_place_and_checked():
    world = FakeWorld()
    drive = Drive(world, Q_NOMINAL)
    before = drive.q_cmd
    drive.q_cmd = Q_NOMINAL + 0.01
    assert drive.q_cmd is before and np.array_equal(before, Q_NOMINAL + 0.01)
    with pytest.raises(ValueError, match="q_cmd"):
        drive.q_cmd = np.zeros(11)


def _same_result(a, b) -> bool:
    return pickle.dumps(a) == pickle.dumps(b)


@pytest.mark.parametrize(
    ("case", "controller", "engine", "robot"),
    [(3, "hybrid", "pybullet", None), (3, "hqp", "pybullet", None),
     (1, "hybrid", "mujoco", None), (3, "hybrid", "pybullet", "a1")],
)  # fmt: skip
def test_runs_are_bitwise_the_same_with_the_compiled_loop(case, controller, engine, robot):
    """The run's result (every logged array) with the compiled drive and state read, and with
    the Python forms alone."""
    rob = load(robot) if robot else None
    the_case = paper_case(case, robot=rob)
    fast = run(the_case, controller, engine=engine, robot=rob).result
    with native.disabled():
        slow = run(the_case, controller, engine=engine, robot=rob).result
    assert _same_result(fast, slow)


def test_a_rough_walk_is_bitwise_the_same_with_the_compiled_loop():
    from wbj.locomotion import walk

    fast = walk("rough", seed=1, steps=3)
    with native.disabled():
        slow = walk("rough", seed=1, steps=3)
    assert _same_result(fast, slow)


@pytest.mark.parametrize("copy_native", [True, False], ids=["native-copy", "python-copy"])
def test_a_copied_drive_goes_on_as_the_original(copy_native):
    """``copy.deepcopy`` of a drive in the middle of a stance (the claim map's shared
    preparation) carries its anchors and fit rotation, natively or into the Python form, and
    never writes into the original's arrays."""
    import copy

    rng = np.random.default_rng(9)
    world = FakeWorld()
    drive = Drive(world, Q_NOMINAL)
    stance = STANCES[1]
    inputs = []
    for _ in range(60):
        q_a = drive.q_cmd + rng.uniform(-0.02, 0.02, 12)
        inputs.append((_state(rng, q_a, kinematics.feet_body(q_a), False),
                       rng.uniform(-2.0, 2.0, 12)))  # fmt: skip
    for state, qd in inputs[:30]:
        drive.step(FakeTick(stance, qd), state, None, None)
    if copy_native:
        twin = copy.deepcopy(drive, memo={id(world): world})
    else:
        with native.disabled():
            twin = copy.deepcopy(drive, memo={id(world): world})
    assert (twin._native is not None) == copy_native
    assert twin.q_cmd is not drive.q_cmd
    for state, qd in inputs[30:]:
        drive.step(FakeTick(stance, qd), state, None, None)
        mine = drive.q_cmd.copy()
        twin.step(FakeTick(stance, qd), state, None, None)
        assert np.array_equal(twin.q_cmd, mine)
        assert np.array_equal(drive.q_cmd, mine)  # the twin wrote into its own arrays
