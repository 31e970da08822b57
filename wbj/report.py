"""The paper's claims set beside what wbj measured: :func:`claim_checks`.

Each claim of ``paper/equations.md`` (section V) becomes a check on the saved results of
``python -m wbj reproduce`` with an explicit rule, the numbers it used and a verdict:
``reproduced``, ``partly``, ``not reproduced`` or ``indistinguishable``. The rules are
deliberately plain; the narrative of why a claim fails lives in ``REPRODUCTION.md``.

A rule has two parts (:func:`claim_evidence`, one robot's runs):

* a **ranking** of controllers, measured by its **margin**: the difference between the
  controllers it compares, in the claim's unit (mm or rad), positive where the paper's ranking
  holds ("lowest" rules give a tie to the hybrid: there a margin of 0 holds);
* an **event** (a fall, a completion, a joint in its limit zone), true or false; some rules
  have none.

The sign rule (issue 26). The evidence is the default robot's runs plus, where given, every
robot and replica of the ensemble (:mod:`wbj.experiments.ensemble`: plausible robots around the
default, each run again from starts perturbed by ~1e-9 rad, so that round-off is counted as the
uncertainty it is), every margin over the same window. ``margin_low`` and ``margin_high`` are
the least and greatest margin over that evidence; the ranking is **robust** on the paper's side
where ``margin_low > 0`` (``>= 0`` for a "lowest" rule) and on the other side where
``margin_high < 0``; otherwise it straddles zero. The event, evaluated on every sample, gives
the ``condition``: ``holds`` (on every sample), ``fails`` (on none), ``mixed``, or empty (no
event). Then (:func:`sign_verdict`):

* **reproduced**: robust on the paper's side, and the condition holds or is empty;
* **partly**: robust on the paper's side, but the condition fails;
* **not reproduced**: robust on the other side; or the condition fails and the ranking does not
  hold robustly;
* **indistinguishable**: otherwise (the ranking straddles zero, or the condition is mixed).

A claim over every case is decided case by case (:func:`combine_cases`): a robust loss in any
case makes it **not reproduced**; "reproduced" in every case makes it **reproduced**; otherwise
it is **indistinguishable** if some case is, and **partly** if not. Without an ensemble the
evidence is the default robot alone, one sample, and the verdict is that sample's.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from wbj.cases import PAPER_CONTROLLERS, PAPER_FIG1_RMS
from wbj.controllers import DEFAULT_GAINS
from wbj.metrics import rms_error
from wbj.metrics.limits import joint_limit_activity
from wbj.results import SimResult

Runs = Mapping[tuple[int, str], "SimResult | RunMetrics"]
FIGURE = {1: "fig1_case1", 2: "fig2_case2", 3: "fig4_case3", 4: "fig5_case4"}

REPRODUCED, PARTLY, NOT_REPRODUCED = "reproduced", "partly", "not reproduced"
INDISTINGUISHABLE = "indistinguishable"
HOLDS, FAILS, MIXED = "holds", "fails", "mixed"


class ClaimCheck(NamedTuple):
    """One claim of the paper and what the simulation shows (a row of ``results/claims.csv``)."""

    case: str  # "1".."4" or "all"
    claim_id: str  # stable identifier (CLAIM_IDS)
    claim: str  # the paper's words (equations.md)
    rule: str  # how wbj decides: the ranking and the condition
    measured: str  # the numbers the rule used
    margin: float  # [unit] the default robot's ranking margin; NaN: the claim ranks nothing
    margin_low: float  # [unit] the least margin over the evidence (default, robots, replicas)
    margin_high: float  # [unit] the greatest margin over the evidence
    condition: str  # the event part over the evidence: holds | fails | mixed | "" (none)
    verdict: str  # reproduced | partly | not reproduced | indistinguishable
    figure: str  # where to look
    unit: str  # "mm", "rad" or "" (no ranking)
    n_samples: int  # runs of the robot the evidence counts: the default, each robot, replica


class Evidence(NamedTuple):
    """One robot's evidence on one claim (or one case of a claim over every case)."""

    margin: float  # [unit] positive where the paper's ranking holds; NaN: no ranking
    event: bool | None  # the rule's event on this robot; None: the rule has none


