"""What one 1 ms control period costs in wall time, against PyBullet's bare step.

:func:`measure_period` prepares the robot for paper case 3 (three feet, FR lifted), then times,
period by period, (a) the bare ``pybullet.stepSimulation`` and (b) a whole control period of
:func:`wbj.simulation.run`: read the measured state, one controller tick, integrate the servo
command, send it and step, log the sample. ``python -m wbj bench`` prints both.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

N_PERIODS = 2000  # [-] timed periods of each kind


class PeriodTiming(NamedTuple):
    """Median wall times [µs] of one period, and their ratio."""

    bare_step_us: float  # pybullet.stepSimulation alone
    period_us: float  # state, tick, servo command, step, log

    @property
    def ratio(self) -> float:
        """A whole period over the bare step [-]."""
        return self.period_us / self.bare_step_us


def measure_period(
    controller: str = "hybrid", n: int = N_PERIODS, engine: str = "pybullet"
) -> PeriodTiming:
    """Median cost [µs] of the bare step and of a whole period, three feet, ``controller``, on
    the physics ``engine`` (:data:`wbj.sim.ENGINES`; the bare step is that engine's)."""
    from wbj.cases import paper_case
    from wbj.controllers import DEFAULT_GAINS, make_tick
    from wbj.protocol import DEFAULT_PROTOCOL
    from wbj.sim import make_world
    from wbj.simulation import RunLog, case_references, prepare

    case = paper_case(3)
    with make_world(engine=engine) as world:
        drive = prepare(world, case, DEFAULT_PROTOCOL, DEFAULT_GAINS)
        refs = case_references(world, case, DEFAULT_PROTOCOL)
        tick = make_tick(controller, case.stance, DEFAULT_GAINS, R_ref=refs.start.R_b,
                    q_0=refs.start.q_a)  # fmt: skip
        log = RunLog(n, world.config.torque_limit)
        whole = np.empty(n)
        for k in range(n):
            t0 = time.perf_counter_ns()
            state = world.state()
            com_ref, swing_ref = refs.at(case, 0)
            out = drive.step(tick, state, com_ref, swing_ref)
            log.put(k, state, out.swing_world, out.com_world, drive.q_cmd, out.qd_a)
            whole[k] = time.perf_counter_ns() - t0
        bare = np.empty(n)
        for k in range(n):
            t0 = time.perf_counter_ns()
            world.bare_step()
            bare[k] = time.perf_counter_ns() - t0
    return PeriodTiming(float(np.median(bare)) / 1e3, float(np.median(whole)) / 1e3)
