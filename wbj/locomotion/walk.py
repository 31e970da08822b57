"""The walking loop: a statically stable crawl on flat or rough terrain (:func:`walk`).

The robot is reset in the nominal posture on the terrain's flat start pad and settled for
:data:`SETTLE_TIME`; then each step is planned from the measured state (:func:`plan_step`) and run
with the chosen controller and option (:data:`OPTIONS`), until ``steps`` steps are done, a step
fails or the robot falls (:func:`wbj.simulation.is_fallen`: tilt over 45°, a non-foot contact, the
body collapsed). After a fall the simulation goes on :data:`AFTER_FALL` with the servo command
held, for the pictures.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from wbj.controllers import DEFAULT_GAINS, ControllerGains
from wbj.controllers.tick import controller_name
from wbj.kinematics import world_points
from wbj.locomotion.footholds import FootholdPlanner
from wbj.locomotion.gait import DEFAULT_GAIT, GaitParams, gait_for_speed, stride_for_speed
from wbj.locomotion.log import WalkLog, WalkTrace
from wbj.locomotion.measures import WalkMeasures, measure
from wbj.locomotion.scale import AFTER_FALL, SETTLE_TIME, TIME_SLACK, CrawlScale, crawl_scale
from wbj.locomotion.step import OPTIONS, StepOutcome, StepPlan, Walker, plan_step
from wbj.model import LEGS, TOTAL_MASS
from wbj.protocol import replica_offset
from wbj.sim import make_world
from wbj.sim.config import DEFAULT_CONFIG, SimConfig
from wbj.sim.engines import DEFAULT_ENGINE

if TYPE_CHECKING:
    from wbj.robots import Robot

__all__ = [
    "AFTER_FALL",
    "SETTLE_TIME",
    "TIME_BUDGET",
    "TIME_SLACK",
    "WALK_CONTROLLERS",
    "WalkResult",
    "walk",
]

# SETTLE_TIME [s] standing on four feet before the first step, AFTER_FALL [s] simulated after
# a fall with the command held, TIME_SLACK [s] the budget's slack: wbj.locomotion.scale's
# (LittleDog's; another robot's scaled, CrawlScale)
TIME_BUDGET = 3.0  # [-] a walk stops ("timeout") after this many times its nominal duration


WALK_CONTROLLERS: tuple[str, ...] = ("partial-ik", "centering", "hybrid", "task-priority", "hqp")
"""The controllers of the walking table: the paper's three, the strict task-priority and the
hierarchical-QP controllers (``walk`` takes any controller of :mod:`wbj.controllers`,
``partial-ik-com`` too)."""


class WalkResult(NamedTuple):
    """One walk: what was asked, what happened, and every sample."""

    terrain: str  # "flat" or "rough"
    seed: int
    controller: str
    option: str
    steps_asked: int
    measures: WalkMeasures
    fell: bool
    cause: str | None  # why the walk stopped early (a fall or a gait failure); None if not
    trace: WalkTrace
    plans: tuple[StepPlan, ...]
    outcomes: tuple[StepOutcome, ...]
    terrain_map: object  # the terrain object walked on (has height_at)
    stubs: int  # [periods] swing foot in contact while moving across
    robot: str = "littledog"  # the robot's name
    mass: float = TOTAL_MASS  # [kg] the robot's mass
    gait: GaitParams = DEFAULT_GAIT  # the gait walked (a robot's: scaled, CrawlScale)
    fall_time: float | None = None  # [s] walk time of the first fallen sample; None: no fall

    @property
    def success(self) -> bool:
        """Every asked step completed and no fall."""
        return not self.fell and self.measures.steps == self.steps_asked

    def last_line(self) -> str:
        """``steps=<k> distance_m=<d> fell=<true|false> min_margin_m=<m> speed_m_s=<v>``."""
        m = self.measures
        return (
            f"steps={m.steps} distance_m={m.distance_m:.4f} "
            f"fell={'true' if self.fell else 'false'} min_margin_m={m.min_margin_m:.4f} "
            f"speed_m_s={m.speed_m_s:.4f}"
        )

    @property
    def static_share_n(self) -> float:
        """[N] one foot's static share of the weight, ``m g / 4``."""
        return self.mass * DEFAULT_CONFIG.gravity / 4

    def shift_loads(self) -> np.ndarray:
        """(n, 4) [N] each foot's normal force at the start of each step's COM shift."""
        rows = [o.shift_loads for o in self.outcomes if o.shift_loads is not None]
        return np.array(rows) if rows else np.zeros((0, 4))

    def landed_loads(self) -> np.ndarray:
        """(n,) [N] at the start of each COM shift after the first, the normal force of the foot
        that touched down in the step before (the foot the review found unloaded)."""
        loads = []
        for prev, out in zip(self.plans, self.outcomes[1:], strict=False):
            if out.shift_loads is not None:
                loads.append(float(out.shift_loads[LEGS.index(prev.leg)]))
        return np.array(loads)