CLAIM_IDS: tuple[str, ...] = (
    "c1-hybrid-lowest-rms", "c1-centering-interferes", "c2-partial-ik-cannot-follow",
    "c2-centering-flips", "c2-hybrid-only-follows", "c2-zmp-strays", "c3-partial-ik-limits",
    "c3-centering-topples", "c3-hybrid-least-twist", "c4-joint-limits", "all-least-error",
    "all-least-rotation", "all-least-slip", "all-least-involvement",
)  # fmt: skip
"""The claims' stable identifiers, in table order (issue 17 refers to them)."""

_OVERALL = (
    ("all-least-error", "rms", "least error on all four tests", (1, 2, 3, 4)),
    ("all-least-rotation", "body_rotation", "minimises body rotation", (1, 2, 3, 4)),
    ("all-least-slip", "slip", "minimises twisting of the stance legs (stance-foot slip)",
     (1, 2, 3, 4)),
    ("all-least-involvement", "involvement",
     "minimises whole-body involvement in a swing-leg task", (3, 4)),
)  # fmt: skip
_UNIT = {"rms": "mm", "slip": "mm", "body_rotation": "rad", "involvement": "rad"}
LIMIT_SHARE = 0.1  # [-] "a large role": each controller over 10 % of the case in a limit zone


class _Rule(NamedTuple):
    case: str
    claim: str  # the paper's words
    rule: str  # the ranking and the condition, in words
    unit: str
    figure: str
    strict: bool  # False: a "lowest" rule, a tie (margin 0) counts for the hybrid


_RULES: dict[str, _Rule] = {
    "c1-hybrid-lowest-rms": _Rule(
        "1", "hybrid very good, lowest RMS of the three (Fig. 1: 0.00311 m)",
        "ranking: the hybrid's RMS is the lowest of the three over the window all three cover; "
        "condition: the hybrid completes", "mm", FIGURE[1], False),
    "c1-centering-interferes": _Rule(
        "1", "partial IK reasonably good; the centering appears to interfere",
        "ranking: centering's RMS (common window) and slip exceed the hybrid's; condition: "
        "partial IK completes", "mm", FIGURE[1], True),
    "c2-partial-ik-cannot-follow": _Rule(
        "2", "partial IK cannot follow at the speed given",
        "ranking: partial IK's RMS exceeds 1.5× the hybrid's; condition: the hybrid completes",
        "mm", FIGURE[2], True),
    "c2-centering-flips": _Rule(
        "2", "centering rotates forward and flips over",
        "ranking: centering's body rotation exceeds the other two's; condition: centering falls",
        "rad", FIGURE[2], True),
    "c2-hybrid-only-follows": _Rule(
        "2", "hybrid is the only one that follows even somewhat closely",
        "ranking: the hybrid's RMS is below the other two's; condition: the hybrid completes "
        "while the other two fall", "mm", FIGURE[2], True),
    "c2-zmp-strays": _Rule(
        "2", "ZMP strays far from the COM projection with centering, stays close with hybrid",
        "ranking: centering's largest ZMP–COM distance (before any fall) exceeds 1.5× the "
        "hybrid's; no condition", "mm", "fig3_zmp_case2", True),
    "c3-partial-ik-limits": _Rule(
        "3", "partial IK poor because joint limits are reached",
        "ranking: partial IK's RMS exceeds 1.5× the hybrid's; condition: some joint of partial "
        "IK enters its limit zone", "mm", FIGURE[3], True),
    "c3-centering-topples": _Rule(
        "3", "centering: rapid twisting, loses footing and topples",
        "ranking: centering's stance slip exceeds the hybrid's; condition: centering falls",
        "mm", FIGURE[3], True),
    "c3-hybrid-least-twist": _Rule(
        "3", "hybrid minimises twisting and tracks reasonably",
        "ranking: the hybrid's slip is the least of the three; condition: the hybrid completes",
        "mm", FIGURE[3], False),
    "c4-joint-limits": _Rule(
        "4", "joint limits play a large role",
        "condition: every controller spends over 10 % of the case in some joint's limit zone "
        "('partly': some controller enters one; holds by construction: the case is sized beyond "
        "the leg's reach, and the preparation already leaves the FR hip roll 0.13 rad from its "
        "limit)", "", FIGURE[4], True),
    **{claim_id: _Rule(
        "all", f"hybrid {words}",
        f"case by case: ranking: the hybrid's {metric} is the lowest of the three"
        + (" (RMS over the window all three cover)" if metric == "rms" else "")
        + "; condition: the hybrid completes the case"
        + (" (swing-leg cases 3-4)" if metric == "involvement" else ""),
        _UNIT[metric], "results/summary.md", False)
       for claim_id, metric, words, _ in _OVERALL},
}  # fmt: skip
"""Each claim's words, rule, unit, figure and tie convention."""


