"""Independent checks of wbj's whole-body Jacobians against Pinocchio's floating base.

On every velocity ``v = [base twist; q'_a]`` that keeps the stance feet fixed (the null space of
the stacked stance-foot Jacobians), the paper's Jacobians are exact: the body, its rotation, the
COM and the swing foot move with ``J q'_a``. Used by the tests and by notebook 02 (LittleDog, the
default) and by :func:`wbj.reference.robot_checks.whole_body_errors` (any robot: its Pinocchio
model :class:`~wbj.reference.pinocchio_robot.PinocchioRobot` and its ``robot.jacobians``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np

from wbj import jacobians as littledog_jacobians
from wbj.model import LEGS
from wbj.reference.pinocchio_model import default_model


class FloatingBaseModel(Protocol):
    """What the check reads of a Pinocchio model: :class:`PinocchioLittleDog` or
    :class:`PinocchioRobot` (velocity ``v`` (nv,), the base twist in the body frame first)."""

    v_index: np.ndarray  # (12,) q'_a[k] -> v[v_index[k]]

    def contact_motion_basis(self, x_b, R_b, q_a, stance: Sequence[str]) -> np.ndarray: ...

    def com_jacobian_world(self, x_b, R_b, q_a) -> np.ndarray: ...  # (3, nv)

    def foot_jacobian(self, x_b, R_b, q_a, leg: str) -> np.ndarray: ...  # (3, nv)


class JacobianSource(Protocol):
    """What the check reads of wbj: :mod:`wbj.jacobians` (LittleDog) or ``robot.jacobians``."""

    def all_jacobians(self, R_b, q_a, stance: Sequence[str]): ...  # .cob .angular .com .swing


def floating_base_errors(
    x_b,
    R_b,
    q_a,
    stance: Sequence[str],
    reference: FloatingBaseModel | None = None,
    jacobians: JacobianSource | None = None,
) -> dict[str, float]:
    """Largest ``|J q'_a − Pinocchio velocity|`` over a contact-consistent basis, per Jacobian.

    Args:
        x_b: (3,) [m] body position; ``R_b`` (3, 3) world-from-body rotation; ``q_a`` (12,)
            [rad] joints in the robot's ``q_a`` order; ``stance`` three or four slots.
        reference: the Pinocchio model (LittleDog's shared :func:`default_model` by default).
        jacobians: wbj's Jacobians of the same robot (:mod:`wbj.jacobians` by default).

    Keys: ``"cob (eq. 10)"``, ``"angular (eq. 12)"``, ``"com (eq. 14)"`` and, with three stance
    feet, ``"swing (eq. 16)"``; values in m/s (rad/s) per unit basis velocity.
    """
    jacobians = littledog_jacobians if jacobians is None else jacobians
    robot = default_model() if reference is None else reference
    legs = tuple(stance)
    V = robot.contact_motion_basis(x_b, R_b, q_a, legs)  # (nv, k), body-frame base twist first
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
