"""The walk table's floor (:mod:`wbj.experiments.walk_cost`) on hand-made costs and tables, and
the bare period it times PyBullet's calls with."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pandas as pd
import pybullet as pb
import pytest

from wbj.experiments.walk_cost import WalkCost, measure_api_floor, table_floor
from wbj.locomotion.walk import SETTLE_TIME
from wbj.model import Q_NOMINAL
from wbj.sim import World
from wbj.sim.config import DEFAULT_CONFIG


def _costs(plain_steps: int = 1000, fed_steps: int = 2000) -> list[WalkCost]:
    # 0.5 s of robot time each; the engine 100 us per step in both
    return [
        WalkCost("rough", "hybrid", "plain", 0.3, plain_steps, 1e-4 * plain_steps, 0.5),
        WalkCost("rough", "hybrid", "feedforward", 0.6, fed_steps, 1e-4 * fed_steps, 0.5),
    ]


def test_a_walk_cost_splits_its_cpu_per_step():
    cost = _costs()[0]
    assert cost.engine_per_step_us == pytest.approx(100.0)
    assert cost.rest_per_step_us == pytest.approx(1e6 * (0.3 - 0.1) / 1000)


def test_the_floor_counts_feedforward_planning_at_the_measured_ratio():
    table = pd.DataFrame({"option": ["plain", "feedforward", "potential"],
                          "duration_s": [10.0, 10.0, 4.0]})  # fmt: skip
    floor = table_floor(_costs(), table, workers=2)
    periods = [(d + SETTLE_TIME) * 1000 for d in (10.0, 10.0, 4.0)]
    expected = periods[0] + 2 * periods[1] + periods[2]  # planned, then replayed
    assert floor.physics_steps == pytest.approx(expected)
    assert floor.engine_cpu_s == pytest.approx(expected * 1e-4)
    assert floor.wall_s == pytest.approx(floor.engine_cpu_s / 2)
    # twice the workers, half the floor; no feedforward overhead, fewer steps
    assert table_floor(_costs(), table, workers=4).wall_s == pytest.approx(floor.wall_s / 2)
    same = table_floor(_costs(fed_steps=1000), table, workers=2)
    assert math.isclose(same.physics_steps, sum(periods))


def test_a_bare_period_moves_the_physics_as_a_period_does():
    """The same servo command through bare_period and through step: the same physics, bit for
    bit (one code path, the engine's, repeated in one process)."""
    q_cmd = Q_NOMINAL + 0.05  # [rad] away from the stand, so that the servo works

    def angles(world: World) -> list[tuple[float, float]]:
        n = pb.getNumJoints(world.robot, physicsClientId=world.client)
        states = pb.getJointStates(world.robot, range(n), physicsClientId=world.client)
        return [s[:2] for s in states]  # angle [rad], velocity [rad/s]

    joints = []
    for bare in (False, True):
        with World() as world:
            world.reset(Q_NOMINAL)
            world.settle(0.1)
            stand = angles(world)
            for _ in range(50):
                if bare:
                    world.bare_period(q_cmd.tolist(), [0.0] * 12)
                else:
                    world.step(q_cmd, np.zeros(12))
            joints.append(angles(world))
        assert max(abs(a[0] - b[0]) for a, b in zip(joints[-1], stand, strict=True)) > 1e-2
    assert joints[0] == joints[1]
    soft = dataclasses.replace(DEFAULT_CONFIG, servo="pd")
    with World(soft) as world, pytest.raises(ValueError, match="position servo"):
        world.bare_period(Q_NOMINAL.tolist(), [0.0] * 12)


def test_the_api_floor_splits_its_cpu():
    floor = measure_api_floor(periods=200)
    assert floor.periods == 200
    assert floor.engine_per_step_us > 0.0 and floor.calls_per_step_us > 0.0
    # the reads cost less than the contact solve they follow (measured ~0.15x)
    assert floor.calls_per_step_us < floor.engine_per_step_us
    with pytest.raises(ValueError, match="periods"):
        measure_api_floor(periods=0)
