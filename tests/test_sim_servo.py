"""The servo scheme on a lifted leg: explicit 1 ms PD is unstable, the chosen scheme is not."""

from __future__ import annotations

import numpy as np

from wbj import model
from wbj.sim import SimConfig, World

ZERO = np.zeros(model.N_JOINTS)
KNEE = model.JOINT_NAMES.index("FR_knee")
STEP = 0.3  # [rad] knee step command


def _knee_step(config: SimConfig, duration: float = 0.3) -> np.ndarray:
    """Knee error q - q_cmd [rad] per control period after a step command, body on a stand."""
    with World(config) as w:
        w.fix_base(0.4)
        q_cmd = model.Q_NOMINAL.copy()
        q_cmd[KNEE] += STEP
        errors = []
        for _ in range(round(duration / config.dt)):
            w.step(q_cmd, ZERO)
            errors.append(w.state().q_a[KNEE] - q_cmd[KNEE])
            assert not w.state().in_contact.any()
    return np.array(errors)


def test_explicit_pd_at_1ms_is_unstable_on_a_free_leg() -> None:
    err = _knee_step(SimConfig(implicit_swing_damping=False), duration=0.2)
    assert np.abs(err[-50:]).max() > 0.1  # torque-saturated limit cycle, never settles


def test_lifted_knee_step_is_stable_and_matches_the_servo_law() -> None:
    err = _knee_step(SimConfig())
    # Overdamped servo (zeta ~ 8): after the sub-ms fast mode the knee follows the slow pole
    # k / b = 20.9 1/s, e(t) = -0.3 exp(-t k / b), plus a small gravity offset.
    t = np.arange(1, err.size + 1) * 1e-3
    rate = model.SERVO_STIFFNESS[KNEE] / model.SERVO_DAMPING[KNEE]
    first_order = -STEP * np.exp(-t * rate)
    assert np.abs(err - first_order)[20:].max() < 3e-3
    # No oscillation growth: the error decreases monotonically in magnitude after 5 ms.
    assert np.all(np.diff(np.abs(err[5:])) < 1e-5)
    assert abs(err[-1]) < 2e-3


def test_implicit_scheme_matches_substepped_reference() -> None:
    reference = _knee_step(SimConfig(implicit_swing_damping=False, servo_substeps=8), 0.15)
    err = _knee_step(SimConfig(), 0.15)
    assert np.abs(err - reference).max() < 3e-3
