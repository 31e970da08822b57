"""``wbj.simulation.run`` on short cases with a short preparation (a few seconds in all): what it
records, the references it tracks, the preparation it does, and how it stops after a fall.

Every expected value follows from the definitions in wbj/simulation.py and wbj/protocol.py: the
desired path is the start point plus the case's displacement; the preparation puts the COM over
the support-triangle centroid and lifts the swing foot by ``swing_lift``; a run stops
``stop_after_fall`` after the first fallen state. Physical bounds are stated where they are used.
"""

from __future__ import annotations

import numpy as np
import pytest

from wbj import kinematics
from wbj.cases import Case
from wbj.controllers import DEFAULT_GAINS
from wbj.metrics.falls import MIN_BODY_HEIGHT
from wbj.model import JOINT_LOWER, JOINT_UPPER, LEGS
from wbj.protocol import Protocol, minimum_jerk
from wbj.sim import World
from wbj.simulation import case_references, prepare, run, simulate

SHORT = Protocol(settle_time=0.1, shift_time=0.3, shift_hold=0.05, lift_time=0.2, lift_hold=0.05)
DT = 1e-3  # [s] the control period of the default SimConfig


def _still(t):
    return np.zeros(3)


def _sideways(t):  # 5 mm to the left in 0.2 s, from rest to rest
    return np.array([0.0, 0.005 * minimum_jerk(t / 0.2)[0], 0.0])


def _down(t):  # 12 cm down in 0.3 s: deeper than the body can go, it collapses
    return np.array([0.0, 0.0, -0.12 * minimum_jerk(t / 0.3)[0]])


FOUR_STILL = Case("still", LEGS, "com", _still, 0.2)
THREE_SIDEWAYS = Case("sideways", ("FL", "BL", "BR"), "com", _sideways, 0.2)
SWING = Case("swing", ("FL", "BL", "BR"), "FR", _sideways, 0.2, swing_lift=0.02)
DOWN = Case("down", LEGS, "com", _down, 1.0)


@pytest.fixture  # per test, so that each test that reads the run also runs it
def still():
    return run(FOUR_STILL, "hybrid", protocol=SHORT, snapshot_times=(0.1,), snapshot_size=(64, 48))


def test_a_run_records_every_sample_of_the_case(still):
    r = still.result
    n = round(FOUR_STILL.duration / DT) + 1
    assert len(r.t) == n and r.t[0] == 0.0
    np.testing.assert_allclose(np.diff(r.t), DT, rtol=0, atol=1e-12)
    assert r.case_name == "still" and r.controller == "hybrid" and not r.fell
    assert r.stance == LEGS and r.tracked == "com"
    for name in ("q_a", "q_cmd", "x_b", "R_b", "contact_force", "tau", "body_height"):
        assert len(getattr(r, name)) == n and np.all(np.isfinite(getattr(r, name))), name
    assert np.all(r.q_cmd <= JOINT_UPPER) and np.all(r.q_cmd >= JOINT_LOWER)


def test_the_desired_path_starts_at_the_measured_start(still):
    """desired = tracked point at t = 0 (from the start state's kinematics) + trajectory(t)."""
    r, start = still.result, still.start_state
    com0 = kinematics.world_points(start.x_b, start.R_b, start.q_a).com_world
    np.testing.assert_allclose(r.desired, np.broadcast_to(com0, r.desired.shape), atol=1e-15)
    # the actual COM is the measured one, the same point the tick's feedback used
    np.testing.assert_allclose(r.actual[0], com0, atol=1e-12)
    np.testing.assert_array_equal(r.actual, r.com)
    # standing still under control: the COM stays within a millimetre (the ground springs
    # compress ~1 mm under the load, the servo is stiff)
    assert np.abs(r.actual - r.desired).max() < 1e-3


def test_snapshots_at_the_requested_times(still):
    assert list(still.snapshots) == [0.1]
    img = still.snapshots[0.1]
    assert img.shape == (48, 64, 3) and img.dtype == np.uint8 and img.std() > 5


def test_a_three_foot_com_case_tracks_its_path():
    r = simulate(THREE_SIDEWAYS, "hybrid", protocol=SHORT)
    offset, _ = THREE_SIDEWAYS.desired(r.t)
    np.testing.assert_allclose(r.desired - r.desired[0], offset, atol=1e-15)
    assert not r.fell
    # 5 mm asked for: the COM moves most of the way, and tracks to better than half of it
    moved = r.actual[-1, 1] - r.actual[0, 1]
    assert 0.0025 < moved < 0.0075
    assert r.rms < 0.0025


