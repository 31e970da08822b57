"""Run a case with a controller on the simulated LittleDog: :func:`simulate`.

Per control period (``SimConfig.dt``, 1 ms): read the measured state, run the controller's tick,
integrate its joint velocity into the servo position command (``q_cmd += q'_a dt``) and send
``(q_cmd, q'_a)`` to the servos (by default PyBullet's position servo, which drives
``q' → q'_cmd + ω (q_cmd − q)``; :class:`~wbj.sim.config.SimConfig`). The command is clipped to
the joint limits and kept within :meth:`~wbj.sim.config.SimConfig.command_window` of the measured
angle (anti-windup: a command further ahead only saturates the servo and unwinds later as a
burst). With ``Protocol.reanchor`` (the default) the stance legs' command is then re-anchored to
the measured stance feet (:func:`reanchored_command`): integrated open loop, ``q_cmd`` would drift
off the stance constraint, and the rigid servos would push against the anchored feet. Before a
case starts the robot is prepared by the same :class:`~wbj.protocol.Protocol` for every
controller.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from wbj import kinematics
from wbj.cases import Case, time_scaled
from wbj.controllers import DEFAULT_GAINS, ControllerGains, Tick, make_tick
from wbj.controllers.hqp import HqpTick
from wbj.controllers.tick import controller_name
from wbj.metrics.falls import MAX_TILT, MIN_BODY_HEIGHT
from wbj.model import JOINT_LOWER, JOINT_UPPER, LEGS, Q_NOMINAL
from wbj.protocol import DEFAULT_PROTOCOL, Protocol, minimum_jerk
from wbj.results import SimResult
from wbj.sim import World, make_world
from wbj.sim.config import DEFAULT_CONFIG, SimConfig
from wbj.sim.state import MeasuredState

_COS_MAX_TILT = math.cos(MAX_TILT)
_ZERO6 = np.zeros(6)


class Run(NamedTuple):
    """A simulated run: the result and any snapshots rendered on the way."""

    result: SimResult
    snapshots: dict[float, np.ndarray]  # case time [s] -> (H, W, 3) uint8 image
    start_state: MeasuredState  # the measured state when the case's trajectory began


def world_tick(world: World, controller: str, stance: Sequence[str],
               gains: ControllerGains = DEFAULT_GAINS, **refs) -> Tick:  # fmt: skip
    """:func:`wbj.controllers.make_tick` for ``world``: the tick gets the world's control period
    and, for the position servo, its bandwidth (``hqp``'s bounds use them). ``refs``: ``R_ref``,
    ``q_0``, ``cob_offset``."""
    cfg = world.config
    omega = cfg.servo_bandwidth if cfg.servo == "position" else 0.0
    return make_tick(controller, stance, gains, dt=cfg.dt, servo_bandwidth=omega, **refs)


def _rigid_fit(source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """(k, 3) ``source`` moved by the rigid motion that best fits it onto ``target`` (k, 3), in
    least squares (Kabsch: rotation from the SVD of the cross-covariance, no reflection)."""
    cs, ct = source.mean(axis=0), target.mean(axis=0)
    u, _, vt = np.linalg.svd((source - cs).T @ (target - ct))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    rot = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return (source - cs) @ rot.T + ct


ANCHOR_FORCE = 2.0  # [N]
"""A stance foot's anchor (:func:`reanchored_command`) follows the measured foot while the foot
carries at least this normal force, and stays where it was while the foot carries less: 30 % of
a foot's standing load (6.74 N). Measured on case 1: unloading feet begin to slide below ~1 N, and
an anchor that followed them there dragged the command after the sliding foot."""


class Anchoring(NamedTuple):
    """What :func:`reanchored_command` did: the command and the residual it removed."""

    q_cmd: np.ndarray  # (12,) [rad] the re-anchored command
    residual: np.ndarray  # (4, 3) [m] per leg, body axes: command's feet minus the fitted measured


def reanchored_command(
    q_cmd: np.ndarray, state: MeasuredState, stance_idx: Sequence[int], anchors: np.ndarray
) -> Anchoring:
    """The servo command with its stance legs moved so that the feet it implies have the shape of
    the stance feet's anchors (position-level contact consistency).

    ``anchors`` (4, 3) [m] are the world positions of the stance feet: measured while a foot is
    loaded (:data:`ANCHOR_FORCE`), held while it is not (:class:`Drive`). The stance feet
    implied by ``q_cmd`` (body frame, :func:`wbj.kinematics.feet_body`) are compared with the
    anchors in the measured body frame (``R_bᵀ (anchor − x_b)``) after the rigid motion that
    fits the anchors onto the commanded feet best (:func:`_rigid_fit`): what the fit leaves is a
    change of the feet's shape, which anchored feet cannot follow and rigid servos turn into an
    internal squeeze. Its horizontal part (world axes; vertical differences are the ground
    springs' own compression) is removed leg by leg, ``δq_i = −J_leg,i⁻¹ r_i`` (eq. 3's Jacobian
    at ``q_cmd``). A rigid offset of the command (the body's motion still to come) is kept.
    """
    idx = list(stance_idx)
    f = kinematics._evaluate(q_cmd)
    feet_cmd = f.outputs[0].reshape(4, 3)[idx]
    jac = f.outputs[2].reshape(4, 3, 3).transpose(0, 2, 1)
    anchored = (anchors[idx] - state.x_b) @ state.R_b  # rows R_bᵀ (p − x_b)
    r = feet_cmd - _rigid_fit(anchored, feet_cmd)  # (k, 3) body axes
    r_world = r @ state.R_b.T
    r_world[:, 2] = 0.0
    r = r_world @ state.R_b
    out = np.array(q_cmd, dtype=float)
    delta = np.linalg.solve(jac[idx], r[:, :, None])[:, :, 0]  # (k, 3) one batched solve
    rows = (3 * np.asarray(idx)[:, None] + np.arange(3)).ravel()
    out[rows] -= delta.ravel()
    residual = np.zeros((4, 3))
    residual[idx] = r
    return Anchoring(out, residual)


class Drive:
    """Sends a tick's joint velocities to the servos as an integrated position command:
    ``q_cmd += q'_a dt``, clipped to the joint limits and (``anti_windup``) to within
    :meth:`~wbj.sim.config.SimConfig.command_window` of the measured angle; with ``reanchor``,
    the stance legs' command is re-anchored to the measured stance feet each period
    (:func:`reanchored_command`)."""

    def __init__(self, world: World, q_cmd: np.ndarray, anti_windup: bool = True,
                 reanchor: bool = True) -> None:  # fmt: skip
        self.world = world
        self.q_cmd = np.array(q_cmd, dtype=float)
        self.dt = world.config.dt
        # [rad] how far the command may run ahead of the measured angle (SimConfig)
        self.max_error = world.config.command_window()
        self.anti_windup = anti_windup
        self.reanchor = reanchor
        self._anchors: tuple[tuple[int, ...], np.ndarray] | None = None  # stance, (4, 3) [m]

    def step(self, tick: Tick, state: MeasuredState, com_ref, swing_ref):
        if isinstance(tick, HqpTick):
            tick.set_servo_command(self.q_cmd)
        out = tick(state.x_b, state.R_b, state.q_a, com_ref, swing_ref)
        q_next = self.q_cmd + out.qd_a * self.dt
        if self.anti_windup:
            q_next = np.clip(q_next, state.q_a - self.max_error, state.q_a + self.max_error)
        if self.reanchor:
            stance = tick.stance_indices
            if self._anchors is None or self._anchors[0] != stance:  # a new stance: latch
                self._anchors = (stance, state.foot_world.copy())
            firm = state.contact_force[:, 2] >= ANCHOR_FORCE  # (4,) loaded feet: follow them
            self._anchors[1][firm] = state.foot_world[firm]
            q_next = reanchored_command(q_next, state, stance, self._anchors[1]).q_cmd
        np.clip(q_next, JOINT_LOWER, JOINT_UPPER, out=self.q_cmd)
        self.world.step(self.q_cmd, out.qd_a)
        return out


def _blend(start: np.ndarray, goal: np.ndarray, t: float, duration: float) -> np.ndarray:
    """(6,) position and velocity of a minimum-jerk move from ``start`` to ``goal``."""
    b, db = minimum_jerk(t / duration)
    return np.concatenate([start + b * (goal - start), db / duration * (goal - start)])


def _hold(point: np.ndarray) -> np.ndarray:
    return np.concatenate([point, np.zeros(3)])


def prepare(world: World, case: Case, protocol: Protocol, gains: ControllerGains) -> Drive:
    """Settle, shift the COM over the support triangle and lift the swing foot (three feet).

    Returns the servo drive with its current command, the robot ready for the case at t = 0.
    """
    dt = world.config.dt
    world.reset(Q_NOMINAL)
    state = world.settle(protocol.settle_time)
    drive = Drive(world, Q_NOMINAL, protocol.anti_windup, protocol.reanchor)
    swing = case.swing_leg
    if swing is None:
        return drive
    level = np.eye(3)
    com_start = kinematics.world_points(state.x_b, state.R_b, state.q_a).com_world
    stance_idx = [LEGS.index(leg) for leg in case.stance]
    centroid = state.foot_world[stance_idx, :2].mean(axis=0)
    com_goal = np.array([centroid[0], centroid[1], com_start[2]])
    four = world_tick(world, protocol.prep_controller, LEGS, gains, R_ref=level, q_0=Q_NOMINAL)
    n_shift = round(protocol.shift_time / dt)
    for k in range(n_shift + round(protocol.shift_hold / dt)):
        drive.step(four, world.state(), _blend(com_start, com_goal, k * dt, protocol.shift_time),
                   _ZERO6)  # fmt: skip
    three = world_tick(world, protocol.prep_controller, case.stance, gains, R_ref=level,
                       q_0=Q_NOMINAL)  # fmt: skip
    foot_start = world.state().foot_world[LEGS.index(swing)].copy()
    foot_goal = foot_start + np.array([0.0, 0.0, case.swing_lift])
    for k in range(round(protocol.lift_time / dt) + round(protocol.lift_hold / dt)):
        drive.step(three, world.state(), _hold(com_goal),
                   _blend(foot_start, foot_goal, k * dt, protocol.lift_time))  # fmt: skip
    return drive


class CaseReferences(NamedTuple):
    """The references of a case phase, fixed when the preparation ends (t = 0 of the case)."""

    start: MeasuredState  # the measured state at t = 0
    t: np.ndarray  # (n,) [s] case time of each sample
    desired: np.ndarray  # (n, 3) [m] start point of the tracked point + the case's displacement
    velocity: np.ndarray  # (n, 3) [m/s] the displacement's time derivative
    com_hold: np.ndarray  # (6,) COM reference while the swing foot is tracked
    swing_hold: np.ndarray  # (6,) swing-foot reference while the COM is tracked

    def at(self, case: Case, k: int) -> tuple[np.ndarray, np.ndarray]:
        """``(com_ref, swing_ref)``, each (6,) position and velocity, at sample ``k``."""
        ref = np.concatenate([self.desired[k], self.velocity[k]])
        if case.tracked == "com":
            return ref, self.swing_hold
        return self.com_hold, ref


def case_references(world: World, case: Case, protocol: Protocol) -> CaseReferences:
    """The references of ``case`` from the state the preparation left in ``world``.

    The tracked point (COM or swing foot) follows its start position plus ``case.trajectory(t)``
    for the case's duration (cut at ``protocol.max_case_time``); the other task holds its start.
    """
    dt = world.config.dt
    start = world.state()
    points = kinematics.world_points(start.x_b, start.R_b, start.q_a)
    swing = case.swing_leg
    swing_start = points.feet_world[LEGS.index(swing)] if swing else np.zeros(3)
    tracked_start = points.com_world if case.tracked == "com" else swing_start
    duration = case.duration
    if protocol.max_case_time is not None:
        duration = min(duration, protocol.max_case_time)
    t = np.arange(round(duration / dt) + 1) * dt
    offset, velocity = case.desired(t)
    return CaseReferences(
        start, t, tracked_start + offset, velocity, _hold(points.com_world), _hold(swing_start)
    )


class RunLog:
    """The raw per-sample logs of a case phase, preallocated for ``n`` samples."""

    NAMES = ("actual", "com", "q_a", "q_cmd", "tau", "x_b", "body_height", "R_b",
             "contact_force", "contact_point", "non_foot_contact")  # fmt: skip

    def __init__(self, n: int, torque_limit) -> None:
        self.torque_limit = tuple(torque_limit)  # (12,) [N m]
        self.actual = np.zeros((n, 3))  # [m] the tracked point, measured
        self.com = np.zeros((n, 3))  # [m] world COM, measured
        self.q_a = np.zeros((n, 12))  # [rad]
        self.q_cmd = np.zeros((n, 12))  # [rad] servo position command sent
        self.qd_cmd = np.zeros((n, 12))  # [rad/s] servo velocity command sent
        self.tau = np.zeros((n, 12))  # [N m] servo torque of the period before the sample
        self.x_b = np.zeros((n, 3))  # [m]
        self.body_height = np.zeros(n)  # [m] above the ground below the body
        self.R_b = np.zeros((n, 3, 3))
        self.contact_force = np.zeros((n, 4, 3))  # [N]
        self.contact_point = np.zeros((n, 4, 3))  # [m]
        self.non_foot_contact = np.zeros(n, dtype=bool)

    def put(self, k: int, state: MeasuredState, actual: np.ndarray, com: np.ndarray,
            q_cmd: np.ndarray, qd_cmd: np.ndarray) -> None:  # fmt: skip
        """Record sample ``k``: the state the controller saw and what was sent."""
        self.actual[k] = actual
        self.com[k] = com
        self.q_a[k] = state.q_a
        self.q_cmd[k] = q_cmd
        self.qd_cmd[k] = qd_cmd
        self.tau[k] = state.tau
        self.x_b[k] = state.x_b
        self.body_height[k] = state.body_height
        self.R_b[k] = state.R_b
        self.contact_force[k] = state.contact_force
        self.contact_point[k] = state.contact_point
        self.non_foot_contact[k] = state.non_foot_contact

    def result(self, case: Case, controller: str, refs: CaseReferences, m: int) -> SimResult:
        """The :class:`SimResult` of the first ``m`` samples."""
        return SimResult.from_logs(
            case, controller, t=refs.t[:m], desired=refs.desired[:m],
            torque_limit=self.torque_limit,
            **{name: getattr(self, name)[:m] for name in self.NAMES},
        )  # fmt: skip


def is_fallen(state: MeasuredState) -> bool:
    """The fall criteria of :func:`wbj.metrics.detect_fall` on one state: tilt past 45°, any
    non-foot contact, or the body below :data:`~wbj.metrics.falls.MIN_BODY_HEIGHT`."""
    return bool(
        state.non_foot_contact
        or state.R_b[2, 2] < _COS_MAX_TILT
        or state.body_height < MIN_BODY_HEIGHT
    )


def run(
    case: Case,
    controller: str = "hybrid",
    *,
    gains: ControllerGains = DEFAULT_GAINS,
    sim_config: SimConfig = DEFAULT_CONFIG,
    protocol: Protocol = DEFAULT_PROTOCOL,
    snapshot_times: Sequence[float] = (),
    snapshot_size: tuple[int, int] = (480, 360),
    engine: str = "pybullet",
) -> Run:
    """Simulate ``case`` with ``controller``; see :func:`simulate`. Also renders a snapshot
    (TinyRenderer, swing leg red) at each of ``snapshot_times`` [s of case time]."""
    controller = controller_name(controller)
    if not isinstance(case, Case):
        raise ValueError(f"case must be a wbj.Case, got {type(case).__name__}")
    with make_world(sim_config, engine) as world:
        drive = prepare(world, case, protocol, gains)
        dt = world.config.dt
        refs = case_references(world, case, protocol)
        tick = world_tick(world, controller, case.stance, gains, R_ref=refs.start.R_b,
                          q_0=refs.start.q_a)  # fmt: skip
        n = len(refs.t)
        log = RunLog(n, world.config.torque_limit)
        snapshots: dict[float, np.ndarray] = {}
        pending = sorted(float(s) for s in snapshot_times)
        stop_at = n
        for k in range(n):
            state = world.state()
            com_ref, swing_ref = refs.at(case, k)
            out = drive.step(tick, state, com_ref, swing_ref)
            actual = out.com_world if case.tracked == "com" else out.swing_world
            log.put(k, state, actual, out.com_world, drive.q_cmd, out.qd_a)
            while pending and pending[0] <= refs.t[k] + 0.5 * dt:
                snapshots[pending.pop(0)] = world.render(*snapshot_size,
                                                         highlight_leg=case.swing_leg)  # fmt: skip
            if is_fallen(state) and stop_at == n:
                stop_at = min(n, k + 1 + round(protocol.stop_after_fall / dt))
            if k + 1 >= stop_at:
                break
        result = log.result(case, controller, refs, min(stop_at, n))
    return Run(result, snapshots, refs.start)


def simulate(
    case: Case,
    controller: str = "hybrid",
    *,
    gains: ControllerGains = DEFAULT_GAINS,
    sim_config: SimConfig = DEFAULT_CONFIG,
    protocol: Protocol = DEFAULT_PROTOCOL,
    engine: str = "pybullet",
    time_scale: float = 1.0,
) -> SimResult:
    """Simulate ``case`` with ``controller``: the paper's ``"partial-ik"`` (COB feedback),
    ``"centering"`` or ``"hybrid"``, or beyond the paper ``"partial-ik-com"`` (COM feedback),
    ``"task-priority"`` or ``"hqp"`` (:data:`wbj.controllers.ALL_CONTROLLERS`).

    The robot is prepared by ``protocol`` (settle; for three feet, COM over the support-triangle
    centroid and the swing foot lifted), then the tracked point (COM or swing foot) follows its
    start position plus ``case.trajectory(t)`` for ``case.duration`` seconds, with the other task
    held where it started. A run stops ``protocol.stop_after_fall`` after a fall (the body tilts
    past 45°, touches the ground or collapses, :func:`is_fallen`); every metric of the result
    covers the whole run, or only the samples before a fall. Contact events (a stance foot
    unloading, the swing foot touching down) are recorded in ``result.contact_events`` and never
    cut the metrics.
    The same gains, simulator settings and protocol serve every controller; ``sim_config``
    selects the robot model (:data:`wbj.sim.config.CONFIGS`), ``engine`` the physics engine
    (:data:`wbj.sim.ENGINES`: ``"pybullet"``, the default, or ``"mujoco"``); ``time_scale`` runs
    the case that many times faster (:func:`wbj.cases.time_scaled`: 2 is twice the speed).
    """
    if not isinstance(case, Case):
        raise ValueError(f"case must be a wbj.Case, got {type(case).__name__}")
    return run(time_scaled(case, time_scale), controller, gains=gains, sim_config=sim_config,
               protocol=protocol, engine=engine).result  # fmt: skip
