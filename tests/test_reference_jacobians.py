"""The reference's whole-body Jacobians (eq. 10, 12, 14, 16) against Pinocchio's floating base.

For every sampled state and stance set, take an orthonormal basis of the velocities
``v = [base twist (body frame); q'_a]`` that keep the stance feet fixed (null space of the stacked
stance-foot Jacobians). On each basis motion the body's world velocity, angular velocity, COM
velocity and swing-foot velocity that Pinocchio computes must equal the reference's Jacobians
times ``q'_a``. The relations are exact, so the tolerance is 1e-9 (observed ~1e-13).
"""

from __future__ import annotations

import numpy as np
import pytest

from wbj.model import LEGS, STANCE_SETS
from wbj.reference import control_law as cl
from wbj.reference.pinocchio_model import default_model
from wbj.reference.sampling import random_states

N_STATES = 100  # per stance set
TOL = 1e-9  # [m/s or rad/s per unit basis velocity]
STATES = random_states(N_STATES, seed=20070410)


def _swing(stance: tuple[str, ...]) -> str | None:
    rest = [leg for leg in LEGS if leg not in stance]
    return rest[0] if rest else None


@pytest.mark.parametrize("stance", STANCE_SETS, ids=["-".join(s) for s in STANCE_SETS])
def test_jacobians_match_floating_base_on_contact_consistent_motions(stance):
    robot = default_model()
    worst = 0.0
    for st in STATES:
        V = robot.contact_motion_basis(st.x_b, st.R_b, st.q_a, stance)  # (18, k)
        assert V.shape == (18, 18 - 3 * len(stance))
        # the basis really keeps the stance feet fixed
        Jc = robot.contact_jacobian(st.x_b, st.R_b, st.q_a, stance)
        assert np.abs(Jc @ V).max() <= TOL

        xd_b = st.R_b @ V[:3]  # free-flyer linear velocity is in the body frame
        omega = st.R_b @ V[3:6]  # so is its angular velocity
        qd_a = V[robot.v_index]  # (12, k), JOINT_NAMES order
        com_velocity = robot.com_jacobian_world(st.x_b, st.R_b, st.q_a) @ V

        kin = robot.body_kinematics(st.q_a)
        jac = cl.whole_body_jacobians(st.R_b, kin, stance)
        errors = {
            "eq10 J_XB": jac.cob @ qd_a - xd_b,
            "eq12 J_w": jac.angular @ qd_a - omega,
            "eq14 J_XM": jac.com @ qd_a - com_velocity,
            # eq. 12's least-squares dR/dq is exactly [w]x R_b on these motions
            "eq12 dR": np.einsum("jab,jk->kab", jac.dR, qd_a)
            - np.einsum("kab,bc->kac", np.stack([cl.skew(w) for w in omega.T]), st.R_b),
        }
        swing = _swing(stance)
        if swing is None:
            assert jac.swing is None
        else:
            foot_velocity = robot.foot_jacobian(st.x_b, st.R_b, st.q_a, swing) @ V
            errors["eq16 J_XSW"] = jac.swing @ qd_a - foot_velocity
        for name, err in errors.items():
            e = float(np.abs(err).max())
            worst = max(worst, e)
            assert e <= TOL, f"{name}: error {e:.3e} at q_a={st.q_a}"
    assert worst <= TOL


def test_basis_motions_are_nontrivial():
    """The contact-consistent basis moves the body (it is not only the swing leg)."""
    robot = default_model()
    st = STATES[0]
    V = robot.contact_motion_basis(st.x_b, st.R_b, st.q_a, ("FR", "BL", "BR"))
    assert np.linalg.matrix_rank(V[:6]) == 6


def test_swing_leg_columns_of_cob_jacobian_are_zero():
    """Eq. 10: only stance legs enter ``J_XB``."""
    robot = default_model()
    for st in STATES[:20]:
        kin = robot.body_kinematics(st.q_a)
        for stance in STANCE_SETS[1:]:
            i = LEGS.index(_swing(stance))
            J = cl.cob_jacobian(st.R_b, kin, stance)
            assert np.all(J[:, 3 * i : 3 * i + 3] == 0.0)


def test_jacobians_against_finite_differences_of_pinocchio_along_contact_motion():
    """Integrate a contact-consistent motion with ``pin.integrate`` for a tiny step: the world COM
    moves by ``J_XM q'_a dt`` to second order (an end-to-end check of eq. 14 with positions)."""
    import pinocchio as pin

    robot = default_model()
    stance = ("FL", "BL", "BR")
    dt = 1e-6  # [s]
    for st in STATES[:20]:
        V = robot.contact_motion_basis(st.x_b, st.R_b, st.q_a, stance)
        v = V @ np.linspace(1.0, -1.0, V.shape[1])
        q = robot.configuration(st.x_b, st.R_b, st.q_a)
        q_plus = pin.integrate(robot.model, q, v * dt)
        q_minus = pin.integrate(robot.model, q, -v * dt)
        c_plus = pin.centerOfMass(robot.model, robot.data, q_plus, False).copy()
        c_minus = pin.centerOfMass(robot.model, robot.data, q_minus, False).copy()
        jac = cl.whole_body_jacobians(st.R_b, robot.body_kinematics(st.q_a), stance)
        fd = (c_plus - c_minus) / (2 * dt)
        assert np.abs(jac.com @ v[robot.v_index] - fd).max() <= 1e-6
