"""The paper's "real robot" experiment, in simulation: feedforward replay vs feedback control.

Shkolnik & Tedrake (2007, section V.B) recorded the joint trajectories of the hybrid controller in
their simulator and sent them to the real LittleDog as a feedforward command: cases 1–3 went
"quite good". Run *with feedback* on the robot, the cases with a foot in the air did badly: the
stance feet slipped, and feedback latency caused oscillations. This module reproduces that setup
with the two mismatches the paper blames, applied to the simulated robot:

* **friction** ``μ`` (lower than the nominal 1.0) for the whole run. PyBullet multiplies the
  plane's and the foot's coefficients; the plane's is set to ``μ / foot_friction`` so that the
  product is ``μ``. It holds from the start, preparation included, because the default model
  anchors static friction (``SimConfig.friction_anchor``) and Bullet keeps a persisting contact's
  coefficient from when the contact began: a change at the case start would not take effect.
  The preparation (settle, COM shift, lift) loads the stance feet far inside the cones of the
  grid, so every run starts the case from nearly the same state (the start states are logged).
* **latency** ``d`` [s] of the feedback: the hybrid controller sees the measured state of ``d / dt``
  control periods ago (a ring buffer of :class:`~wbj.sim.state.MeasuredState`; before the case has
  run ``d`` the controller sees the state at the case start, where the robot was at rest). The
  servo PD loop itself stays local and undelayed, as on the robot's motor boards. An open-loop
  replay has no feedback, so latency does not enter it.

The *feedforward* mode (:func:`replay`) prepares the robot with the same protocol, then sends the
recorded servo command ``q_cmd[k]`` with ``qd_cmd[k] = (q_cmd[k] - q_cmd[k-1]) / dt`` (its finite
difference; ``q_cmd[-1]`` is the command the preparation ended with). The recording is the
hybrid controller's run at nominal friction and zero latency (:func:`record`), simulated for the
whole case even if it falls, so that there is a command for every sample of the case.

Every run is measured the same way as :func:`wbj.simulation.run` (same tracked point, fall
detection, stop ``protocol.stop_after_fall`` after a fall, :class:`~wbj.results.SimResult`).
``python -m wbj realrobot`` runs the grid of :func:`experiment` and writes the table and figure.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import sys
import time
from collections import deque
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import NamedTuple

import numpy as np

from wbj.cases import Case, paper_case, scaled_case
from wbj.controllers import DEFAULT_GAINS, ControllerGains, Tick, make_tick
from wbj.io import write_bytes, write_text
from wbj.protocol import DEFAULT_PROTOCOL, Protocol
from wbj.results import SimResult
from wbj.sim import World
from wbj.sim.config import DEFAULT_CONFIG, SimConfig
from wbj.sim.state import MeasuredState
from wbj.simulation import CaseReferences, RunLog, case_references, is_fallen, prepare

__all__ = [
    "FEEDBACK",
    "FEEDFORWARD",
    "FULL_GRID",
    "QUICK_GRID",
    "Grid",
    "Mismatch",
    "Recording",
    "RowResult",
    "experiment",
    "feedback_run",
    "finite_difference_velocity",
    "main",
    "record",
    "replay",
]

FEEDBACK = "feedback"  # mode: the hybrid controller closes the loop on the (delayed) state
FEEDFORWARD = "feedforward"  # mode: open-loop replay of the recorded hybrid servo command
CONTROLLER = "hybrid"  # the paper recorded and ran the hybrid controller


# ---------------------------------------------------------------------------- types
@dataclass(frozen=True)
class Mismatch:
    """A difference between the world the command was made for and the one it runs in.

    Attributes:
        friction: [-] Coulomb coefficient of the feet on the ground during the case phase
            (the product PyBullet uses); the nominal world has 1.0.
        latency: [s] age of the measured state the feedback controller sees; a multiple of the
            control period ``dt`` (rounded to one). Ignored by an open-loop replay.
    """

    friction: float = 1.0
    latency: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.friction) and self.friction > 0):
            raise ValueError(f"friction must be finite and > 0, got {self.friction}")
        if not (math.isfinite(self.latency) and self.latency >= 0):
            raise ValueError(f"latency must be finite and >= 0 [s], got {self.latency}")

    def latency_steps(self, dt: float) -> int:
        """The latency in whole control periods of ``dt`` [s]."""
        return round(self.latency / dt)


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
    mismatch: str  # "none", "friction" or "latency": which sweep the row belongs to
    friction: float  # [-]
    latency_ms: float  # [ms]
    rms_m: float  # tracking RMS over the samples before a fall [m]
    fell: bool
    fall_time_s: float  # [s] case time of the fall; NaN if it did not fall
    fall_reason: str  # "" if it did not fall
    max_stance_slip_m: float  # [m] largest horizontal displacement of a stance foot
    body_rotation_rms_rad: float  # [rad]
    # [s] last simulated case time: a run stops 0.2 s after a fall, except the recording (the
    # nominal feedback row), which simulates the whole case so that the replay has every command
    t_end_s: float
    duration_s: float  # [s] commanded case duration (cut to the grid's max_case_time)


@dataclass(frozen=True)
class Grid:
    """The experiment grid: which cases, frictions [-] and latencies [s]; ``max_case_time`` [s]
    cuts every case short (quick mode) or ``None`` for whole cases."""

    cases: tuple[int, ...] = (1, 2, 3)
    frictions: tuple[float, ...] = (1.0, 0.4, 0.25, 0.15)
    latencies: tuple[float, ...] = (0.0, 0.010, 0.020, 0.040)
    max_case_time: float | None = None
    # Size of each case's figure-8 relative to the paper-sized one (wbj.cases.scaled_case). A
    # replay needs a recording that completes; on the default stiff model the hybrid completes
    # every paper-sized case, so the default is the paper's size (rows labelled case1..case3).
    # On the soft servo model only smaller figure-8s completed (0.4, 0.2 and 1.0 of cases 1-3).
    scales: tuple[tuple[int, float], ...] = ()

    def scale(self, case: int) -> float:
        """The figure-8 size used for ``case`` [-]."""
        return dict(self.scales).get(case, 1.0)


FULL_GRID = Grid()
QUICK_GRID = Grid(cases=(1, 3), frictions=(1.0, 0.15), latencies=(0.0, 0.020), max_case_time=0.3)


# ---------------------------------------------------------------------------- runs
def _with_friction(sim_config: SimConfig, friction: float | None) -> SimConfig:
    """``sim_config`` with the foot-ground coefficient (plane x foot) equal to ``friction`` [-]
    (unchanged for ``None`` or the nominal value)."""
    if friction is None or friction == sim_config.ground_friction * sim_config.foot_friction:
        return sim_config
    Mismatch(friction=friction)  # validates
    return replace(sim_config, ground_friction=friction / sim_config.foot_friction)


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
    """The hybrid controller on ``case`` under ``mismatch``, with the servo command it sent.

    The loop of :func:`wbj.simulation.run`, except that the controller is given the measured state
    ``mismatch.latency`` old, in a world of ``mismatch.friction``. With
    ``Mismatch()`` (nominal) the run is bitwise that of ``wbj.simulation.run(case, "hybrid")``.
    The logged tracked point is measured on the current state. With ``stop_after_fall=False``
    the whole case is simulated even after a fall (a command for every sample, for a replay);
    the metrics, which end at the fall, are the same either way.
    """
    with World(_with_friction(sim_config, mismatch.friction)) as world:
        drive = prepare(world, case, protocol, gains)
        refs = case_references(world, case, protocol)
        meter = _meter(case, gains, refs)
        q_cmd_start = drive.q_cmd.copy()
        tick = make_tick(CONTROLLER, case.stance, gains, R_ref=refs.start.R_b, q_0=refs.start.q_a)
        delay = mismatch.latency_steps(world.config.dt)
        past: deque[MeasuredState] = deque([refs.start] * (delay + 1), maxlen=delay + 1)
        n = len(refs.t)
        logs = RunLog(n, world.config.torque_limit)
        stop_at = n
        for k in range(n):
            state = world.state()
            past.append(state)
            seen = past[0]  # the state `delay` periods ago (the start state early on)
            com_ref, swing_ref = refs.at(case, k)
            out = drive.step(tick, seen, com_ref, swing_ref)
            if delay:
                out_now = meter(state.x_b, state.R_b, state.q_a, com_ref, swing_ref)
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
    """The trajectory to replay: the hybrid controller in the nominal world, whole case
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
    friction: float | None = None,
    gains: ControllerGains = DEFAULT_GAINS,
    sim_config: SimConfig = DEFAULT_CONFIG,
    protocol: Protocol = DEFAULT_PROTOCOL,
) -> SimResult:
    """Open-loop replay of a servo command on ``case``; the result's controller is
    ``"feedforward"``.

    The robot is prepared by ``protocol`` (as for the recording: the same start state), the
    friction is ``friction`` [-] (``None``: nominal) for the whole run, then sample ``k``
    sends ``q_cmd[k]`` (n, 12) [rad] with ``qd_cmd[k]`` [rad/s]: by default the finite difference
    of ``q_cmd`` (:func:`finite_difference_velocity` from the preparation's last command), or the
    given (n, 12) array (e.g. :attr:`Recording.qd_cmd`, to reproduce a recording bitwise). The
    replay covers ``min(n, case samples)`` samples and stops ``protocol.stop_after_fall`` after a
    fall, like every run. ``gains`` only set the (unused for control) measuring tick.
    """
    q_cmd = np.asarray(q_cmd, dtype=float)
    if q_cmd.ndim != 2 or q_cmd.shape[1] != 12 or not np.all(np.isfinite(q_cmd)):
        raise ValueError(f"q_cmd must be a finite (n, 12) array, got shape {q_cmd.shape}")
    with World(_with_friction(sim_config, friction)) as world:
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


