"""Every measure of a walk (wbj.locomotion.measures) on hand-built traces whose answer is known:
distance, duration and speed, stance slip, static margin, the stop at a fall, the loads."""

from __future__ import annotations

import numpy as np
import pytest

from wbj.locomotion.log import PHASES, WalkTrace
from wbj.locomotion.measures import measure, static_margins

DT = 0.001  # [s]
# feet on the corners of a 0.2 m x 0.16 m rectangle, LEGS order (FL, FR, BL, BR)
FEET = np.array([[0.1, 0.08, 0.0], [0.1, -0.08, 0.0], [-0.1, 0.08, 0.0], [-0.1, -0.08, 0.0]])


def _trace(n_steps: int, per_step: int, com_x, stance=None, feet=None) -> WalkTrace:
    """A trace of ``n_steps`` steps of ``per_step`` samples each; COM x from ``com_x(t)``."""
    n = n_steps * per_step
    t = np.arange(n) * DT
    com = np.zeros((n, 3))
    com[:, 0] = com_x(t)
    com[:, 2] = 0.13
    contact = np.repeat(FEET[None], n, axis=0) if feet is None else feet
    st = np.ones((n, 4), dtype=bool) if stance is None else stance
    return WalkTrace(
        t=t, com=com, com_ref=com.copy(), x_b=com.copy(), R_b=np.repeat(np.eye(3)[None], n, 0),
        body_height=np.full(n, 0.14), contact_point=contact, normal_force=np.full((n, 4), 6.7),
        stance=st, phase=np.full(n, PHASES.index("shift")), step=np.repeat(np.arange(n_steps),
        per_step), non_foot_contact=np.zeros(n, dtype=bool),
    )  # fmt: skip


def test_distance_duration_and_speed_of_a_steady_walk():
    v = 0.025  # [m/s]
    trace = _trace(3, 1000, lambda t: v * t)
    m = measure(trace, steps=2, fall_index=None)  # the third step did not complete
    last = 1999  # the last sample of the second step
    assert m.steps == 2
    assert m.duration_s == pytest.approx(last * DT, abs=1e-12)
    assert m.distance_m == pytest.approx(v * last * DT, abs=1e-12)
    assert m.speed_m_s == pytest.approx(v, abs=1e-12)


def test_distance_is_the_net_forward_travel_not_the_path_length():
    # forward 4 cm and back 1 cm within the steps: 3 cm net, whatever the wiggle
    trace = _trace(2, 1000, lambda t: 0.04 * np.minimum(t, 1.0) - 0.01 * np.maximum(t - 1.0, 0))
    m = measure(trace, steps=2, fall_index=None)
    assert m.distance_m == pytest.approx(0.04 - 0.01 * 0.999, abs=1e-9)


def test_no_completed_step_gives_zero_distance_and_speed():
    m = measure(_trace(1, 500, lambda t: 0.1 * t), steps=0, fall_index=None)
    assert (m.steps, m.distance_m, m.duration_s, m.speed_m_s) == (0, 0.0, 0.0, 0.0)
    assert m.max_stance_slip_m == 0.0


def test_slip_is_the_largest_slide_of_a_foot_down_through_the_step():
    n = 1000
    feet = np.repeat(FEET[None], 2 * n, axis=0).copy()
    stance = np.ones((2 * n, 4), dtype=bool)
    # step 0: FR slides 4 mm along x and 3 mm along y (5 mm); BL swings 8 cm (not down
    # throughout, not slip); step 1: FL slides 2 mm and comes back (2 mm, not 0)
    s = np.linspace(0.0, 1.0, n)
    feet[:n, 1, 0] += 0.004 * s
    feet[:n, 1, 1] += 0.003 * s
    feet[:n, 2, 0] += 0.08 * s
    stance[100:900, 2] = False
    feet[n:, 0, 0] += 0.002 * np.sin(np.pi * s)
    trace = _trace(2, n, lambda t: 0 * t, stance=stance, feet=feet)
    m = measure(trace, steps=2, fall_index=None)
    assert m.max_stance_slip_m == pytest.approx(0.005, abs=1e-9)
    m1 = measure(trace._replace(step=np.r_[np.zeros(n, int), np.ones(n, int)]), 1, None)
    assert m1.max_stance_slip_m == pytest.approx(0.005, abs=1e-9)  # step 0 alone
    feet[:n, 1] = FEET[1]  # FR still: now the largest is FL's 2 mm in step 1
    trace = _trace(2, n, lambda t: 0 * t, stance=stance, feet=feet)
    assert measure(trace, 2, None).max_stance_slip_m == pytest.approx(0.002, abs=1e-6)


