"""What one 1 ms control period costs in wall time, against the engine's bare step.

:func:`measure_period` prepares the robot (LittleDog, or any robot: ``robot=``) for paper case 3
(three feet, FR lifted), then times (a) the bare engine step (``pybullet.stepSimulation`` or
``mujoco.mj_step``) and (b) a whole control period of :func:`wbj.simulation.run` (the body of
:func:`wbj.simulation.case_phase`'s loop): read the measured state, take the period's
references, one controller tick, integrate the servo command, send it and step, log the
sample, test for a fall. (b) is timed the way the runs make it: period by period, with its
parts, in the Python loop (PyBullet); in chunks of :data:`CHUNK` periods of the compiled loop
where the runs use it (:mod:`wbj.compiled_loop`, MuJoCo), whose parts are not timed apart.
Beside them: the tick alone, ``World.step`` alone, and (c) the period's engine calls made from
Python alone (``World.bare_period``). ``python -m wbj bench`` prints (a) and (b);
``python -m wbj.timing`` prints the periods of several robots on both engines (:func:`main`)."""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

N_PERIODS = 2000  # [-] timed periods of each kind
CHUNK = 10  # [-] periods per timed call of the compiled loop (its per-period cost: the mean)


class PeriodTiming(NamedTuple):
    """Median wall times [µs] of one period, and their ratio; the parts of the period (``nan``
    where not measured) say where its time goes."""

    bare_step_us: float  # the engine's bare step alone (pybullet.stepSimulation / mj_step)
    period_us: float  # state, references, tick, servo command, step, log, fall test
    state_us: float = math.nan  # World.state(): the measured state and contact read
    drive_us: float = math.nan  # Drive.step: the tick, the command's clip/re-anchor, World.step
    log_us: float = math.nan  # RunLog.put and is_fallen: the sample logged, the fall test
    tick_us: float = math.nan  # the controller's tick alone, on the period's last state
    world_step_us: float = math.nan  # World.step alone: the servo command and the engine's step
    bare_period_us: float = math.nan  # World.bare_period: the period's engine calls alone
    compiled: bool = False  # the whole periods ran in the compiled loop (wbj.compiled_loop)

    @property
    def ratio(self) -> float:
        """A whole period over the bare step [-]."""
        return self.period_us / self.bare_step_us

    @property
    def command_us(self) -> float:
        """[µs] the drive's own Python (integrate, clip, re-anchor): ``drive - tick - world
        step``, a difference of medians (an estimate)."""
        return self.drive_us - self.tick_us - self.world_step_us


