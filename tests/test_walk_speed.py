"""The speed study (wbj.experiments.walk_speed): its runs, the success table, the sustained
speed, figure 12, and the short mode end to end on the study engine."""

from __future__ import annotations

import pandas as pd
import pytest

from wbj.experiments.study import Run
from wbj.experiments.walk_speed import (
    ROUGH_SEEDS,
    SPEEDS,
    speed_study,
    success_table,
    sustained_speeds,
)


def test_the_study_has_one_flat_walk_and_the_seeds_on_blocks_per_point():
    study = speed_study(("hybrid", "partial-ik"))
    runs = study.runs
    assert len(runs) == 2 * len(SPEEDS) * (1 + ROUGH_SEEDS)
    flat = [r for r in runs if r.target == "flat"]
    assert {r.seed for r in flat} == {0}
    rough = [r for r in runs if r.target == "rough"]
    assert {r.seed for r in rough} == set(range(ROUGH_SEEDS))
    assert {r.option("speed") for r in runs} == set(SPEEDS)
    assert {r.option("max_height") for r in rough} == {0.05}


def test_a_bad_speed_run_is_refused_by_name():
    with pytest.raises(ValueError, match="speed"):
        Run(kind="walk-speed", target="flat", options={"speed": 0.5})
    with pytest.raises(ValueError, match="terrain"):
        Run(kind="walk-speed", target="moon", options={"speed": 0.02})


def _frame(rows):
    return pd.DataFrame(
        [
            {"case": t, "controller": c, "speed": v, "success": ok, "fell": not ok,
             "speed_m_s": 0.9 * v, "min_landed_load_n": 4.0, "cause": "" if ok else "fell"}
            for t, c, v, ok in rows
        ]
    )  # fmt: skip


def test_success_rates_and_the_sustained_speed():
    rows = []
    for seed in range(10):  # 10 walks per point
        rows += [("rough", "a", 0.01, True), ("rough", "a", 0.02, seed != 0)]  # 100 %, 90 %
        rows += [("rough", "a", 0.03, seed < 5), ("rough", "a", 0.04, True)]  # 50 %, then 100 %
        rows += [("rough", "b", 0.01, seed < 8), ("rough", "b", 0.02, True)]  # 80 % first
    table = success_table(_frame(rows))
    a = table[table.controller == "a"].set_index("speed_cmd_m_s")
    assert a.loc[0.02, "success_rate"] == pytest.approx(0.9)
    assert a.loc[0.03, "successes"] == 5 and a.loc[0.03, "walks"] == 10
    assert a.loc[0.01, "median_speed_m_s"] == pytest.approx(0.009)
    sustained = sustained_speeds(table)
    assert sustained[("rough", "a")] == 0.02  # 0.04 passes, but 0.03 broke the run
    assert sustained[("rough", "b")] == 0.0  # the slowest speed already below 90 %


def test_a_walk_in_place_is_no_success():
    # every step done, no fall, but a tenth of the commanded speed (centering on flat ground)
    frame = _frame([("flat", "c", 0.02, True)])
    frame["speed_m_s"] = 0.002
    table = success_table(frame)
    assert table.completed.iloc[0] == 1 and table.successes.iloc[0] == 0


def test_figure_12_has_a_curve_per_controller_and_terrain():
    from wbj.figures.speed import build_speed_figure

    rows = [(t, c, v, v < 0.03) for t in ("flat", "rough") for c in ("a", "b") for v in SPEEDS]
    table = success_table(_frame(rows))
    fig = build_speed_figure(table, sustained_speeds(table))
    flat, rough = fig.axes
    assert len(flat.get_lines()) == 2 + 1 and len(rough.get_lines()) == 2 + 1  # + the 90 % line
    xs = flat.get_lines()[0].get_xdata()
    assert list(xs) == pytest.approx([100 * v for v in SPEEDS])


def test_the_short_mode_runs_on_the_study_engine(tmp_path, capsys):
    from wbj.experiments.walk import main

    assert main(["--speed-study", "--quick", "--workers", "1", "--out", str(tmp_path)]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert last.startswith("runs=4 success=")
    table = pd.read_csv(tmp_path / "results" / "walk_speed.csv")
    assert set(table.controller) == {"hybrid", "partial-ik"}
    assert (table.walks == 1).all()
    assert (tmp_path / "results" / "walk_speed.md").read_text().startswith("# Crawl success")
    assert (tmp_path / "figures" / "fig12_speed.png").stat().st_size > 10_000
