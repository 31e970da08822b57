"""The ``"ranked-case"`` kind: a paper case run as ``python -m wbj reproduce`` runs it, its row
with the common-window RMS its case's controllers are ranked over (:mod:`wbj.experiments.ensemble`).

A run's ``target`` is a paper case (1-4) at the paper's speed; its robot (``Run.robot``: the case
scaled to it), model, engine, controller and protocol (``Protocol.replica``: the start perturbed
by ~1e-9 rad) are the run's. The runs of one robot and replica (equal :func:`_share`) go to one
task (at most 12, a sample's) and are simulated each alone from a fresh world
(:func:`wbj.simulation.run`, what the ``"paper"`` kind simulates, without its snapshots), so that
replica 0 is bit for bit ``reproduce``'s run; each row is
:func:`wbj.experiments.claim_map.shared.robot_rows`' (``rms_common_m`` over the window of the
case's runs given together, ``common_window_s``), the time near a joint limit against the robot's
own limits.

The kind lives in its own module so that its runs' keys (which hold the source of the modules a
run executes, :mod:`wbj.experiments.study.keys`) do not change with the ensemble's tables and
command line.
"""

from __future__ import annotations

from collections.abc import Sequence

from wbj.experiments.study.kinds import Kind, Outcome, register_kind
from wbj.experiments.study.spec import Run

__all__ = ["KIND", "run_fresh", "run_one"]

_CASES = (1, 2, 3, 4)


def _check(run: Run) -> None:
    """The target must be a paper case number, 1-4, at the paper's speed."""
    if isinstance(run.target, bool) or run.target not in _CASES:
        raise ValueError(f"a ranked-case run's target is a paper case 1-4, got {run.target!r}")
    if run.time_scale != 1.0:
        raise ValueError("a ranked-case run is the paper's case: time_scale must be 1")


def _share(run: Run) -> tuple:
    """Runs with equal values are one robot and replica: their rows are computed together."""
    return (run.model, run.sim, run.gains, run.protocol, run.engine, run.time_scale, run.robot)


def run_fresh(runs: Sequence[Run]) -> list[Outcome]:
    """The ``run_many`` hook: every run simulated alone, from a fresh world, as ``reproduce``
    does (on the run's robot, ``Run.robot``: the paper case scaled to it and the SimConfig,
    gains and protocol scaled by :mod:`wbj.robots.scales`); the rows of
    :func:`~wbj.experiments.claim_map.shared.robot_rows` (the common window of the runs of each
    case given together), the time near a joint limit measured against the robot's own limits
    (as ``reproduce --robot`` measures it)."""
    from wbj.cases import paper_case
    from wbj.experiments.claim_map.shared import robot_rows
    from wbj.metrics.limits import joint_limit_activity
    from wbj.simulation import run as simulate

    results = []
    for r in runs:
        robot = r.robot_model()
        case = paper_case(r.target) if robot is None else paper_case(r.target, robot=robot)
        results.append(simulate(case, r.controller, gains=r.controller_gains(),
                                sim_config=r.sim_config(), protocol=r.run_protocol(),
                                engine=r.engine, robot=robot).result)  # fmt: skip
    d_lim = runs[0].controller_gains().d_lim
    rows = robot_rows(results, [r.target for r in runs], d_lim)
    robot = runs[0].robot_model()
    if robot is not None:  # the robot's own limits, not LittleDog's (robot_rows' default)
        from wbj.sim.robot_model import sim_robot

        scales = sim_robot(robot).scales
        for row, result in zip(rows, results, strict=True):
            near, joint = joint_limit_activity(result.q_a[: result.end_index], d_lim,
                                               scales.joint_lower, scales.joint_upper)  # fmt: skip
            row.update({"near_joint_limits": near, "joint_most_near_limit": joint})
    return [Outcome(row) for row in rows]


def run_one(run: Run) -> Outcome:
    """One run alone (the engine's ``run`` hook; its common window is its own)."""
    return run_fresh([run])[0]


KIND = register_kind(
    Kind(
        "ranked-case",
        run="wbj.experiments.study.ranked_kind:run_one",
        check="wbj.experiments.study.ranked_kind:_check",
        warm="wbj.experiments.study.case_kind:warm",
        cost="wbj.experiments.study.case_kind:cost",
        share="wbj.experiments.study.ranked_kind:_share",
        run_many="wbj.experiments.study.ranked_kind:run_fresh",
        batch=12,
        robots=True,
    )
)
"""The kind, registered on import."""
