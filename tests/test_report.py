"""The claims table (wbj/report.py) on synthetic results whose verdicts are known by construction.

Each scenario sets the few scalar metrics a rule reads (RMS, fall, slip, body rotation,
involvement, ZMP-COM distance, time near a joint limit) on otherwise quiet synthetic runs, so the
expected verdict of every claim follows from the rule's words, not from a recorded run. A
"paper" scenario, in which the robot does what the paper reports, must reproduce every claim; each
claim is then broken into "partly" and "not reproduced" by changing one run.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from wbj import cases, report
from wbj.cases import PAPER_CONTROLLERS as CONTROLLERS
from wbj.cases import PAPER_FIG1_RMS
from wbj.controllers import DEFAULT_GAINS
from wbj.model import JOINT_UPPER, LEGS, Q_NOMINAL, TORQUE_LIMIT
from wbj.results import SimResult

N = 40  # samples per synthetic run
MM = 1e-3  # [m]


def _quiet_run(n_case: int, controller: str, rms: float = 0.0) -> SimResult:
    """A run that stands still on its nominal stance, the tracked point a constant ``rms`` [m]
    off its target (so its RMS over any window is ``rms``): no fall, every other metric ~0."""
    case = cases.paper_case(n_case)
    t = np.linspace(0.0, case.duration, N)
    feet = cases.nominal_feet_body() + np.array([0.0, 0.0, 0.14])
    point = np.broadcast_to(feet, (N, 4, 3)).copy()
    force = np.zeros((N, 4, 3))
    idx = [LEGS.index(leg) for leg in case.stance]
    force[:, idx, 2] = 9.0  # [N] every stance foot loaded
    # the start on a 1/1024 m grid, so that start + rms - start == rms exactly for binary rms
    start = np.round(np.array([*cases.nominal_support_centroid(case.stance), 0.13]) * 1024) / 1024
    pos = np.tile(start, (N, 1))
    return SimResult.from_logs(
        case, controller, t=t, desired=pos, actual=pos + np.array([rms, 0.0, 0.0]), com=pos,
        q_a=np.tile(Q_NOMINAL, (N, 1)), q_cmd=np.tile(Q_NOMINAL, (N, 1)), tau=np.zeros((N, 12)),
        x_b=pos + np.array([0.0, 0.0, 0.01]), body_height=np.full(N, 0.14),
        R_b=np.broadcast_to(np.eye(3), (N, 3, 3)), contact_force=force, contact_point=point,
        non_foot_contact=np.zeros(N, dtype=bool), torque_limit=tuple(TORQUE_LIMIT),
    )  # fmt: skip


def _run(n_case, controller, *, rms, fell=False, slip=0.5 * MM, rot=0.01, inv=0.1, zmp=5 * MM,
         limits=0.0):  # fmt: skip
    """A quiet run with the metrics the claims read set. ``limits``: fraction of the metric
    window in which FL's hip roll sits inside the joint-limit zone (``d_lim``)."""
    r = _quiet_run(n_case, controller, rms)
    q = np.tile(Q_NOMINAL, (N, 1))
    k = N // 2 if fell else N  # a fall half-way: the window is the first half
    q[: round(limits * k), 0] = JOINT_UPPER[0] - 0.5 * DEFAULT_GAINS.d_lim
    return dataclasses.replace(
        r, fell=fell, fall_time=float(r.t[k]) if fell else None,
        fall_reason="body tilt" if fell else None, end_index=k, slip=slip, body_rotation=rot,
        involvement=inv, max_zmp_com_distance=zmp, q_a=q,
    )  # fmt: skip


