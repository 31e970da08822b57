"""Runs of one robot that share their preparation: prepare once, snapshot, restore per run.

Every controller of a case starts from the same prepared state (the protocol's preparation uses
``partial-ik-com`` whatever the controller, :mod:`wbj.protocol`). So for one robot the
preparation is simulated once per *preparation group* and each run restores it
(:meth:`wbj.sim.World.snapshot` / ``restore``), together with a copy of the servo drive (its
integrated command and stance anchors). The case phase is then :func:`wbj.simulation.run`'s
loop (:func:`run_case_phase`). Cases whose preparations are equal share one: case 1 (four feet,
settle only) alone, and the three-foot cases 2-4 (same stance, same swing lift) together.

A restored run is not bitwise a fresh :func:`wbj.simulate` run: the contact solver's warm start
is not carried over (``World.restore``), so it agrees with ``simulate`` to the solver's tolerance
(``tests/test_claim_map.py`` bounds the difference); every controller of one robot starts from
bitwise the same restored state.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import NamedTuple

from wbj.cases import Case, paper_case, time_scaled
from wbj.controllers import ControllerGains
from wbj.protocol import Protocol
from wbj.results import SimResult
from wbj.sim import World
from wbj.sim.config import SimConfig
from wbj.simulation import Drive, case_phase, prepare

__all__ = ["SharedRun", "build_case", "preparation_group", "robot_rows", "run_case_phase",
           "run_robot", "run_shared"]  # fmt: skip


class SharedRun(NamedTuple):
    """One requested run of a robot: the case (already time-scaled) and the controller."""

    case: Case
    controller: str


def build_case(run) -> Case:
    """The paper case of a study run (``run.target``) run ``run.time_scale`` times faster."""
    return time_scaled(paper_case(run.target), run.time_scale)


def preparation_group(case: Case) -> tuple:
    """What a case's preparation depends on besides the robot: its stance, its swing leg and
    the swing foot's lift. Cases with equal groups start from the same prepared state."""
    return (tuple(case.stance), case.swing_leg, case.swing_lift if case.swing_leg else 0.0)


def run_case_phase(world: World, drive: Drive, case: Case, controller: str,
                   gains: ControllerGains, protocol: Protocol) -> SimResult:  # fmt: skip
    """The case phase of :func:`wbj.simulation.run` from the state ``world`` and ``drive`` are
    in (a finished preparation): :func:`wbj.simulation.case_phase`'s result."""
    return case_phase(world, drive, case, controller, gains, protocol).result


def run_shared(runs: Sequence[SharedRun], sim_config: SimConfig, gains: ControllerGains,
               protocol: Protocol) -> list[SimResult]:  # fmt: skip
    """Every run of ``runs`` on one robot, in one World: one preparation per
    :func:`preparation_group`, restored for each run. Results in the order of ``runs``."""
    groups: dict[tuple, list[int]] = {}
    for i, r in enumerate(runs):
        groups.setdefault(preparation_group(r.case), []).append(i)
    out: list[SimResult | None] = [None] * len(runs)
    with World(sim_config) as world:
        for members in groups.values():
            drive = prepare(world, runs[members[0]].case, protocol, gains)
            snap = world.snapshot()
            for i in members:
                world.restore(snap)
                own = copy.deepcopy(drive, memo={id(world): world})  # command and anchors
                out[i] = run_case_phase(world, own, runs[i].case, runs[i].controller, gains,
                                        protocol)  # fmt: skip
    return out  # type: ignore[return-value]


def robot_rows(results: Sequence[SimResult], cases: Sequence[object], d_lim: float) -> list[dict]:
    """The study rows of one robot's ``results`` (``cases[i]``: the case ``results[i]`` ran).

    Each row is :meth:`SimResult.summary_row` plus ``near_joint_limits`` (time within ``d_lim``
    [rad] of a limit), ``window_s`` (the metric window's last sample) and, per case, the common
    window of the controllers run with it and each one's RMS over it (``common_window_s``,
    ``rms_common_m``: :func:`wbj.report.common_window`, :func:`wbj.report.rms_until`), the
    quantity the paper's ranking claims compare.
    """
    from wbj.metrics.limits import joint_limit_activity
    from wbj.report import common_window, rms_until

    rows = []
    for result in results:
        row = result.summary_row()
        row["case_name"] = row.pop("case")
        row.pop("controller")
        near, joint = joint_limit_activity(result.q_a[: result.end_index], d_lim)
        row.update({"near_joint_limits": near, "joint_most_near_limit": joint,
                    "n_contact_events": len(result.contact_events),
                    "window_s": float(result.t[max(result.end_index - 1, 0)]),
                    "duration_s": float(result.duration)})  # fmt: skip
        rows.append(row)
    by_case: dict[object, list[int]] = {}
    for i, n in enumerate(cases):
        by_case.setdefault(n, []).append(i)
    for members in by_case.values():
        t_end = common_window(*(results[i] for i in members))
        for i in members:
            rows[i]["common_window_s"] = t_end
            rows[i]["rms_common_m"] = rms_until(results[i], t_end)
    return rows


def run_robot(runs: Sequence) -> list:
    """The ``run_many`` hook of the ``"robot"`` kind (:mod:`~.kind`): the study runs of one
    robot (equal :func:`~.kind.share`), simulated by :func:`run_shared`, as engine outcomes
    with the rows of :func:`robot_rows`."""
    from wbj.experiments.study.kinds import Outcome

    first = runs[0]
    gains = first.controller_gains()
    requested = [SharedRun(build_case(r), r.controller) for r in runs]
    results = run_shared(requested, first.sim_config(), gains, first.run_protocol())
    rows = robot_rows(results, [r.target for r in runs], gains.d_lim)
    return [Outcome(row) for row in rows]
