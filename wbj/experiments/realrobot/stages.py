"""The real-robot experiment as a two-stage study on the engine: the kinds
``"realrobot-feedback"`` (stage 1, each case's recording among them, its command kept in the
store) and ``"realrobot-replay"`` (stage 2, each replay keyed by its recording's key), the
grid's runs, and :func:`experiment`, which runs both stages on one cluster."""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from wbj.cases import Case, paper_case
from wbj.experiments.realrobot.robots import (
    CONTROLLER,
    FEEDBACK,
    FEEDFORWARD,
    FULL_GRID,
    NOMINAL,
    ROBOTS,
    Grid,
    Mismatch,
    RowResult,
)
from wbj.experiments.realrobot.runs import feedback_run, oscillation, replay
from wbj.experiments.study import Kind, Outcome, Run, Study, register_kind
from wbj.experiments.study.driver import run_complete
from wbj.io import write_bytes
from wbj.results import SimResult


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
                             protocol=protocol, stop_after_fall=not run.option("record"),
                             engine=run.engine)  # fmt: skip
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
                    sim_config=sim, protocol=protocol, engine=run.engine)  # fmt: skip
    return Outcome(_metrics(result, case, protocol.max_case_time))


FEEDBACK_KIND = "realrobot-feedback"
REPLAY_KIND = "realrobot-replay"
register_kind(Kind(FEEDBACK_KIND, run="wbj.experiments.realrobot.stages:run_feedback",
                   options={"latency": 0.0, "record": False},
                   check="wbj.experiments.realrobot.stages:check",
                   warm="wbj.experiments.study.case_kind:warm",
                   cost="wbj.experiments.realrobot.stages:cost"))  # fmt: skip
register_kind(Kind(REPLAY_KIND, run="wbj.experiments.realrobot.stages:run_replay",
                   options={"recording": ""}, check="wbj.experiments.realrobot.stages:check",
                   warm="wbj.experiments.study.case_kind:warm",
                   cost="wbj.experiments.realrobot.stages:cost"))  # fmt: skip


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
            labels={"robot": p.mismatch.robot, "sweep": p.sweep}, engine=grid.engine)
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
            labels={"robot": p.mismatch.robot, "sweep": p.sweep, "recordings": root},
            engine=grid.engine)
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

    from wbj.experiments.study import cluster

    feedback, replays = plan(grid)
    first = feedback_study(grid)
    # one LocalCluster for both stages (a second start costs its workers' imports and warm-up);
    # each stage reaches it by its address, as it would an existing cluster's (the replays run
    # the recordings' controller, so the first stage's runs name every generated unit)
    local = cluster(None, processes, first.runs) if scheduler is None else nullcontext()
    with local as client:
        address = scheduler if client is None else client.scheduler.address
        frame1, _, kept = run_complete(first, store=store, scheduler=address,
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
