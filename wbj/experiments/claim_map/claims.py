"""Each claim of ``results/claims.csv`` decided on one robot of the study, from its rows.

The rules are those of :func:`wbj.report.claim_checks` (same ids, :data:`wbj.report.CLAIM_IDS`;
same margins, positive where the paper's ranking holds; RMS over the window all three
controllers cover where the report uses it), applied to a study's scalar rows instead of saved
time series. There is no ensemble spread here: the map itself is the spread, so a verdict is
``reproduced``, ``partly`` or ``not reproduced``. A claim holds on a robot where it is
``reproduced``. ``tests/test_claim_map.py`` checks that these verdicts equal ``claim_checks``'s
on the same runs.

A robot's rows: ``rows[(case, controller)]``, mappings with the columns of the ``"robot"`` kind
(:func:`~.shared.run_robot`): ``rms_m``, ``rms_common_m``, ``fell``, ``max_stance_slip_m``,
``body_rotation_rms_rad``, ``involvement_rad``, ``max_zmp_com_distance_m``,
``near_joint_limits``. A claim whose runs are missing or failed gets no verdict (``None``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import pandas as pd

from wbj.cases import PAPER_CONTROLLERS
from wbj.report import CLAIM_IDS

__all__ = ["CLAIM_CASES", "HOLDS", "claim_texts", "robot_verdicts", "verdict_table"]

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

_OVERALL_COLUMN = {"all-least-error": "rms_common_m", "all-least-rotation": "body_rotation_rms_rad",
                   "all-least-slip": "max_stance_slip_m",
                   "all-least-involvement": "involvement_rad"}  # fmt: skip


def _verdict(full: bool, part: bool) -> str:
    return "reproduced" if full else ("partly" if part else "not reproduced")


class _Robot:
    """One robot's rows with the accessors the rules read."""

    def __init__(self, rows: Rows) -> None:
        self.rows = rows

    def get(self, n: int, k: str, column: str) -> Any:
        return self.rows[(n, k)][column]

    def fell(self, n: int, k: str) -> bool:
        return bool(self.get(n, k, "fell"))

    def rms(self, n: int, k: str) -> float:
        return float(self.get(n, k, "rms_m"))

    def common(self, n: int, k: str) -> float:
        return float(self.get(n, k, "rms_common_m"))

    def slip(self, n: int, k: str) -> float:
        return float(self.get(n, k, "max_stance_slip_m"))

    def rot(self, n: int, k: str) -> float:
        return float(self.get(n, k, "body_rotation_rms_rad"))

    def zmp(self, n: int, k: str) -> float:
        return float(self.get(n, k, "max_zmp_com_distance_m"))

    def limits(self, n: int, k: str) -> float:
        return float(self.get(n, k, "near_joint_limits"))


def _c1_lowest(r: _Robot) -> str:
    best = min(r.common(1, P), r.common(1, C))
    return _verdict(not r.fell(1, H) and best - r.common(1, H) >= 0, r.common(1, H) <= 1.5 * best)


def _c1_interferes(r: _Robot) -> str:
    ranks = min(r.common(1, C) - r.common(1, H), r.slip(1, C) - r.slip(1, H)) > 0
    return _verdict(not r.fell(1, P) and ranks, ranks)


def _c2_cannot_follow(r: _Robot) -> str:
    ranks = r.rms(2, P) - 1.5 * r.rms(2, H) > 0
    return _verdict((r.fell(2, P) or ranks) and not r.fell(2, H), ranks)


def _c2_flips(r: _Robot) -> str:
    ranks = r.rot(2, C) - max(r.rot(2, P), r.rot(2, H)) > 0
    return _verdict(r.fell(2, C) and ranks, r.fell(2, C))


def _c2_only_follows(r: _Robot) -> str:
    ranks = min(r.rms(2, P), r.rms(2, C)) - r.rms(2, H) > 0
    return _verdict(not r.fell(2, H) and r.fell(2, P) and r.fell(2, C), ranks)