def load_runs(results_dir: Path) -> dict[tuple[int, str], SimResult]:
    """The saved runs ``results/case{N}_{controller}.csv`` of the paper cases."""
    runs = {}
    for n in (1, 2, 3, 4):
        for c in PAPER_CONTROLLERS:
            path = Path(results_dir) / f"case{n}_{c}.csv"
            if path.exists():
                runs[(n, c)] = SimResult.from_csv(path)
    return runs


def _mm(x: float) -> str:
    return f"{1000 * x:.1f} mm"


def _run(r: SimResult | RunMetrics) -> str:
    if not r.fell:
        return f"RMS {_mm(r.rms)}, completed"
    if isinstance(r, RunMetrics):  # a study's row keeps no fall time
        return f"RMS {_mm(r.rms)}, fell"
    return f"RMS {_mm(r.rms)}, fell at {r.fall_time:.2f} s ({r.fall_reason})"


def common_window(*results: SimResult) -> float:
    """[s] the end of the time window every one of ``results`` covers: the last sample of the
    shortest metric window. A claim that ranks controllers compares them over this window."""
    return min(float(r.t[r.end_index - 1]) for r in results)


def rms_until(r: SimResult, t_end: float) -> float:
    """[m] RMS tracking error of ``r`` over its samples with ``t <= t_end`` (inside its window)."""
    k = min(r.end_index, int(np.searchsorted(r.t, t_end + 1e-9, side="right")))
    return rms_error(r.desired[:k], r.actual[:k])


class RunMetrics(NamedTuple):
    """The scalars of a run that :func:`claim_evidence` reads (SI units), e.g. from a study's
    row. ``rms_common`` is the RMS over the window every controller of the case covers (as
    :func:`common_window`), which the robot's rows must have computed together."""

    rms: float  # [m] over the run's own window
    fell: bool
    slip: float  # [m]
    body_rotation: float  # [rad]
    involvement: float  # [rad]
    max_zmp_com_distance: float  # [m]
    rms_common: float  # [m] over the case's common window
    near_limits: float  # [-] share of the window within d_lim of a joint limit

    @classmethod
    def from_row(cls, row: Mapping) -> RunMetrics:
        """The metrics of a study's row: :meth:`SimResult.summary_row`'s columns (``rms_m``,
        ``fell``, ``max_stance_slip_m``, ``body_rotation_rms_rad``, ``involvement_rad``,
        ``max_zmp_com_distance_m``) and the case's common-window RMS and the time near a
        limit that :func:`wbj.experiments.claim_map.shared.robot_rows` adds (``rms_common_m``,
        ``near_joint_limits``)."""
        return cls(
            rms=float(row["rms_m"]), fell=bool(row["fell"]),
            slip=float(row["max_stance_slip_m"]),
            body_rotation=float(row["body_rotation_rms_rad"]),
            involvement=float(row["involvement_rad"]),
            max_zmp_com_distance=float(row["max_zmp_com_distance_m"]),
            rms_common=float(row["rms_common_m"]), near_limits=float(row["near_joint_limits"]),
        )  # fmt: skip


