"""The ensemble's margins and spreads (wbj.experiments.ensemble) on a synthetic study frame."""

from __future__ import annotations

import pandas as pd
import pytest

from wbj.cases import PAPER_CONTROLLERS
from wbj.experiments import ensemble
from wbj.report import CLAIM_IDS
from wbj.sim.config import ENSEMBLE

MM = 1e-3


def _frame(hybrid_case1_rms: dict[str, float]) -> pd.DataFrame:
    """Every robot, case and controller; only the hybrid's case-1 RMS differs between robots."""
    rows = []
    for member in ENSEMBLE:
        for n in (1, 2, 3, 4):
            for c in PAPER_CONTROLLERS:
                rms = 2 * MM if c != "hybrid" else 1 * MM
                if (n, c) == (1, "hybrid"):
                    rms = hybrid_case1_rms.get(member, 1 * MM)
                rows.append({"model": member, "case": f"case{n}", "controller": c,
                             "rms_m": rms, "fell": False, "max_stance_slip_m": 1 * MM,
                             "body_rotation_rms_rad": 0.01, "involvement_rad": 0.1,
                             "max_zmp_com_distance_m": 10 * MM, "error": None})  # fmt: skip
    return pd.DataFrame(rows)


def test_the_spread_is_the_largest_change_from_the_default_robot():
    frame = _frame({"stiff-ground-x10": 2.5 * MM, "stiff-ball": 1.2 * MM})
    table = ensemble.spread_table(ensemble.margins_by_member(frame))
    row = table.set_index("key").loc["c1-hybrid-lowest-rms"]
    assert row["default"] == pytest.approx(1.0)  # [mm] 2 - 1
    assert row["stiff-ground-x10"] == pytest.approx(-0.5)  # this robot ranks them the other way
    assert row["spread"] == pytest.approx(1.5) and row["spread_member"] == "stiff-ground-x10"
    assert set(CLAIM_IDS) - {"c4-joint-limits"} <= set(table["claim_id"])


def test_the_spreads_are_read_back_by_key(tmp_path):
    from wbj.io import write_text

    frame = _frame({"stiff-ground-x10": 2.5 * MM})
    table = ensemble.spread_table(ensemble.margins_by_member(frame))
    write_text(tmp_path / "ensemble.csv", table.to_csv(index=False))
    spreads = ensemble.load_spreads(tmp_path)
    assert spreads["c1-hybrid-lowest-rms"] == pytest.approx(1.5)
    assert ensemble.load_spreads(tmp_path / "nowhere") is None
    # the default robot's margin the spread is measured from, as reproduce compares it
    assert ensemble.ensemble_defaults(tmp_path)["c1-hybrid-lowest-rms"] == pytest.approx(1.0)


def test_a_failed_or_missing_run_is_refused():
    frame = _frame({})
    bad = frame.copy()
    bad.loc[0, "error"] = "Timeout"
    with pytest.raises(ValueError, match="failed runs"):
        ensemble.margins_by_member(bad)
    with pytest.raises(ValueError, match="lacks runs"):
        ensemble.margins_by_member(frame.iloc[1:])