# ---------------------------------------------------------------------------- experiment
def _row(result: SimResult, case: Case, mode: str, sweep: str, mismatch: Mismatch,
         max_case_time: float | None) -> RowResult:  # fmt: skip
    duration = case.duration if max_case_time is None else min(case.duration, max_case_time)
    return RowResult(
        case=case.name,
        mode=mode,
        mismatch=sweep,
        friction=float(mismatch.friction),
        latency_ms=round(mismatch.latency * 1e3, 6),
        rms_m=float(result.rms),
        fell=bool(result.fell),
        fall_time_s=math.nan if result.fall_time is None else float(result.fall_time),
        fall_reason=result.fall_reason or "",
        max_stance_slip_m=float(result.slip),
        body_rotation_rms_rad=float(result.body_rotation),
        t_end_s=float(result.t[-1]),
        duration_s=float(duration),
    )


class _Job(NamedTuple):
    case_number: int
    mode: str
    sweep: str
    mismatch: Mismatch
    max_case_time: float | None
    q_cmd: np.ndarray | None  # feedforward only
    scale: float = 1.0  # [-] figure-8 size relative to the paper-sized case


def _protocol(max_case_time: float | None) -> Protocol:
    return replace(DEFAULT_PROTOCOL, max_case_time=max_case_time)


