"""The crawl on taller blocks (wbj.experiments.walk_blocks): its runs, bad runs refused by name,
the success table on a hand-built frame whose answer is known, and the short mode end to end on
the study engine."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from wbj.experiments.study import Run
from wbj.experiments.walk_blocks import CONTROLLERS, MAX_HEIGHT, SEEDS, blocks_study, success_table


def test_the_study_walks_every_controller_on_every_seed_of_the_blocks():
    runs = blocks_study().runs
    assert len(runs) == len(CONTROLLERS) * SEEDS
    assert {(r.controller, r.seed) for r in runs} == {
        (c, s) for c in CONTROLLERS for s in range(SEEDS)
    }
    assert {r.target for r in runs} == {"rough"}
    assert {r.option("max_height") for r in runs} == {MAX_HEIGHT} == {0.05}
    assert {r.option("steps") for r in runs} == {12}
    with pytest.raises(ValueError, match="seeds"):
        blocks_study(seeds=0)


def test_at_a_speed_the_blocks_walks_are_speed_walks():
    """``--blocks --speed V``: the same terrains and controllers, walked by the speed study's
    kind at V, into outputs of their own name."""
    from wbj.experiments.walk_blocks import output_name

    runs = blocks_study(speed=0.02).runs
    assert len(runs) == len(CONTROLLERS) * SEEDS
    assert {r.kind for r in runs} == {"walk-speed"}
    assert {(r.option("speed"), r.option("max_height"), r.option("steps")) for r in runs} == {
        (0.02, MAX_HEIGHT, 12)
    }
    assert output_name(None) == "walk_blocks" and output_name(0.02) == "walk_blocks_2cm_s"
    with pytest.raises(ValueError, match="speed"):
        blocks_study(speed=0.0)


def test_a_bad_blocks_run_is_refused_by_name():
    with pytest.raises(ValueError, match="rough terrain"):
        Run(kind="walk-blocks", target="flat")
    with pytest.raises(ValueError, match="max_height"):
        Run(kind="walk-blocks", target="rough", options={"max_height": 0.5})
    with pytest.raises(ValueError, match="steps"):
        Run(kind="walk-blocks", target="rough", options={"steps": 0})


def test_the_success_table_counts_what_the_walks_say():
    frame = pd.DataFrame([
        # controller, seed, success, fell, steps completed, cause, speed, slip
        ("hybrid", 0, True, False, 12, "", 0.012, 0.002),
        ("hybrid", 1, False, True, 3, "tilt 45 deg", 0.004, 0.010),
        ("hybrid", 2, True, False, 12, "", 0.014, 0.001),
        ("task-priority", 0, False, False, 7, "", 0.006, 0.0),
        ("task-priority", 1, False, True, 1, "non-foot contact", 0.001, 0.0),
    ], columns=["controller", "seed", "success", "fell", "steps_completed", "cause",
                "speed_m_s", "max_stance_slip_m"])  # fmt: skip
    table = success_table(frame).set_index("controller")
    hybrid, tp = table.loc["hybrid"], table.loc["task-priority"]
    assert (hybrid.walks, hybrid.successes, hybrid.falls) == (3, 2, 1)
    assert hybrid.failures == "seed 1: step 4, tilt 45 deg"
    assert hybrid.median_speed_m_s == pytest.approx(0.013)  # of the successes only
    assert hybrid.max_stance_slip_m == pytest.approx(0.002)  # the failure's 10 mm left out
    assert (tp.walks, tp.successes, tp.falls) == (2, 0, 1)
    assert tp.failures == "seed 0: step 8, no fall; seed 1: step 2, non-foot contact"
    assert math.isnan(tp.median_speed_m_s) and math.isnan(tp.max_stance_slip_m)


def test_the_short_mode_runs_on_the_study_engine(tmp_path, capsys):
    from wbj.experiments.walk import main

    assert main(["--blocks", "--quick", "--workers", "1", "--out", str(tmp_path)]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert last.startswith("walks=4 success=")
    frame = pd.read_csv(tmp_path / "results" / "walk_blocks.csv")
    assert set(frame.controller) == {"hybrid", "task-priority"}
    assert set(frame.seed) == {0, 1}
    assert (frame.steps_completed <= 2).all()
    text = (tmp_path / "results" / "walk_blocks.md").read_text()
    assert text.startswith("# The crawl on 5 cm blocks")
    assert "| hybrid |" in text and "| task-priority |" in text