def _ranked(named: Mapping[str, SimResult | RunMetrics]) -> tuple[dict[str, float], float]:
    """Each run's RMS over the common window, and that window's end [s] (``nan`` for runs
    known by their scalars, :class:`RunMetrics`, which carry their common-window RMS)."""
    if not all(isinstance(v, SimResult) for v in named.values()):
        return {k: v.rms_common for k, v in named.items()}, math.nan
    t_end = common_window(*named.values())
    return {k: rms_until(v, t_end) for k, v in named.items()}, t_end


JointLimits = tuple[np.ndarray, np.ndarray] | None
"""A robot's (lower, upper) joint limits, (12,) each [rad]; ``None``: LittleDog's."""


def _limits(r: SimResult | RunMetrics, joint_limits: JointLimits = None) -> float:
    if isinstance(r, RunMetrics):
        return r.near_limits
    lower, upper = joint_limits if joint_limits is not None else (None, None)
    return joint_limit_activity(r.q_a[: r.end_index], DEFAULT_GAINS.d_lim, lower, upper)[0]


def _scale(unit: str) -> float:
    return 1000.0 if unit == "mm" else 1.0


def _check_complete(runs: Runs) -> None:
    missing = [(n, c) for n in (1, 2, 3, 4) for c in PAPER_CONTROLLERS if (n, c) not in runs]
    if missing:
        raise ValueError(f"claim checks need every paper case and controller; missing {missing}")


def _overall_value(runs: Runs, n: int, k: str, metric: str) -> float:
    if metric != "rms":
        return getattr(runs[(n, k)], metric)
    return _ranked({c: runs[(n, c)] for c in PAPER_CONTROLLERS})[0][k]  # common window


def limit_level(runs: Runs, joint_limits: JointLimits = None) -> int:
    """Case 4's joint-limit claim on one robot: 2 where every controller spends over
    :data:`LIMIT_SHARE` of the case in some joint's limit zone, 1 where some controller enters
    one, 0 where none does. ``joint_limits``: the robot's (default LittleDog's)."""
    acts = [_limits(runs[(4, c)], joint_limits) for c in PAPER_CONTROLLERS]
    return 2 if all(v > LIMIT_SHARE for v in acts) else (1 if any(v > 0 for v in acts) else 0)


