"""wbj's contract API (generated code) against the independent Pinocchio + numpy reference.

Feet and COM must agree to 1e-12, the Jacobians of eq. 10–16 and the controller ticks to 1e-9,
on 100 seeded states (joints inside the limits, body rotated up to 30°) and every stance set.

The tick comparison is the benchmark's own (:func:`wbj.bench.check_agreement`), so the test and
``python -m wbj bench`` check the same thing.
"""

from __future__ import annotations

import numpy as np
import pytest

from wbj.bench import check_agreement
from wbj.controllers.gains import ControllerGains
from wbj.model import LEGS, STANCE_SETS
from wbj.reference import control_law as cl
from wbj.reference.pinocchio_model import default_model
from wbj.reference.sampling import random_states

N_STATES = 100
TOL_FK = 1e-12  # [m]
TOL_JAC = 1e-9  # [m/rad], [rad/rad]
TOL_TICK = 1e-9  # [rad/s], [m]
STATES = random_states(N_STATES, seed=31337)
IDS = ["-".join(s) for s in STANCE_SETS]


def _swing(stance: tuple[str, ...]) -> str | None:
    rest = [leg for leg in LEGS if leg not in stance]
    return rest[0] if rest else None


def test_feet_and_com_body():
    from wbj import kinematics

    robot = default_model()
    for st in STATES:
        kin = robot.body_kinematics(st.q_a)
        feet = np.asarray(kinematics.feet_body(st.q_a))
        com = np.asarray(kinematics.com_body(st.q_a))
        assert feet.shape == (4, 3) and com.shape == (3,)
        assert np.abs(feet - kin.feet).max() <= TOL_FK
        assert np.abs(com - kin.com).max() <= TOL_FK


@pytest.mark.parametrize("stance", STANCE_SETS, ids=IDS)
def test_whole_body_jacobians(stance):
    from wbj import jacobians

    robot = default_model()
    swing = _swing(stance)
    for st in STATES:
        ref = cl.whole_body_jacobians(st.R_b, robot.body_kinematics(st.q_a), stance)
        pairs = {
            "cob (eq. 10)": (jacobians.cob(st.R_b, st.q_a, stance), ref.cob),
            "angular (eq. 12)": (jacobians.angular(st.R_b, st.q_a, stance), ref.angular),
            "com (eq. 14)": (jacobians.com(st.R_b, st.q_a, stance), ref.com),
        }
        if swing is not None:
            pairs["swing_foot (eq. 16)"] = (
                jacobians.swing_foot(st.R_b, st.q_a, stance, swing),
                ref.swing,
            )
        for name, (got, want) in pairs.items():
            got = np.asarray(got)
            assert got.shape == (3, 12), name
            err = float(np.abs(got - want).max())
            assert err <= TOL_JAC, f"{name}: |wbj - reference| = {err:.3e} at q_a={st.q_a}"


def test_ticks():
    worst = check_agreement(STATES, ControllerGains())
    assert len(worst) == len(cl.CONTROLLERS) * len(STANCE_SETS)
    bad = {pair: err for pair, err in worst.items() if not err <= TOL_TICK}
    assert not bad, f"ticks differ from the reference by more than {TOL_TICK:g}: {bad}"