def paper_runs() -> dict:
    """What the paper reports, as metrics: every claim holds."""
    return {
        # case 1: hybrid best; partial IK fine; centering worse and slips
        (1, "partial-ik"): _run(1, "partial-ik", rms=4 * MM, slip=1 * MM, rot=0.02, inv=0.2),
        (1, "centering"): _run(1, "centering", rms=6 * MM, slip=3 * MM, rot=0.03, inv=0.3),
        (1, "hybrid"): _run(1, "hybrid", rms=3 * MM, slip=0.5 * MM, rot=0.01, inv=0.1),
        # case 2: partial IK and centering fall, centering rotates most; hybrid follows
        (2, "partial-ik"): _run(2, "partial-ik", rms=8 * MM, fell=True, slip=2 * MM, rot=0.1),
        (2, "centering"): _run(
            2, "centering", rms=9 * MM, fell=True, slip=3 * MM, rot=0.3, zmp=30 * MM
        ),
        (2, "hybrid"): _run(2, "hybrid", rms=4 * MM, rot=0.05, zmp=10 * MM),
        # case 3: partial IK at its joint limits; centering slips and topples; hybrid least slip
        (3, "partial-ik"): _run(3, "partial-ik", rms=9 * MM, slip=1 * MM, limits=0.3),
        (3, "centering"): _run(3, "centering", rms=7 * MM, fell=True, slip=5 * MM),
        (3, "hybrid"): _run(3, "hybrid", rms=4 * MM, slip=0.4 * MM, rot=0.005, inv=0.05),
        # case 4: every controller in a limit zone a good part of the time
        (4, "partial-ik"): _run(4, "partial-ik", rms=9 * MM, limits=0.5, slip=1 * MM),
        (4, "centering"): _run(4, "centering", rms=8 * MM, limits=0.5, slip=2 * MM),
        (4, "hybrid"): _run(
            4, "hybrid", rms=5 * MM, limits=0.5, slip=0.4 * MM, rot=0.005, inv=0.05
        ),
    }


def _verdicts(runs) -> dict[tuple[str, str], str]:
    return {(c.case, c.claim): c.verdict for c in report.claim_checks(runs)}


def _find(verdicts, case: str, words: str) -> str:
    (key,) = [k for k in verdicts if k[0] == case and words in k[1]]
    return verdicts[key]


def test_the_paper_scenario_reproduces_every_claim():
    checks = report.claim_checks(paper_runs())
    assert len(checks) == 14
    bad = [(c.case, c.claim, c.measured) for c in checks if c.verdict != "reproduced"]
    assert not bad, bad
    assert {c.case for c in checks} == {"1", "2", "3", "4", "all"}
    assert all(c.rule and c.measured and c.figure for c in checks)


def test_a_robot_that_does_nothing_the_paper_says_reproduces_nothing_in_full():
    """Every controller equal: ties go to the hybrid in the "lowest" rules (<=), but nothing that
    needs a fall, a ratio or a limit zone holds."""
    runs = {(n, c): _run(n, c, rms=5 * MM) for n in (1, 2, 3, 4) for c in CONTROLLERS}
    v = _verdicts(runs)
    assert _find(v, "1", "hybrid very good") == "reproduced"  # completes and ties for lowest
    assert _find(v, "2", "cannot follow") == "not reproduced"
    assert _find(v, "2", "flips over") == "not reproduced"
    assert _find(v, "2", "only one") == "not reproduced"
    assert _find(v, "2", "ZMP") == "not reproduced"
    assert _find(v, "3", "joint limits are reached") == "not reproduced"
    assert _find(v, "3", "topples") == "not reproduced"
    assert _find(v, "4", "joint limits") == "not reproduced"


