"""The ensemble's evidence (wbj.experiments.ensemble) on a synthetic study frame: every robot
and replica a sample, margins on the claims' window, events and conditions, read back as
wbj.report.claim_checks takes them."""

from __future__ import annotations

import pandas as pd
import pytest

from wbj.cases import PAPER_CONTROLLERS
from wbj.experiments import ensemble
from wbj.report import CLAIM_IDS, Evidence

MM = 1e-3
ROBOTS = ("stiff", "stiff-ground-x10", "stiff-ball")


def _frame(hybrid_case1_rms: dict[tuple[str, int], float], replicas: int = 2) -> pd.DataFrame:
    """Every robot, replica, case and controller; only the hybrid's case-1 RMS differs."""
    rows = []
    for member in ROBOTS:
        for k in range(replicas):
            for n in (1, 2, 3, 4):
                for c in PAPER_CONTROLLERS:
                    rms = 2 * MM if c != "hybrid" else 1 * MM
                    if (n, c) == (1, "hybrid"):
                        rms = hybrid_case1_rms.get((member, k), 1 * MM)
                    rows.append({"model": member, "replica": k if k else None,
                                 "case": f"case{n}", "controller": c, "rms_m": rms,
                                 "rms_common_m": rms, "common_window_s": 2.0, "fell": False,
                                 "max_stance_slip_m": 1 * MM, "body_rotation_rms_rad": 0.01,
                                 "involvement_rad": 0.1, "max_zmp_com_distance_m": 10 * MM,
                                 "near_joint_limits": 0.2, "error": None})  # fmt: skip
    return pd.DataFrame(rows)


def test_every_robot_and_replica_is_a_sample_with_the_claims_margins():
    frame = _frame({("stiff-ground-x10", 1): 2.5 * MM, ("stiff-ball", 0): 0.5 * MM})
    margins, events = ensemble.evidence_tables(ensemble.evidence_by_sample(frame))
    labels = ["stiff", "stiff#1", "stiff-ground-x10", "stiff-ground-x10#1", "stiff-ball",
              "stiff-ball#1"]  # fmt: skip
    assert [c for c in margins.columns if c in labels] == labels
    row = margins.set_index("key").loc["c1-hybrid-lowest-rms"]
    assert row["stiff"] == pytest.approx(1.0)  # [mm] 2 - 1
    assert row["stiff-ground-x10#1"] == pytest.approx(-0.5)  # this replica ranks them reversed
    # the least and greatest margin count favourable changes as what they are
    assert row["margin_low"] == pytest.approx(-0.5) and row["margin_high"] == pytest.approx(1.5)
    assert set(CLAIM_IDS) <= set(margins["claim_id"])
    assert {f"all-least-error:{n}" for n in (1, 2, 3, 4)} <= set(margins["key"])
    ev = events.set_index("key")
    assert ev.loc["c1-hybrid-lowest-rms", "condition"] == "holds"  # the hybrid never falls
    assert ev.loc["c2-centering-flips", "condition"] == "fails"  # centering never falls
    assert ev.loc["c2-zmp-strays", "condition"] == ""  # no event
    assert ev.loc["c4-joint-limits", "condition"] == "holds"  # 20 % each: level 2


def test_the_tables_are_read_back_as_claim_checks_takes_them(tmp_path):
    frame = _frame({("stiff-ground-x10", 1): 2.5 * MM})
    ensemble.write_tables(frame, tmp_path, "pybullet")
    loaded = ensemble.load_ensemble(tmp_path)
    assert len(loaded["c1-hybrid-lowest-rms"]) == 6
    assert loaded["c1-hybrid-lowest-rms"][3] == Evidence(pytest.approx(-0.5), True)
    assert loaded["c2-zmp-strays"][0].event is None
    assert loaded["c4-joint-limits"][0].event == 2
    assert ensemble.load_ensemble(tmp_path / "nowhere") is None
    assert ensemble.default_margins(tmp_path)["c1-hybrid-lowest-rms"] == pytest.approx(1.0)
    assert (
        "| c1-hybrid-lowest-rms | +1.00 | -0.50 | +1.00 | holds |"
        in (tmp_path / "ensemble.md").read_text()
    )


def test_a_failed_missing_or_split_run_is_refused():
    frame = _frame({})
    bad = frame.copy()
    bad.loc[0, "error"] = "Timeout"
    with pytest.raises(ValueError, match="failed runs"):
        ensemble.evidence_by_sample(bad)
    with pytest.raises(ValueError, match="lacks runs"):
        ensemble.evidence_by_sample(frame.iloc[1:])
    split = frame.copy()
    split.loc[0, "common_window_s"] = 1.5  # one run ranked over another window
    with pytest.raises(ValueError, match="not ranked over one window"):
        ensemble.evidence_by_sample(split)


def test_the_design_runs_every_case_controller_robot_and_replica():
    runs = ensemble.design({"models": ["stiff", "stiff-ball"], "replicas": 3})
    assert len(runs) == 2 * 3 * 12
    assert {r.run_protocol().replica for r in runs} == {0, 1, 2}
    assert {r.kind for r in runs} == {"ranked-case"}
    # replica 0 is the plain run: its protocol is the default's, so its key is reproduce's run
    assert runs[0].protocol == ()


@pytest.mark.parametrize(
    ("table", "match"),
    [
        ({"replicas": 0}, "replicas must be an integer >= 1"),
        ({"replicas": -2}, "replicas must be an integer >= 1"),
        ({"models": ["stiff-ball"]}, "starting with 'stiff'"),
        ({"models": ["stiff", "no-such-robot"]}, "distinct names of ENSEMBLE"),
        ({"models": ["stiff", "stiff"]}, "distinct names of ENSEMBLE"),
        ({"replica": 3}, "unknown ensemble design keys"),
    ],
)
def test_a_bad_design_is_refused(table, match):
    with pytest.raises(ValueError, match=match):
        ensemble.design(table)
