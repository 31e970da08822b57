"""``python -m wbj compare --quick``: every controller runs, the files are written whole, the new
controllers keep the stance feet fixed in simulation, and the table matches its runs."""

from __future__ import annotations

import numpy as np
import pandas as pd

from wbj.controllers import ALL_CONTROLLERS
from wbj.experiments import compare


def test_quick_compare_writes_every_file(tmp_path, capsys):
    assert compare.main(["--quick", "--out", str(tmp_path), "--workers", "2"]) == 0
    df = pd.read_csv(tmp_path / "results" / "compare.csv")
    assert len(df) == 2 * len(ALL_CONTROLLERS)  # cases 2 and 4 x every controller
    assert set(df.controller) == set(ALL_CONTROLLERS) and set(df.case) == {"case2", "case4"}
    assert np.all(np.isfinite(df.rms_m)) and np.all(df.window_s > 0)
    # contact-consistent ticks: the residual is of the sent command's rate, which also carries
    # the drive's re-anchoring of the stance legs (wbj.simulation.reanchored_command), a
    # position-level correction measured at ~1.4e-5 m/s at the feet (5e-15 without it)
    for c in ("task-priority", "hqp", "partial-ik"):
        assert df[df.controller == c].stance_residual_rms_mps.max() < 5e-5
    md = (tmp_path / "results" / "compare.md").read_text()
    assert "| case" in md and "task-priority" in md and "## The crawl" in md
    walks = pd.read_csv(tmp_path / "results" / "compare_walk.csv")
    assert set(walks.controller) == {"task-priority", "hqp"}
    assert set(walks.terrain) == {"flat"} and np.all(walks.steps_asked == 1)
    for name in ("fig8_controllers.png", "fig8_controllers.pdf"):
        assert (tmp_path / "figures" / name).stat().st_size > 0
    assert "compare took" in capsys.readouterr().out


def test_custom_cases_are_valid_three_foot_cases():
    cases = compare.custom_cases()
    assert [c.name for c in cases] == ["com8_fast", "swing8_flat"]
    for case in cases:
        assert len(case.stance) == 3
        t = np.linspace(0.0, case.duration, 5)
        offset, velocity = case.desired(t)
        assert np.abs(offset[0]).max() < 1e-9 and np.abs(velocity[-1]).max() < 1e-9
    assert [c.name for c in compare.all_cases()] == [
        "case1", "case2", "case3", "case4", "com8_fast", "swing8_flat",
    ]  # fmt: skip
