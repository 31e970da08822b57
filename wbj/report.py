"""The paper's claims set beside what wbj measured: :func:`claim_checks`.

Each claim of ``paper/equations.md`` (section V) becomes a check on the saved results of
``python -m wbj reproduce`` with an explicit rule, the numbers it used and a verdict:
``reproduced``, ``partly``, ``not reproduced`` or ``indistinguishable``. The rules are
deliberately plain; the narrative of why a claim fails lives in ``REPRODUCTION.md``.

Uncertainty (issue 18). A claim that ranks controllers has a **margin**: the default robot's
difference between the controllers that its rule compares, in the claim's own unit (mm or rad;
positive where the paper's ranking holds), :func:`claim_margins`. Its **spread** is the largest
change of that margin over an ensemble of plausible robots around the default
(:mod:`wbj.experiments.ensemble`, ``results/ensemble.csv``). Where the ranking decides the
verdict (the verdict would differ with the ranking the other way) and ``|margin| <= spread``,
some plausible robot ranks the controllers the other way, or too close to call: the verdict is
``indistinguishable``. A claim over every case is decided case by case this way. Without an
ensemble the spread is unknown (NaN) and the verdict is the rule's alone.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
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


class ClaimCheck(NamedTuple):
    """One claim of the paper and what the simulation shows."""

    claim_id: str  # stable identifier (CLAIM_IDS)
    case: str  # "1".."4" or "all"
    claim: str  # the paper's words (equations.md)
    rule: str  # how wbj decides
    measured: str  # the numbers the rule used
    verdict: str  # reproduced | partly | not reproduced | indistinguishable
    margin: float  # [unit] the default robot's ranking difference; NaN: the claim ranks nothing
    spread: float  # [unit] its largest change over the ensemble; NaN: no ensemble or no ranking
    unit: str  # "mm", "rad" or "" (no ranking)
    figure: str  # where to look


CLAIM_IDS: tuple[str, ...] = (
    "c1-hybrid-lowest-rms", "c1-centering-interferes", "c2-partial-ik-cannot-follow",
    "c2-centering-flips", "c2-hybrid-only-follows", "c2-zmp-strays", "c3-partial-ik-limits",
    "c3-centering-topples", "c3-hybrid-least-twist", "c4-joint-limits", "all-least-error",
    "all-least-rotation", "all-least-slip", "all-least-involvement",
)  # fmt: skip
"""The claims' stable identifiers, in table order (issue 17 refers to them)."""

INDISTINGUISHABLE = "indistinguishable"
_OVERALL = (
    ("all-least-error", "rms", "least error on all four tests", (1, 2, 3, 4)),
    ("all-least-rotation", "body_rotation", "minimises body rotation", (1, 2, 3, 4)),
    ("all-least-slip", "slip", "minimises twisting of the stance legs (stance-foot slip)",
     (1, 2, 3, 4)),
    ("all-least-involvement", "involvement",
     "minimises whole-body involvement in a swing-leg task", (3, 4)),
)  # fmt: skip
_UNIT = {"rms": "mm", "slip": "mm", "body_rotation": "rad", "involvement": "rad"}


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


def _run(r: SimResult) -> str:
    fell = f"fell at {r.fall_time:.2f} s ({r.fall_reason})" if r.fell else "completed"
    return f"RMS {_mm(r.rms)}, {fell}"


def common_window(*results: SimResult) -> float:
    """[s] the end of the time window every one of ``results`` covers: the last sample of the
    shortest metric window. A claim that ranks controllers compares them over this window."""
    return min(float(r.t[r.end_index - 1]) for r in results)


def rms_until(r: SimResult, t_end: float) -> float:
    """[m] RMS tracking error of ``r`` over its samples with ``t <= t_end`` (inside its window)."""
    k = min(r.end_index, int(np.searchsorted(r.t, t_end + 1e-9, side="right")))
    return rms_error(r.desired[:k], r.actual[:k])


def _ranked(named: Mapping[str, SimResult]) -> tuple[dict[str, float], float]:
    """Each run's RMS over the common window, and that window's end [s]. Runs known by their
    scalars only (a study's rows, :class:`RunMetrics`) give their own RMS, and ``nan``."""
    if not all(isinstance(v, SimResult) for v in named.values()):
        return {k: v.rms for k, v in named.items()}, math.nan
    t_end = common_window(*named.values())
    return {k: rms_until(v, t_end) for k, v in named.items()}, t_end


