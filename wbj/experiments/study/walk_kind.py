"""The ``"walk"`` kind: a crawl (:func:`wbj.locomotion.walk.walk`) on the terrain named by the
run's target (``"flat"``, or ``"rough"`` of the run's seed), by the run's robot (``Run.robot``,
as a case run: ``""``, LittleDog's committed model, whose walks keep their keys; another robot
walks the crawl scaled to it, :mod:`wbj.locomotion.scale`). Options: ``steps`` (crawl steps
asked) and ``option`` (``plain``, ``feedforward``, ``potential``); ``protocol.replica`` starts
the walk from perturbed joint angles (:func:`wbj.locomotion.walk.walk`'s ``replica``). The row
holds the columns of ``results/walk.csv`` (``steps_completed`` is that table's ``steps``) and
``fall_time_s`` (NaN without a fall)."""

from __future__ import annotations

import math

import numpy as np

from wbj.experiments.study.kinds import Outcome
from wbj.experiments.study.spec import Run
from wbj.locomotion.step import OPTIONS
from wbj.locomotion.walk import walk

__all__ = ["check", "cost", "run_walk", "walk_row"]

TERRAINS = ("flat", "rough")


def check(run: Run) -> None:
    """A known terrain and option, ``steps`` >= 1, no time scale."""
    if run.target not in TERRAINS:
        raise ValueError(f"unknown terrain {run.target!r} of a walk; choose one of {TERRAINS}")
    if run.option("option") not in OPTIONS:
        raise ValueError(f"unknown walk option {run.option('option')!r}; choose one of {OPTIONS}")
    if run.option("steps") < 1:
        raise ValueError(f"steps must be >= 1, got {run.option('steps')}")
    if run.time_scale != 1.0:
        raise ValueError("time_scale applies to case runs, not to walks")


def cost(run: Run) -> float:
    """Relative wall time: feedforward simulates each step twice; hqp solves a QP."""
    return (
        run.option("steps")
        * (2.0 if run.option("option") == "feedforward" else 1.0)
        * (1.5 if run.controller == "hqp" else 1.0)
    )


def walk_row(result) -> dict:
    """The measures of one :class:`~wbj.locomotion.walk.WalkResult` (SI units in the names)."""
    m = result.measures
    errors = [o.touchdown_error for o in result.outcomes if math.isfinite(o.touchdown_error)]
    return {
        "steps_completed": m.steps, "success": result.success, "fell": result.fell,
        "cause": result.cause or "", "distance_m": m.distance_m, "duration_s": m.duration_s,
        "speed_m_s": m.speed_m_s, "max_stance_slip_m": m.max_stance_slip_m,
        "min_margin_m": m.min_margin_m,
        "max_touchdown_error_m": max(errors) if errors else float(np.nan),
        "fall_time_s": float(np.nan) if result.fall_time is None else result.fall_time,
    }  # fmt: skip


def run_walk(run: Run) -> Outcome:
    """Walk ``run`` (on its robot, :meth:`Run.robot_model`); its row."""
    result = walk(run.target, run.seed, run.option("steps"), run.controller, run.option("option"),
                  gains=run.controller_gains(), sim_config=run.sim_config(),
                  engine=run.engine, robot=run.robot_model(),
                  replica=run.run_protocol().replica)  # fmt: skip
    return Outcome(walk_row(result))
