"""wbj's generated Jacobians against Pinocchio's floating base, directly: on contact-consistent
motions the paper's Jacobians are exact (expect ~1e-12, assert ≤ 1e-9)."""

from __future__ import annotations

import pytest

from wbj.model import STANCE_SETS
from wbj.reference.checks import floating_base_errors
from wbj.reference.sampling import random_states

TOL = 1e-9  # [m/s, rad/s per unit basis velocity]
STATES = random_states(100, seed=1905)


@pytest.mark.parametrize("stance", STANCE_SETS, ids="-".join)
def test_generated_jacobians_match_pinocchio_floating_base(stance):
    worst = {}
    for st in STATES:
        for name, err in floating_base_errors(st.x_b, st.R_b, st.q_a, stance).items():
            worst[name] = max(worst.get(name, 0.0), err)
    assert len(worst) == (3 if len(stance) == 4 else 4)
    for name, err in worst.items():
        assert err <= TOL, f"{name}: {err:.2e}"


def test_leg_jacobians_match_pinocchio():
    """J_leg,i (eq. 3) from the generated code against Pinocchio's frame Jacobians."""
    import numpy as np

    from wbj import kinematics
    from wbj.reference import pinocchio_model

    for st in STATES:
        got = kinematics.leg_jacobians(st.q_a)
        assert got.shape == (4, 3, 3)
        np.testing.assert_allclose(got, pinocchio_model.leg_jacobians(st.q_a), rtol=0, atol=1e-12)