def claim_evidence(runs: Runs, joint_limits: JointLimits = None) -> dict[str, Evidence]:
    """Every claim's :class:`Evidence` on one robot's ``runs`` (all 12 needed): keys the claim
    ids of :data:`CLAIM_IDS`, and ``"<id>:<case>"`` per case of a claim over every case (its own
    key then holds the smallest margin of its cases and whether the hybrid completes them all).
    ``c4-joint-limits`` ranks nothing: its event is the robot's :func:`limit_level` (0, 1, 2).
    The same function serves the ensemble (:mod:`wbj.experiments.ensemble`) and the claim map.
    ``joint_limits``: the robot's (lower, upper) [rad] for the limit zones (default LittleDog's)."""
    _check_complete(runs)

    def r(n: int, c: str) -> SimResult | RunMetrics:
        return runs[(n, c)]

    mm = 1000.0
    out: dict[str, Evidence] = {}
    rms1, _ = _ranked({k: r(1, k) for k in PAPER_CONTROLLERS})
    p, c, h = r(1, "partial-ik"), r(1, "centering"), r(1, "hybrid")
    best_other = min(rms1["partial-ik"], rms1["centering"])
    out["c1-hybrid-lowest-rms"] = Evidence(mm * (best_other - rms1["hybrid"]), not h.fell)
    slip_gap = c.slip - h.slip
    out["c1-centering-interferes"] = Evidence(
        mm * min(rms1["centering"] - rms1["hybrid"], slip_gap), not p.fell
    )
    p, c, h = r(2, "partial-ik"), r(2, "centering"), r(2, "hybrid")
    out["c2-partial-ik-cannot-follow"] = Evidence(mm * (p.rms - 1.5 * h.rms), not h.fell)
    out["c2-centering-flips"] = Evidence(
        c.body_rotation - max(p.body_rotation, h.body_rotation), bool(c.fell)
    )
    out["c2-hybrid-only-follows"] = Evidence(
        mm * (min(p.rms, c.rms) - h.rms), bool(not h.fell and p.fell and c.fell)
    )
    out["c2-zmp-strays"] = Evidence(
        mm * (c.max_zmp_com_distance - 1.5 * h.max_zmp_com_distance), None
    )
    p, c, h = r(3, "partial-ik"), r(3, "centering"), r(3, "hybrid")
    out["c3-partial-ik-limits"] = Evidence(mm * (p.rms - 1.5 * h.rms),
                                           _limits(p, joint_limits) > 0)  # fmt: skip
    out["c3-centering-topples"] = Evidence(mm * (c.slip - h.slip), bool(c.fell))
    out["c3-hybrid-least-twist"] = Evidence(mm * (min(p.slip, c.slip) - h.slip), not h.fell)
    out["c4-joint-limits"] = Evidence(math.nan, limit_level(runs, joint_limits))  # type: ignore[arg-type]
    for claim_id, metric, _, cases in _OVERALL:
        scale = _scale(_UNIT[metric])
        per_case = []
        for n in cases:
            others = min(_overall_value(runs, n, k, metric) for k in PAPER_CONTROLLERS
                         if k != "hybrid")  # fmt: skip
            value = scale * (others - _overall_value(runs, n, "hybrid", metric))
            out[f"{claim_id}:{n}"] = Evidence(value, not r(n, "hybrid").fell)
            per_case.append(out[f"{claim_id}:{n}"])
        out[claim_id] = Evidence(min(e.margin for e in per_case), all(e.event for e in per_case))
    return out


def claim_margins(runs: Runs) -> dict[str, float]:
    """Every ranking claim's margin on ``runs`` (:func:`claim_evidence`'s, ranking keys only)."""
    return {k: e.margin for k, e in claim_evidence(runs).items() if not math.isnan(e.margin)}


class SignVerdict(NamedTuple):
    """A ranking rule decided over its evidence by the sign rule (module docstring)."""

    verdict: str
    margin_low: float  # [unit]
    margin_high: float  # [unit]
    condition: str  # holds | fails | mixed | ""


def condition_of(events: Sequence[bool | None]) -> str:
    """``holds`` where every event is true, ``fails`` where none is, ``mixed`` otherwise, and
    ``""`` where the rule has no event (every entry ``None``). ``ValueError`` on a mix of
    events and ``None``s, or no evidence."""
    if not events:
        raise ValueError("no evidence: a claim needs at least one robot's runs")
    known = [e for e in events if e is not None]
    if not known:
        return ""
    if len(known) != len(events):
        raise ValueError("a rule's event must be known on every robot or on none")
    return HOLDS if all(known) else (FAILS if not any(known) else MIXED)


