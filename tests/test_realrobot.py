"""The real-robot experiment in simulation (wbj.experiments.realrobot): replay on robots that
differ, latency, servo delay, main.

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
from wbj.model import JOINT_NAMES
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
    replay is the recording bit for bit (also with a latency, which a replay ignores)."""
    for mismatch in (rr.NOMINAL, rr.Mismatch(latency=0.02)):
        rep = rr.replay(case3, recording.q_cmd, qd_cmd=recording.qd_cmd, mismatch=mismatch,
                        protocol=PROTOCOL)  # fmt: skip
        assert rep.controller == rr.FEEDFORWARD
        for name in (*STATE_LOGS, "non_foot_contact"):
            assert np.array_equal(getattr(rep, name), getattr(recording.result, name)), name
        assert rep.rms == recording.result.rms


def test_replay_with_finite_difference_velocity_is_close(case3, recording):
    """The default replay derives qd_cmd by differencing q_cmd. The recorded q_cmd also carries
    the drive's re-anchoring of the stance legs (wbj.simulation.reanchored_command), which the
    tick's velocity (the recorded qd_cmd) does not: the two differ by that correction's rate,
    measured < 0.04 rad/s here, and the replay's body stays within micrometres of the
    recording's (measured 2.7 µm, joints 3e-4 rad)."""
    qd = rr.finite_difference_velocity(recording.q_cmd, recording.q_cmd_start, 1e-3)
    assert np.max(np.abs(qd - recording.qd_cmd)) < 0.1
    rep = rr.replay(case3, recording.q_cmd, protocol=PROTOCOL)
    assert np.max(np.abs(rep.x_b - recording.result.x_b)) < 1e-5
    assert np.max(np.abs(rep.q_a - recording.result.q_a)) < 2e-3
    assert rep.rms == pytest.approx(recording.result.rms, rel=0.1)
    assert rep.fell == recording.result.fell


def test_latency_delays_state_and_reference(case3, recording):
    """With the reference delayed as the state is, the delayed loop's command is the undelayed
    one's, late: for the first d the controller sees the start (state and reference), so it
    sends the start command; afterwards it differs from the recording."""
    late = rr.feedback_run(case3, rr.Mismatch(latency=0.02), protocol=PROTOCOL)
    assert np.array_equal(late.result.q_a[0], recording.result.q_a[0])  # same start state
    assert not np.array_equal(late.q_cmd, recording.q_cmd)
    assert late.result.rms > recording.result.rms


def test_the_replay_on_a_differing_robot_is_not_its_recording(case3, recording):
    """Corrected set-up (issue 18): on the nominal robot a replay must equal its recording (same
    deterministic model, same start), so only a replay on a robot that differs tests the paper's
    feedforward claim. On a softer ground (spring x0.5) the same command gives a different run,
    and so does feedback on that robot."""
    soft = rr.Mismatch(robot="ground x0.5")
    rep = rr.replay(case3, recording.q_cmd, mismatch=soft, protocol=PROTOCOL)
    fb = rr.feedback_run(case3, soft, protocol=PROTOCOL).result
    for other in (rep, fb):
        assert np.abs(other.q_a - recording.result.q_a[: len(other.q_a)]).max() > 1e-5
        assert other.rms != recording.result.rms
    assert rr.ROBOTS["ground x0.5"]["contact_stiffness"] == pytest.approx(3500.0)


def test_a_heavier_body_loads_the_feet_more(case3):
    """body_mass_scale reaches the physics: +10 % body mass gives ~+10 % of the body's weight on
    the stance feet (the legs are 30 % of the mass)."""
    from wbj.model import TOTAL_MASS
    from wbj.sim import World

    weights = {}
    for robot in ("nominal", "body mass +10 %"):
        with World(rr.Mismatch(robot=robot).sim_config()) as world:
            world.reset()
            state = world.settle(0.3)
            weights[robot] = state.contact_force[:, 2].sum()
    assert weights["nominal"] == pytest.approx(TOTAL_MASS * 9.81, rel=0.02)
    assert weights["body mass +10 %"] > weights["nominal"] * 1.04


def test_lower_friction_increases_slip(case3, recording):
    """At nominal friction the anchored stance feet do not move (< 1 µm); at mu = 0.15, where
    the stance feet's |F_t| / F_n (up to ~0.5 in the lift and the case) leaves the cone, they
    slide, in feedback and in the replay alike."""
    assert recording.result.slip < 1e-6
    low = rr.Mismatch(robot="friction 0.15")
    low_fb = rr.feedback_run(case3, low, protocol=PROTOCOL).result
    low_ff = rr.replay(case3, recording.q_cmd, mismatch=low, protocol=PROTOCOL)
    assert low_fb.slip > 1e-5
    assert low_ff.slip > 1e-5


