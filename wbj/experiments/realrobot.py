"""The paper's "real robot" experiment, in simulation: feedforward replay vs feedback control.

Shkolnik & Tedrake (2007, section V.B) recorded the joint trajectories of the hybrid controller in
their simulator and sent them to the real LittleDog as a feedforward command: cases 1–3 went
"quite good". Run *with feedback* on the robot, the cases with a foot in the air did badly: the
stance feet slipped, and feedback latency caused oscillations. This module runs that experiment
as the paper did: the command is **recorded on the nominal robot** (:func:`record`) and replayed
open loop on **robots that differ from it** (:data:`ROBOTS`: leg and body mass ±10 %, the ground
spring ×0.5 and ×2, the servo bandwidth ×0.5, LittleDog's 11 mm ball feet, lower friction),
beside the hybrid controller with feedback on the same differing robot. A replay on the nominal
robot is the recording itself (same deterministic model, same prepared state), so only the rows
on a differing robot test the paper's claim.

* **robot** (:class:`Mismatch` ``robot``): the differing robot, for the whole run (preparation
  included, as the robot is the robot). A lower friction must hold from the start anyway: the
  default model anchors static friction and Bullet keeps a persisting contact's coefficient.
  The controllers keep the nominal model (their Jacobians and COM are the model's).
* **latency** ``d`` [s] of the feedback loop: the controller sees the measured state and the
  reference of ``d / dt`` periods ago, so its command is the undelayed loop's, ``d`` late (a ring
  buffer of :class:`~wbj.sim.state.MeasuredState`; before ``d`` has passed, the state and
  reference at the case start). Delaying the state alone (as an earlier version did) compared an
  old state with a new reference, an error of about ``K d`` times the motion's amplitude that
  the set-up made. An open-loop replay has no feedback: latency does not enter it.
* **servo delay** (``SimConfig.servo_delay``): a delay inside the servo's position loop itself,
  ``q' -> qd_cmd + ω (q_cmd − q(t − delay))``: the mechanism the paper names for oscillation,
  latency in a stiff loop. It acts on feedback and replay alike. Each run reports its
  oscillation (:func:`oscillation`): the RMS of the joint angles' part faster than a 20 ms moving
  average, the joint where it is largest and its frequency.

The *feedforward* mode (:func:`replay`) prepares the robot with the same protocol, then sends the
recorded servo command ``q_cmd[k]`` with ``qd_cmd[k] = (q_cmd[k] - q_cmd[k-1]) / dt`` (its finite
difference; ``q_cmd[-1]`` is the command the preparation ended with). The recording is simulated
for the whole case even if it falls, so that there is a command for every sample.

Every run is measured the same way as :func:`wbj.simulation.run` (same tracked point, fall
detection, stop ``protocol.stop_after_fall`` after a fall, :class:`~wbj.results.SimResult`).
``python -m wbj realrobot`` runs the grid of :func:`experiment` and writes the table and figure.
The grid is a two-stage study on the engine (:mod:`wbj.experiments.study`): stage 1, kind
``"realrobot-feedback"``, the feedback runs, among them each case's recording (its command kept
in the store, ``results/<key>.npz``); stage 2, kind ``"realrobot-replay"``, the replays, each
naming its recording's key (so a replay's key changes with its recording). ``--scheduler``,
``--workers`` (``--processes``), ``--store``.
"""

from __future__ import annotations

import argparse
import io
import math
import time
from collections import deque
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import NamedTuple

import numpy as np

from wbj.cases import Case, paper_case
from wbj.controllers import DEFAULT_GAINS, ControllerGains, Tick, make_tick
from wbj.experiments.study import Kind, Outcome, Run, Study, register_kind
from wbj.experiments.study.driver import add_driver_options, run_complete
from wbj.io import write_bytes, write_text
from wbj.model import JOINT_NAMES
from wbj.protocol import DEFAULT_PROTOCOL, Protocol
from wbj.results import SimResult
from wbj.sim import World
from wbj.sim.config import DEFAULT_CONFIG, SimConfig
from wbj.sim.state import MeasuredState
from wbj.simulation import CaseReferences, RunLog, case_references, is_fallen, prepare, world_tick

__all__ = [
    "FEEDBACK",
    "FEEDBACK_KIND",
    "FEEDFORWARD",
    "FULL_GRID",
    "QUICK_GRID",
    "REPLAY_KIND",
    "ROBOTS",
    "Command",
    "Grid",
    "Mismatch",
    "Oscillation",
    "Planned",
    "Recording",
    "RowResult",
    "experiment",
    "feedback_run",
    "feedback_study",
    "finite_difference_velocity",
    "main",
    "oscillation",
    "oscillation_of",
    "plan",
    "record",
    "recording_keys",
    "replay",
    "replay_study",
    "run_feedback",
    "run_replay",
]

FEEDBACK = "feedback"  # mode: the hybrid controller closes the loop on the (delayed) state
FEEDFORWARD = "feedforward"  # mode: open-loop replay of the recorded hybrid servo command
CONTROLLER = "hybrid"  # the paper recorded and ran the hybrid controller


