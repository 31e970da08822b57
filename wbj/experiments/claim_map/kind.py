"""The ``"robot"`` kind of run: a paper case on one robot of the space, its preparation shared.

Registered with the study engine on import (:func:`wbj.experiments.study.register_kind`). A run's
``target`` is a paper case (1-4); the runs of one robot (equal :func:`share`: model, SimConfig,
gains, protocol, time scale) go to one worker in one task, where :func:`~.shared.run_robot`
prepares each preparation group once and restores it for every run (``World.snapshot`` /
``restore``). A run alone (no batch) goes through the same path.
"""

from __future__ import annotations

from wbj.experiments.claim_map.shared import run_robot
from wbj.experiments.study.kinds import Kind, Outcome, register_kind
from wbj.experiments.study.spec import Run

__all__ = ["KIND", "check", "cost", "run_one", "share"]

_CASE_DURATION = {1: 2.0, 2: 3.0, 3: 1.0, 4: 15.0}  # [s] the paper's; only for the cost estimate
_PREPARATION = 2.6  # [s] robot time of a three-foot preparation (wbj.protocol)


def check(run: Run) -> None:
    """The target must be a paper case number, 1-4."""
    if isinstance(run.target, bool) or run.target not in _CASE_DURATION:
        raise ValueError(f"a robot run's target is a paper case 1-4, got {run.target!r}")


def share(run: Run) -> tuple:
    """Runs with equal values are one robot: they share its preparations."""
    return (run.model, run.sim, run.gains, run.protocol, run.time_scale)


def cost(run: Run) -> float:
    """[s] robot time of the case phase, plus its share of a preparation."""
    limit = run.run_protocol().max_case_time
    duration = _CASE_DURATION[run.target] / run.time_scale
    return (duration if limit is None else min(duration, limit)) + _PREPARATION / 3


def run_one(run: Run) -> Outcome:
    """One run alone (the engine's ``run`` hook)."""
    return run_robot([run])[0]


KIND = register_kind(Kind(
    "robot",
    run="wbj.experiments.claim_map.kind:run_one",
    check="wbj.experiments.claim_map.kind:check",
    warm="wbj.experiments.study.case_kind:warm",
    cost="wbj.experiments.claim_map.kind:cost",
    share="wbj.experiments.claim_map.kind:share",
    run_many="wbj.experiments.claim_map.shared:run_robot",
    batch=12,
))  # fmt: skip
"""The kind, registered."""