def sign_verdict(evidence: Sequence[Evidence], strict: bool = True) -> SignVerdict:
    """The sign rule over ``evidence`` (one :class:`Evidence` per robot or replica, the
    default's included, all on the same window). ``strict=False``: a "lowest" rule, where a
    margin of 0 is on the paper's side. ``ValueError`` on a NaN margin or no evidence."""
    margins = [float(e.margin) for e in evidence]
    condition = condition_of([e.event for e in evidence])
    if any(math.isnan(m) for m in margins):
        raise ValueError("a ranking's margin is not a number on some robot")
    low, high = min(margins), max(margins)
    paper_side = low > 0 if strict else low >= 0
    if paper_side and condition in (HOLDS, ""):
        verdict = REPRODUCED
    elif paper_side and condition == FAILS:
        verdict = PARTLY
    elif high < 0 or condition == FAILS:
        verdict = NOT_REPRODUCED
    else:
        verdict = INDISTINGUISHABLE
    return SignVerdict(verdict, low, high, condition)


def combine_cases(per_case: Sequence[SignVerdict]) -> str:
    """A claim over every case from its cases' verdicts: a robust loss (``margin_high < 0``) in
    any case: not reproduced; reproduced in every case: reproduced; otherwise indistinguishable
    if some case is, and partly if not."""
    if any(v.margin_high < 0 for v in per_case):
        return NOT_REPRODUCED
    if all(v.verdict == REPRODUCED for v in per_case):
        return REPRODUCED
    return INDISTINGUISHABLE if any(v.verdict == INDISTINGUISHABLE for v in per_case) else PARTLY


def limits_verdict(levels: Sequence[int]) -> SignVerdict:
    """Case 4's joint-limit claim over the evidence (each robot's :func:`limit_level`):
    reproduced where every robot's is 2, partly where every one's is 1 or 2 but not all 2, not
    reproduced where every one's is 0, indistinguishable otherwise."""
    condition = condition_of([level == 2 for level in levels])
    if all(level == 2 for level in levels):
        verdict = REPRODUCED
    elif all(level >= 1 for level in levels):
        verdict = PARTLY
    elif all(level == 0 for level in levels):
        verdict = NOT_REPRODUCED
    else:
        verdict = INDISTINGUISHABLE
    return SignVerdict(verdict, math.nan, math.nan, condition)


Ensemble = Mapping[str, Sequence[Evidence]]
"""The evidence of other robots and replicas: per key of :func:`claim_evidence`, one
:class:`Evidence` per sample, every key's list in the same sample order."""


def _pm(v: SignVerdict, unit: str) -> str:
    digits = 2 if unit == "mm" else 3
    out = f"margin {v.margin_low:+.{digits}f}…{v.margin_high:+.{digits}f} {unit}"
    return out + (f", condition {v.condition}" if v.condition else "")


class Decision(NamedTuple):
    """One claim decided over its evidence (:func:`decide`)."""

    verdict: str
    margin_low: float  # [unit] NaN: the claim ranks nothing
    margin_high: float  # [unit]
    condition: str  # holds | fails | mixed | ""
    per_case: dict[int, SignVerdict]  # a claim over every case: each case's; else empty


def claim_keys(claim_id: str) -> tuple[str, ...]:
    """The evidence keys a claim reads: its id, or ``"<id>:<case>"`` per case of a claim over
    every case."""
    cases = next((c for i, _, _, c in _OVERALL if i == claim_id), None)
    return (claim_id,) if cases is None else tuple(f"{claim_id}:{n}" for n in cases)


def decide(claim_id: str, evidence: Mapping[str, Sequence[Evidence]]) -> Decision:
    """The claim ``claim_id`` decided by the sign rule over ``evidence`` (per key of
    :func:`claim_keys`, one :class:`Evidence` per sample, the default's included, every key in
    the same sample order). ``ValueError`` where a margin is not a number (a metric undefined on
    some sample: see :func:`is_decidable`)."""
    rule = _RULES[claim_id]
    if claim_id == "c4-joint-limits":
        v = limits_verdict([int(e.event) for e in evidence[claim_id]])  # type: ignore[arg-type]
        return Decision(v.verdict, math.nan, math.nan, v.condition, {})
    if rule.case != "all":
        v = sign_verdict(evidence[claim_id], rule.strict)
        return Decision(v.verdict, v.margin_low, v.margin_high, v.condition, {})
    keys = claim_keys(claim_id)
    per = {int(k.split(":")[1]): sign_verdict(evidence[k], rule.strict) for k in keys}
    worst = [min(e.margin for e in column)
             for column in zip(*(evidence[k] for k in keys), strict=True)]  # fmt: skip
    conditions = {v.condition for v in per.values()}
    condition = conditions.pop() if len(conditions) == 1 else MIXED
    return Decision(combine_cases(list(per.values())), min(worst), max(worst), condition, per)


