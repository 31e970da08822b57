"""``reproduce`` and ``realrobot`` as studies on the engine (issue 16, item 3).

* reproduce --quick through the engine (kind ``"paper"``) writes the same result files as the
  same run simulated directly, in this process; a second invocation on the same store computes
  nothing and still rewrites every output whole, bitwise equal;
* realrobot's two stages on the engine give the rows of the direct functions (record,
  feedback_run, replay) bitwise;
* a replay's key changes when its recording changes, and only then.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from PIL import Image

from wbj.cases import paper_case
from wbj.experiments import realrobot as rr
from wbj.experiments import reproduce as rep
from wbj.experiments.realrobot.stages import _metrics
from wbj.experiments.study.runner import study_keys
from wbj.figures.paper import result_path, snapshot_path
from wbj.protocol import DEFAULT_PROTOCOL
from wbj.simulation import run as simulate

PAIRS = [(3, "hybrid"), (3, "partial-ik")]


def _outputs(out):
    return {
        p.relative_to(out): p.read_bytes()
        for p in sorted(out.rglob("*"))
        if p.is_file() and p.suffix in (".csv", ".json", ".md", ".png", ".pdf")
    }


def test_reproduce_on_the_engine_is_the_direct_run_and_a_cached_rerun_rewrites_everything(
    tmp_path, capsys
):
    out, store = tmp_path / "out", tmp_path / "store"
    cases, controllers = (3,), tuple(c for _, c in PAIRS)
    results = rep.reproduce(cases, controllers, out=out, workers=2, quick=True, progress=False,
                            store=store)  # fmt: skip
    assert "2 computed, 0 from the store" in capsys.readouterr().out
    protocol = dataclasses.replace(rep.QUICK_PROTOCOL, max_case_time=rep.QUICK_CASE_TIME)
    mid = 0.5 * rep.QUICK_CASE_TIME
    for (n, c), result in zip(PAIRS, results, strict=True):
        direct = simulate(paper_case(n), c, protocol=protocol, snapshot_times=(mid,),
                          snapshot_size=rep.SNAPSHOT_SIZE)  # fmt: skip
        assert not direct.result.fell  # so the snapshot is the mid-trajectory one
        direct.result.to_csv(tmp_path / "direct.csv")
        for suffix in (".csv", ".json"):
            got = result_path(out / "results", n, c).with_suffix(suffix).read_bytes()
            assert got == (tmp_path / "direct").with_suffix(suffix).read_bytes(), (n, c, suffix)
        with Image.open(snapshot_path(out / "results", n, c)) as image:
            assert np.array_equal(np.asarray(image.convert("RGB")), direct.snapshots[mid])
        assert np.array_equal(result.q_a, direct.result.q_a)
    first = _outputs(out)
    assert (out / "figures" / "fig4_case3.png").exists() and len(first) > 10
    for path in first:  # a second invocation must write every output again, whole
        (out / path).write_bytes(b"stale")
    rep.reproduce(cases, controllers, out=out, workers=1, quick=True, progress=False,
                  store=store)  # fmt: skip
    assert "0 computed, 2 from the store" in capsys.readouterr().out
    assert _outputs(out) == first
    assert not [p for p in out.rglob("*") if p.name.endswith(".tmp")]


GRID = rr.Grid(cases=(3,), robots=("nominal", "ground x0.5"), latencies=(), servo_delays=(),
               max_case_time=0.3)  # fmt: skip


def test_realrobot_two_stages_on_the_engine_give_the_direct_rows(tmp_path):
    rows = rr.experiment(GRID, processes=2, store=tmp_path / "store")
    case = paper_case(3)
    protocol = dataclasses.replace(DEFAULT_PROTOCOL, max_case_time=GRID.max_case_time)
    recording = rr.record(case, protocol=protocol)
    ground = rr.Mismatch(robot="ground x0.5")
    direct = {
        (rr.FEEDBACK, "nominal"): recording.result,
        (rr.FEEDBACK, "ground x0.5"): rr.feedback_run(case, ground, protocol=protocol).result,
        (rr.FEEDFORWARD, "nominal"): rr.replay(case, recording.q_cmd, protocol=protocol),
        (rr.FEEDFORWARD, "ground x0.5"): rr.replay(case, recording.q_cmd, mismatch=ground,
                                                   protocol=protocol),
    }  # fmt: skip
    assert sorted((r.mode, r.robot) for r in rows) == sorted(direct)
    for row in rows:
        want = _metrics(direct[(row.mode, row.robot)], case, GRID.max_case_time)
        got = {name: getattr(row, name) for name in want}
        for name, value in want.items():  # bitwise: NaN only where NaN
            assert type(got[name]) is type(value), name
            assert got[name] == value or (math.isnan(got[name]) and math.isnan(value)), name
    # the recording's command is in the store, bitwise
    keys = rr.recording_keys(GRID, _frame(GRID))
    command = rr.Command.load(rr.command_path(tmp_path / "store" / "results", keys[3]))
    assert np.array_equal(command.q_cmd, recording.q_cmd)
    text = rr.csv_text(rows)
    assert text.count("\n") == 1 + len(direct)


def _frame(grid):
    """Stage 1's keys as a frame-like mapping (what recording_keys reads)."""
    return {"key": study_keys(rr.feedback_study(grid))}


def test_a_replay_key_changes_with_its_recording_only(tmp_path):
    def replay_keys(grid):
        recordings = rr.recording_keys(grid, _frame(grid))
        return study_keys(rr.replay_study(grid, recordings, tmp_path))

    base = replay_keys(GRID)
    assert base == replay_keys(GRID)  # stable
    assert replay_keys(dataclasses.replace(GRID, max_case_time=0.4)) != base  # via the recording
    recordings = rr.recording_keys(GRID, _frame(GRID))
    other = {3: "0" * 32}
    assert recordings != other
    moved = study_keys(rr.replay_study(GRID, other, tmp_path))
    assert all(a != b for a, b in zip(base, moved, strict=True))
    # where the store is does not enter the key (a label)
    assert study_keys(rr.replay_study(GRID, recordings, tmp_path / "elsewhere")) == base
    with pytest.raises(ValueError, match="recording"):
        rr.replay_study(GRID, {3: ""}, tmp_path)