class RunMetrics(NamedTuple):
    """The scalars of a run that :func:`claim_margins` reads (SI units), e.g. from a study's
    row; the RMS is then the run's own window's, not the common window's."""

    rms: float  # [m]
    fell: bool
    slip: float  # [m]
    body_rotation: float  # [rad]
    involvement: float  # [rad]
    max_zmp_com_distance: float  # [m]


def _limits(r: SimResult) -> float:
    return joint_limit_activity(r.q_a[: r.end_index], DEFAULT_GAINS.d_lim)[0]


def _verdict(full: bool, part: bool) -> str:
    return "reproduced" if full else ("partly" if part else "not reproduced")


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


def claim_margins(runs: Runs) -> dict[str, float]:
    """Every ranking claim's margin on ``runs`` (all 12 needed), in the claim's unit (mm, rad),
    positive where the paper's ranking holds. Keys: the claim ids of :data:`CLAIM_IDS` (those
    that rank), and ``"<id>:<case>"`` per case of a claim over every case (its own key is the
    smallest of these). The same function serves the ensemble (:mod:`wbj.experiments.ensemble`).
    """
    _check_complete(runs)

    def r(n: int, c: str) -> SimResult:
        return runs[(n, c)]

    mm = 1000.0
    out: dict[str, float] = {}
    rms1, _ = _ranked({k: r(1, k) for k in PAPER_CONTROLLERS})
    best_other = min(rms1["partial-ik"], rms1["centering"])
    out["c1-hybrid-lowest-rms"] = mm * (best_other - rms1["hybrid"])
    slip_gap = r(1, "centering").slip - r(1, "hybrid").slip
    out["c1-centering-interferes"] = mm * min(rms1["centering"] - rms1["hybrid"], slip_gap)
    p, c, h = r(2, "partial-ik"), r(2, "centering"), r(2, "hybrid")
    out["c2-partial-ik-cannot-follow"] = mm * (p.rms - 1.5 * h.rms)
    out["c2-centering-flips"] = c.body_rotation - max(p.body_rotation, h.body_rotation)
    out["c2-hybrid-only-follows"] = mm * (min(p.rms, c.rms) - h.rms)
    out["c2-zmp-strays"] = mm * (c.max_zmp_com_distance - 1.5 * h.max_zmp_com_distance)
    p, c, h = r(3, "partial-ik"), r(3, "centering"), r(3, "hybrid")
    out["c3-partial-ik-limits"] = mm * (p.rms - 1.5 * h.rms)
    out["c3-centering-topples"] = mm * (c.slip - h.slip)
    out["c3-hybrid-least-twist"] = mm * (min(p.slip, c.slip) - h.slip)
    for claim_id, metric, _, cases in _OVERALL:
        scale = _scale(_UNIT[metric])
        per_case = []
        for n in cases:
            others = min(_overall_value(runs, n, k, metric) for k in PAPER_CONTROLLERS
                         if k != "hybrid")  # fmt: skip
            value = scale * (others - _overall_value(runs, n, "hybrid", metric))
            out[f"{claim_id}:{n}"] = value
            per_case.append(value)
        out[claim_id] = min(per_case)
    return out


def _decide(verdict_of, margin: float, spread: float, strict: bool) -> str:
    """The rule's verdict (``verdict_of(ranks)``, ``ranks = margin > 0``, or ``>= 0`` where the
    rule is not ``strict``: "lowest" rules give a tie to the hybrid), or
    :data:`INDISTINGUISHABLE` where the ranking decides it (the verdict with the ranking the
    other way differs) and ``|margin| <= spread``."""
    ranks = margin > 0 if strict else margin >= 0
    base = verdict_of(ranks)
    if math.isnan(spread) or verdict_of(not ranks) == base or abs(margin) > spread:
        return base
    return INDISTINGUISHABLE


def _pm(margin: float, spread: float, unit: str) -> str:
    digits = 2 if unit == "mm" else 3
    s = "unknown" if math.isnan(spread) else f"{spread:.{digits}f} {unit}"
    return f"margin {margin:+.{digits}f} {unit}, spread {s}"