def is_decidable(claim_id: str, evidence: Mapping[str, Sequence[Evidence]]) -> bool:
    """Whether every margin ``claim_id`` reads is a number on every sample (a run with no valid
    ZMP sample, for one, has an infinite ZMP distance, and two of them no difference)."""
    if claim_id == "c4-joint-limits":
        return True
    return all(not math.isnan(e.margin) for k in claim_keys(claim_id) for e in evidence[k])


def claim_checks(runs: Runs, ensemble: Ensemble | None = None,
                 joint_limits: JointLimits = None) -> list[ClaimCheck]:  # fmt: skip
    """Every claim of the paper checked on ``runs[(case, controller)]`` (all 12 needed), by the
    sign rule (:func:`decide`) over the default robot's evidence (:func:`claim_evidence`) and,
    where given, the ``ensemble``'s (:func:`wbj.experiments.ensemble.load_ensemble`): one row
    per claim, in :data:`CLAIM_IDS` order. ``joint_limits``: the robot's (lower, upper) [rad]
    for the limit-zone claims (default LittleDog's)."""
    _check_complete(runs)
    own = claim_evidence(runs, joint_limits)
    others: dict[str, list] = {k: list(v) for k, v in (ensemble or {}).items()}
    lengths = {len(v) for v in others.values()}
    if len(lengths) > 1:
        raise ValueError("every key of the ensemble needs one entry per sample")
    if others and set(others) != set(own):
        missing = sorted(set(own) - set(others))
        raise ValueError(f"the ensemble lacks the keys {missing}" if missing else
                         f"unknown ensemble keys {sorted(set(others) - set(own))}")  # fmt: skip
    n = 1 + (lengths.pop() if lengths else 0)
    evidence = {k: [e, *others.get(k, [])] for k, e in own.items()}
    measured = _measured(runs, joint_limits)
    out: list[ClaimCheck] = []
    for claim_id in CLAIM_IDS:
        rule = _RULES[claim_id]
        d = decide(claim_id, evidence)
        text = measured.get(claim_id, "")
        if rule.case == "all":
            cases = list(d.per_case)
            completes = [k for k in cases if not runs[(k, "hybrid")].fell]
            labels = (
                ("reproduced", REPRODUCED),
                ("partly", PARTLY),
                ("not reproduced", NOT_REPRODUCED),
                ("too close to call", INDISTINGUISHABLE),
            )
            text = "; ".join(
                f"{label} in cases {[k for k in cases if d.per_case[k].verdict == verdict]}"
                for label, verdict in labels
                if any(d.per_case[k].verdict == verdict for k in cases)
            )  # fmt: skip
            text += f"; hybrid completes {completes}; " + "; ".join(
                f"case {k}: {_pm(v, rule.unit)}" for k, v in d.per_case.items()
            )
        elif n > 1:
            text += f"; over {n} samples: " + (
                f"condition {d.condition}" if claim_id == "c4-joint-limits"
                else _pm(SignVerdict(d.verdict, d.margin_low, d.margin_high, d.condition),
                         rule.unit)
            )  # fmt: skip
        out.append(ClaimCheck(rule.case, claim_id, rule.claim, rule.rule, text,
                              own[claim_id].margin, d.margin_low, d.margin_high, d.condition,
                              d.verdict, rule.figure, rule.unit, n))  # fmt: skip
    return out