def walk(
    terrain: str = "flat",
    seed: int = 0,
    steps: int = 16,
    controller: str = "hybrid",
    option: str = "plain",
    *,
    gait: GaitParams = DEFAULT_GAIT,
    gains: ControllerGains = DEFAULT_GAINS,
    sim_config: SimConfig = DEFAULT_CONFIG,
    on_sample=None,
    speed: float | None = None,
    max_height: float | None = None,
    engine: str = DEFAULT_ENGINE,
    robot: Robot | str | Path | None = None,
    replica: int = 0,
) -> WalkResult:
    """Walk ``steps`` crawl steps on ``terrain`` (``"flat"``, ``"rough"`` of ``seed`` or
    ``"stairs"``, :func:`~wbj.locomotion.terrain.make_terrain`).

    Args:
        controller: a controller of :mod:`wbj.controllers` (the table uses
            :data:`WALK_CONTROLLERS`).
        option: ``"plain"``, ``"feedforward"`` or ``"potential"`` (:data:`OPTIONS`).
        on_sample: optional ``callable(walker, state)`` after every logged sample (pictures).
        speed: [m/s] if given, the gait is :func:`~wbj.locomotion.gait.gait_for_speed` of it
            (and ``gait`` is its base), timed so that the ``steps`` steps from the settled
            stand (its measured contact points) on the planner's footholds plan ``speed``,
            start and stop included.
        max_height: [m] the rough terrain's highest block top (default 2.5 cm).
        engine: the physics engine (:data:`wbj.sim.engines.ENGINES`); the feedforward option's
            planning world is of the same engine.
        robot: a :class:`wbj.robots.Robot`, a known name (``"solo12"``, ``"a1"``) or a URDF
            path; ``None``: LittleDog's committed model. Another robot walks its own model with
            ``sim_config`` and ``gains`` scaled to it (as :func:`wbj.simulate`), and every number
            of the crawl scaled by :func:`wbj.locomotion.scale.crawl_scale`: a ``gait`` equal
            to LittleDog's default is replaced by the scaled one (any other is walked as
            given), the terrain's blocks and stairs by its own (``max_height`` default 25 % of
            its leg length), and ``speed`` times its gait by its scaled stride table
            (:attr:`~wbj.locomotion.scale.CrawlScale.speeds`: the stride LittleDog walks at
            ``speed / (l/t)``, times ``l``).
        replica: 0, the walk as it is; ``k > 0``, the same walk from joint angles moved by
            :func:`wbj.protocol.replica_offset` (~1e-9 rad) at the reset, as a case's
            ``Protocol.replica``: round-off's chaos counted as the uncertainty it is.

    A walk stops with cause ``"timeout"`` once its robot time passes :data:`TIME_BUDGET` times
    the gait's nominal duration plus :data:`TIME_SLACK` (every phase is bounded, so this is a
    backstop, never expected to act).

    Raises:
        ValueError: unknown terrain, controller, option or robot, ``steps < 1``, a bad speed
            (outside the robot's stride table) or height, a negative or non-integer replica.
    """
    controller = controller_name(controller)  # any controller of wbj.controllers
    if option not in OPTIONS:
        raise ValueError(f"unknown option {option!r}; choose one of {OPTIONS}")
    if int(steps) != steps or steps < 1:
        raise ValueError(f"steps must be a whole number >= 1, got {steps}")
    if isinstance(replica, bool) or int(replica) != replica or replica < 0:
        raise ValueError(f"replica must be a whole number >= 0, got {replica!r}")
    from wbj.robots import resolve

    robot = resolve(robot)  # a name or URDF path loaded; ValueError for anything else
    scale: CrawlScale = crawl_scale(robot)
    if speed is not None:  # checks the speed; the timing needs the footholds (below)
        stride_for_speed(speed, scale.speeds)
    if robot is not None and gait == DEFAULT_GAIT:
        gait = scale.gait
    ground = scale.terrain(terrain, seed, max_height)
    log = WalkLog()
    plans: list[StepPlan] = []
    outcomes: list[StepOutcome] = []
    recorder = None
    timeout: str | None = None
    with make_world(sim_config, engine, terrain=ground, robot=robot) as world:
        q_nominal = world.sim_robot.q_nominal  # (12,) [rad] LittleDog's: wbj.model.Q_NOMINAL
        points = world_points if robot is None else robot.kinematics.world_points
        if replica:  # a replica starts from joint angles moved by ~1e-9 rad (issue 26)
            world.reset(q_nominal + replica_offset(int(replica), len(q_nominal)))
        else:
            world.reset(q_nominal)
        state = world.settle(scale.settle_time)
        com0 = points(state.x_b, state.R_b, state.q_a).com_world  # as Walker.com
        com_height = float(com0[2] - np.mean(state.contact_point[:, 2]))
        planner = FootholdPlanner(
            ground,
            state.contact_point[:, :2],
            gait.stride if speed is None else stride_for_speed(speed, scale.speeds),
            foot_radius=world.config.foot_radius,
            com_height=com_height,
            com_margin=gait.margin,
            lengths=scale.footholds,
            legs=scale.legs,
            com_offset=scale.com_offset,
        )
        if speed is not None:  # timed for these steps from this stand, on these footholds
            gait = gait_for_speed(
                speed,
                gait,
                int(steps),
                state.contact_point[:, :2],
                lambda leg, k: planner.foothold(leg, k).ground[:2],
                scale.speeds,
            )
        budget = TIME_BUDGET * steps * gait.step_time + scale.time_slack  # [s] of robot time
        walker = Walker(world, controller, gait, q_nominal, gains, log, lengths=scale.step)
        walker.on_sample = on_sample
        if option == "feedforward":
            from wbj.locomotion.feedforward import StepRecorder

            recorder = StepRecorder(sim_config, ground, controller, gait, gains, engine,
                                    robot=robot, lengths=scale.step)  # fmt: skip
        try:
            for index in range(int(steps)):
                state = world.state()
                plan = plan_step(index, state, walker.com(state), planner, gait, com_height,
                                 scale.step)  # fmt: skip
                plans.append(plan)
                if recorder is not None:
                    recorded = recorder.record(world, walker.drive.q_cmd, plan)
                    if not recorded.completed:
                        outcomes.append(
                            recorded._replace(
                                cause=f"plan failed: {recorded.cause}",
                                fell=False,
                                q_cmd=None,
                                qd_cmd=None,
                            )
                        )
                        break
                    outcome = walker.replay(plan, recorded)
                else:
                    outcome = walker.step(plan, option)
                outcomes.append(outcome)
                if not outcome.completed:
                    break
                if walker.t > budget and index + 1 < steps:
                    timeout = f"timeout (robot time over {budget:.1f} s)"
                    break
        finally:
            if recorder is not None:
                recorder.close()
        if walker.fall is not None:
            walker.coast(scale.after_fall, len(plans) - 1)
    trace = log.trace()
    done = sum(1 for o in outcomes if o.completed)
    fell = walker.fall is not None
    fall_index = None
    if fell:
        last = outcomes[-1] if outcomes else None
        fall_index = (
            _first_fall_sample(trace, walker, scale.after_fall) if last is not None else None
        )
    cause = next((o.cause for o in outcomes if not o.completed), timeout)
    return WalkResult(
        terrain,
        int(seed),
        controller,
        option,
        int(steps),
        measure(trace, done, fall_index),
        fell,
        cause,
        trace,
        tuple(plans),
        tuple(outcomes),
        ground,
        walker.stubs,
        scale.name,
        walker.mass,
        gait,
        None if fall_index is None else float(trace.t[fall_index]),
    )


def _first_fall_sample(trace: WalkTrace, walker: Walker, after_fall: float = AFTER_FALL) -> int:
    """Index of the first logged sample that counts as a fall (the coast of ``after_fall`` [s]
    is after it)."""
    n_coast = round(after_fall / walker.dt)
    return max(0, len(trace.t) - n_coast - 1)
