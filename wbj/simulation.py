"""Run a case with a controller on the simulated LittleDog: :func:`simulate`.

Per 1 ms control period: read the measured state, run the controller's generated tick, integrate
its joint velocity into the servo position command (``q_cmd += q'_a dt``) and send
``(q_cmd, q'_a)`` to the PD servos. The command is clipped to the joint limits and kept within
``τ_max / k`` of the measured angle (anti-windup: a command further ahead only saturates the servo
and unwinds later as a torque burst; measured on case 2 at a fifth of its size, the run no longer
falls with it). Before a case starts the robot is prepared
by the same :class:`~wbj.protocol.Protocol` for every controller.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from wbj import kinematics
from wbj.cases import Case
from wbj.controllers import DEFAULT_GAINS, ControllerGains, Tick
from wbj.controllers.tick import controller_name
from wbj.metrics.falls import MAX_TILT
from wbj.model import JOINT_LOWER, JOINT_UPPER, LEGS, Q_NOMINAL
from wbj.protocol import DEFAULT_PROTOCOL, Protocol, minimum_jerk
from wbj.results import SimResult
from wbj.sim import World
from wbj.sim.config import DEFAULT_CONFIG, SimConfig
from wbj.sim.state import MeasuredState

_COS_MAX_TILT = math.cos(MAX_TILT)
_ZERO6 = np.zeros(6)


class Run(NamedTuple):
    """A simulated run: the result and any snapshots rendered on the way."""

    result: SimResult
    snapshots: dict[float, np.ndarray]  # case time [s] -> (H, W, 3) uint8 image
    start_state: MeasuredState  # the measured state when the case's trajectory began


class _Drive:
    """Sends a tick's joint velocities to the servos as an integrated position command."""

    def __init__(self, world: World, q_cmd: np.ndarray, anti_windup: bool = True) -> None:
        self.world = world
        self.q_cmd = np.array(q_cmd, dtype=float)
        self.dt = world.config.dt
        cfg = world.config
        # [rad] servo error at which the PD saturates: a command further ahead only winds up
        self.max_error = np.array(cfg.torque_limit) / np.array(cfg.servo_stiffness)
        self.anti_windup = anti_windup

    def step(self, tick: Tick, state: MeasuredState, com_ref, swing_ref):
        out = tick(state.x_b, state.R_b, state.q_a, com_ref, swing_ref)
        q_next = self.q_cmd + out.qd_a * self.dt
        if self.anti_windup:
            q_next = np.clip(q_next, state.q_a - self.max_error, state.q_a + self.max_error)
        np.clip(q_next, JOINT_LOWER, JOINT_UPPER, out=self.q_cmd)
        self.world.step(self.q_cmd, out.qd_a)
        return out


def _blend(start: np.ndarray, goal: np.ndarray, t: float, duration: float) -> np.ndarray:
    """(6,) position and velocity of a minimum-jerk move from ``start`` to ``goal``."""
    b, db = minimum_jerk(t / duration)
    return np.concatenate([start + b * (goal - start), db / duration * (goal - start)])


def _hold(point: np.ndarray) -> np.ndarray:
    return np.concatenate([point, np.zeros(3)])


def prepare(world: World, case: Case, protocol: Protocol, gains: ControllerGains) -> _Drive:
    """Settle, shift the COM over the support triangle and lift the swing foot (three feet).

    Returns the servo drive with its current command, the robot ready for the case at t = 0.
    """
    dt = world.config.dt
    world.reset(Q_NOMINAL)
    state = world.settle(protocol.settle_time)
    drive = _Drive(world, Q_NOMINAL)
    swing = case.swing_leg
    if swing is None:
        return drive
    level = np.eye(3)
    com_start = kinematics.world_points(state.x_b, state.R_b, state.q_a).com_world
    stance_idx = [LEGS.index(leg) for leg in case.stance]
    centroid = state.foot_world[stance_idx, :2].mean(axis=0)
    com_goal = np.array([centroid[0], centroid[1], com_start[2]])
    four = Tick(protocol.prep_controller, LEGS, gains, R_ref=level, q_0=Q_NOMINAL)
    n_shift = round(protocol.shift_time / dt)
    for k in range(n_shift + round(protocol.shift_hold / dt)):
        drive.step(four, world.state(), _blend(com_start, com_goal, k * dt, protocol.shift_time),
                   _ZERO6)  # fmt: skip
    three = Tick(protocol.prep_controller, case.stance, gains, R_ref=level, q_0=Q_NOMINAL)
    foot_start = world.state().foot_world[LEGS.index(swing)].copy()
    foot_goal = foot_start + np.array([0.0, 0.0, case.swing_lift])
    for k in range(round(protocol.lift_time / dt) + round(protocol.lift_hold / dt)):
        drive.step(three, world.state(), _hold(com_goal),
                   _blend(foot_start, foot_goal, k * dt, protocol.lift_time))  # fmt: skip
    return drive