# (case, words of the claim, change to the paper runs, expected verdict)
BREAKS = [
    ("1", "hybrid very good", {(1, "hybrid"): dict(rms=3 * MM, fell=True)}, "partly"),
    ("1", "hybrid very good", {(1, "hybrid"): dict(rms=4.5 * MM, fell=True)}, "partly"),
    ("1", "hybrid very good", {(1, "hybrid"): dict(rms=7 * MM)}, "not reproduced"),
    ("1", "reasonably good", {(1, "partial-ik"): dict(rms=4 * MM, fell=True)}, "partly"),
    ("1", "reasonably good", {(1, "centering"): dict(rms=6 * MM, slip=0.2 * MM)}, "not reproduced"),
    ("2", "cannot follow", {(2, "hybrid"): dict(rms=4 * MM, fell=True)}, "partly"),
    ("2", "cannot follow", {(2, "partial-ik"): dict(rms=5 * MM)}, "not reproduced"),
    ("2", "cannot follow", {(2, "partial-ik"): dict(rms=8 * MM, rot=0.1)}, "reproduced"),
    ("2", "flips over", {(2, "centering"): dict(rms=9 * MM, fell=True, rot=0.07)}, "partly"),
    ("2", "flips over", {(2, "centering"): dict(rms=9 * MM, rot=0.3)}, "not reproduced"),
    ("2", "only one", {(2, "centering"): dict(rms=9 * MM)}, "partly"),
    ("2", "only one", {(2, "hybrid"): dict(rms=10 * MM, fell=True)}, "not reproduced"),
    ("2", "ZMP", {(2, "hybrid"): dict(rms=4 * MM, zmp=25 * MM)}, "partly"),
    ("2", "ZMP", {(2, "hybrid"): dict(rms=4 * MM, rot=0.05, zmp=15 * MM)}, "reproduced"),
    (
        "3",
        "minimises twisting",
        {(3, "hybrid"): dict(rms=4 * MM, slip=1 * MM, fell=True)},
        "partly",
    ),
    ("2", "ZMP", {(2, "hybrid"): dict(rms=4 * MM, zmp=40 * MM)}, "not reproduced"),
    ("3", "joint limits are reached", {(3, "partial-ik"): dict(rms=9 * MM)}, "partly"),
    (
        "3",
        "joint limits are reached",
        {(3, "partial-ik"): dict(rms=5 * MM, limits=0.3)},
        "not reproduced",
    ),
    ("3", "topples", {(3, "centering"): dict(rms=7 * MM, slip=5 * MM)}, "partly"),
    (
        "3",
        "topples",
        {(3, "centering"): dict(rms=7 * MM, fell=True, slip=0.1 * MM)},
        "not reproduced",
    ),
    (
        "3",
        "minimises twisting",
        {(3, "hybrid"): dict(rms=4 * MM, slip=0.4 * MM, fell=True)},
        "partly",
    ),
    ("3", "minimises twisting", {(3, "hybrid"): dict(rms=4 * MM, slip=2 * MM)}, "not reproduced"),
    ("4", "joint limits", {(4, "hybrid"): dict(rms=5 * MM, limits=0.05)}, "partly"),
    (
        "4",
        "joint limits",
        {(4, c): dict(rms=5 * MM, limits=0.0) for c in CONTROLLERS},
        "not reproduced",
    ),
    ("all", "least error", {(2, "hybrid"): dict(rms=10 * MM, rot=0.05, zmp=10 * MM)}, "partly"),
    (
        "all",
        "least error",
        {(n, "hybrid"): dict(rms=20 * MM) for n in (1, 2, 3, 4)},
        "not reproduced",
    ),
    ("all", "body rotation", {(1, "hybrid"): dict(rms=3 * MM, rot=0.5)}, "partly"),
    (
        "all",
        "body rotation",
        {(n, "hybrid"): dict(rms=3 * MM, rot=0.9) for n in (1, 2, 3, 4)},
        "not reproduced",
    ),
    ("all", "stance-foot slip", {(4, "hybrid"): dict(rms=5 * MM, slip=9 * MM)}, "partly"),
    (
        "all",
        "stance-foot slip",
        {(n, "hybrid"): dict(rms=3 * MM, slip=9 * MM) for n in (1, 2, 3, 4)},
        "not reproduced",
    ),
    ("all", "involvement", {(3, "hybrid"): dict(rms=4 * MM, inv=0.9)}, "partly"),
    (
        "all",
        "involvement",
        {(n, "hybrid"): dict(rms=4 * MM, inv=0.9) for n in (3, 4)},
        "not reproduced",
    ),
    ("all", "least error", {(4, "hybrid"): dict(rms=5 * MM, fell=True)}, "partly"),
]