def _measured(runs: Runs, joint_limits: JointLimits = None) -> dict[str, str]:
    """The default robot's numbers that each rule reads, in words (the ``measured`` column)."""

    def r(n: int, c: str) -> SimResult:
        return runs[(n, c)]

    out: dict[str, str] = {}
    p, c, h = r(1, "partial-ik"), r(1, "centering"), r(1, "hybrid")
    rms1, t1 = _ranked({"partial-ik": p, "centering": c, "hybrid": h})
    paper = ", ".join(f"{_mm(v)}" for v in PAPER_FIG1_RMS)
    out["c1-hybrid-lowest-rms"] = (
        f"partial IK {_run(p)}; centering {_run(c)}; hybrid {_run(h)}; over 0–{t1:.2f} s: "
        + ", ".join(f"{k} {_mm(v)}" for k, v in rms1.items())
        + f" (paper's Fig. 1, same order: {paper})"
    )
    out["c1-centering-interferes"] = (
        f"partial IK {'fell' if p.fell else 'completed'}; slip: partial IK {_mm(p.slip)}, "
        f"centering {_mm(c.slip)}, hybrid {_mm(h.slip)}"
    )
    p, c, h = r(2, "partial-ik"), r(2, "centering"), r(2, "hybrid")
    out["c2-partial-ik-cannot-follow"] = f"partial IK {_run(p)}; hybrid {_run(h)}"
    out["c2-centering-flips"] = (
        f"centering {_run(c)}, body rotation {c.body_rotation:.3f} rad "
        f"(partial IK {p.body_rotation:.3f}, hybrid {h.body_rotation:.3f})"
    )
    out["c2-hybrid-only-follows"] = f"hybrid {_run(h)}; partial IK {_run(p)}; centering {_run(c)}"
    out["c2-zmp-strays"] = (
        f"centering {_mm(c.max_zmp_com_distance)}, hybrid {_mm(h.max_zmp_com_distance)}"
    )
    p, c, h = r(3, "partial-ik"), r(3, "centering"), r(3, "hybrid")
    out["c3-partial-ik-limits"] = (
        f"partial IK {_run(p)}, time near a limit {100 * _limits(p, joint_limits):.0f} %; "
        f"hybrid {_run(h)}"
    )
    out["c3-centering-topples"] = f"centering {_run(c)}, slip {_mm(c.slip)} (hybrid {_mm(h.slip)})"
    out["c3-hybrid-least-twist"] = (
        f"hybrid {_run(h)}, slip {_mm(h.slip)} (partial IK {_mm(p.slip)}, centering {_mm(c.slip)})"
    )
    out["c4-joint-limits"] = ", ".join(
        f"{k} {100 * _limits(r(4, k), joint_limits):.0f} %" for k in PAPER_CONTROLLERS
    )
    return out


def claims_table(checks: list[ClaimCheck]) -> pd.DataFrame:
    """The checks as a table (the columns of ``results/claims.csv``)."""
    return pd.DataFrame([c._asdict() for c in checks], columns=list(ClaimCheck._fields))


def _cell(value: float, unit: str) -> str:
    if math.isnan(value):
        return "—"
    return f"{value:+.2f} {unit}" if unit == "mm" else f"{value:+.3f} {unit}"


def claims_markdown(checks: list[ClaimCheck]) -> str:
    """The checks as a Markdown table (the margin, its range over the evidence and the
    condition beside each verdict)."""
    lines = [
        "| id | case | the paper | rule | measured | verdict | margin | low | high | condition "
        "| figure |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in checks:
        lines.append(
            f"| {c.claim_id} | {c.case} | {c.claim} | {c.rule} | {c.measured} | **{c.verdict}** "
            f"| {_cell(c.margin, c.unit)} | {_cell(c.margin_low, c.unit)} "
            f"| {_cell(c.margin_high, c.unit)} | {c.condition or '—'} | {c.figure} |"
        )
    return "\n".join(lines) + "\n"
