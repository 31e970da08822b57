"""``python -m wbj.experiments.walk_cost``: where a walk's CPU goes, and what the walk table must
cost at least.

A benchmark, not a test. It walks a few walks of the table (``results/walk.*``) in this process,
one after the other, with the physics engine's own step timed (``time.process_time`` around every
``pybullet.stepSimulation``, ~0.3 µs each), and prints per walk: its CPU, its physics steps, the
share in the engine's step, and the rest per step (our Python and the other PyBullet calls).

Then the table's **floor**: its physics steps (from the committed ``results/walk.csv``: each
walk's robot time plus the settle, the feedforward option's planning simulation counted at the
ratio measured here) times the engine step's cost measured here, over ``--workers`` cores. That
is the wall time the table would take if every line of Python around the engine cost nothing.

And the floor of a period written natively around PyBullet: a settled robot on the rough
terrain, its control periods reduced to PyBullet's own calls (:meth:`wbj.sim.World.bare_period`:
the servo command, the step, the reads a measured state needs), timed split at the step. What
those calls cost besides the step is what even a compiled control loop would still pay through
PyBullet's Python interface; the table at that cost is printed beside the floor.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import NamedTuple

import pandas as pd

from wbj.cli.invoke import invoke
from wbj.cli.options import Parser, UsageError, add_progress, add_workers
from wbj.experiments import REPO_ROOT
from wbj.locomotion.terrain import make_terrain
from wbj.locomotion.walk import SETTLE_TIME, walk
from wbj.model import Q_NOMINAL
from wbj.sim import World
from wbj.sim._pybullet import pybullet
from wbj.sim.config import DEFAULT_CONFIG

__all__ = ["WALKS", "ApiFloor", "WalkCost", "main", "measure_api_floor", "measure_walk",
           "table_floor"]  # fmt: skip

API_PERIODS = 4000  # [-] bare periods timed by measure_api_floor

WALKS: tuple[tuple[str, str, str], ...] = (
    ("flat", "hybrid", "plain"),
    ("rough", "hybrid", "plain"),
    ("rough", "hybrid", "feedforward"),
    ("rough", "hybrid", "potential"),
    ("rough", "hqp", "plain"),
)
"""(terrain, controller, option) of the walks timed: the table's classes (rough: seed 1)."""


class WalkCost(NamedTuple):
    """One walk's CPU, split at the engine's step."""

    terrain: str
    controller: str
    option: str
    cpu_s: float  # [s] the walk's CPU (this process)
    physics_steps: int  # pybullet.stepSimulation calls (planning worlds included)
    engine_s: float  # [s] CPU inside pybullet.stepSimulation
    robot_time_s: float  # [s] the walk time of its completed steps (walk.csv duration_s)

    @property
    def engine_per_step_us(self) -> float:
        """[µs] CPU of one engine step."""
        return 1e6 * self.engine_s / self.physics_steps

    @property
    def rest_per_step_us(self) -> float:
        """[µs] CPU per physics step outside the engine's step."""
        return 1e6 * (self.cpu_s - self.engine_s) / self.physics_steps


@contextmanager
def _engine_timer() -> Iterator[list[float]]:
    """Time every ``pybullet.stepSimulation`` in this process: yields ``[seconds, calls]``."""
    step = pybullet.stepSimulation
    total = [0.0, 0.0]

    def timed(*args, **kwargs):
        start = time.process_time()
        try:
            return step(*args, **kwargs)
        finally:
            total[0] += time.process_time() - start
            total[1] += 1

    pybullet.stepSimulation = timed
    try:
        yield total
    finally:
        pybullet.stepSimulation = step


def measure_walk(terrain: str, controller: str, option: str, seed: int = 1,
                 steps: int = 12) -> WalkCost:  # fmt: skip
    """Walk one walk of the table here with the engine's step timed."""
    with _engine_timer() as engine:
        start = time.process_time()
        result = walk(terrain=terrain, seed=seed, steps=steps, controller=controller,
                      option=option)  # fmt: skip
        cpu = time.process_time() - start
    return WalkCost(terrain, controller, option, cpu, int(engine[1]), engine[0],
                    float(result.measures.duration_s))  # fmt: skip


class ApiFloor(NamedTuple):
    """A control period reduced to PyBullet's own calls (:meth:`wbj.sim.World.bare_period`)."""

    periods: int
    engine_s: float  # [s] CPU inside pybullet.stepSimulation
    calls_s: float  # [s] CPU in the period's other PyBullet calls

    @property
    def engine_per_step_us(self) -> float:
        """[µs] CPU of one engine step."""
        return 1e6 * self.engine_s / self.periods

    @property
    def calls_per_step_us(self) -> float:
        """[µs] CPU of a period's other PyBullet calls: a native loop's least rest per step."""
        return 1e6 * self.calls_s / self.periods