def _verdict_after(change, case, words):
    """The verdict of claim (``case``, ``words``) on the paper scenario with ``change`` applied:
    ``{(case, controller): run fields}`` (case 4 runs keep their joint-limit share)."""
    runs = paper_runs()
    for (n, c), kw in change.items():
        keep = {"limits": 0.5} if n == 4 else {}
        keep.update(kw)
        runs[(n, c)] = _run(n, c, **keep)
    return _find(_verdicts(runs), case, words)


@pytest.mark.parametrize(("case", "words", "change", "expected"), BREAKS)
def test_each_claim_can_be_partly_or_not_reproduced(case, words, change, expected):
    assert _verdict_after(change, case, words) == expected


def test_measured_text_reports_the_numbers_the_rule_used():
    checks = {(c.case, c.claim): c for c in report.claim_checks(paper_runs())}
    first = next(c for k, c in checks.items() if k[0] == "1" and "hybrid very good" in k[1])
    assert "RMS 3.0 mm" in first.measured and "RMS 4.0 mm" in first.measured
    assert "completed" in first.measured
    falls = next(c for k, c in checks.items() if k[0] == "2" and "cannot follow" in k[1])
    assert "fell at" in falls.measured and "body tilt" in falls.measured
    limits = next(c for k, c in checks.items() if k[0] == "4")
    assert "50 %" in limits.measured


def test_missing_runs_are_refused():
    runs = paper_runs()
    del runs[(3, "hybrid")]
    with pytest.raises(ValueError, match=r"missing \[\(3, 'hybrid'\)\]"):
        report.claim_checks(runs)
    del runs[(1, "centering")]
    with pytest.raises(ValueError, match=r"missing \[\(1, 'centering'\), \(3, 'hybrid'\)\]"):
        report.claim_checks(runs)


def test_markdown_and_table_have_one_row_per_claim():
    checks = report.claim_checks(paper_runs())
    md = report.claims_markdown(checks).splitlines()
    assert md[0].startswith("| id | case | the paper |") and md[1].startswith("|---")
    assert len(md) == 2 + len(checks)
    assert all(row.count("**reproduced**") == 1 for row in md[2:])
    table = report.claims_table(checks)
    assert list(table.columns) == list(report.ClaimCheck._fields)
    assert len(table) == len(checks) and set(table["verdict"]) == {"reproduced"}


def test_load_runs_reads_the_saved_results(tmp_path):
    runs = paper_runs()
    for (n, c), r in runs.items():
        r.to_csv(tmp_path / f"case{n}_{c}.csv")
    loaded = report.load_runs(tmp_path)
    assert set(loaded) == set(runs)
    assert _verdicts(loaded) == _verdicts(runs)
    assert report.load_runs(tmp_path / "nowhere") == {}


# ------------------------------------------------------------------ the rules at their edges
H = 2.0**-8  # [m] 3.9 mm: binary-exact, so that 1.5 H and the RMS of a constant error are exact


