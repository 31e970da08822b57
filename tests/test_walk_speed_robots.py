"""Walk replicas (``walk(..., replica=k)``, the walk kinds' ``protocol.replica``) and the robots'
speed walks over them (:mod:`wbj.experiments.walk_speed_robots`, its ``--quick`` design)."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from wbj.experiments import walk_speed_robots as wsr
from wbj.locomotion.walk import walk


def test_replica_zero_is_the_walk_and_a_replica_starts_elsewhere():
    """Replica 0 is the walk as it is, bit for bit; replica 1 starts ~1e-9 rad away, so its
    walk is another sample of the same walk: not the same bits, the same walk to a millimetre."""
    plain = walk("flat", 0, 1, "hybrid")
    zero = walk("flat", 0, 1, "hybrid", replica=0)
    one = walk("flat", 0, 1, "hybrid", replica=1)
    assert plain.measures == zero.measures
    assert one.measures != plain.measures
    assert one.success == plain.success
    assert math.isclose(one.measures.distance_m, plain.measures.distance_m, abs_tol=1e-3)


@pytest.mark.parametrize("replica", [-1, 1.5, True])
def test_a_bad_replica_is_refused(replica):
    with pytest.raises(ValueError, match="replica"):
        walk("flat", 0, 1, "hybrid", replica=replica)


def test_the_design_scales_the_speed_and_counts_the_replicas():
    runs = wsr.design({"robots": ["solo12"], "engines": ["pybullet", "mujoco"],
                       "speeds": [0.02, 0.04], "replicas": 3, "steps": 16,
                       "speed_offsets": [-0.001, 0.001]})  # fmt: skip
    assert len(runs) == 2 * 2 * (3 + 2)
    changed = [r for r in runs if dict(r.labels)["speed_offset"]]
    assert len(changed) == 2 * 2 * 2 and all(r.run_protocol().replica == 0 for r in changed)
    runs = [r for r in runs if not dict(r.labels)["speed_offset"]]
    speeds = {dict(r.labels)["littledog_speed"]: r.option("speed") for r in runs}
    assert math.isclose(speeds[0.04], 2 * speeds[0.02])
    assert math.isclose(speeds[0.02], wsr.robot_speed("solo12", 0.02))
    assert speeds[0.02] > 0.02  # solo12's legs are longer than LittleDog's: l/t > 1
    assert sorted(r.run_protocol().replica for r in runs[:3]) == [0, 1, 2]
    assert all(r.robot == "solo12" and r.kind == "walk-speed" for r in runs)


@pytest.mark.parametrize(
    ("change", "match"),
    [({"robots": [""]}, "other robots than LittleDog"), ({"replicas": 0}, "replicas"),
     ({"steps": 1.5}, "steps"), ({"colour": 1}, "unknown"), ({"robots": ["nope"]}, "nope"),
     ({"speed_offsets": [0.0]}, "speed_offsets"), ({"speed_offsets": [0.2]}, "speed_offsets")],
)  # fmt: skip
def test_a_bad_design_is_refused(change, match):
    table = {"robots": ["a1"], "speeds": [0.02], **change}
    with pytest.raises(ValueError, match=match):
        wsr.design(table)


def test_the_quick_study_writes_its_table(tmp_path):
    assert wsr.main(["--quick", "--out", str(tmp_path), "--workers", "1"]) == 0
    folder = tmp_path / "results" / "robots"
    table = pd.read_csv(folder / "walk_speed_replicas.csv")
    assert list(table["sample"]) == ["starts", "speeds"]
    row, speeds = table.iloc[0], table.iloc[1]
    assert row["robot"] == "a1" and row["walks"] == wsr.QUICK["replicas"]
    assert speeds["walks"] == len(wsr.QUICK["speed_offsets"])
    assert row["successes"] + row["falls"] <= row["walks"]
    assert math.isclose(row["speed_m_s"], wsr.robot_speed("a1", 0.02))
    text = (folder / "walk_speed_replicas.md").read_text()
    assert "| a1 | pybullet | 2 cm/s | 3.01 cm/s | starts |" in text
    runs = pd.read_parquet(folder / "walk_speed_replicas" / "runs.parquet")
    # replica 0's row is walk()'s own walk, at the robot's speed
    direct = walk("flat", 0, wsr.QUICK["steps"], "hybrid", speed=wsr.robot_speed("a1", 0.02),
                  robot="a1")  # fmt: skip
    zero = runs[runs["replica"].isna()].iloc[0]
    assert bool(zero["fell"]) == direct.fell
    assert int(zero["steps_completed"]) == direct.measures.steps
    if direct.fell:
        assert zero["fall_time_s"] == direct.fall_time


def test_a_failed_walk_is_an_error_not_a_row():
    frame = pd.DataFrame([{"robot": "a1", "engine": "pybullet", "littledog_speed": 0.02,
                           "error": "ValueError: 2 steps plan no forward COM travel"}])  # fmt: skip
    with pytest.raises(ValueError, match="failed to run"):
        wsr.summary(frame)