def test_oscillation_finds_a_fast_joint_motion():
    """The oscillation measure passes a 25 Hz, 2 mrad wobble of one joint and not a 1 Hz, 0.1 rad
    task motion of all of them."""
    t = np.arange(1001) * 1e-3
    q = np.tile(np.sin(2 * np.pi * 1.0 * t)[:, None] * 0.1, (1, 12))
    calm = rr.oscillation_of(q, 1e-3)
    q[:, 4] += 0.002 * np.sin(2 * np.pi * 25.0 * t)
    osc = rr.oscillation_of(q, 1e-3)
    assert calm.rms < 1e-4
    assert osc.joint == JOINT_NAMES[4]
    assert osc.frequency == pytest.approx(25.0, abs=1.0)
    assert 1e-4 < osc.rms < 2e-3  # one joint of twelve: part of its 2 mrad wobble


def test_helpers_validate():
    with pytest.raises(ValueError, match="unknown robot"):
        rr.Mismatch(robot="marble")
    with pytest.raises(ValueError):
        rr.Mismatch(latency=-0.01)
    with pytest.raises(ValueError):
        rr.Mismatch(servo_delay=float("nan"))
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
    # per case: recording, feedback on each other robot, at each latency and servo delay; the
    # replays on each robot and at each servo delay
    others = len(grid.robots) - 1
    per_case = 1 + others + len(grid.latencies) + len(grid.servo_delays)
    per_case += 1 + others + len(grid.servo_delays)
    assert len(rows) == len(grid.cases) * per_case
    assert {r["mode"] for r in rows} == {rr.FEEDBACK, rr.FEEDFORWARD}
    assert b"Software" not in (tmp_path / "figures/fig6_feedforward.png").read_bytes()[:4096]
    md = (tmp_path / "results/realrobot.md").read_text()
    assert "| case | robot |" in md and "| case | latency [ms] |" in md
    assert "| case | servo delay [ms] |" in md


def test_figure_bytes_are_deterministic():
    from wbj.figures.fig6_feedforward import render

    def row(mode, robot="nominal", latency=0.0, delay=0.0, rms=0.001):
        return rr.RowResult(
            case="case1", mode=mode, sweep="robot", robot=robot, latency_ms=latency,
            servo_delay_ms=delay, rms_m=rms, fell=robot == "ground x0.5",
            fall_time_s=0.5 if robot == "ground x0.5" else float("nan"), fall_reason="",
            max_stance_slip_m=0.001, body_rotation_rms_rad=0.01, oscillation_rms_rad=1e-4,
            oscillation_joint="FL_knee", oscillation_hz=3.0, squeeze_end_n=1.7, t_end_s=1.0,
            duration_s=2.0,
        )  # fmt: skip

    rows = [row(m, r) for m in (rr.FEEDBACK, rr.FEEDFORWARD) for r in ("nominal", "ground x0.5")]
    rows += [row(rr.FEEDBACK, latency=20.0, rms=0.002), row(rr.FEEDBACK, delay=10.0)]
    args = (("nominal", "ground x0.5"), (20.0,), (10.0,))
    a, b = render(rows, *args), render(rows, *args)
    assert a == b
    assert a["png"].startswith(b"\x89PNG") and a["pdf"].startswith(b"%PDF")


def _row(**kw) -> rr.RowResult:
    base = dict(case="case2", mode=rr.FEEDBACK, sweep="servo delay", robot="nominal",
                latency_ms=0.0, servo_delay_ms=20.0, rms_m=0.0, fell=False,
                fall_time_s=float("nan"), fall_reason="", max_stance_slip_m=0.0,
                body_rotation_rms_rad=0.0, oscillation_rms_rad=0.0, oscillation_joint="FL_knee",
                oscillation_hz=0.0, squeeze_end_n=0.0, t_end_s=3.0, duration_s=3.0)  # fmt: skip
    base.update(kw)
    return rr.RowResult(**base)


def test_a_fall_in_the_preparation_is_labelled_as_such():
    from wbj.experiments.realrobot.tables import fell_text

    assert fell_text(_row()) == "no"
    assert fell_text(_row(fell=True, fall_time_s=0.0, fall_reason="body tilt")) == (
        "**fell in its preparation**"
    )
    assert fell_text(_row(fell=True, fall_time_s=1.25, fall_reason="body tilt")) == (
        "**fell 1.25 s**"
    )


def test_the_grid_engine_reaches_every_run():
    from wbj.experiments.realrobot.stages import feedback_study, replay_study

    grid = replace(rr.QUICK_GRID, engine="mujoco")
    assert {r.engine for r in feedback_study(grid).runs} == {"mujoco"}
    replays = replay_study(grid, {3: "k" * 32}, "/tmp/store").runs
    assert {r.engine for r in replays} == {"mujoco"}