# ---------------------------------------------------------------------------- types
def _ground(factor: float) -> dict[str, float]:
    return {"contact_stiffness": DEFAULT_CONFIG.contact_stiffness * factor,
            "contact_damping": DEFAULT_CONFIG.contact_damping * math.sqrt(factor)}  # fmt: skip


ROBOTS: dict[str, dict[str, object]] = {
    "nominal": {},
    "leg mass +10 %": {"leg_mass_scale": 1.1},
    "leg mass -10 %": {"leg_mass_scale": 0.9},
    "body mass +10 %": {"body_mass_scale": 1.1},
    "body mass -10 %": {"body_mass_scale": 0.9},
    "ground x0.5": _ground(0.5),
    "ground x2": _ground(2.0),
    "servo x0.5": {"servo_bandwidth": 0.5 * DEFAULT_CONFIG.servo_bandwidth},
    "ball feet 11 mm": {"foot": "ball"},
    "friction 0.4": {"ground_friction": 0.4},
    "friction 0.15": {"ground_friction": 0.15},
}
"""The robots the recorded command is replayed on: SimConfig fields replaced on the model the
command was made for (the ground's damper scaled by the square root of its spring; friction: the
foot-ground product, the foot's coefficient being 1.0)."""


@dataclass(frozen=True)
class Mismatch:
    """A difference between the world the command was made for and the one it runs in.

    Attributes:
        robot: a name of :data:`ROBOTS`: the robot the run is on.
        latency: [s] age of the state and reference the feedback controller sees; a multiple of
            the control period ``dt`` (rounded to one). Ignored by an open-loop replay.
        servo_delay: [s] delay inside the servo's position loop (``SimConfig.servo_delay``).
    """

    robot: str = "nominal"
    latency: float = 0.0
    servo_delay: float = 0.0

    def __post_init__(self) -> None:
        if self.robot not in ROBOTS:
            raise ValueError(f"unknown robot {self.robot!r}; choose one of {tuple(ROBOTS)}")
        for name in ("latency", "servo_delay"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be finite and >= 0 [s], got {value}")

    def latency_steps(self, dt: float) -> int:
        """The latency in whole control periods of ``dt`` [s]."""
        return round(self.latency / dt)

    def sim_config(self, base: SimConfig = DEFAULT_CONFIG) -> SimConfig:
        """``base`` with the robot's fields and the servo delay replaced."""
        return replace(base, **ROBOTS[self.robot], servo_delay=self.servo_delay)


NOMINAL = Mismatch()


class Recording(NamedTuple):
    """A feedback run and the servo command it sent, sample by sample (SI units).

    ``q_cmd[k]`` (rad) and ``qd_cmd[k]`` (rad/s), shape (n, 12), are what went to the servos in
    control period ``k`` of the case (``qd_cmd`` is the controller's joint velocity, which differs
    from the finite difference of ``q_cmd`` by rounding, and where ``q_cmd`` was clipped at a joint
    limit). ``q_cmd_start`` (12,) is the command the preparation left in place.
    """

    result: SimResult
    q_cmd: np.ndarray
    qd_cmd: np.ndarray
    q_cmd_start: np.ndarray


@dataclass(frozen=True)
class RowResult:
    """One row of ``results/realrobot.csv``: a run's scalar metrics (SI units, in the names)."""

    case: str
    mode: str  # FEEDBACK or FEEDFORWARD
    sweep: str  # "robot", "latency" or "servo delay": which table the row belongs to
    robot: str  # a name of ROBOTS
    latency_ms: float  # [ms] of the feedback loop (state and reference)
    servo_delay_ms: float  # [ms] inside the servo's position loop
    rms_m: float  # tracking RMS over the samples before a fall [m]
    fell: bool
    fall_time_s: float  # [s] case time of the fall; NaN if it did not fall
    fall_reason: str  # "" if it did not fall
    max_stance_slip_m: float  # [m] largest horizontal displacement of a stance foot
    body_rotation_rms_rad: float  # [rad]
    oscillation_rms_rad: float  # [rad] joint angles faster than a 20 ms average (oscillation)
    oscillation_joint: str  # the joint where it is largest
    oscillation_hz: float  # [Hz] that joint's dominant frequency of it
    squeeze_end_n: float  # [N] internal squeeze of the stance feet, last 100 ms
    # [s] last simulated case time: a run stops 0.2 s after a fall, except the recording (the
    # nominal feedback row), which simulates the whole case so that the replay has every command
    t_end_s: float
    duration_s: float  # [s] commanded case duration (cut to the grid's max_case_time)


@dataclass(frozen=True)
class Grid:
    """The experiment grid: cases, robots (:data:`ROBOTS`), feedback latencies [s] and servo
    delays [s]; ``max_case_time`` [s] cuts every case short (quick mode) or ``None``."""

    cases: tuple[int, ...] = (1, 2, 3)
    robots: tuple[str, ...] = tuple(ROBOTS)
    latencies: tuple[float, ...] = (0.010, 0.020, 0.040)
    servo_delays: tuple[float, ...] = (0.005, 0.010, 0.015, 0.020)
    max_case_time: float | None = None


FULL_GRID = Grid()
QUICK_GRID = Grid(cases=(3,), robots=("nominal", "ground x0.5"), latencies=(0.020,),
                  servo_delays=(0.010,), max_case_time=0.3)  # fmt: skip


# ---------------------------------------------------------------------------- runs
def _meter(case: Case, gains: ControllerGains, refs: CaseReferences) -> Tick:
    """A hybrid tick evaluated on the *current* state, to measure the tracked point."""
    return make_tick(CONTROLLER, case.stance, gains, R_ref=refs.start.R_b, q_0=refs.start.q_a)


def feedback_run(
    case: Case,
    mismatch: Mismatch = NOMINAL,
    *,
    gains: ControllerGains = DEFAULT_GAINS,
    sim_config: SimConfig = DEFAULT_CONFIG,
    protocol: Protocol = DEFAULT_PROTOCOL,
    stop_after_fall: bool = True,
) -> Recording:
    """The hybrid controller on ``case`` on the robot of ``mismatch``, with the command it sent.

    The loop of :func:`wbj.simulation.run`, except that the controller is given the measured state
    and the reference ``mismatch.latency`` old. With ``Mismatch()`` (nominal) the run is bitwise
    that of ``wbj.simulation.run(case, "hybrid")``. The logged tracked point is measured on the
    current state, against the current reference. With ``stop_after_fall=False`` the whole case
    is simulated even after a fall (a command for every sample, for a replay); the metrics, which
    end at the fall, are the same either way.
    """
    with World(mismatch.sim_config(sim_config)) as world:
        drive = prepare(world, case, protocol, gains)
        refs = case_references(world, case, protocol)
        meter = _meter(case, gains, refs)
        q_cmd_start = drive.q_cmd.copy()
        tick = world_tick(world, CONTROLLER, case.stance, gains, R_ref=refs.start.R_b,
                          q_0=refs.start.q_a)  # fmt: skip
        delay = mismatch.latency_steps(world.config.dt)
        past: deque[MeasuredState] = deque([refs.start] * (delay + 1), maxlen=delay + 1)
        n = len(refs.t)
        logs = RunLog(n, world.config.torque_limit)
        stop_at = n
        for k in range(n):
            state = world.state()
            past.append(state)
            seen = past[0]  # the state `delay` periods ago (the start state early on)
            com_ref, swing_ref = refs.at(case, max(k - delay, 0))  # the reference as old
            out = drive.step(tick, seen, com_ref, swing_ref)
            if delay:
                now_com, now_swing = refs.at(case, k)
                out_now = meter(state.x_b, state.R_b, state.q_a, now_com, now_swing)
            else:
                out_now = out
            actual = out_now.com_world if case.tracked == "com" else out_now.swing_world
            logs.put(k, state, actual, out_now.com_world, drive.q_cmd, out.qd_a)
            if stop_after_fall and is_fallen(state) and stop_at == n:
                stop_at = min(n, k + 1 + round(protocol.stop_after_fall / world.config.dt))
            if k + 1 >= stop_at:
                break
        m = min(stop_at, n)
        result = logs.result(case, CONTROLLER, refs, m)
    return Recording(result, logs.q_cmd[:m].copy(), logs.qd_cmd[:m].copy(), q_cmd_start)


def record(
    case: Case,
    *,
    gains: ControllerGains = DEFAULT_GAINS,
    sim_config: SimConfig = DEFAULT_CONFIG,
    protocol: Protocol = DEFAULT_PROTOCOL,
) -> Recording:
    """The trajectory to replay: the hybrid controller on the nominal robot, whole case
    (not stopped at a fall, so that every sample of the case has a command)."""
    return feedback_run(case, NOMINAL, gains=gains, sim_config=sim_config, protocol=protocol,
                        stop_after_fall=False)  # fmt: skip


def finite_difference_velocity(q_cmd: np.ndarray, q_start: np.ndarray, dt: float) -> np.ndarray:
    """Backward difference ``(q_cmd[k] - q_cmd[k-1]) / dt`` [rad/s], shape (n, 12), of a command
    ``q_cmd`` (n, 12) [rad] sent every ``dt`` [s], with ``q_cmd[-1] = q_start`` (12,)."""
    q = np.asarray(q_cmd, dtype=float)
    prev = np.vstack([np.asarray(q_start, dtype=float)[None, :], q[:-1]])
    return (q - prev) / dt


def replay(
    case: Case,
    q_cmd: np.ndarray,
    *,
    qd_cmd: np.ndarray | None = None,
    mismatch: Mismatch = NOMINAL,
    gains: ControllerGains = DEFAULT_GAINS,
    sim_config: SimConfig = DEFAULT_CONFIG,
    protocol: Protocol = DEFAULT_PROTOCOL,
) -> SimResult:
    """Open-loop replay of a servo command on ``case``, on the robot of ``mismatch`` (its latency
    is ignored: there is no feedback); the result's controller is ``"feedforward"``.

    The robot is prepared by ``protocol`` (as for the recording), then sample ``k`` sends
    ``q_cmd[k]`` (n, 12) [rad] with ``qd_cmd[k]`` [rad/s]: by default the finite difference of
    ``q_cmd`` (:func:`finite_difference_velocity` from the preparation's last command), or the
    given (n, 12) array (e.g. :attr:`Recording.qd_cmd`, to reproduce a recording bitwise). The
    replay covers ``min(n, case samples)`` samples and stops ``protocol.stop_after_fall`` after a
    fall, like every run. ``gains`` only set the (unused for control) measuring tick.
    """
    q_cmd = np.asarray(q_cmd, dtype=float)
    if q_cmd.ndim != 2 or q_cmd.shape[1] != 12 or not np.all(np.isfinite(q_cmd)):
        raise ValueError(f"q_cmd must be a finite (n, 12) array, got shape {q_cmd.shape}")
    with World(mismatch.sim_config(sim_config)) as world:
        drive = prepare(world, case, protocol, gains)
        dt = world.config.dt
        refs = case_references(world, case, protocol)
        meter = _meter(case, gains, refs)
        n = min(len(refs.t), len(q_cmd))
        if qd_cmd is None:
            qd = finite_difference_velocity(q_cmd[:n], drive.q_cmd, dt)
        else:
            qd = np.asarray(qd_cmd, dtype=float)[:n]
            if qd.shape != (n, 12):
                raise ValueError(f"qd_cmd must have shape {(n, 12)}, got {qd.shape}")
        logs = RunLog(n, world.config.torque_limit)
        stop_at = n
        for k in range(n):
            state = world.state()
            com_ref, swing_ref = refs.at(case, k)
            out = meter(state.x_b, state.R_b, state.q_a, com_ref, swing_ref)
            world.step(q_cmd[k], qd[k])
            actual = out.com_world if case.tracked == "com" else out.swing_world
            logs.put(k, state, actual, out.com_world, q_cmd[k], qd[k])
            if is_fallen(state) and stop_at == n:
                stop_at = min(n, k + 1 + round(protocol.stop_after_fall / dt))
            if k + 1 >= stop_at:
                break
        m = min(stop_at, n)
        return logs.result(case, FEEDFORWARD, refs, m)


OSCILLATION_WINDOW = 0.02  # [s] the moving average an oscillation is measured against


class Oscillation(NamedTuple):
    """The fast part of a run's joint motion (:func:`oscillation`)."""

    rms: float  # [rad] over every joint and sample of the window
    joint: str  # the joint where it is largest
    frequency: float  # [Hz] that joint's dominant frequency; 0 if the window is too short


def oscillation(result: SimResult) -> Oscillation:
    """:func:`oscillation_of` the measured joint angles of ``result``'s metric window."""
    dt = float(result.t[1] - result.t[0]) if len(result.t) > 1 else 1e-3
    return oscillation_of(np.asarray(result.q_a[: result.end_index]), dt)


def oscillation_of(q: np.ndarray, dt: float) -> Oscillation:
    """Joint angles ``q`` (n, 12) [rad] sampled every ``dt`` [s] minus their centred
    :data:`OSCILLATION_WINDOW` moving average: its RMS [rad], the joint with the largest RMS, and
    that joint's dominant frequency [Hz] (the peak of its spectrum). The paper's tasks are below
    ~2 Hz, which such an average passes to 0.3 %; a servo-loop oscillation (tens of Hz) it does
    not."""
    w = 2 * round(OSCILLATION_WINDOW / (2 * dt)) + 1  # odd: centred on the sample
    if len(q) <= 2 * w:
        return Oscillation(0.0, JOINT_NAMES[0], 0.0)
    kernel = np.ones(w) / w
    smooth = np.column_stack([np.convolve(q[:, j], kernel, mode="same") for j in range(12)])
    fast = (q - smooth)[w:-w]  # the ends, where the average is one-sided, left out
    per_joint = np.sqrt(np.mean(fast**2, axis=0))
    j = int(np.argmax(per_joint))
    spectrum = np.abs(np.fft.rfft(fast[:, j]))
    freqs = np.fft.rfftfreq(len(fast), dt)
    frequency = float(freqs[1:][np.argmax(spectrum[1:])]) if len(freqs) > 1 else 0.0
    return Oscillation(float(np.sqrt(np.mean(fast**2))), JOINT_NAMES[j], frequency)


# ---------------------------------------------------------------------------- experiment
class Command(NamedTuple):
    """A recording's servo command, kept in the study's store as ``results/<key>.npz``: ``q_cmd``
    (n, 12) [rad], ``qd_cmd`` (n, 12) [rad/s], ``q_cmd_start`` (12,) [rad] (see
    :class:`Recording`)."""

    q_cmd: np.ndarray
    qd_cmd: np.ndarray
    q_cmd_start: np.ndarray

    def to_store(self, directory: Path, key: str) -> None:
        """Write the arrays, whole, to ``directory / f"{key}.npz"``."""
        buffer = io.BytesIO()
        np.savez(buffer, q_cmd=self.q_cmd, qd_cmd=self.qd_cmd, q_cmd_start=self.q_cmd_start)
        write_bytes(command_path(directory, key), buffer.getvalue())

    @classmethod
    def load(cls, path: str | Path) -> Command:
        """The command written by :meth:`to_store` at ``path``."""
        with np.load(path) as data:
            return cls(data["q_cmd"], data["qd_cmd"], data["q_cmd_start"])


def command_path(directory: str | Path, key: str) -> Path:
    """Where the store's ``results`` ``directory`` keeps the command of recording ``key``."""
    return Path(directory) / f"{key}.npz"


def _metrics(result: SimResult, case: Case, max_case_time: float | None) -> dict[str, object]:
    """A run's metrics: the fields of :class:`RowResult` that its result gives."""
    duration = case.duration if max_case_time is None else min(case.duration, max_case_time)
    osc = oscillation(result)
    return {
        "rms_m": float(result.rms),
        "fell": bool(result.fell),
        "fall_time_s": math.nan if result.fall_time is None else float(result.fall_time),
        "fall_reason": result.fall_reason or "",
        "max_stance_slip_m": float(result.slip),
        "body_rotation_rms_rad": float(result.body_rotation),
        "oscillation_rms_rad": osc.rms,
        "oscillation_joint": osc.joint,
        "oscillation_hz": osc.frequency,
        "squeeze_end_n": float(result.squeeze_end),
        "t_end_s": float(result.t[-1]),
        "duration_s": float(duration),
    }


_CASE_COST = {1: 1.0, 2: 3.0, 3: 2.0, 4: 8.0}  # rough relative wall time, longest jobs first


def check(run: Run) -> None:
    """A paper case, the hybrid controller, a latency >= 0 [s] (feedback), a recording's key
    and its store (replay)."""
    if isinstance(run.target, bool) or run.target not in _CASE_COST:
        raise ValueError(f"a realrobot run's target is a paper case 1-4, got {run.target!r}")
    if run.controller != CONTROLLER:
        raise ValueError(f"the realrobot runs are of the {CONTROLLER} controller, not "
                         f"{run.controller!r}")  # fmt: skip
    if run.kind == FEEDBACK_KIND:
        Mismatch(latency=run.option("latency"))  # validates
    else:
        if not run.option("recording"):
            raise ValueError("a replay names its recording's key (option recording)")
        if not dict(run.labels).get("recordings"):
            raise ValueError("a replay names its recording's store (label recordings)")
    if run.time_scale != 1.0:
        raise ValueError("time_scale does not apply to the realrobot runs")


def cost(run: Run) -> float:
    """Relative wall time (longest first)."""
    return _CASE_COST.get(run.target, 1.0)


def _mismatch(run: Run) -> Mismatch:
    """The run's latency and servo delay; its robot is ``run.sim_config()`` itself."""
    latency = run.option("latency") if run.kind == FEEDBACK_KIND else 0.0
    return Mismatch(latency=latency, servo_delay=run.sim_config().servo_delay)


def run_feedback(run: Run) -> Outcome:
    """Stage 1: the hybrid with feedback on the run's robot, at its latency; with option
    ``record`` the whole case is simulated (not stopped at a fall) and its command kept
    (:class:`Command`), the recording that stage 2 replays."""
    case, protocol, sim = paper_case(run.target), run.run_protocol(), run.sim_config()
    recording = feedback_run(case, _mismatch(run), gains=run.controller_gains(), sim_config=sim,
                             protocol=protocol,
                             stop_after_fall=not run.option("record"))  # fmt: skip
    command = None
    if run.option("record"):
        command = Command(recording.q_cmd, recording.qd_cmd, recording.q_cmd_start)
    return Outcome(_metrics(recording.result, case, protocol.max_case_time), command)


def run_replay(run: Run) -> Outcome:
    """Stage 2: the open-loop replay, on the run's robot, of the command of the recording
    ``option("recording")`` (its key) read from the store of label ``recordings``."""
    from wbj.experiments.study.store import Store

    case, protocol, sim = paper_case(run.target), run.run_protocol(), run.sim_config()
    store = Store(dict(run.labels)["recordings"])
    command = Command.load(command_path(store.results, run.option("recording")))
    result = replay(case, command.q_cmd, mismatch=_mismatch(run), gains=run.controller_gains(),
                    sim_config=sim, protocol=protocol)  # fmt: skip
    return Outcome(_metrics(result, case, protocol.max_case_time))


FEEDBACK_KIND = "realrobot-feedback"
REPLAY_KIND = "realrobot-replay"
register_kind(Kind(FEEDBACK_KIND, run="wbj.experiments.realrobot:run_feedback",
                   options={"latency": 0.0, "record": False},
                   check="wbj.experiments.realrobot:check",
                   warm="wbj.experiments.study.case_kind:warm",
                   cost="wbj.experiments.realrobot:cost"))  # fmt: skip
register_kind(Kind(REPLAY_KIND, run="wbj.experiments.realrobot:run_replay",
                   options={"recording": ""}, check="wbj.experiments.realrobot:check",
                   warm="wbj.experiments.study.case_kind:warm",
                   cost="wbj.experiments.realrobot:cost"))  # fmt: skip


class Planned(NamedTuple):
    """One row of the grid: its case, mode, sweep and mismatch."""

    case_number: int
    mode: str
    sweep: str
    mismatch: Mismatch


def plan(grid: Grid) -> tuple[list[Planned], list[Planned]]:
    """The feedback rows (stage 1; the recording, nominal, first per case) and the replays
    (stage 2)."""
    feedback: list[Planned] = []
    replays: list[Planned] = []
    for n in grid.cases:
        feedback.append(Planned(n, FEEDBACK, "robot", NOMINAL))
        replays.append(Planned(n, FEEDFORWARD, "robot", NOMINAL))
        for robot in grid.robots:
            if robot != "nominal":
                feedback.append(Planned(n, FEEDBACK, "robot", Mismatch(robot=robot)))
                replays.append(Planned(n, FEEDFORWARD, "robot", Mismatch(robot=robot)))
        for d in grid.latencies:
            feedback.append(Planned(n, FEEDBACK, "latency", Mismatch(latency=d)))
        for d in grid.servo_delays:
            feedback.append(Planned(n, FEEDBACK, "servo delay", Mismatch(servo_delay=d)))
            replays.append(Planned(n, FEEDFORWARD, "servo delay", Mismatch(servo_delay=d)))
    return feedback, replays


def _sim(mismatch: Mismatch) -> dict[str, object]:
    """The SimConfig fields the robot of ``mismatch`` replaces (its servo delay included)."""
    return {**ROBOTS[mismatch.robot], "servo_delay": mismatch.servo_delay}


def _protocol(max_case_time: float | None) -> dict[str, float]:
    return {} if max_case_time is None else {"max_case_time": max_case_time}


def feedback_study(grid: Grid) -> Study:
    """Stage 1 of ``grid``: every feedback run, the recordings (option ``record``) among them."""
    runs = [
        Run(kind=FEEDBACK_KIND, target=p.case_number, controller=CONTROLLER,
            sim=_sim(p.mismatch), protocol=_protocol(grid.max_case_time),
            options={"latency": p.mismatch.latency, "record": p.mismatch == NOMINAL},
            labels={"robot": p.mismatch.robot, "sweep": p.sweep})
        for p in plan(grid)[0]
    ]  # fmt: skip
    return Study(tuple(runs), name="realrobot feedback")


def replay_study(grid: Grid, recordings: dict[int, str], store: str | Path) -> Study:
    """Stage 2 of ``grid``: every replay, of the recording of its case (``recordings``: case
    number -> the recording run's key, which enters the replay's key) kept in ``store``."""
    root = str(Path(store).resolve())
    runs = [
        Run(kind=REPLAY_KIND, target=p.case_number, controller=CONTROLLER,
            sim=_sim(p.mismatch), protocol=_protocol(grid.max_case_time),
            options={"recording": recordings[p.case_number]},
            labels={"robot": p.mismatch.robot, "sweep": p.sweep, "recordings": root})
        for p in plan(grid)[1]
    ]  # fmt: skip
    return Study(tuple(runs), name="realrobot replays")


def recording_keys(grid: Grid, frame) -> dict[int, str]:
    """Case number -> key of its recording, from stage 1's frame (study order)."""
    feedback = plan(grid)[0]
    return {p.case_number: key for p, key in zip(feedback, frame["key"], strict=True)
            if p.mismatch == NOMINAL}  # fmt: skip


def _rows(planned: Sequence[Planned], frame) -> list[RowResult]:
    rows = []
    for p, r in zip(planned, frame.to_dict("records"), strict=True):
        metrics = {name: r[name] for name in _METRICS}
        for name in ("fell",):
            metrics[name] = bool(metrics[name])
        for name in ("fall_reason", "oscillation_joint"):
            metrics[name] = str(metrics[name])
        for name in _METRICS - {"fell", "fall_reason", "oscillation_joint"}:
            metrics[name] = float(metrics[name])
        rows.append(RowResult(
            case=paper_case(p.case_number).name, mode=p.mode, sweep=p.sweep,
            robot=p.mismatch.robot, latency_ms=round(p.mismatch.latency * 1e3, 6),
            servo_delay_ms=round(p.mismatch.servo_delay * 1e3, 6), **metrics,
        ))  # fmt: skip
    return rows


_METRICS = frozenset(RowResult.__dataclass_fields__) - {
    "case", "mode", "sweep", "robot", "latency_ms", "servo_delay_ms"
}  # fmt: skip


def experiment(grid: Grid = FULL_GRID, processes: int | None = 2, *,
               scheduler: str | None = None, store: str | Path | None = None,
               progress: bool = False) -> list[RowResult]:  # fmt: skip
    """Run the grid as a two-stage study on the engine: stage 1, per case, the recording
    (feedback, nominal robot, its command kept in the store), feedback on each other robot, at
    each latency and each servo delay; stage 2, the replay of the recording on each robot and at
    each servo delay (latency does not enter a replay), each replay keyed by its recording's key.
    ``processes``: LocalCluster workers (None: one per core); ``scheduler``: an existing cluster
    (the replays read their recording from the store's directory, which its workers must see);
    ``store``: keep the runs (default: a temporary store). Returns the rows sorted by case,
    sweep, robot, delays and mode."""
    from contextlib import nullcontext

    from wbj.experiments.study.runner import _client  # the runner's own LocalCluster

    feedback, replays = plan(grid)
    # one LocalCluster for both stages (a second start costs its workers' imports and warm-up);
    # each stage reaches it by its address, as it would an existing cluster's
    with _client(None, processes) if scheduler is None else nullcontext() as client:
        address = scheduler if client is None else client.scheduler.address
        frame1, _, kept = run_complete(feedback_study(grid), store=store, scheduler=address,
                                       progress=progress)  # fmt: skip
        stage2 = replay_study(grid, recording_keys(grid, frame1), kept.root)
        frame2, _, _ = run_complete(stage2, store=kept.root, scheduler=address,
                                    progress=progress)  # fmt: skip
    rows = _rows(feedback, frame1) + _rows(replays, frame2)
    robot_order = {r: i for i, r in enumerate(ROBOTS)}
    sweep_order = {"robot": 0, "latency": 1, "servo delay": 2}
    rows.sort(key=lambda r: (r.case, sweep_order[r.sweep], robot_order[r.robot], r.latency_ms,
                             r.servo_delay_ms, r.mode))  # fmt: skip
    return rows


# ---------------------------------------------------------------------------- files
_FIELDS = tuple(RowResult.__dataclass_fields__)


def _fmt(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    text = str(value)
    return f'"{text}"' if ("," in text or '"' in text) else text


def csv_text(rows: Sequence[RowResult]) -> str:
    """The CSV of ``rows`` (header + one line per row; floats in shortest round-trip form)."""
    lines = [",".join(_FIELDS)]
    for row in rows:
        lines.append(",".join(_fmt(v) for v in asdict(row).values()))
    return "\n".join(lines) + "\n"


def _cell(r: RowResult | None) -> str:
    if r is None:
        return "– | – | – | –"
    fell = f"**fell {r.fall_time_s:.2f} s**" if r.fell else "no"
    return (f"{r.rms_m * 1e3:.2f} | {fell} | {r.max_stance_slip_m * 1e3:.1f} | "
            f"{r.oscillation_rms_rad * 1e3:.2f}")  # fmt: skip


def markdown_text(rows: Sequence[RowResult], grid: Grid) -> str:
    """The Markdown report: one table per sweep, feedback and feedforward side by side."""
    from wbj.figures.fig6_feedforward import find_row  # the figure's lookup (matplotlib)

    cases = sorted({r.case for r in rows})
    head = (
        "| case | {x} | FB rms [mm] | FB fell | FB slip [mm] | FB osc [mrad] | FF rms [mm] | "
        "FF fell | FF slip [mm] | FF osc [mrad] |\n|---|---|---|---|---|---|---|---|---|---|"
    )
    scope = "whole cases" if grid.max_case_time is None else f"cases cut at {grid.max_case_time} s"
    out = [
        "# Real-robot experiment in simulation: feedforward replay vs feedback (hybrid)",
        "",
        f"Generated by `python -m wbj realrobot` ({scope}). The hybrid's servo command is "
        "recorded on the nominal robot (the `nominal` FB row) and replayed open loop (FF, "
        "`q_cmd[k]`, `qd_cmd` by finite differences) on robots that differ from it, beside the "
        "hybrid with feedback (FB) on the same robot. The controllers keep the nominal model. "
        "On the nominal robot the replay is the recording itself (same model, same prepared "
        'state): only the other rows test the paper\'s "feedforward was quite good". rms = '
        "tracking RMS of the tracked point, slip = largest horizontal displacement of a stance "
        "foot (both before any fall), osc = RMS of the joint angles' part faster than a 20 ms "
        "average (an oscillation; the tasks are below 2 Hz).",
        "",
        "## Robots that differ from the one the command was made for",
        "",
        head.format(x="robot"),
    ]
    for case in cases:
        for robot in grid.robots:
            fb, ff = find_row(rows, case, FEEDBACK, robot), find_row(rows, case, FEEDFORWARD, robot)
            out.append(f"| {case} | {robot} | {_cell(fb)} | {_cell(ff)} |")
    out += [
        "",
        "## Feedback latency (nominal robot): state and reference delayed",
        "",
        "The controller sees the state and the reference of `d` ago. A replay has no feedback: "
        "its columns repeat the nominal replay.",
        "",
        head.format(x="latency [ms]"),
    ]
    for case in cases:
        for d in (0.0, *grid.latencies):
            ms = round(d * 1e3, 6)
            fb = find_row(rows, case, FEEDBACK, latency_ms=ms)
            out.append(
                f"| {case} | {ms:g} | {_cell(fb)} | {_cell(find_row(rows, case, FEEDFORWARD))} |"
            )
    out += [
        "",
        "## Delay inside the servo's position loop (nominal robot)",
        "",
        "`SimConfig.servo_delay`: the servo drives `q' -> qd_cmd + ω (q_cmd − q(t − delay))` "
        "(ω = 100 rad/s), for feedback and replay alike. Where it oscillates: the joint with the "
        "largest fast part and its frequency.",
        "",
        "| case | servo delay [ms] | FB rms [mm] | FB fell | FB osc [mrad] | FB where "
        "| FF rms [mm] | FF fell | FF osc [mrad] | FF where |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for case in cases:
        for d in (0.0, *grid.servo_delays):
            ms = round(d * 1e3, 6)
            cells = []
            for mode in (FEEDBACK, FEEDFORWARD):
                r = find_row(rows, case, mode, servo_delay_ms=ms)
                if r is None:
                    cells.append("– | – | – | –")
                    continue
                fell = f"**fell {r.fall_time_s:.2f} s**" if r.fell else "no"
                cells.append(f"{r.rms_m * 1e3:.2f} | {fell} | {r.oscillation_rms_rad * 1e3:.2f} | "
                             f"{r.oscillation_joint} {r.oscillation_hz:.0f} Hz")  # fmt: skip
            out.append(f"| {case} | {ms:g} | " + " | ".join(cells) + " |")
    out += ["", "Fall reasons:", ""]
    for r in rows:
        if r.fell:
            out.append(f"- {r.case}, {r.mode}, {r.robot}, latency {r.latency_ms:g} ms, servo "
                       f"delay {r.servo_delay_ms:g} ms: {r.fall_reason} at "
                       f"{r.fall_time_s:.3f} s")  # fmt: skip
    if not any(r.fell for r in rows):
        out.append("- none")
    return "\n".join(out) + "\n"


def write_outputs(rows: Sequence[RowResult], grid: Grid, out: Path) -> list[Path]:
    """Write ``results/realrobot.{csv,md}`` and ``figures/fig6_feedforward.{png,pdf}`` under
    ``out``; returns the paths."""
    from wbj.figures.fig6_feedforward import render

    results_dir, figures_dir = out / "results", out / "figures"
    csv_path, md_path = results_dir / "realrobot.csv", results_dir / "realrobot.md"
    write_text(csv_path, csv_text(rows))
    write_text(md_path, markdown_text(rows, grid))
    images = render(rows, grid.robots, [round(d * 1e3, 6) for d in grid.latencies],
                    [round(d * 1e3, 6) for d in grid.servo_delays])  # fmt: skip
    paths = [csv_path, md_path]
    for ext, data in images.items():
        path = figures_dir / f"fig6_feedforward.{ext}"
        write_bytes(path, data)
        paths.append(path)
    return paths


def main(argv: list[str] | None = None) -> int:
    """``python -m wbj realrobot [--out DIR] [--quick] [--cases N ...] [--workers P]
    [--scheduler ADDRESS] [--store DIR]`` (``--processes`` is ``--workers``)."""
    parser = argparse.ArgumentParser(
        prog="python -m wbj realrobot",
        description="Feedforward replay vs feedback on robots that differ from the nominal one.",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("."),
        help="directory that receives results/ and figures/ (default: .)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="small grid, cases cut at 0.3 s (a smoke test, not a result)",
    )
    parser.add_argument(
        "--cases",
        type=int,
        nargs="+",
        choices=(1, 2, 3, 4),
        help="paper cases to run (default 1 2 3)",
    )
    parser.add_argument("--workers", "--processes", dest="workers", type=int, default=2,
                        help="LocalCluster worker processes (default 2)")  # fmt: skip
    add_driver_options(parser)
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    grid = QUICK_GRID if args.quick else FULL_GRID
    if args.cases:
        grid = replace(grid, cases=tuple(sorted(set(args.cases))))
    t0 = time.perf_counter()
    rows = experiment(grid, processes=args.workers, scheduler=args.scheduler, store=args.store,
                      progress=not args.no_progress)  # fmt: skip
    paths = write_outputs(rows, grid, args.out)
    wall = time.perf_counter() - t0
    print(markdown_text(rows, grid))
    for path in paths:
        print(f"wrote {path}")
    where = args.scheduler if args.scheduler is not None else f"{args.workers} process(es)"
    print(f"{len(rows)} runs, wall time {wall:.1f} s with {where}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