def measure_period(
    controller: str = "hybrid", n: int = N_PERIODS, engine: str = "pybullet", robot=None,
    rounds: int = 1,
) -> PeriodTiming:  # fmt: skip
    """Median cost [µs] of the bare step and of a whole period, three feet, ``controller``, on
    the physics ``engine`` (:data:`wbj.sim.ENGINES`; the bare step is that engine's), of
    ``robot`` (a :class:`wbj.robots.Robot`, name or URDF path; ``None``: LittleDog's committed
    model), prepared for its paper case 3 as :func:`wbj.simulation.run` prepares it.

    ``n`` periods of each kind in ``rounds`` alternating blocks (whole periods, then the tick
    alone, ``World.step`` alone, the bare step and ``World.bare_period``, on the same world), so
    that a change of the machine's load hits every kind alike."""
    from wbj.cases import paper_case
    from wbj.compiled_loop import DONE, compiled_loop
    from wbj.controllers import DEFAULT_GAINS
    from wbj.metrics.falls import MAX_TILT
    from wbj.protocol import DEFAULT_PROTOCOL
    from wbj.robots import resolve
    from wbj.sim import make_world
    from wbj.simulation import (
        RunLog,
        case_references,
        is_fallen,
        prepare,
        robot_protocol,
        world_tick,
    )

    robot = resolve(robot)
    case = paper_case(3, robot=robot)
    protocol = robot_protocol(DEFAULT_PROTOCOL, robot)
    block = max(1, n // rounds)
    samples: dict[str, list[float]] = {k: [] for k in PeriodTiming._fields if k != "compiled"}
    with make_world(engine=engine, robot=robot) as world:
        drive = prepare(world, case, protocol, DEFAULT_GAINS)
        refs = case_references(world, case, protocol)
        tick = world_tick(world, controller, case.stance, DEFAULT_GAINS, R_ref=refs.start.R_b,
                          q_0=refs.start.q_a)  # fmt: skip
        log = RunLog(block * rounds + 1, world.config.torque_limit)
        # the references as case_phase takes them (its first row held: the world also takes the
        # other kinds' steps, so the run is no real trajectory)
        tracked_com = case.tracked == "com"
        rows = np.concatenate([refs.desired, refs.velocity], axis=1)
        min_height = world.sim_robot.scales.fall_height
        hold = refs.swing_hold if tracked_com else refs.com_hold
        com_ref, swing_ref = (rows[0], hold) if tracked_com else (hold, rows[0])
        held = np.repeat(rows[:1], block * rounds + 1, axis=0)  # every period's row: the first
        loop = compiled_loop(world, drive, tick, held, hold, log, tracked_com,
                             math.cos(MAX_TILT), min_height)  # fmt: skip
        k = 0
        if loop is not None:  # the first tick latches its COB offset: Python's, untimed
            drive.step(tick, world.state(), com_ref, swing_ref)
            k = 1
        for _ in range(rounds):
            if loop is not None:  # the compiled loop: chunks of periods, each chunk's mean
                for _ in range(max(1, block // CHUNK)):
                    t0 = time.perf_counter_ns()
                    code = loop.run(k, k + CHUNK, report_fall=False)
                    t1 = time.perf_counter_ns()
                    if code != DONE:
                        raise RuntimeError(f"the timed loop stopped at period {loop.done} "
                                           f"(code {code})")  # fmt: skip
                    k = loop.done
                    samples["period_us"].append((t1 - t0) / CHUNK)
                state, qd_a = world.state(), loop.qd_cmd.copy()
            else:
                for _ in range(block):
                    t0 = time.perf_counter_ns()
                    state = world.state()
                    t1 = time.perf_counter_ns()
                    t2 = time.perf_counter_ns()
                    out = drive.step(tick, state, com_ref, swing_ref)
                    t3 = time.perf_counter_ns()
                    actual = out.com_world if tracked_com else out.swing_world
                    log.put(k, state, actual, out.com_world, drive.q_cmd, out.qd_a)
                    is_fallen(state, min_height)
                    t4 = time.perf_counter_ns()
                    k += 1
                    samples["period_us"].append(t4 - t0)
                    samples["state_us"].append(t1 - t0)
                    samples["drive_us"].append(t3 - t2)
                    samples["log_us"].append(t4 - t3)
                qd_a = out.qd_a.copy()
            args = (state.x_b, state.R_b, state.q_a, com_ref, swing_ref)
            samples["tick_us"] += _timed(tick, block, *args)
            command = (drive.q_cmd.copy(), qd_a)
            samples["world_step_us"] += _timed(world.step, block, *command)
            samples["bare_step_us"] += _timed(world.bare_step, block)
            lists = (drive.q_cmd.tolist(), qd_a.tolist())
            samples["bare_period_us"] += _timed(world.bare_period, block, *lists)
        compiled = loop is not None
    medians = {k: float(np.median(v)) / 1e3 if v else math.nan for k, v in samples.items()}
    return PeriodTiming(**medians, compiled=compiled)


def _timed(call, n: int, *args) -> list[float]:
    """[ns] the wall time of each of ``n`` calls of ``call(*args)``."""
    out = []
    for _ in range(n):
        t0 = time.perf_counter_ns()
        call(*args)
        out.append(time.perf_counter_ns() - t0)
    return out


ROBOTS = ("littledog", "solo12", "a1")  # littledog: the committed model (robot=None)
ENGINES = ("pybullet", "mujoco")
PERIOD_RATIO = 2.0  # issue 28: the control period within 2x the bare physics step


def period_rows(robots=ROBOTS, engines=ENGINES, controller: str = "hybrid",
                n: int = N_PERIODS, rounds: int = 10) -> list[dict]:  # fmt: skip
    """One row per robot and engine: :func:`measure_period`'s medians [µs] and ratio."""
    rows = []
    for engine in engines:
        for name in robots:
            t = measure_period(controller, n, engine, None if name == "littledog" else name,
                               rounds)  # fmt: skip
            rows.append({"robot": name, "engine": engine, **t._asdict(),
                         "command_us": t.command_us, "ratio": t.ratio})  # fmt: skip
    return rows


def _us(x: float) -> str:
    """``x`` [µs] to one decimal, ``–`` where it was not measured (the compiled loop's parts)."""
    return "–" if math.isnan(x) else f"{x:.1f}"


def markdown(rows: list[dict]) -> str:
    """The rows as a Markdown table (µs, the ratio to the bare step; the loop: ``C`` for
    :mod:`wbj.compiled_loop`, whose parts are not timed apart, else ``Python``)."""
    head = ("| robot | engine | loop | bare step | whole period (ratio) | bare period (ratio) | "
            "state read | tick | drive's Python | World.step (servo + step) | log, fall test |\n"
            "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n")  # fmt: skip
    lines = [
        f"| {r['robot']} | {r['engine']} | {'C' if r['compiled'] else 'Python'} | "
        f"{r['bare_step_us']:.1f} | {r['period_us']:.1f} "
        f"({r['ratio']:.2f}×) | {r['bare_period_us']:.1f} "
        f"({r['bare_period_us'] / r['bare_step_us']:.2f}×) | {_us(r['state_us'])} | "
        f"{r['tick_us']:.1f} | {_us(r['command_us'])} | {r['world_step_us']:.1f} | "
        f"{_us(r['log_us'])} |\n"
        for r in rows
    ]
    return head + "".join(lines)


def main(argv=None) -> int:
    """``python -m wbj.timing [--robots NAME ...] [--engines NAME ...] [--periods N]
    [--rounds R]``: the table of :func:`markdown`; the last line ``max_ratio=…``."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m wbj.timing", description=__doc__)
    parser.add_argument("--robots", nargs="+", default=list(ROBOTS), metavar="NAME")
    parser.add_argument("--engines", nargs="+", default=list(ENGINES), metavar="NAME")
    parser.add_argument("--controller", default="hybrid")
    parser.add_argument("--periods", type=int, default=N_PERIODS, metavar="N")
    parser.add_argument("--rounds", type=int, default=10, metavar="R")
    args = parser.parse_args(argv)
    rows = period_rows(args.robots, args.engines, args.controller, args.periods, args.rounds)
    print(markdown(rows), end="")
    print(f"max_ratio={max(r['ratio'] for r in rows):.2f} target={PERIOD_RATIO:g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
