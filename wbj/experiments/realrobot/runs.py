"""The real-robot experiment's runs: the hybrid with feedback on a differing robot (latency
included), the recording on the nominal robot, its open-loop replay, and the oscillation of a
run (see :mod:`wbj.experiments.realrobot`)."""

from __future__ import annotations

from collections import deque
from typing import NamedTuple

import numpy as np

from wbj.cases import Case
from wbj.controllers import DEFAULT_GAINS, ControllerGains, Tick, make_tick
from wbj.experiments.realrobot.robots import CONTROLLER, FEEDFORWARD, NOMINAL, Mismatch, Recording
from wbj.model import JOINT_NAMES
from wbj.protocol import DEFAULT_PROTOCOL, Protocol
from wbj.results import SimResult
from wbj.sim import make_world
from wbj.sim.config import DEFAULT_CONFIG, SimConfig
from wbj.sim.state import MeasuredState
from wbj.simulation import CaseReferences, RunLog, case_references, is_fallen, prepare, world_tick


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
    engine: str = "pybullet",
) -> Recording:
    """The hybrid controller on ``case`` on the robot of ``mismatch``, with the command it sent.

    The loop of :func:`wbj.simulation.run`, except that the controller is given the measured state
    and the reference ``mismatch.latency`` old. With ``Mismatch()`` (nominal) the run is bitwise
    that of ``wbj.simulation.run(case, "hybrid")``. The logged tracked point is measured on the
    current state, against the current reference. With ``stop_after_fall=False`` the whole case
    is simulated even after a fall (a command for every sample, for a replay); the metrics, which
    end at the fall, are the same either way. ``engine``: the physics engine
    (:data:`wbj.sim.ENGINES`).
    """
    with make_world(mismatch.sim_config(sim_config), engine) as world:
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
    engine: str = "pybullet",
) -> SimResult:
    """Open-loop replay of a servo command on ``case``, on the robot of ``mismatch`` (its latency
    is ignored: there is no feedback); the result's controller is ``"feedforward"``.

    The robot is prepared by ``protocol`` (as for the recording), then sample ``k`` sends
    ``q_cmd[k]`` (n, 12) [rad] with ``qd_cmd[k]`` [rad/s]: by default the finite difference of
    ``q_cmd`` (:func:`finite_difference_velocity` from the preparation's last command), or the
    given (n, 12) array (e.g. :attr:`Recording.qd_cmd`, to reproduce a recording bitwise). The
    replay covers ``min(n, case samples)`` samples and stops ``protocol.stop_after_fall`` after a
    fall, like every run. ``gains`` only set the (unused for control) measuring tick;
    ``engine``: the physics engine (:data:`wbj.sim.ENGINES`).
    """
    q_cmd = np.asarray(q_cmd, dtype=float)
    if q_cmd.ndim != 2 or q_cmd.shape[1] != 12 or not np.all(np.isfinite(q_cmd)):
        raise ValueError(f"q_cmd must be a finite (n, 12) array, got shape {q_cmd.shape}")
    with make_world(mismatch.sim_config(sim_config), engine) as world:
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
