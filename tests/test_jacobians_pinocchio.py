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