def run(
    case: Case,
    controller: str = "hybrid",
    *,
    gains: ControllerGains = DEFAULT_GAINS,
    sim_config: SimConfig = DEFAULT_CONFIG,
    protocol: Protocol = DEFAULT_PROTOCOL,
    snapshot_times: Sequence[float] = (),
    snapshot_size: tuple[int, int] = (480, 360),
) -> Run:
    """Simulate ``case`` with ``controller``; see :func:`simulate`. Also renders a snapshot
    (TinyRenderer, swing leg red) at each of ``snapshot_times`` [s of case time]."""
    controller = controller_name(controller)
    if not isinstance(case, Case):
        raise ValueError(f"case must be a wbj.Case, got {type(case).__name__}")
    with World(sim_config) as world:
        drive = prepare(world, case, protocol, gains)
        dt = world.config.dt
        start = world.state()
        points = kinematics.world_points(start.x_b, start.R_b, start.q_a)
        swing = case.swing_leg
        swing_start = points.feet_world[LEGS.index(swing)] if swing else np.zeros(3)
        tracked_start = points.com_world if case.tracked == "com" else swing_start
        tick = Tick(controller, case.stance, gains, R_ref=start.R_b, q_0=start.q_a)

        duration = case.duration
        if protocol.max_case_time is not None:
            duration = min(duration, protocol.max_case_time)
        n = round(duration / dt) + 1
        t = np.arange(n) * dt
        offset, velocity = case.desired(t)
        desired = tracked_start + offset
        logs = {
            "actual": np.zeros((n, 3)), "com": np.zeros((n, 3)), "q_a": np.zeros((n, 12)),
            "q_cmd": np.zeros((n, 12)), "x_b": np.zeros((n, 3)), "R_b": np.zeros((n, 3, 3)),
            "contact_force": np.zeros((n, 4, 3)), "contact_point": np.zeros((n, 4, 3)),
            "non_foot_contact": np.zeros(n, dtype=bool),
        }  # fmt: skip
        snapshots: dict[float, np.ndarray] = {}
        pending = sorted(float(s) for s in snapshot_times)
        com_hold, swing_hold = _hold(points.com_world), _hold(swing_start)
        stop_at = n
        for k in range(n):
            state = world.state()
            ref = np.concatenate([desired[k], velocity[k]])
            if case.tracked == "com":
                out = drive.step(tick, state, ref, swing_hold)
                logs["actual"][k] = out.com_world
            else:
                out = drive.step(tick, state, com_hold, ref)
                logs["actual"][k] = out.swing_world
            logs["com"][k] = out.com_world
            logs["q_a"][k] = state.q_a
            logs["q_cmd"][k] = drive.q_cmd
            logs["x_b"][k] = state.x_b
            logs["R_b"][k] = state.R_b
            logs["contact_force"][k] = state.contact_force
            logs["contact_point"][k] = state.contact_point
            logs["non_foot_contact"][k] = state.non_foot_contact
            while pending and pending[0] <= t[k] + 0.5 * dt:
                snapshots[pending.pop(0)] = world.render(*snapshot_size, highlight_leg=swing)
            fallen = state.non_foot_contact or state.R_b[2, 2] < _COS_MAX_TILT
            if fallen and stop_at == n:
                stop_at = min(n, k + 1 + round(protocol.stop_after_fall / dt))
            if k + 1 >= stop_at:
                break
        m = min(stop_at, n)
        result = SimResult.from_logs(
            case, controller, t=t[:m], desired=desired[:m],
            **{name: values[:m] for name, values in logs.items()},
        )  # fmt: skip
    return Run(result, snapshots, start)


def simulate(
    case: Case,
    controller: str = "hybrid",
    *,
    gains: ControllerGains = DEFAULT_GAINS,
    sim_config: SimConfig = DEFAULT_CONFIG,
    protocol: Protocol = DEFAULT_PROTOCOL,
) -> SimResult:
    """Simulate ``case`` with ``controller`` (``"partial-ik"``, ``"centering"`` or ``"hybrid"``).

    The robot is prepared by ``protocol`` (settle; for three feet, COM over the support-triangle
    centroid and the swing foot lifted), then the tracked point (COM or swing foot) follows its
    start position plus ``case.trajectory(t)`` for ``case.duration`` seconds, with the other task
    held where it started. A run stops ``protocol.stop_after_fall`` after the body tilts past 45° or
    touches the ground; every metric of the result covers only the samples before a fall.
    The same gains, simulator settings and protocol serve every controller.
    """
    return run(case, controller, gains=gains, sim_config=sim_config, protocol=protocol).result