def _c2_zmp(r: _Robot) -> str:
    return _verdict(r.zmp(2, C) - 1.5 * r.zmp(2, H) > 0, r.zmp(2, C) > r.zmp(2, H))


def _c3_limits(r: _Robot) -> str:
    ranks = r.rms(3, P) - 1.5 * r.rms(3, H) > 0
    return _verdict(ranks and r.limits(3, P) > 0, ranks)


def _c3_topples(r: _Robot) -> str:
    ranks = r.slip(3, C) - r.slip(3, H) > 0
    return _verdict(r.fell(3, C) and ranks, ranks)


def _c3_least_twist(r: _Robot) -> str:
    ranks = min(r.slip(3, P), r.slip(3, C)) - r.slip(3, H) >= 0
    return _verdict(not r.fell(3, H) and ranks, ranks)


def _c4_limits(r: _Robot) -> str:
    acts = [r.limits(4, k) for k in PAPER_CONTROLLERS]
    return _verdict(all(v > 0.1 for v in acts), any(v > 0 for v in acts))


def _overall(claim_id: str) -> Callable[[_Robot], str]:
    column, cases = _OVERALL_COLUMN[claim_id], CLAIM_CASES[claim_id]

    def rule(r: _Robot) -> str:
        def value(n: int, k: str) -> float:
            return float(r.get(n, k, column))

        wins = [n for n in cases
                if min(value(n, k) for k in (P, C)) - value(n, H) >= 0]  # fmt: skip
        completes = [n for n in cases if not r.fell(n, H)]
        return _verdict(len(wins) == len(cases) and len(completes) == len(cases), bool(wins))

    return rule


_RULES: dict[str, Callable[[_Robot], str]] = {
    "c1-hybrid-lowest-rms": _c1_lowest, "c1-centering-interferes": _c1_interferes,
    "c2-partial-ik-cannot-follow": _c2_cannot_follow, "c2-centering-flips": _c2_flips,
    "c2-hybrid-only-follows": _c2_only_follows, "c2-zmp-strays": _c2_zmp,
    "c3-partial-ik-limits": _c3_limits, "c3-centering-topples": _c3_topples,
    "c3-hybrid-least-twist": _c3_least_twist, "c4-joint-limits": _c4_limits,
    **{claim_id: _overall(claim_id) for claim_id in _OVERALL_COLUMN},
}  # fmt: skip
if set(_RULES) != set(CLAIM_IDS):  # pragma: no cover - the report's claims changed
    raise ImportError(f"claim_map rules {sorted(_RULES)} differ from wbj.report's {CLAIM_IDS}")


def robot_verdicts(rows: Rows) -> dict[str, str | None]:
    """Every claim's verdict on one robot (:data:`CLAIM_IDS` order); ``None`` where a run it
    reads is missing or failed."""
    robot = _Robot(rows)
    out: dict[str, str | None] = {}
    for claim_id in CLAIM_IDS:
        needed = [(n, k) for n in CLAIM_CASES[claim_id] for k in PAPER_CONTROLLERS]
        ok = all(key in rows and _valid(rows[key]) for key in needed)
        out[claim_id] = _RULES[claim_id](robot) if ok else None
    return out


def _valid(row: Mapping[str, Any]) -> bool:
    error = row.get("error")
    return (error is None or (isinstance(error, float) and error != error)) and not pd.isna(
        row.get("rms_m")
    )


def verdict_table(frame: pd.DataFrame) -> pd.DataFrame:
    """One row per robot (``frame``'s ``robot`` label), one column per claim id: the verdicts
    of :func:`robot_verdicts` (``None`` where not decided)."""
    out = []
    for robot, rows in frame.groupby("robot", sort=True):
        by_run = {(int(str(r["case"]).removeprefix("case")), r["controller"]): r
                  for r in rows.to_dict("records")}  # fmt: skip
        out.append({"robot": robot, **robot_verdicts(by_run)})
    return pd.DataFrame(out).set_index("robot")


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
