"""The claim map's pieces (issue 17): the space, continuous foot radius, shared preparations, the
per-robot claim rules against ``wbj.report.claim_checks``, the Morris design and the spec hooks.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from wbj import simulate
from wbj.cases import PAPER_CONTROLLERS, paper_case
from wbj.controllers import DEFAULT_GAINS
from wbj.experiments.claim_map import claims as claim_rules
from wbj.experiments.claim_map.design import design, design_options, morris_points
from wbj.experiments.claim_map.shared import SharedRun, robot_rows, run_shared
from wbj.experiments.claim_map.space import (
    PARAMETER_NAMES,
    RIGID_FROM,
    SPACE,
    robot_inputs,
)
from wbj.experiments.study.spec import study_from_mapping
from wbj.protocol import Protocol
from wbj.report import CLAIM_IDS, claim_checks
from wbj.sim import World
from wbj.sim.config import DEFAULT_CONFIG, SimConfig

SHORT = Protocol(max_case_time=0.3)


def _number(run: SharedRun) -> int:
    return int(run.case.name.removeprefix("case"))


def _unit(**overrides: float) -> dict[str, float]:
    point = dict.fromkeys(PARAMETER_NAMES, 0.5)
    point.update(overrides)
    return point


# ---------------------------------------------------------------------------- the space
def test_space_maps_the_ends_of_every_range() -> None:
    for p in SPACE:
        assert math.isclose(p.value(0.0), p.low) and math.isclose(p.value(1.0), p.high)
        assert p.reason, p.name
    mid = SPACE[PARAMETER_NAMES.index("servo_bandwidth")].value(0.5)
    assert math.isclose(mid, math.sqrt(5.0 * 400.0))  # log-uniform: geometric mean


def test_robot_inputs_rigid_and_pd_families() -> None:
    rigid = robot_inputs(_unit(servo_static_stiffness=1.0))
    assert rigid.sim["servo"] == "position" and "servo_stiffness" not in rigid.sim
    assert rigid.sim["servo_delay"] == pytest.approx(0.020)
    soft = robot_inputs(_unit(servo_static_stiffness=0.0))
    assert soft.sim["servo"] == "pd" and soft.sim["servo_delay"] == 0.0
    assert soft.sim["servo_stiffness"] == (10.0,) * 12
    assert soft.values["servo_static_stiffness"] < RIGID_FROM
    for inputs in (rigid, soft):  # every field is the simulator's own and accepted by it
        SimConfig(**inputs.sim)
        assert set(inputs.gains) == {"K_com", "K_swing", "K_rot"}


def test_ground_damping_ratio_one_is_the_default_damper() -> None:
    u = (math.log(7000.0) - math.log(1e3)) / (math.log(1e5) - math.log(1e3))
    ratio_one = (1.0 - 0.3) / (1.5 - 0.3)
    sim = robot_inputs(_unit(contact_stiffness=u, ground_damping_ratio=ratio_one)).sim
    assert sim["contact_stiffness"] == pytest.approx(7000.0)
    assert sim["contact_damping"] == pytest.approx(DEFAULT_CONFIG.contact_damping, rel=0.01)


def test_robot_inputs_refuses_a_bad_point() -> None:
    with pytest.raises(ValueError, match="missing"):
        robot_inputs({"servo_bandwidth": 0.5})
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        robot_inputs(_unit(task_gain=1.5))


# ---------------------------------------------------------------------------- foot radius
@pytest.mark.parametrize("radius", [0.004, 0.011])
def test_continuous_foot_radius_stands_on_its_spheres(radius: float) -> None:
    with World(SimConfig(foot_radius_m=radius)) as world:
        feet = world.settle(0.2).foot_world
    # the foot centres stand one radius (plus the ground spring's ~1 mm) above the ground
    assert np.all(np.abs(feet[:, 2] - radius) < 1.5e-3)


def test_foot_radius_is_checked() -> None:
    with pytest.raises(ValueError, match="foot_radius_m"):
        SimConfig(foot_radius_m=0.0)
    with pytest.raises(ValueError, match="foot_radius_m"):
        SimConfig(foot_radius_m=0.05)


# ---------------------------------------------------------------------------- shared runs
@pytest.fixture(scope="module")
def twelve() -> tuple[list[SharedRun], list]:
    """Every paper case with every paper controller, cut to 0.3 s, sharing preparations."""
    runs = [SharedRun(paper_case(n), c) for n in (1, 2, 3, 4) for c in PAPER_CONTROLLERS]
    return runs, run_shared(runs, DEFAULT_CONFIG, DEFAULT_GAINS, SHORT)


def test_every_controller_starts_from_the_same_prepared_state(twelve) -> None:
    runs, results = twelve
    for n in (1, 2, 3, 4):
        starts = [r.q_a[0] for s, r in zip(runs, results, strict=True) if _number(s) == n]
        assert all(np.array_equal(starts[0], q) for q in starts[1:])


def test_shared_preparation_agrees_with_simulate(twelve) -> None:
    runs, results = twelve
    for s, r in list(zip(runs, results, strict=True))[:6]:  # cases 1 and 2
        alone = simulate(s.case, s.controller, protocol=SHORT)
        assert r.fell == alone.fell
        # restore drops the contact solver's warm start: equal to the solver's tolerance
        assert abs(r.rms - alone.rms) <= 0.05 * alone.rms + 2e-5, (s.case.name, s.controller)


def test_robot_rules_match_the_report(twelve) -> None:
    runs, results = twelve
    rows = robot_rows(results, [_number(s) for s in runs], DEFAULT_GAINS.d_lim)
    by_run = {(_number(s), s.controller): row for s, row in zip(runs, rows, strict=True)}
    mine = claim_rules.robot_verdicts(by_run)
    report = {
        c.claim_id: c
        for c in claim_checks(
            {(_number(s), s.controller): r for s, r in zip(runs, results, strict=True)}
        )
    }
    assert list(mine) == list(CLAIM_IDS)
    for claim_id, verdict in mine.items():
        assert verdict == report[claim_id].verdict, claim_id
        assert claim_rules.claim_texts()[claim_id] == report[claim_id].claim


def test_a_failed_run_leaves_its_claims_undecided(twelve) -> None:
    runs, results = twelve
    rows = robot_rows(results, [_number(s) for s in runs], DEFAULT_GAINS.d_lim)
    by_run = {(_number(s), s.controller): row for s, row in zip(runs, rows, strict=True)}
    by_run[(2, "hybrid")] = {"error": "RuntimeError: crashed", "rms_m": float("nan")}
    verdicts = claim_rules.robot_verdicts(by_run)
    assert verdicts["c2-zmp-strays"] is None and verdicts["all-least-error"] is None
    assert verdicts["c1-hybrid-lowest-rms"] is not None


def test_a_run_that_fell_in_its_preparation_reproduces_nothing_it_reads(twelve) -> None:
    runs, results = twelve
    rows = robot_rows(results, [_number(s) for s in runs], DEFAULT_GAINS.d_lim)
    by_run = {(_number(s), s.controller): dict(row) for s, row in zip(runs, rows, strict=True)}
    before = claim_rules.robot_verdicts(by_run)
    by_run[(3, "centering")].update(fell=True, fall_time_s=0.0, rms_m=0.0)  # fell before t = 0
    verdicts = claim_rules.robot_verdicts(by_run)
    assert claim_rules.fell_in_preparation(by_run[(3, "centering")])
    assert not claim_rules.fell_in_preparation(by_run[(3, "hybrid")])
    for claim_id in ("c3-centering-topples", "c3-hybrid-least-twist", "all-least-slip"):
        assert verdicts[claim_id] == "not reproduced", claim_id
    assert verdicts["c1-hybrid-lowest-rms"] == before["c1-hybrid-lowest-rms"]


# ---------------------------------------------------------------------------- design, spec
def test_morris_design_is_a_prefix_of_a_longer_one() -> None:
    short, longer = morris_points(3, 8, 17), morris_points(7, 8, 17)
    assert short.shape == (3 * (len(SPACE) + 1), len(SPACE))
    assert np.array_equal(short, longer[: len(short)])
    steps = np.count_nonzero(np.diff(short[: len(SPACE) + 1], axis=0), axis=1)
    assert np.all(steps == 1)  # a trajectory moves one coordinate at a time


def test_design_runs_every_case_and_case4_on_a_subset() -> None:
    runs = design({"trajectories": 2, "levels": 4, "seed": 1, "case4_trajectories": 1})
    d1 = len(SPACE) + 1
    assert len(runs) == 2 * d1 * 3 * 3 + d1 * 3
    assert {r.kind for r in runs} == {"robot"}
    case4 = {dict(r.labels)["robot"] for r in runs if r.target == 4}
    assert case4 == set(range(d1))


@pytest.mark.parametrize("bad, match", [
    ({"levels": 5}, "even"), ({"cases": [4]}, "cases"), ({"nope": 1}, "unknown"),
    ({"trajectories": 1, "case4_trajectories": 2}, "exceeds"), ({"max_case_time": -1}, "max_case"),
])  # fmt: skip
def test_design_refuses_bad_tables(bad: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        design_options(bad)


def test_spec_with_design_and_report() -> None:
    table = {"function": "wbj.experiments.claim_map.design:design", "trajectories": 1,
             "levels": 4, "max_case_time": 0.3}  # fmt: skip
    study = study_from_mapping({"name": "x", "design": table,
                                "report": {"function": "wbj.experiments.claim_map.report:write",
                                           "figures": ""}})  # fmt: skip
    assert len(study.runs) == (len(SPACE) + 1) * 9
    assert dict(study.report)["figures"] == ""
    with pytest.raises(ValueError, match="remove"):
        study_from_mapping({"design": table, "cases": [1]})
    with pytest.raises(ValueError, match=r"design\.function"):
        study_from_mapping({"design": {"trajectories": 1}})
    with pytest.raises(ValueError, match=r"report\.function"):
        study_from_mapping({"design": table, "report": {"figures": ""}})
