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
    ("1", "hybrid very good", {(1, "hybrid"): dict(rms=4.5 * MM, fell=True)}, "not reproduced"),
    ("1", "hybrid very good", {(1, "hybrid"): dict(rms=7 * MM)}, "not reproduced"),
    ("1", "reasonably good", {(1, "partial-ik"): dict(rms=4 * MM, fell=True)}, "partly"),
    ("1", "reasonably good", {(1, "centering"): dict(rms=6 * MM, slip=0.2 * MM)}, "not reproduced"),
    ("2", "cannot follow", {(2, "hybrid"): dict(rms=4 * MM, fell=True)}, "partly"),
    ("2", "cannot follow", {(2, "partial-ik"): dict(rms=5 * MM)}, "not reproduced"),
    ("2", "cannot follow", {(2, "partial-ik"): dict(rms=8 * MM, rot=0.1)}, "reproduced"),
    (
        "2",
        "flips over",
        {(2, "centering"): dict(rms=9 * MM, fell=True, rot=0.07)},
        "not reproduced",
    ),  # a fall, but the ranking fails
    ("2", "flips over", {(2, "centering"): dict(rms=9 * MM, rot=0.3)}, "partly"),  # no fall
    ("2", "only one", {(2, "centering"): dict(rms=9 * MM)}, "partly"),
    ("2", "only one", {(2, "hybrid"): dict(rms=10 * MM, fell=True)}, "not reproduced"),
    ("2", "ZMP", {(2, "hybrid"): dict(rms=4 * MM, zmp=25 * MM)}, "not reproduced"),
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
    # one case lost on every sample refutes "on all four tests"
    (
        "all",
        "least error",
        {(2, "hybrid"): dict(rms=10 * MM, rot=0.05, zmp=10 * MM)},
        "not reproduced",
    ),
    (
        "all",
        "least error",
        {(n, "hybrid"): dict(rms=20 * MM) for n in (1, 2, 3, 4)},
        "not reproduced",
    ),
    ("all", "body rotation", {(1, "hybrid"): dict(rms=3 * MM, rot=0.5)}, "not reproduced"),
    (
        "all",
        "body rotation",
        {(n, "hybrid"): dict(rms=3 * MM, rot=0.9) for n in (1, 2, 3, 4)},
        "not reproduced",
    ),
    ("all", "stance-foot slip", {(4, "hybrid"): dict(rms=5 * MM, slip=9 * MM)}, "not reproduced"),
    (
        "all",
        "stance-foot slip",
        {(n, "hybrid"): dict(rms=3 * MM, slip=9 * MM) for n in (1, 2, 3, 4)},
        "not reproduced",
    ),
    ("all", "involvement", {(3, "hybrid"): dict(rms=4 * MM, inv=0.9)}, "not reproduced"),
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
        # "exceeds 1.5x" is strict: exactly 1.5x the hybrid's RMS is a tie, too close to call
        ("2", "cannot follow", {(2, "partial-ik"): dict(rms=1.5 * H), (2, "hybrid"): dict(rms=H)},
         "indistinguishable"),
        ("3", "joint limits are reached",
         {(3, "partial-ik"): dict(rms=1.5 * H, limits=0.3), (3, "hybrid"): dict(rms=H)},
         "indistinguishable"),
        ("2", "ZMP", {(2, "centering"): dict(rms=9 * MM, fell=True, rot=0.3, zmp=1.5 * H),
                      (2, "hybrid"): dict(rms=4 * MM, rot=0.05, zmp=H)}, "indistinguishable"),
        ("2", "ZMP", {(2, "centering"): dict(rms=9 * MM, fell=True, rot=0.3, zmp=H),
                      (2, "hybrid"): dict(rms=4 * MM, rot=0.05, zmp=H)}, "not reproduced"),
        # "more body rotation than the others" is strict: a tie, with the fall, is undecided
        ("2", "flips over", {(2, "centering"): dict(rms=9 * MM, fell=True, rot=0.1, zmp=30 * MM)},
         "indistinguishable"),
        # "slip exceeds the hybrid's" is strict; "least slip" allows a tie
        ("3", "topples", {(3, "centering"): dict(rms=7 * MM, fell=True, slip=0.4 * MM)},
         "indistinguishable"),
        ("3", "minimises twisting", {(3, "partial-ik"): dict(rms=9 * MM, slip=0.4 * MM,
                                                            limits=0.3)}, "reproduced"),
        ("1", "reasonably good", {(1, "centering"): dict(rms=6 * MM, slip=0.5 * MM)},
         "indistinguishable"),
        ("1", "reasonably good", {(1, "centering"): dict(rms=3 * MM, slip=3 * MM)},
         "indistinguishable"),
        ("1", "reasonably good", {(1, "centering"): dict(rms=3 * MM - H / 64, slip=3 * MM)},
         "not reproduced"),
        # "a good part of the time" is more than 10 % for every controller
        ("4", "joint limits", {(4, "hybrid"): dict(rms=5 * MM, limits=0.1)}, "partly"),
        # case 1: the hybrid above the best of the others is a loss, whatever its ratio
        ("1", "hybrid very good", {(1, "hybrid"): dict(rms=6 * MM)}, "not reproduced"),
        ("1", "hybrid very good", {(1, "partial-ik"): dict(rms=H),
                                   (1, "hybrid"): dict(rms=1.5 * H, fell=True)}, "not reproduced"),
        ("1", "hybrid very good", {(1, "partial-ik"): dict(rms=H),
                                   (1, "hybrid"): dict(rms=H, fell=True)}, "partly"),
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
        "reproduced in cases [1, 2, 3, 4]"
    ] * 3 + ["reproduced in cases [3, 4]"]
    assert all("; hybrid completes [1, 2, 3, 4]; case 1: margin" in c.measured for c in overall[:3])
    runs = {k: _run(*k, rms=5 * MM, rot=0.2 if k[1] == "hybrid" else 0.1) for k in runs}
    rot = next(c for c in report.claim_checks(runs) if c.case == "all" and "rotation" in c.claim)
    assert rot.measured.startswith("not reproduced in cases [1, 2, 3, 4]")
    assert rot.verdict == "not reproduced"


