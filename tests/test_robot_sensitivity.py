"""The sensitivity of a robot's verdicts to its unpublished numbers (issue 28): the design's
runs, the variants' robots, the kind's checks. The runs themselves: ``results/robots/solo12/
sensitivity.md`` (``python -m wbj study studies/solo12_sensitivity.toml``)."""

from __future__ import annotations

import numpy as np
import pytest

from wbj.experiments import robot_sensitivity as rs
from wbj.experiments.study import Run, load_study
from wbj.robots.scales import scales


def test_the_design_runs_the_reference_and_each_variant():
    study = load_study("studies/solo12_sensitivity.toml")
    runs = study.runs
    assert len(runs) == 12 + 6 * 6 and {r.robot for r in runs} == {"solo12"}
    labels = [dict(r.labels)["variant"] for r in runs]
    assert labels.count("published") == 12
    for v in rs.variants()[1:]:
        mine = [r for r, label in zip(runs, labels, strict=True) if label == v.label]
        assert sorted((r.target, r.controller) for r in mine) == sorted(
            (n, c) for n in (1, 2, 3) for c in ("partial-ik", "hybrid")
        )
    servo = [r for r in runs if dict(r.labels)["variant"] == "servo_bandwidth ×0.5"]
    assert all(r.sim_config().servo_bandwidth == 50.0 for r in servo)  # LittleDog-relative


def test_a_variant_robot_changes_only_its_number():
    base = rs.variant_robot("solo12")
    slow = rs.variant_robot("solo12", velocity_factor=0.5)
    narrow = rs.variant_robot("solo12", range_factor=0.5)
    assert np.allclose(scales(slow).velocity_limit, 0.5 * scales(base).velocity_limit)
    assert np.array_equal(slow.lower, base.lower) and np.array_equal(slow.effort, base.effort)
    assert np.allclose(narrow.upper - narrow.lower, 0.5 * (base.upper - base.lower))
    assert np.array_equal(scales(narrow).torque_limit, scales(base).torque_limit)  # 2.7 N m
    assert len({base.model_hash, slow.model_hash, narrow.model_hash}) == 3


def test_the_kind_refuses_littledog_and_bad_factors():
    with pytest.raises(ValueError, match="needs a robot"):
        Run(kind="robot-variant", target=1)
    with pytest.raises(ValueError, match="velocity_factor must be > 0"):
        Run(kind="robot-variant", target=1, robot="solo12", options={"velocity_factor": 0.0})


def test_each_variants_limit_claims_read_the_limits_it_ran_with(monkeypatch):
    """The range variants' limit-zone claims are read against their own (narrower or wider)
    joint limits, not LittleDog's or the published robot's; case 4's claim, whose runs are the
    published robot's, against the published limits."""
    import wbj.report

    base = scales(rs.variant_robot("solo12"))
    narrow = rs.variant_limits("solo12", rs.Variant("range ×0.5", "range", 0.5))
    half = (base.joint_upper - base.joint_lower) / 2
    assert np.allclose((narrow[1] - narrow[0]) / 2, 0.5 * half)
    assert np.allclose((narrow[1] + narrow[0]) / 2, (base.joint_upper + base.joint_lower) / 2)
    servo = rs.variant_limits("solo12", rs.Variant("servo_bandwidth ×2", "servo_bandwidth", 2.0))
    assert np.array_equal(servo[0], base.joint_lower) and np.array_equal(servo[1], base.joint_upper)

    seen = []

    def fake_checks(runs, ensemble=None, joint_limits=None):
        seen.append(joint_limits)
        width = float(joint_limits[1][0] - joint_limits[0][0])  # each call's own limits
        blank = {f: None for f in wbj.report.ClaimCheck._fields}
        return [wbj.report.ClaimCheck(**{**blank, "claim_id": cid, "margin": width})
                for cid in ("c3-partial-ik-limits", "c4-joint-limits")]  # fmt: skip

    monkeypatch.setattr(wbj.report, "claim_checks", fake_checks)
    results = {(v.label, n, c): None for v in rs.variants() for n in (1, 2, 3, 4)
               for c in ("partial-ik", "hybrid")}  # fmt: skip
    table = rs.verdicts(results, "solo12").set_index(["variant", "claim_id"]).margin
    full = float(base.joint_upper[0] - base.joint_lower[0])
    assert table["range ×0.5", "c3-partial-ik-limits"] == pytest.approx(0.5 * full)
    assert table["range ×2", "c3-partial-ik-limits"] == pytest.approx(2.0 * full)
    assert table["range ×0.5", "c4-joint-limits"] == pytest.approx(full)  # the published's
    assert all(j is not None for j in seen)  # never LittleDog's default
