"""The real-robot experiment in simulation (wbj.experiments.realrobot): replay, latency, friction,
main.

Runs are case 3 cut at 0.3 s of case time (plus the ~2.6 s preparation): the robot does not fall
there, so a rounding-level difference in the command stays at rounding level (in the cases that
fall, 1e-16 grows by ~e every 8 ms near the fall: see the report in realrobot.md).
"""

from __future__ import annotations

import csv
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from wbj.cases import paper_case
from wbj.experiments import realrobot as rr
from wbj.protocol import DEFAULT_PROTOCOL
from wbj.simulation import run

PROTOCOL = replace(DEFAULT_PROTOCOL, max_case_time=0.3)  # [s] of case time
STATE_LOGS = ("actual", "com", "q_a", "q_cmd", "x_b", "R_b", "contact_force", "contact_point")


@pytest.fixture(scope="module")
def case3():
    return paper_case(3)


@pytest.fixture(scope="module")
def recording(case3) -> rr.Recording:
    return rr.record(case3, protocol=PROTOCOL)


def test_latency_zero_is_the_plain_hybrid_run_bitwise(case3, recording):
    plain = run(case3, "hybrid", protocol=PROTOCOL).result
    ours = recording.result
    assert len(ours.t) == len(plain.t)
    for name in (*STATE_LOGS, "non_foot_contact"):
        assert np.array_equal(getattr(ours, name), getattr(plain, name)), name
    assert (ours.rms, ours.slip, ours.body_rotation) == (plain.rms, plain.slip, plain.body_rotation)


def test_replay_with_the_recorded_velocity_is_bitwise(case3, recording):
    """Same start state, same (q_cmd, qd_cmd) per period: the simulation is deterministic, so the
    replay is the recording bit for bit (also with the friction explicitly reset to 1.0)."""
    for friction in (None, 1.0):
        rep = rr.replay(case3, recording.q_cmd, qd_cmd=recording.qd_cmd, friction=friction,
                        protocol=PROTOCOL)  # fmt: skip
        assert rep.controller == rr.FEEDFORWARD
        for name in (*STATE_LOGS, "non_foot_contact"):
            assert np.array_equal(getattr(rep, name), getattr(recording.result, name)), name
        assert rep.rms == recording.result.rms


def test_replay_with_finite_difference_velocity_is_within_rounding(case3, recording):
    """The default replay derives qd_cmd by differencing q_cmd: (a + b dt - a) / dt differs from
    b by ~1e-13 rad/s (rounding of a ~1 rad angle, divided by 1 ms), which perturbs the servo
    torque by ~1e-14 N m. Measured: state difference <= 2e-15; asserted 1e-12 (not bitwise)."""
    qd = rr.finite_difference_velocity(recording.q_cmd, recording.q_cmd_start, 1e-3)
    assert np.max(np.abs(qd - recording.qd_cmd)) < 1e-11
    rep = rr.replay(case3, recording.q_cmd, protocol=PROTOCOL)
    for name in ("actual", "q_a", "x_b", "R_b"):
        assert np.max(np.abs(getattr(rep, name) - getattr(recording.result, name))) < 1e-12, name
    assert rep.rms == pytest.approx(recording.result.rms, rel=1e-9, abs=1e-15)
    assert rep.fell == recording.result.fell


def test_latency_changes_the_feedback_run(case3, recording):
    late = rr.feedback_run(case3, rr.Mismatch(latency=0.02), protocol=PROTOCOL)
    assert np.array_equal(late.result.q_a[0], recording.result.q_a[0])  # same start state
    assert not np.array_equal(late.q_cmd, recording.q_cmd)
    assert late.result.rms > recording.result.rms  # measured 1.28 -> 1.35 mm


def test_lower_friction_increases_slip(case3, recording):
    """At nominal friction the anchored stance feet do not move (< 1 µm); at mu = 0.15, where
    the stance feet's |F_t| / F_n (up to ~0.5 in the lift and the case) leaves the cone, they
    slide, in feedback and in the replay alike (measured ~0.3 mm in 0.3 s: a stiff robot on
    three feet carries little tangential load)."""
    assert recording.result.slip < 1e-6
    low_fb = rr.feedback_run(case3, rr.Mismatch(friction=0.15), protocol=PROTOCOL).result
    low_ff = rr.replay(case3, recording.q_cmd, friction=0.15, protocol=PROTOCOL)
    assert low_fb.slip > 1e-5
    assert low_ff.slip > 1e-5


def test_helpers_validate():
    with pytest.raises(ValueError):
        rr.Mismatch(friction=0.0)
    with pytest.raises(ValueError):
        rr.Mismatch(latency=-0.01)
    assert rr.Mismatch(latency=0.0104).latency_steps(1e-3) == 10
    q = np.array([[1.0] * 12, [1.5] * 12])
    qd = rr.finite_difference_velocity(q, np.zeros(12), 0.5)
    assert np.array_equal(qd, np.array([[2.0] * 12, [1.0] * 12]))
    with pytest.raises(ValueError):
        rr.replay(paper_case(3), np.zeros((5, 11)))


def test_main_quick_writes_every_file(tmp_path: Path):
    assert rr.main(["--quick", "--out", str(tmp_path)]) == 0
    files = {
        "results/realrobot.csv", "results/realrobot.md",
        "figures/fig6_feedforward.png", "figures/fig6_feedforward.pdf",
    }  # fmt: skip
    for name in files:
        path = tmp_path / name
        assert path.is_file() and path.stat().st_size > 0, name
    assert not list(tmp_path.rglob("*.tmp"))
    with open(tmp_path / "results/realrobot.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    grid = rr.QUICK_GRID
    # per case: recording, feedback at each lower friction and non-zero latency, replays
    per_case = 1 + 2 * (len(grid.frictions) - 1) + (len(grid.latencies) - 1) + 1
    assert len(rows) == len(grid.cases) * per_case
    assert {r["mode"] for r in rows} == {rr.FEEDBACK, rr.FEEDFORWARD}
    assert b"Software" not in (tmp_path / "figures/fig6_feedforward.png").read_bytes()[:4096]
    md = (tmp_path / "results/realrobot.md").read_text()
    assert "| case | μ |" in md and "| case | latency [ms] |" in md


def test_figure_bytes_are_deterministic():
    from wbj.figures.fig6_feedforward import render

    rows = [
        rr.RowResult(
            case="case1",
            mode=mode,
            mismatch="friction",
            friction=mu,
            latency_ms=0.0,
            rms_m=0.01 * mu,
            fell=mu < 0.5,
            fall_time_s=0.5 if mu < 0.5 else float("nan"),
            fall_reason="x" if mu < 0.5 else "",
            max_stance_slip_m=0.001,
            body_rotation_rms_rad=0.01,
            t_end_s=1.0,
            duration_s=2.0,
        )
        for mode in (rr.FEEDBACK, rr.FEEDFORWARD)
        for mu in (1.0, 0.4)
    ]
    a, b = render(rows, (1.0, 0.4), (0.0,)), render(rows, (1.0, 0.4), (0.0,))
    assert a == b
    assert a["png"].startswith(b"\x89PNG") and a["pdf"].startswith(b"%PDF")