def claim_checks(runs: Runs, spreads: Mapping[str, float] | None = None) -> list[ClaimCheck]:
    """Every claim of the paper checked on ``runs[(case, controller)]`` (all 12 needed), with the
    margins of :func:`claim_margins` and, from ``spreads`` (key as the margins'; the ensemble's,
    :func:`wbj.experiments.ensemble.spreads`), their spreads."""
    _check_complete(runs)
    margins = claim_margins(runs)
    spreads = dict(spreads or {})
    out: list[ClaimCheck] = []

    def r(n: int, c: str) -> SimResult:
        return runs[(n, c)]

    def spread(key: str) -> float:
        return float(spreads.get(key, math.nan))

    def ranked(claim_id, case, claim, rule, measured, verdict_of, unit, figure,
               strict=True) -> None:  # fmt: skip
        m, s = margins[claim_id], spread(claim_id)
        out.append(ClaimCheck(claim_id, case, claim, rule, measured,
                              _decide(verdict_of, m, s, strict), m, s, unit, figure))  # fmt: skip

    # Case 1 ------------------------------------------------------------------------------
    p, c, h = r(1, "partial-ik"), r(1, "centering"), r(1, "hybrid")
    rms1, t1 = _ranked({"partial-ik": p, "centering": c, "hybrid": h})
    paper = ", ".join(f"{_mm(v)}" for v in PAPER_FIG1_RMS)
    ranked(
        "c1-hybrid-lowest-rms", "1",
        "hybrid very good, lowest RMS of the three (Fig. 1: 0.00311 m)",
        "hybrid completes and has the lowest RMS over the window all three cover",
        f"partial IK {_run(p)}; centering {_run(c)}; hybrid {_run(h)}; over 0–{t1:.2f} s: "
        + ", ".join(f"{k} {_mm(v)}" for k, v in rms1.items())
        + f" (paper's Fig. 1, same order: {paper})",
        lambda ranks: _verdict(not h.fell and ranks,
                               rms1["hybrid"] <= min(rms1["partial-ik"], rms1["centering"]) * 1.5),
        "mm", FIGURE[1], strict=False,
    )  # fmt: skip
    ranked(
        "c1-centering-interferes", "1",
        "partial IK reasonably good; the centering appears to interfere",
        "partial IK completes; centering's RMS (common window) and slip exceed the hybrid's",
        f"slip: partial IK {_mm(p.slip)}, centering {_mm(c.slip)}, hybrid {_mm(h.slip)}",
        lambda ranks: _verdict(not p.fell and ranks, ranks), "mm", FIGURE[1],
    )  # fmt: skip
    # Case 2 ------------------------------------------------------------------------------
    p, c, h = r(2, "partial-ik"), r(2, "centering"), r(2, "hybrid")
    ranked(
        "c2-partial-ik-cannot-follow", "2", "partial IK cannot follow at the speed given",
        "partial IK falls or its RMS exceeds 1.5× the hybrid's, while the hybrid completes",
        f"partial IK {_run(p)}; hybrid {_run(h)}",
        lambda ranks: _verdict((p.fell or ranks) and not h.fell, ranks), "mm", FIGURE[2],
    )  # fmt: skip
    ranked(
        "c2-centering-flips", "2", "centering rotates forward and flips over",
        "centering falls, with more body rotation than the others",
        f"centering {_run(c)}, body rotation {c.body_rotation:.3f} rad "
        f"(partial IK {p.body_rotation:.3f}, hybrid {h.body_rotation:.3f})",
        lambda ranks: _verdict(c.fell and ranks, c.fell), "rad", FIGURE[2],
    )  # fmt: skip
    ranked(
        "c2-hybrid-only-follows", "2", "hybrid is the only one that follows even somewhat closely",
        "hybrid completes while the other two fall",
        f"hybrid {_run(h)}",
        lambda ranks: _verdict(not h.fell and p.fell and c.fell, ranks), "mm", FIGURE[2],
    )  # fmt: skip
    ranked(
        "c2-zmp-strays", "2",
        "ZMP strays far from the COM projection with centering, stays close with hybrid",
        "largest ZMP–COM distance (before any fall): centering > hybrid",
        f"centering {_mm(c.max_zmp_com_distance)}, hybrid {_mm(h.max_zmp_com_distance)}",
        lambda ranks: _verdict(ranks, c.max_zmp_com_distance > h.max_zmp_com_distance),
        "mm", "fig3_zmp_case2",
    )  # fmt: skip
    # Case 3 ------------------------------------------------------------------------------
    p, c, h = r(3, "partial-ik"), r(3, "centering"), r(3, "hybrid")
    ranked(
        "c3-partial-ik-limits", "3", "partial IK poor because joint limits are reached",
        "partial IK's RMS exceeds 1.5× the hybrid's and some joint enters its limit zone",
        f"partial IK {_run(p)}, time near a limit {100 * _limits(p):.0f} %; hybrid {_run(h)}",
        lambda ranks: _verdict(ranks and _limits(p) > 0, ranks), "mm", FIGURE[3],
    )  # fmt: skip
    ranked(
        "c3-centering-topples", "3", "centering: rapid twisting, loses footing and topples",
        "centering falls; its stance slip exceeds the hybrid's",
        f"centering {_run(c)}, slip {_mm(c.slip)} (hybrid {_mm(h.slip)})",
        lambda ranks: _verdict(c.fell and ranks, ranks), "mm", FIGURE[3],
    )  # fmt: skip
    ranked(
        "c3-hybrid-least-twist", "3", "hybrid minimises twisting and tracks reasonably",
        "hybrid completes with the least slip of the three",
        f"hybrid {_run(h)}, slip {_mm(h.slip)}",
        lambda ranks: _verdict(not h.fell and ranks, ranks), "mm", FIGURE[3], strict=False,
    )  # fmt: skip
    # Case 4 ------------------------------------------------------------------------------
    acts = {name: _limits(r(4, name)) for name in PAPER_CONTROLLERS}
    out.append(ClaimCheck(
        "c4-joint-limits", "4", "joint limits play a large role",
        "every controller spends time in some joint's limit zone (holds by construction: the "
        "case is sized beyond the leg's reach, and the preparation already leaves the FR hip "
        "roll 0.13 rad from its limit)",
        ", ".join(f"{k} {100 * v:.0f} %" for k, v in acts.items()),
        _verdict(all(v > 0.1 for v in acts.values()), any(v > 0 for v in acts.values())),
        math.nan, math.nan, "", FIGURE[4],
    ))  # fmt: skip
    # Overall, case by case ----------------------------------------------------------------
    for claim_id, metric, words, cases in _OVERALL:
        unit = _UNIT[metric]
        completes = [n for n in cases if not r(n, "hybrid").fell]
        per = {n: (margins[f"{claim_id}:{n}"], spread(f"{claim_id}:{n}")) for n in cases}
        wins = [n for n, (m, s) in per.items() if m >= 0 and not (m <= s)]  # robust, or no spread
        losses = [n for n, (m, s) in per.items() if m < 0 and not (-m <= s)]
        ties = [n for n in cases if n not in wins and n not in losses]
        if len(wins) == len(cases) and len(completes) == len(cases):
            verdict = "reproduced"
        elif wins:
            verdict = "partly"
        elif ties:
            verdict = INDISTINGUISHABLE
        else:
            verdict = "not reproduced"
        worst = min(cases, key=lambda n: per[n][0])
        detail = "; ".join(f"case {n}: {_pm(m, s, unit)}" for n, (m, s) in per.items())
        out.append(ClaimCheck(
            claim_id, "all", f"hybrid {words}",
            f"hybrid's {metric} is the lowest of the three, case by case"
            + (" (RMS over the window all three cover)" if metric == "rms" else "")
            + (" (swing-leg cases 3-4)" if metric == "involvement" else ""),
            f"lowest in cases {wins or 'none'} of {list(cases)}"
            + (f", too close to call in {ties}" if ties else "")
            + f"; hybrid completes {completes}; {detail}",
            verdict, per[worst][0], per[worst][1], unit, "results/summary.md",
        ))  # fmt: skip
    return out


def claims_table(checks: list[ClaimCheck]) -> pd.DataFrame:
    """The checks as a table."""
    return pd.DataFrame([c._asdict() for c in checks])


def _cell(value: float, unit: str) -> str:
    if math.isnan(value):
        return "—"
    return f"{value:+.2f} {unit}" if unit == "mm" else f"{value:+.3f} {unit}"


def claims_markdown(checks: list[ClaimCheck]) -> str:
    """The checks as a Markdown table (margin and spread beside each verdict)."""
    lines = [
        "| id | case | the paper | rule | measured | verdict | margin | spread | figure |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c in checks:
        spread = _cell(c.spread, c.unit).lstrip("+")
        lines.append(
            f"| {c.claim_id} | {c.case} | {c.claim} | {c.rule} | {c.measured} | **{c.verdict}** "
            f"| {_cell(c.margin, c.unit)} | {spread} | {c.figure} |"
        )
    return "\n".join(lines) + "\n"