def test_the_preparation_shifts_the_com_and_lifts_the_swing_foot():
    with World() as world:
        drive = prepare(world, SWING, SHORT, DEFAULT_GAINS)
        state = world.state()
        refs = case_references(world, SWING, SHORT)
    stance = [LEGS.index(leg) for leg in SWING.stance]
    pts = kinematics.world_points(state.x_b, state.R_b, state.q_a)
    centroid = state.foot_world[stance, :2].mean(axis=0)
    # the COM over the support triangle's centroid (to the feedback's accuracy: a few mm)
    assert np.linalg.norm(pts.com_world[:2] - centroid) < 3e-3
    # the swing foot raised by swing_lift above the stance feet (within 3 mm), stance loaded
    fr = LEGS.index("FR")
    lift = pts.feet_world[fr, 2] - state.foot_world[stance, 2].mean()
    assert lift == pytest.approx(SWING.swing_lift, abs=3e-3)
    assert state.contact_force[fr, 2] == 0.0 and np.all(state.contact_force[stance, 2] > 1.0)
    # the drive's command is where the preparation left it; the swing task starts at the foot
    assert np.all(np.abs(drive.q_cmd - state.q_a) < 0.2)
    np.testing.assert_allclose(refs.desired[0], pts.feet_world[fr], atol=1e-15)
    np.testing.assert_allclose(refs.com_hold[:3], pts.com_world, atol=1e-15)
    np.testing.assert_array_equal(refs.com_hold[3:], 0.0)
    com_ref, swing_ref = refs.at(SWING, 5)
    np.testing.assert_array_equal(com_ref, refs.com_hold)
    np.testing.assert_array_equal(swing_ref, np.r_[refs.desired[5], refs.velocity[5]])


def test_max_case_time_cuts_the_case():
    r = simulate(SWING, "hybrid", protocol=Protocol(**{**SHORT.__dict__, "max_case_time": 0.05}))
    assert len(r.t) == round(0.05 / DT) + 1
    assert r.tracked == "FR" and not r.fell
    # the swing foot starts lifted: swing_lift above the ground, within 3 mm
    assert r.actual[0, 2] == pytest.approx(SWING.swing_lift, abs=3e-3)


def test_a_run_stops_soon_after_a_fall():
    """Asked to lower the COM by 12 cm, the body goes below MIN_BODY_HEIGHT: a fall, and the
    run stops stop_after_fall later instead of running the whole second."""
    r = simulate(DOWN, "partial-ik-com", protocol=SHORT)
    assert r.fell and "body height" in r.fall_reason
    # the first fallen sample, then exactly stop_after_fall more
    assert r.t[-1] == pytest.approx(r.fall_time + SHORT.stop_after_fall, abs=1e-9)
    assert r.t[-1] < DOWN.duration
    k = r.end_index
    assert r.t[k] == r.fall_time and r.body_height[k] < MIN_BODY_HEIGHT
    assert np.all(r.body_height[:k] >= MIN_BODY_HEIGHT)


def test_the_snapshot_at_the_fall_is_the_image_at_the_fall_time():
    """``snapshot_at_fall`` renders at the sample of the result's ``fall_time``: the same image
    as a second run stopped there with a snapshot requested at that time (what the paper kind
    did before), and no snapshot when the run does not fall."""
    size = (64, 48)
    first = run(DOWN, "partial-ik-com", protocol=SHORT, snapshot_size=size, snapshot_at_fall=True)
    r = first.result
    assert r.fell and list(first.snapshots) == [r.fall_time]
    short = Protocol(**{**SHORT.__dict__, "max_case_time": r.fall_time})
    again = run(DOWN, "partial-ik-com", protocol=short, snapshot_times=(r.fall_time,),
                snapshot_size=size)  # fmt: skip
    image = again.snapshots[r.fall_time]
    assert image.shape == (48, 64, 3) and image.std() > 0  # a picture, not a blank
    assert np.array_equal(first.snapshots[r.fall_time], image)
    calm = run(FOUR_STILL, "hybrid", protocol=SHORT, snapshot_size=size, snapshot_at_fall=True)
    assert not calm.result.fell and calm.snapshots == {}


def test_bad_arguments():
    with pytest.raises(ValueError, match="unknown controller"):
        run(FOUR_STILL, "magic")
    with pytest.raises(ValueError, match=r"must be a wbj\.Case"):
        run("case2", "hybrid")


def test_the_preparation_takes_the_protocol_times():
    """settle + shift + shift_hold + lift + lift_hold of simulated time, and the drive keeps the
    protocol's anti-windup setting."""
    for anti_windup in (True, False):
        protocol = Protocol(**{**SHORT.__dict__, "anti_windup": anti_windup})
        with World() as world:
            drive = prepare(world, SWING, protocol, DEFAULT_GAINS)
            t = world.state().t
        total = SHORT.settle_time + SHORT.shift_time + SHORT.shift_hold
        total += SHORT.lift_time + SHORT.lift_hold
        assert t == pytest.approx(total, abs=1e-9)
        assert drive.anti_windup is anti_windup


def test_simulate_passes_its_options_on():
    """``simulate`` is ``run(...).result`` with every option; the default controller is the
    hybrid; other gains give another run."""
    from wbj.controllers import ControllerGains

    cut = Protocol(**{**SHORT.__dict__, "max_case_time": 0.03})
    a = simulate(THREE_SIDEWAYS, protocol=cut)
    assert a.controller == "hybrid"
    b = run(THREE_SIDEWAYS, protocol=cut).result
    np.testing.assert_array_equal(a.q_a, b.q_a)
    gains = ControllerGains(K_com=0.5)
    c = simulate(THREE_SIDEWAYS, "hybrid", gains=gains, protocol=cut)
    d = run(THREE_SIDEWAYS, "hybrid", gains=gains, protocol=cut).result
    np.testing.assert_array_equal(c.q_a, d.q_a)
    assert not np.array_equal(c.q_a, a.q_a)
