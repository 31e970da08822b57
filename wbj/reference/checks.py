"""Independent checks of wbj's whole-body Jacobians against Pinocchio's floating base.

On every velocity ``v = [base twist; q'_a]`` that keeps the stance feet fixed (the null space of
the stacked stance-foot Jacobians), the paper's Jacobians are exact: the body, its rotation, the
COM and the swing foot move with ``J q'_a``. Used by the tests and by notebook 02.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from wbj import jacobians
from wbj.model import LEGS
from wbj.reference.pinocchio_model import default_model


def floating_base_errors(x_b, R_b, q_a, stance: Sequence[str]) -> dict[str, float]:
    """Largest ``|J q'_a − Pinocchio velocity|`` over a contact-consistent basis, per Jacobian.

    Keys: ``"cob (eq. 10)"``, ``"angular (eq. 12)"``, ``"com (eq. 14)"`` and, with three stance
    feet, ``"swing (eq. 16)"``; values in m/s (rad/s) per unit basis velocity.
    """
    robot = default_model()
    legs = tuple(stance)
    V = robot.contact_motion_basis(x_b, R_b, q_a, legs)  # (18, k), body-frame base twist first
    xd_b, omega = R_b @ V[:3], R_b @ V[3:6]
    qd_a = V[robot.v_index]
    J = jacobians.all_jacobians(R_b, q_a, legs)
    errors = {
        "cob (eq. 10)": J.cob @ qd_a - xd_b,
        "angular (eq. 12)": J.angular @ qd_a - omega,
        "com (eq. 14)": J.com @ qd_a - robot.com_jacobian_world(x_b, R_b, q_a) @ V,
    }
    swing = [leg for leg in LEGS if leg not in legs]
    if swing:
        foot = robot.foot_jacobian(x_b, R_b, q_a, swing[0]) @ V
        errors["swing (eq. 16)"] = J.swing @ qd_a - foot
    return {name: float(np.abs(err).max()) for name, err in errors.items()}