def _run_job(job: _Job) -> tuple[RowResult, np.ndarray | None]:
    """Worker: one run; the recording (nominal feedback) also returns its command (n, 12)."""
    n = job.case_number
    case = scaled_case(n, job.scale) if job.scale != 1.0 else paper_case(n)
    protocol = _protocol(job.max_case_time)
    if job.mode == FEEDFORWARD:
        assert job.q_cmd is not None
        result = replay(case, job.q_cmd, friction=job.mismatch.friction, protocol=protocol)
        return _row(result, case, FEEDFORWARD, job.sweep, job.mismatch, job.max_case_time), None
    if job.mismatch == NOMINAL:
        rec = record(case, protocol=protocol)
        commands: np.ndarray | None = rec.q_cmd
    else:
        rec = feedback_run(case, job.mismatch, protocol=protocol)
        commands = None
    return _row(rec.result, case, FEEDBACK, job.sweep, job.mismatch, job.max_case_time), commands


_CASE_COST = {1: 1.0, 2: 3.0, 3: 2.0, 4: 8.0}  # rough relative wall time, longest jobs first


def experiment(grid: Grid = FULL_GRID, processes: int = 2) -> list[RowResult]:
    """Run the grid: per case, the recording (feedback, nominal), feedback at each lower friction
    and each non-zero latency, and the replay of the recording at each friction (latency does
    not enter a replay). Returns the rows sorted by case, mode, sweep, friction, latency."""
    feedback: list[_Job] = []
    for n in grid.cases:
        k = grid.scale(n)
        feedback.append(_Job(n, FEEDBACK, "none", NOMINAL, grid.max_case_time, None, k))
        for mu in grid.frictions:
            if mu != 1.0:
                feedback.append(_Job(n, FEEDBACK, "friction", Mismatch(friction=mu),
                                     grid.max_case_time, None, k))  # fmt: skip
        for d in grid.latencies:
            if d != 0.0:
                feedback.append(_Job(n, FEEDBACK, "latency", Mismatch(latency=d),
                                     grid.max_case_time, None, k))  # fmt: skip
    feedback.sort(key=lambda j: -_CASE_COST.get(j.case_number, 1.0))
    rows: list[RowResult] = []
    commands: dict[int, np.ndarray] = {}

    def collect(job: _Job, out: tuple[RowResult, np.ndarray | None]) -> None:
        rows.append(out[0])
        if out[1] is not None:
            commands[job.case_number] = out[1]

    def replays() -> list[_Job]:
        jobs = [
            _Job(n, FEEDFORWARD, "none" if mu == 1.0 else "friction", Mismatch(friction=mu),
                 grid.max_case_time, commands[n], grid.scale(n))
            for n in grid.cases for mu in grid.frictions
        ]  # fmt: skip
        jobs.sort(key=lambda j: -_CASE_COST.get(j.case_number, 1.0))
        return jobs

    if processes <= 1:
        for job in feedback:
            collect(job, _run_job(job))
        for job in replays():
            collect(job, _run_job(job))
    else:
        ctx = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else "spawn")
        with ctx.Pool(processes) as pool:
            for job, out in zip(feedback, pool.imap(_run_job, feedback), strict=True):
                collect(job, out)
            jobs = replays()
            for job, out in zip(jobs, pool.imap(_run_job, jobs), strict=True):
                collect(job, out)
    order = {FEEDBACK: 0, FEEDFORWARD: 1}
    sweep_order = {"none": 0, "friction": 1, "latency": 2}
    rows.sort(key=lambda r: (r.case, order[r.mode], sweep_order[r.mismatch], -r.friction,
                             r.latency_ms))  # fmt: skip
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


