"""SimConfig.servo_delay (issue 18): a delay inside the position servo's loop, on a lifted leg."""

from __future__ import annotations

import numpy as np
import pytest

from wbj.model import Q_NOMINAL
from wbj.sim import World
from wbj.sim.config import SimConfig

KNEE = 2  # FL knee


def _step_response(delay: float) -> np.ndarray:
    """The FL knee's angle [rad] over 0.4 s after a 0.1 rad step command, body on a stand."""
    with World(SimConfig(servo_delay=delay)) as world:
        world.reset(Q_NOMINAL)
        world.fix_base(0.4)
        world.settle(0.1)
        q_cmd = world.state().q_a.copy()
        q_cmd[KNEE] += 0.1
        angles = []
        for _ in range(400):
            world.step(q_cmd, np.zeros(12))
            angles.append(world.state().q_a[KNEE])
        return np.array(angles) - q_cmd[KNEE]


def test_no_delay_is_first_order_and_a_long_delay_oscillates():
    """Without a delay the servo is first order (no overshoot); with 5 ms it overshoots but
    settles; with 25 ms, past ω d = π/2 (16 ms at 100 rad/s), it does not settle."""
    plain, short, long_ = (_step_response(d) for d in (0.0, 0.005, 0.025))
    assert plain.max() <= 1e-3  # approaches from below: no overshoot
    assert abs(plain[-1]) < 1e-3
    assert short.max() > 5e-3 and abs(short[-1]) < 2e-3  # overshoots, then settles
    assert np.abs(long_[-100:]).max() > 0.02  # still swinging after 0.3 s


def test_bad_servo_delay_is_refused():
    with pytest.raises(ValueError, match="servo_delay"):
        SimConfig(servo_delay=-1e-3)
    with pytest.raises(ValueError, match="servo_delay"):
        SimConfig(servo="pd", servo_delay=0.01)
    with pytest.raises(ValueError, match="body_mass_scale"):
        SimConfig(body_mass_scale=0.0)
    assert SimConfig(servo_delay=0.0104).servo_delay_steps() == 10