@pytest.mark.parametrize(
    ("case", "words", "change", "expected"),
    [
        # "exceeds 1.5x" is strict: exactly 1.5x the hybrid's RMS is not enough
        ("2", "cannot follow", {(2, "partial-ik"): dict(rms=1.5 * H), (2, "hybrid"): dict(rms=H)},
         "not reproduced"),
        ("3", "joint limits are reached",
         {(3, "partial-ik"): dict(rms=1.5 * H, limits=0.3), (3, "hybrid"): dict(rms=H)},
         "not reproduced"),
        ("2", "ZMP", {(2, "centering"): dict(rms=9 * MM, fell=True, rot=0.3, zmp=1.5 * H),
                      (2, "hybrid"): dict(rms=4 * MM, rot=0.05, zmp=H)}, "partly"),
        ("2", "ZMP", {(2, "centering"): dict(rms=9 * MM, fell=True, rot=0.3, zmp=H),
                      (2, "hybrid"): dict(rms=4 * MM, rot=0.05, zmp=H)}, "not reproduced"),
        # "more body rotation than the others" is strict
        ("2", "flips over", {(2, "centering"): dict(rms=9 * MM, fell=True, rot=0.1, zmp=30 * MM)},
         "partly"),
        # "slip exceeds the hybrid's" is strict; "least slip" allows a tie
        ("3", "topples", {(3, "centering"): dict(rms=7 * MM, fell=True, slip=0.4 * MM)},
         "not reproduced"),
        ("3", "minimises twisting", {(3, "partial-ik"): dict(rms=9 * MM, slip=0.4 * MM,
                                                            limits=0.3)}, "reproduced"),
        ("1", "reasonably good", {(1, "centering"): dict(rms=6 * MM, slip=0.5 * MM)},
         "not reproduced"),
        ("1", "reasonably good", {(1, "centering"): dict(rms=3 * MM, slip=3 * MM)},
         "not reproduced"),
        # "a good part of the time" is more than 10 % for every controller
        ("4", "joint limits", {(4, "hybrid"): dict(rms=5 * MM, limits=0.1)}, "partly"),
        # case 1's "partly": within 1.5x of the best
        ("1", "hybrid very good", {(1, "hybrid"): dict(rms=6 * MM)}, "partly"),
        ("1", "hybrid very good", {(1, "partial-ik"): dict(rms=H),
                                   (1, "hybrid"): dict(rms=1.5 * H, fell=True)}, "partly"),
        ("1", "hybrid very good", {(1, "partial-ik"): dict(rms=H),
                                   (1, "hybrid"): dict(rms=1.5000001 * H)}, "not reproduced"),
    ],
)  # fmt: skip
def test_each_rule_at_its_boundary(case, words, change, expected):
    assert _verdict_after(change, case, words) == expected