def _find(rows: Sequence[RowResult], case: str, mode: str, friction: float,
          latency_ms: float) -> RowResult | None:  # fmt: skip
    for r in rows:
        if (r.case, r.mode, r.friction, r.latency_ms) == (case, mode, friction, latency_ms):
            return r
    return None


def _cell(r: RowResult | None) -> str:
    if r is None:
        return "– | – | –"
    fell = f"**fell {r.fall_time_s:.2f} s**" if r.fell else "no"
    return f"{r.rms_m * 1e3:.2f} | {fell} | {r.max_stance_slip_m * 1e3:.1f}"


def markdown_text(rows: Sequence[RowResult], grid: Grid) -> str:
    """The Markdown report: one table per sweep, feedback and feedforward side by side."""
    cases = sorted({r.case for r in rows})
    head = ("| case | {x} | FB rms [mm] | FB fell | FB slip [mm] | FF rms [mm] | FF fell | "
            "FF slip [mm] |\n|---|---|---|---|---|---|---|---|")  # fmt: skip
    scope = "whole cases" if grid.max_case_time is None else f"cases cut at {grid.max_case_time} s"
    out = [
        "# Real-robot experiment in simulation: feedforward replay vs feedback (hybrid)",
        "",
        f"Generated by `python -m wbj realrobot` ({scope}). Figure-8 sizes relative to the "
        "paper-sized cases: "
        + ", ".join(f"case {n} ×{grid.scale(n):g}" for n in grid.cases)
        + " (a replay needs a recording that completes; on the default stiff model the hybrid "
        "completes every paper-sized case). FB = hybrid controller with feedback; "
        "FF = open-loop replay of the hybrid's servo command recorded at μ = 1.0, latency 0 "
        "(`q_cmd[k]`, `qd_cmd` by finite differences). A lower friction holds for the whole "
        "run, preparation included (the anchored static friction keeps a persisting contact's "
        "coefficient, so it cannot be changed mid-run); latency applies from the case's t = 0. "
        "Metrics cover the whole run, or the samples before a fall: rms = tracking RMS of the "
        "tracked point, slip = largest horizontal displacement of a stance foot. Latency does "
        "not enter an open-loop replay: its FF columns repeat the μ = 1.0 replay.",
        "",
        "## Lower friction (whole run)",
        "",
        head.format(x="μ"),
    ]
    for case in cases:
        for mu in grid.frictions:
            fb, ff = _find(rows, case, FEEDBACK, mu, 0.0), _find(rows, case, FEEDFORWARD, mu, 0.0)
            out.append(f"| {case} | {mu:g} | {_cell(fb)} | {_cell(ff)} |")
    out += ["", "## Feedback latency (μ = 1.0)", "", head.format(x="latency [ms]")]
    for case in cases:
        for d in grid.latencies:
            ms = round(d * 1e3, 6)
            fb, ff = _find(rows, case, FEEDBACK, 1.0, ms), _find(rows, case, FEEDFORWARD, 1.0, 0.0)
            out.append(f"| {case} | {ms:g} | {_cell(fb)} | {_cell(ff)} |")
    out += [
        "",
        "## Rounding-noise floor",
        "",
        "The μ = 1.0 replay sends the recorded command with `qd_cmd` from finite differences, "
        "which differ from the recorded `qd_cmd` by ~1e-13 rad/s (rounding), and nothing else. "
        "Where the run is near a fall, that grows to visible differences; feedback-vs-"
        "feedforward differences of this size are not significant:",
        "",
        "| case | FB rms [mm] | FF rms [mm] | FB fall [s] | FF fall [s] |",
        "|---|---|---|---|---|",
    ]
    for case in cases:
        fb, ff = _find(rows, case, FEEDBACK, 1.0, 0.0), _find(rows, case, FEEDFORWARD, 1.0, 0.0)
        if fb is None or ff is None:
            continue
        line = (f"| {case} | {fb.rms_m * 1e3:.3f} | {ff.rms_m * 1e3:.3f} | "
                f"{fb.fall_time_s:.3f} | {ff.fall_time_s:.3f} |")  # fmt: skip
        out.append(line.replace("nan", "–"))
    out += ["", "Fall reasons:", ""]
    for r in rows:
        if r.fell:
            out.append(f"- {r.case}, {r.mode}, μ = {r.friction:g}, latency {r.latency_ms:g} ms: "
                       f"{r.fall_reason} at {r.fall_time_s:.3f} s")  # fmt: skip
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
    images = render(rows, grid.frictions, [round(d * 1e3, 6) for d in grid.latencies])
    paths = [csv_path, md_path]
    for ext, data in images.items():
        path = figures_dir / f"fig6_feedforward.{ext}"
        write_bytes(path, data)
        paths.append(path)
    return paths


def main(argv: list[str] | None = None) -> int:
    """``python -m wbj realrobot [--out DIR] [--quick] [--cases N ...] [--processes P]``."""
    parser = argparse.ArgumentParser(
        prog="python -m wbj realrobot",
        description="Feedforward replay vs feedback under lower friction and feedback latency.",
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
    parser.add_argument("--processes", type=int, default=2, help="worker processes (default 2)")
    args = parser.parse_args(argv)  # fmt: skip
    grid = QUICK_GRID if args.quick else FULL_GRID
    if args.cases:
        grid = replace(grid, cases=tuple(sorted(set(args.cases))))
    t0 = time.perf_counter()
    rows = experiment(grid, processes=args.processes)
    paths = write_outputs(rows, grid, args.out)
    wall = time.perf_counter() - t0
    print(markdown_text(rows, grid))
    for path in paths:
        print(f"wrote {path}")
    print(f"{len(rows)} runs, wall time {wall:.1f} s with {args.processes} process(es)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
