"""Each claim of ``results/claims.csv`` decided on one robot of the study, from its rows.

The rule is :func:`wbj.report.claim_checks`' own (same ids, :data:`wbj.report.CLAIM_IDS`; same
margins, positive where the paper's ranking holds; RMS over the window all three controllers
cover where the report uses it; the sign rule), applied to a study's scalar rows instead of
saved time series, with one robot as the whole evidence: the map itself is the spread. A claim
holds on a robot where it is ``reproduced``. ``tests/test_claim_map.py`` checks that these
verdicts equal ``claim_checks``'s on the same runs.

A robot's rows: ``rows[(case, controller)]``, mappings with the columns of the ``"robot"`` kind
(:func:`~.shared.run_robot`): ``rms_m``, ``rms_common_m``, ``fell``, ``max_stance_slip_m``,
``body_rotation_rms_rad``, ``involvement_rad``, ``max_zmp_com_distance_m``,
``near_joint_limits``. A claim whose runs are missing or failed gets no verdict (``None``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import pandas as pd

from wbj.cases import PAPER_CONTROLLERS
from wbj.report import (
    CLAIM_IDS,
    NOT_REPRODUCED,
    RunMetrics,
    claim_evidence,
    decide,
    is_decidable,
)

__all__ = ["CLAIM_CASES", "HOLDS", "claim_texts", "fell_in_preparation", "replica_column",
           "replica_verdicts",
           "robot_verdicts", "verdict_table"]  # fmt: skip

HOLDS = "reproduced"
Rows = Mapping[tuple[int, str], Mapping[str, Any]]
P, C, H = PAPER_CONTROLLERS  # "partial-ik", "centering", "hybrid"

CLAIM_CASES: dict[str, tuple[int, ...]] = {
    "c1-hybrid-lowest-rms": (1,), "c1-centering-interferes": (1,),
    "c2-partial-ik-cannot-follow": (2,), "c2-centering-flips": (2,),
    "c2-hybrid-only-follows": (2,), "c2-zmp-strays": (2,), "c3-partial-ik-limits": (3,),
    "c3-centering-topples": (3,), "c3-hybrid-least-twist": (3,), "c4-joint-limits": (4,),
    "all-least-error": (1, 2, 3, 4), "all-least-rotation": (1, 2, 3, 4),
    "all-least-slip": (1, 2, 3, 4), "all-least-involvement": (3, 4),
}  # fmt: skip
"""The cases each claim reads (every controller of each)."""


def _one_sample(rows: Rows) -> dict[str, str | None]:
    """Every claim's verdict by the sign rule of :func:`wbj.report.decide` on this robot's rows
    alone; ``None`` where a margin the claim reads is not a number on this robot."""
    own = claim_evidence({key: RunMetrics.from_row(row) for key, row in rows.items()})
    evidence = {k: [e] for k, e in own.items()}
    return {
        claim_id: decide(claim_id, evidence).verdict if is_decidable(claim_id, evidence) else None
        for claim_id in CLAIM_IDS
    }


def robot_verdicts(rows: Rows) -> dict[str, str | None]:
    """Every claim's verdict on one robot (:data:`CLAIM_IDS` order): the sign rule of
    :func:`wbj.report.decide` on this robot's runs alone, one sample. A claim that reads a run
    that fell in its preparation (:func:`fell_in_preparation`) is ``not reproduced``: the robot
    never ran the case, so nothing the paper says of it happens there. ``None`` (undecided)
    where a run the claim reads is missing or failed, or a margin it reads is not a number."""
    complete = {key: row for key, row in rows.items() if _valid(row)}
    if not complete:
        return dict.fromkeys(CLAIM_IDS)
    # a missing or failed run leaves undecided only the claims that read it; the rule is
    # evaluated on the robot with such runs filled in from a decided one (they enter no decided
    # claim), so that every claim is decided by the one rule
    filler = next(iter(complete.values()))
    needed = [(n, k) for n in (1, 2, 3, 4) for k in PAPER_CONTROLLERS]
    verdicts = _one_sample({key: complete.get(key, filler) for key in needed})
    out: dict[str, str | None] = {}
    for claim_id in CLAIM_IDS:
        reads = [(n, k) for n in CLAIM_CASES[claim_id] for k in PAPER_CONTROLLERS]
        if not all(key in complete for key in reads):
            out[claim_id] = None
        elif any(fell_in_preparation(complete[key]) for key in reads):
            out[claim_id] = NOT_REPRODUCED
        else:
            out[claim_id] = verdicts[claim_id]
    return out


def fell_in_preparation(row: Mapping[str, Any]) -> bool:
    """The run fell before its case started (in the settle, the COM shift or the lift: its
    metric window is empty, ``fall_time_s`` 0): the robot never ran the case."""
    return bool(row.get("fell")) and float(row.get("fall_time_s") or 0.0) == 0.0


def _valid(row: Mapping[str, Any]) -> bool:
    """A run that finished without error."""
    error = row.get("error")
    ok = error is None or (isinstance(error, float) and error != error)
    return ok and not pd.isna(row.get("rms_m"))


def replica_column(frame: pd.DataFrame) -> pd.Series:
    """Each row's replica of a study's frame (``Protocol.replica``: 0 where the frame has no
    ``replica`` column or the row none), as ints."""
    if "replica" not in frame:
        return pd.Series(0, index=frame.index)
    return pd.to_numeric(frame["replica"], errors="coerce").fillna(0).astype(int)


def replica_verdicts(frame: pd.DataFrame) -> pd.DataFrame:
    """One row per robot and replica (index ``(robot, replica)``; replica 0 where the frame has
    none), one column per claim id: the verdicts of :func:`robot_verdicts`."""
    out = []
    frame = frame.assign(replica=replica_column(frame))
    for (robot, replica), rows in frame.groupby(["robot", "replica"], sort=True):
        by_run = {(int(str(r["case"]).removeprefix("case")), r["controller"]): r
                  for r in rows.to_dict("records")}  # fmt: skip
        out.append({"robot": robot, "replica": int(replica), **robot_verdicts(by_run)})
    return pd.DataFrame(out).set_index(["robot", "replica"])


def verdict_table(frame: pd.DataFrame) -> pd.DataFrame:
    """One row per robot (``frame``'s ``robot`` label), one column per claim id: the verdicts
    of :func:`robot_verdicts` on its design's run (replica 0; ``None`` where not decided)."""
    return replica_verdicts(frame[replica_column(frame) == 0]).droplevel("replica")


def claim_texts() -> dict[str, str]:
    """The paper's words of each claim id, as :func:`wbj.report.claim_checks` states them."""
    return dict(_TEXTS)


_TEXTS = {
    "c1-hybrid-lowest-rms": "hybrid very good, lowest RMS of the three (Fig. 1: 0.00311 m)",
    "c1-centering-interferes": "partial IK reasonably good; the centering appears to interfere",
    "c2-partial-ik-cannot-follow": "partial IK cannot follow at the speed given",
    "c2-centering-flips": "centering rotates forward and flips over",
    "c2-hybrid-only-follows": "hybrid is the only one that follows even somewhat closely",
    "c2-zmp-strays": "ZMP strays far from the COM projection with centering, stays close with "
                     "hybrid",
    "c3-partial-ik-limits": "partial IK poor because joint limits are reached",
    "c3-centering-topples": "centering: rapid twisting, loses footing and topples",
    "c3-hybrid-least-twist": "hybrid minimises twisting and tracks reasonably",
    "c4-joint-limits": "joint limits play a large role",
    "all-least-error": "hybrid least error on all four tests",
    "all-least-rotation": "hybrid minimises body rotation",
    "all-least-slip": "hybrid minimises twisting of the stance legs (stance-foot slip)",
    "all-least-involvement": "hybrid minimises whole-body involvement in a swing-leg task",
}  # fmt: skip