def measure_api_floor(seed: int = 1, periods: int = API_PERIODS) -> ApiFloor:
    """Time ``periods`` bare periods of the robot settled on rough terrain ``seed``, holding
    the nominal posture."""
    if periods < 1:
        raise ValueError(f"periods must be >= 1, got {periods}")
    with World(DEFAULT_CONFIG, terrain=make_terrain("rough", seed)) as world:
        world.reset(Q_NOMINAL)
        q_hold = world.settle(SETTLE_TIME).q_a.tolist()
        zero = [0.0] * len(q_hold)
        with _engine_timer() as engine:
            start = time.process_time()
            for _ in range(periods):
                world.bare_period(q_hold, zero)
            cpu = time.process_time() - start
    return ApiFloor(periods, engine[0], cpu - engine[0])


class TableFloor(NamedTuple):
    """The walk table's physics steps and the least wall time they take."""

    physics_steps: float  # estimated from results/walk.csv
    engine_cpu_s: float  # [s] those steps at the measured engine cost
    workers: int
    wall_s: float  # [s] engine_cpu_s / workers: the floor


def table_floor(costs: Sequence[WalkCost], table: pd.DataFrame, workers: int = 2) -> TableFloor:
    """The table's physics steps (each walk's ``duration_s`` plus :data:`SETTLE_TIME`, at
    ``DEFAULT_CONFIG.dt``; the feedforward walks times the planned-plus-replayed ratio measured
    in ``costs``) at the mean engine step cost of ``costs``, over ``workers`` cores."""
    by = {(c.terrain, c.option): c for c in costs}
    plain, fed = by[("rough", "plain")], by[("rough", "feedforward")]
    replay = (fed.physics_steps / plain.physics_steps) * (
        (plain.robot_time_s + SETTLE_TIME) / (fed.robot_time_s + SETTLE_TIME)
    )
    periods = (table["duration_s"] + SETTLE_TIME) / DEFAULT_CONFIG.dt
    steps = float(periods.where(table["option"] != "feedforward", periods * replay).sum())
    per_step = sum(c.engine_s for c in costs) / sum(c.physics_steps for c in costs)
    engine = steps * per_step
    return TableFloor(steps, engine, workers, engine / workers)


DESCRIPTION = (
    "Where a walk's CPU time goes (PyBullet's step timed apart, one walk of each class of the "
    "walk table) and the walk table's floor: its physics steps at that cost. Prints only."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``wbj walk-cost``."""
    add_workers(parser, 2, what="cores the walk table runs on")
    parser.add_argument("--table", type=Path, default=None, metavar="FILE",
                        help="the walk table (default: the checkout's results/walk.csv, else "
                             "./results/walk.csv, which 'wbj walk --batch' writes)")  # fmt: skip
    add_progress(parser)


def _table_path(given: Path | None) -> Path:
    """The walk table to read (:class:`UsageError` if there is none)."""
    candidates = [given] if given is not None else [
        REPO_ROOT / "results" / "walk.csv", Path.cwd() / "results" / "walk.csv"]  # fmt: skip
    for path in candidates:
        if path.is_file():
            return path
    raise UsageError(f"--table must be a walk table (results/walk.csv, from 'wbj walk "
                     f"--batch'), but {candidates[-1]} is not a file")  # fmt: skip


def main(argv: Sequence[str] | None = None) -> int:
    """Print the walks' costs and the table's floor; returns the exit status."""
    parser = Parser(prog="python -m wbj.experiments.walk_cost", description=DESCRIPTION)
    add_arguments(parser)
    return invoke(parser, run, argv)


def run(args: argparse.Namespace) -> int:
    """Measure and print (the walk table read first); returns 0."""
    walk_table = pd.read_csv(_table_path(args.table))
    from tqdm import tqdm

    from wbj.cli.options import progress_of

    costs = [measure_walk(*w) for w in tqdm(WALKS, disable=not progress_of(args), unit="walk")]
    print("| walk | CPU [s] | physics steps | in the engine's step | engine per step [µs] "
          "| rest per step [µs] |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for c in costs:
        print(f"| {c.terrain} {c.controller} {c.option} | {c.cpu_s:.2f} | {c.physics_steps} "
              f"| {c.engine_s:.2f} s ({100 * c.engine_s / c.cpu_s:.0f} %) "
              f"| {c.engine_per_step_us:.0f} | {c.rest_per_step_us:.0f} |")  # fmt: skip
    floor = table_floor(costs, walk_table, args.workers)
    print(f"walk table: ~{floor.physics_steps / 1e6:.2f} M physics steps; the engine's step "
          f"alone {floor.engine_cpu_s:.0f} CPU-s, {floor.wall_s / 60:.1f} min on "
          f"{floor.workers} cores")  # fmt: skip
    api = measure_api_floor()
    native = floor.wall_s * (1.0 + api.calls_per_step_us / api.engine_per_step_us)
    print(
        f"a period of PyBullet calls alone (rough seed 1, standing): engine "
        f"{api.engine_per_step_us:.0f} µs, its other calls {api.calls_per_step_us:.1f} µs per "
        f"step; the table at that rest: {native / 60:.1f} min on {floor.workers} cores"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
