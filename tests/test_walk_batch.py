"""``walk --batch`` on the study engine: its rows are the single walks' rows, in the specs'
order, and the table's files are written from them."""

from __future__ import annotations

import pandas as pd

from wbj.experiments.walk_batch import TrialSpec, batch_specs, run_batch, run_trial, write_tables


def test_the_batch_on_the_engine_gives_the_single_walks_rows(tmp_path):
    specs = [
        TrialSpec("rough", 4, 1, "partial-ik", "plain"),
        TrialSpec("flat", 0, 1, "hybrid", "potential"),
    ]
    rows, wall = run_batch(specs, workers=2, progress=False)
    assert [(r.terrain, r.seed, r.controller, r.option) for r in rows] == [
        (s.terrain, s.seed, s.controller, s.option) for s in specs
    ]
    assert rows == [run_trial(s)[0] for s in specs]  # bitwise: one code path
    write_tables(rows, tmp_path, wall, 2)
    table = pd.read_csv(tmp_path / "walk.csv")
    assert list(table.steps) == [r.steps for r in rows] and (tmp_path / "walk.md").exists()


def test_the_batch_is_every_controller_and_option_flat_once_and_rough_per_seed():
    specs = batch_specs(rough_seeds=3, rough_steps=2, flat_steps=4, controllers=["hybrid"])
    assert len(specs) == 3 * (1 + 3)  # three options, each flat once and three rough seeds
    assert {s.steps for s in specs if s.terrain == "flat"} == {4}
    assert sorted({s.seed for s in specs if s.terrain == "rough"}) == [0, 1, 2]