def test_static_margin_in_the_polygon_of_the_feet_down():
    # COM 3 cm forward of the centre: 7 cm from the front edge, 8 cm from the sides
    trace = _trace(1, 100, lambda t: 0.03 + 0 * t)
    assert measure(trace, 1, None).min_margin_m == pytest.approx(0.07, abs=1e-12)
    # FL up: the triangle FR, BL, BR, whose long edge FR-BL passes through the centre
    stance = np.ones((100, 4), dtype=bool)
    stance[:, 0] = False
    trace = _trace(1, 100, lambda t: 0.03 + 0 * t, stance=stance)
    # line through FR (0.1, -0.08) and BL (-0.1, 0.08): 0.8 x + y = 0; the COM (0.03, 0) lies
    # on FL's side of it, outside the triangle, by 0.024 / |(0.8, 1)|
    expected = -0.024 / np.hypot(0.8, 1.0)
    assert measure(trace, 1, None).min_margin_m == pytest.approx(expected, abs=1e-12)


def test_the_margin_stops_at_the_fall():
    # inside (margin 0.07) until sample 300, then the COM runs out of the polygon
    trace = _trace(1, 1000, lambda t: np.where(t < 0.3, 0.03, 0.5))
    assert measure(trace, 0, fall_index=300).min_margin_m == pytest.approx(0.07, abs=1e-12)
    assert measure(trace, 0, fall_index=None).min_margin_m < 0
    t, _ = static_margins(trace, 300)
    assert np.all(t < 0.3) and len(t) == 60  # one sample every 5 ms


def test_a_walk_that_keeps_the_speed_rules_plan_measures_the_commanded_speed():
    # the speed rule (wbj.locomotion.gait.gait_for_speed): n steps, each lasting
    # walked_step_time, cover planned_distance. A trace that does exactly that (the COM on
    # each step's planned goal by the step's end) measures the command, less the one period
    # the measure's time (first to last sample) leaves out
    from wbj.locomotion.gait import gait_for_speed, planned_distance, walked_step_time

    stance = FEET[:, :2]
    v, n = 0.04, 4  # [m/s], steps
    gait = gait_for_speed(v, steps=n, stance_xy=stance)
    per_step = round(walked_step_time(gait) / DT)
    goals = [planned_distance(k + 1, gait.stride, gait.margin, stance) for k in range(n)]
    reached = np.array([0.0, *goals])  # the COM stands on the feet's centroid, x = 0

    def com_x(t):  # on the last goal reached, the step's own from the step's last sample
        i = np.rint(t / DT).astype(int)
        return reached[i // per_step + (i % per_step == per_step - 1)]

    trace = _trace(n, per_step, com_x)
    m = measure(trace, steps=n, fall_index=None)
    assert m.distance_m == pytest.approx(goals[-1], abs=1e-12)
    assert m.duration_s == pytest.approx((n * per_step - 1) * DT, abs=1e-9)
    assert m.speed_m_s == pytest.approx(v * walked_step_time(gait) / (per_step * DT)
                                        * n * per_step / (n * per_step - 1), rel=1e-9)  # fmt: skip
    assert m.speed_m_s == pytest.approx(v, rel=2e-3)  # 1 ms of 4 steps of 0.4 s, the rounding
