"""The walk table's floor (:mod:`wbj.experiments.walk_cost`) on hand-made costs and tables."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from wbj.experiments.walk_cost import WalkCost, table_floor
from wbj.locomotion.walk import SETTLE_TIME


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