# The claims table's fixed columns: what a reader of results/claims.md sees beside the numbers.
TABLE = [
    ("1", "hybrid very good, lowest RMS of the three (Fig. 1: 0.00311 m)",
     "ranking: the hybrid's RMS is the lowest of the three over the window all three cover; "
     "condition: the hybrid completes", "fig1_case1"),
    ("1", "partial IK reasonably good; the centering appears to interfere",
     "ranking: centering's RMS (common window) and slip exceed the hybrid's; condition: partial "
     "IK completes", "fig1_case1"),
    ("2", "partial IK cannot follow at the speed given",
     "ranking: partial IK's RMS exceeds 1.5× the hybrid's; condition: the hybrid completes",
     "fig2_case2"),
    ("2", "centering rotates forward and flips over",
     "ranking: centering's body rotation exceeds the other two's; condition: centering falls",
     "fig2_case2"),
    ("2", "hybrid is the only one that follows even somewhat closely",
     "ranking: the hybrid's RMS is below the other two's; condition: the hybrid completes while "
     "the other two fall", "fig2_case2"),
    ("2", "ZMP strays far from the COM projection with centering, stays close with hybrid",
     "ranking: centering's largest ZMP–COM distance (before any fall) exceeds 1.5× the hybrid's; "
     "no condition", "fig3_zmp_case2"),
    ("3", "partial IK poor because joint limits are reached",
     "ranking: partial IK's RMS exceeds 1.5× the hybrid's; condition: some joint of partial IK "
     "enters its limit zone", "fig4_case3"),
    ("3", "centering: rapid twisting, loses footing and topples",
     "ranking: centering's stance slip exceeds the hybrid's; condition: centering falls",
     "fig4_case3"),
    ("3", "hybrid minimises twisting and tracks reasonably",
     "ranking: the hybrid's slip is the least of the three; condition: the hybrid completes",
     "fig4_case3"),
    ("4", "joint limits play a large role",
     "condition: every controller spends over 10 % of the case in some joint's limit zone "
     "('partly': some controller enters one; holds by construction: the case is sized beyond the "
     "leg's reach, and the preparation already leaves the FR hip roll 0.13 rad from its limit)",
     "fig5_case4"),
    ("all", "hybrid least error on all four tests",
     "case by case: ranking: the hybrid's rms is the lowest of the three (RMS over the window all "
     "three cover); condition: the hybrid completes the case", "results/summary.md"),
    ("all", "hybrid minimises body rotation",
     "case by case: ranking: the hybrid's body_rotation is the lowest of the three; condition: "
     "the hybrid completes the case", "results/summary.md"),
    ("all", "hybrid minimises twisting of the stance legs (stance-foot slip)",
     "case by case: ranking: the hybrid's slip is the lowest of the three; condition: the hybrid "
     "completes the case", "results/summary.md"),
    ("all", "hybrid minimises whole-body involvement in a swing-leg task",
     "case by case: ranking: the hybrid's involvement is the lowest of the three; condition: the "
     "hybrid completes the case (swing-leg cases 3-4)", "results/summary.md"),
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


# ------------------------------------------------------------------ the sign rule (issue 26)
def test_margins_are_the_ranking_differences_in_the_claims_unit():
    runs = paper_runs()
    m = report.claim_margins(runs)
    checks = {c.claim_id: c for c in report.claim_checks(runs)}
    assert list(checks) == list(report.CLAIM_IDS)
    p, c, h = runs[(1, "partial-ik")], runs[(1, "centering")], runs[(1, "hybrid")]
    assert m["c1-hybrid-lowest-rms"] == pytest.approx(1000 * (min(p.rms, c.rms) - h.rms))
    assert checks["c1-hybrid-lowest-rms"].unit == "mm"
    assert checks["c2-centering-flips"].unit == "rad"
    assert math.isnan(checks["c4-joint-limits"].margin) and checks["c4-joint-limits"].unit == ""
    # a claim over every case: its margin is the smallest of its cases'
    per_case = [m[f"all-least-slip:{n}"] for n in (1, 2, 3, 4)]
    assert m["all-least-slip"] == min(per_case)
    # no ensemble: the evidence is the one robot, low = high = margin
    for check in checks.values():
        assert check.n_samples == 1
        if not math.isnan(check.margin):
            assert check.margin_low == check.margin_high == check.margin
    assert checks["c2-zmp-strays"].condition == ""
    assert checks["c2-centering-flips"].condition == "holds"


def _ensemble(runs_per_sample):
    """The ``ensemble`` argument of claim_checks from a list of other robots' runs."""
    evidence = [report.claim_evidence(r) for r in runs_per_sample]
    return {k: [e[k] for e in evidence] for k in evidence[0]}


def _with(runs, change):
    out = dict(runs)
    for (n, c), kw in change.items():
        keep = {"limits": 0.5} if n == 4 else {}
        keep.update(kw)
        out[(n, c)] = _run(n, c, **keep)
    return out


@pytest.mark.parametrize(
    ("others", "expected", "condition"),
    [
        # every sample on the paper's side: reproduced
        ([{(1, "hybrid"): dict(rms=3.5 * MM)}], "reproduced", "holds"),
        # one sample on the other side: the ranking straddles zero
        ([{(1, "hybrid"): dict(rms=4.5 * MM)}], "indistinguishable", "holds"),
        # a sample where the hybrid falls (ranking still the paper's): the condition is mixed
        ([{(1, "hybrid"): dict(rms=3 * MM, fell=True)}], "indistinguishable", "mixed"),
    ],
)  # fmt: skip
def test_the_sign_rule_over_the_ensemble(others, expected, condition):
    runs = paper_runs()
    ensemble = _ensemble([_with(runs, change) for change in others])
    check = _by_id(report.claim_checks(runs, ensemble))["c1-hybrid-lowest-rms"]
    assert (check.verdict, check.condition, check.n_samples) == (expected, condition, 2)
    margins = [report.claim_margins(runs)["c1-hybrid-lowest-rms"],
               *(e.margin for e in ensemble["c1-hybrid-lowest-rms"])]  # fmt: skip
    assert (check.margin_low, check.margin_high) == (min(margins), max(margins))


def test_the_sign_rule_branches():
    E = report.Evidence
    v = report.sign_verdict
    assert v([E(1.0, True), E(2.0, True)]).verdict == "reproduced"
    assert v([E(1.0, None), E(2.0, None)]).verdict == "reproduced"  # no event
    assert v([E(1.0, False), E(2.0, False)]).verdict == "partly"
    assert v([E(-1.0, True), E(-2.0, True)]).verdict == "not reproduced"  # robust loss
    assert v([E(-1.0, False), E(1.0, False)]).verdict == "not reproduced"  # fails, not robust
    assert v([E(-1.0, True), E(1.0, True)]).verdict == "indistinguishable"  # straddles
    assert v([E(1.0, True), E(1.0, False)]).verdict == "indistinguishable"  # mixed condition
    assert v([E(0.0, True)]).verdict == "indistinguishable"  # a strict tie
    assert v([E(0.0, True)], strict=False).verdict == "reproduced"  # a "lowest" tie
    assert v([E(-1.0, True), E(0.5, True)]).margin_low == -1.0
    with pytest.raises(ValueError, match="not a number"):
        v([E(math.nan, True)])
    with pytest.raises(ValueError, match="no evidence"):
        v([])
    with pytest.raises(ValueError, match="every robot or on none"):
        v([E(1.0, True), E(1.0, None)])


def test_a_favourable_change_is_not_uncertainty():
    """Issue 26, point 2: a robot that makes the paper's side stronger leaves the verdict."""
    runs = paper_runs()
    stronger = _with(runs, {(1, "hybrid"): dict(rms=0.5 * MM)})
    check = _by_id(report.claim_checks(runs, _ensemble([stronger])))["c1-hybrid-lowest-rms"]
    assert check.verdict == "reproduced" and check.margin_high > check.margin


def test_an_overall_claim_is_lost_by_one_robust_loss_beside_a_tie():
    runs = paper_runs()
    key = "all-least-error"
    assert _by_id(report.claim_checks(runs))[key].verdict == "reproduced"
    # case 2 straddles zero over the samples: too close to call
    tie = _with(runs, {(2, "hybrid"): dict(rms=8.5 * MM, rot=0.05, zmp=10 * MM)})
    check = _by_id(report.claim_checks(runs, _ensemble([tie])))[key]
    assert check.verdict == "indistinguishable" and "too close to call in cases [2]" in (
        check.measured
    )
    # and case 3 lost on every sample: a loss beside a tie refutes the claim
    lost = {(3, "hybrid"): dict(rms=9.5 * MM, slip=0.4 * MM, rot=0.005, inv=0.05)}
    check = _by_id(report.claim_checks(_with(runs, lost), _ensemble([_with(tie, lost)])))[key]
    assert check.verdict == "not reproduced" and "not reproduced in cases [3]" in check.measured
    assert check.margin_high < 0
    # the hybrid falling in one case (ranking kept): partly
    fell = _with(runs, {(4, "hybrid"): dict(rms=5 * MM, fell=True)})
    assert _by_id(report.claim_checks(fell, _ensemble([fell])))[key].verdict == "partly"


def test_an_event_that_never_happens_cannot_be_indistinguishable():
    """Issue 26, point 3: centering never falls in case 3 on any robot; the ranking straddles:
    not reproduced (the condition fails and the ranking does not hold robustly)."""
    runs = _with(paper_runs(), {(3, "centering"): dict(rms=7 * MM, slip=5 * MM)})
    other = _with(runs, {(3, "centering"): dict(rms=7 * MM, slip=0.1 * MM)})
    check = _by_id(report.claim_checks(runs, _ensemble([other])))["c3-centering-topples"]
    assert (check.verdict, check.condition) == ("not reproduced", "fails")
    robust = _with(runs, {(3, "centering"): dict(rms=7 * MM, slip=9 * MM)})
    check = _by_id(report.claim_checks(runs, _ensemble([robust])))["c3-centering-topples"]
    assert (check.verdict, check.condition) == ("partly", "fails")


def test_the_joint_limit_claim_over_the_ensemble():
    runs = paper_runs()
    some = _with(runs, {(4, "hybrid"): dict(rms=5 * MM, limits=0.05)})
    none = _with(runs, {(4, c): dict(rms=5 * MM, limits=0.0) for c in CONTROLLERS})
    checks = [_by_id(report.claim_checks(runs, _ensemble(o)))["c4-joint-limits"]
              for o in ([runs], [some], [none])]  # fmt: skip
    assert [(c.verdict, c.condition) for c in checks] == [
        ("reproduced", "holds"),
        ("partly", "mixed"),
        ("indistinguishable", "mixed"),
    ]


def test_a_bad_ensemble_is_refused():
    runs = paper_runs()
    ensemble = _ensemble([runs])
    with pytest.raises(ValueError, match="lacks the keys"):
        report.claim_checks(runs, {k: v for k, v in ensemble.items() if k != "c2-zmp-strays"})
    with pytest.raises(ValueError, match="one entry per sample"):
        report.claim_checks(runs, {**ensemble, "c2-zmp-strays": ensemble["c2-zmp-strays"] * 2})


def test_the_claims_table_has_the_contract_columns():
    table = report.claims_table(report.claim_checks(paper_runs()))
    contract = ["case", "claim_id", "claim", "rule", "measured", "margin", "margin_low",
                "margin_high", "condition", "verdict", "figure"]  # fmt: skip
    assert list(table.columns)[: len(contract)] == contract


def _by_id(checks):
    return {c.claim_id: c for c in checks}