def test_rms_is_ranked_over_the_window_every_run_covers():
    """Case 1 with partial IK falling half-way: the hybrid, accurate in the first half and poor
    in the second, has the lowest RMS over the common window though not over its own."""
    runs = paper_runs()
    h = runs[(1, "hybrid")]
    late = h.t > h.t[N // 2 - 1]
    actual = h.desired + np.array([1 * MM, 0.0, 0.0])
    actual[late] += np.array([20 * MM, 0.0, 0.0])
    runs[(1, "hybrid")] = dataclasses.replace(
        h, actual=actual, rms=report.rms_error(h.desired, actual)
    )
    runs[(1, "partial-ik")] = _run(1, "partial-ik", rms=4 * MM, fell=True, slip=1 * MM)
    assert runs[(1, "hybrid")].rms > runs[(1, "partial-ik")].rms
    t_end = report.common_window(*(runs[(1, c)] for c in CONTROLLERS))
    assert t_end == runs[(1, "partial-ik")].t[N // 2 - 1]
    assert report.rms_until(runs[(1, "hybrid")], t_end) == pytest.approx(1 * MM, rel=1e-12)
    v = _verdicts(runs)
    assert _find(v, "1", "hybrid very good") == "reproduced"
    first = next(c for c in report.claim_checks(runs) if c.case == "1")
    assert f"over 0–{t_end:.2f} s: partial-ik 4.0 mm, centering 6.0 mm, hybrid 1.0 mm" in (
        first.measured
    )
    # the overall "least error" claim ranks case 1 over the same window
    assert _find(v, "all", "least error") == "reproduced"


def test_rms_until_includes_the_sample_at_the_end_time():
    r = _run(3, "hybrid", rms=0.0)
    actual = r.desired.copy()
    actual[10] += np.array([0.0, 0.0, 1.0])  # [m] one sample off by 1 m
    r = dataclasses.replace(r, actual=actual)
    assert report.rms_until(r, float(r.t[10])) == pytest.approx(1.0 / math.sqrt(11), rel=1e-12)
    assert report.rms_until(r, float(r.t[9])) == 0.0
    assert report.rms_until(r, float(r.t[-1]) + 5.0) == pytest.approx(1 / math.sqrt(N), rel=1e-12)


def test_numbers_in_the_measured_text():
    runs = paper_runs()
    runs[(3, "centering")] = _run(3, "centering", rms=7 * MM, fell=True, slip=100 * MM)
    runs[(3, "partial-ik")] = _run(3, "partial-ik", rms=9 * MM, slip=1 * MM, limits=1.0)
    runs[(4, "hybrid")] = _run(4, "hybrid", rms=5 * MM, limits=1.0, slip=0.4 * MM, rot=0.005,
                               inv=0.05)  # fmt: skip
    checks = report.claim_checks(runs)
    topples = next(c for c in checks if c.case == "3" and "topples" in c.claim)
    assert "slip 100.0 mm" in topples.measured
    poor = next(c for c in checks if c.case == "3" and "joint limits" in c.claim)
    assert "time near a limit 100 %" in poor.measured
    limits = next(c for c in checks if c.case == "4")
    assert limits.measured == "partial-ik 50 %, centering 50 %, hybrid 100 %"
    overall = [c for c in checks if c.case == "all"]
    assert [c.measured.split(";")[0] for c in overall] == [
        "lowest in cases [1, 2, 3, 4] of [1, 2, 3, 4]"
    ] * 3 + ["lowest in cases [3, 4] of [3, 4]"]
    assert all("; hybrid completes [1, 2, 3, 4]; case 1: margin" in c.measured for c in overall[:3])
    runs = {k: _run(*k, rms=5 * MM, rot=0.2 if k[1] == "hybrid" else 0.1) for k in runs}
    rot = next(c for c in report.claim_checks(runs) if c.case == "all" and "rotation" in c.claim)
    assert rot.measured.startswith("lowest in cases none of [1, 2, 3, 4]")


# The claims table's fixed columns: what a reader of results/claims.md sees beside the numbers.
TABLE = [
    ("1", "hybrid very good, lowest RMS of the three (Fig. 1: 0.00311 m)",
     "hybrid completes and has the lowest RMS over the window all three cover", "fig1_case1"),
    ("1", "partial IK reasonably good; the centering appears to interfere",
     "partial IK completes; centering's RMS (common window) and slip exceed the hybrid's",
     "fig1_case1"),
    ("2", "partial IK cannot follow at the speed given",
     "partial IK falls or its RMS exceeds 1.5× the hybrid's, while the hybrid completes",
     "fig2_case2"),
    ("2", "centering rotates forward and flips over",
     "centering falls, with more body rotation than the others", "fig2_case2"),
    ("2", "hybrid is the only one that follows even somewhat closely",
     "hybrid completes while the other two fall", "fig2_case2"),
    ("2", "ZMP strays far from the COM projection with centering, stays close with hybrid",
     "largest ZMP–COM distance (before any fall): centering > hybrid", "fig3_zmp_case2"),
    ("3", "partial IK poor because joint limits are reached",
     "partial IK's RMS exceeds 1.5× the hybrid's and some joint enters its limit zone",
     "fig4_case3"),
    ("3", "centering: rapid twisting, loses footing and topples",
     "centering falls; its stance slip exceeds the hybrid's", "fig4_case3"),
    ("3", "hybrid minimises twisting and tracks reasonably",
     "hybrid completes with the least slip of the three", "fig4_case3"),
    ("4", "joint limits play a large role",
     "every controller spends time in some joint's limit zone (holds by construction: the case "
     "is sized beyond the leg's reach, and the preparation already leaves the FR hip roll "
     "0.13 rad from its limit)", "fig5_case4"),
    ("all", "hybrid least error on all four tests",
     "hybrid's rms is the lowest of the three, case by case (RMS over the window all three cover)",
     "results/summary.md"),
    ("all", "hybrid minimises body rotation",
     "hybrid's body_rotation is the lowest of the three, case by case", "results/summary.md"),
    ("all", "hybrid minimises twisting of the stance legs (stance-foot slip)",
     "hybrid's slip is the lowest of the three, case by case", "results/summary.md"),
    ("all", "hybrid minimises whole-body involvement in a swing-leg task",
     "hybrid's involvement is the lowest of the three, case by case (swing-leg cases 3-4)",
     "results/summary.md"),
]  # fmt: skip


def test_the_claims_table_text():
    """The claims and rules as the table prints them (a rewording is a change of the report)."""
    got = [(c.case, c.claim, c.rule, c.figure) for c in report.claim_checks(paper_runs())]
    assert got == TABLE
    first = report.claim_checks(paper_runs())[0]
    assert first.measured.endswith("(paper's Fig. 1, same order: "
                                   + ", ".join(f"{1000 * v:.1f} mm" for v in PAPER_FIG1_RMS)
                                   + ")")  # fmt: skip
    assert "; centering RMS 6.0 mm, completed; hybrid" in first.measured


# ------------------------------------------------------------------ margins and spreads (issue 18)
def test_margins_are_the_ranking_differences_in_the_claims_unit():
    runs = paper_runs()
    m = report.claim_margins(runs)
    checks = {c.claim_id: c for c in report.claim_checks(runs)}
    assert list(checks) == list(report.CLAIM_IDS)
    # case 1: best other RMS minus the hybrid's, in mm (paper scenario: 4.0 and 3.0 mm... )
    p, c, h = runs[(1, "partial-ik")], runs[(1, "centering")], runs[(1, "hybrid")]
    assert m["c1-hybrid-lowest-rms"] == pytest.approx(1000 * (min(p.rms, c.rms) - h.rms))
    assert checks["c1-hybrid-lowest-rms"].unit == "mm"
    assert checks["c2-centering-flips"].unit == "rad"
    assert math.isnan(checks["c4-joint-limits"].margin) and checks["c4-joint-limits"].unit == ""
    # a claim over every case: its margin is the smallest of its cases'
    per_case = [m[f"all-least-slip:{n}"] for n in (1, 2, 3, 4)]
    assert m["all-least-slip"] == min(per_case)
    assert all(math.isnan(c.spread) for c in checks.values())  # no ensemble given


def test_a_margin_inside_the_spread_is_indistinguishable():
    """Corrected rule (issue 18): where the ranking decides the verdict and |margin| <= spread,
    the verdict is "indistinguishable"; a spread below |margin| keeps the rule's verdict; a
    claim whose verdict the ranking does not decide keeps it whatever the spread."""
    runs = paper_runs()
    m = report.claim_margins(runs)
    key = "c1-hybrid-lowest-rms"
    wide = {key: abs(m[key]) * 1.01}
    narrow = {key: abs(m[key]) * 0.99}
    assert _by_id(report.claim_checks(runs, wide))[key].verdict == "indistinguishable"
    assert _by_id(report.claim_checks(runs, narrow))[key].verdict == "reproduced"
    # the ZMP claim holds by its 1.5x threshold; a huge spread makes it indistinguishable, but
    # the case-2 flip claim (centering must fall: here it does not) stays "not reproduced"
    runs[(2, "centering")] = _run(2, "centering", rms=9 * MM, rot=0.3)
    huge = dict.fromkeys(m, 1e9)
    checks = _by_id(report.claim_checks(runs, huge))
    assert checks["c2-zmp-strays"].verdict == "indistinguishable"
    assert checks["c2-centering-flips"].verdict == "not reproduced"
    assert checks["c4-joint-limits"].verdict == "reproduced"  # ranks nothing


def test_an_overall_claim_counts_only_the_cases_its_margin_survives():
    runs = paper_runs()
    m = report.claim_margins(runs)
    key = "all-least-error"
    spreads = {f"{key}:{n}": 0.0 for n in (1, 2, 3, 4)}
    assert _by_id(report.claim_checks(runs, spreads))[key].verdict == "reproduced"
    spreads[f"{key}:2"] = abs(m[f"{key}:2"]) + 1.0  # case 2 too close to call
    check = _by_id(report.claim_checks(runs, spreads))[key]
    assert check.verdict == "partly" and "too close to call in [2]" in check.measured
    every = {f"{key}:{n}": abs(m[f"{key}:{n}"]) + 1.0 for n in (1, 2, 3, 4)}
    assert _by_id(report.claim_checks(runs, every))[key].verdict == "indistinguishable"


def _by_id(checks):
    return {c.claim_id: c for c in checks}
