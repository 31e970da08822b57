"""Whole-body Jacobians (paper eq. 10, 12, 14, 16) of any :class:`~wbj.robots.robot.Robot`.

The same equations as LittleDog's generated ``jacobians_<stance>`` (``derivations/wholebody.py``'s
:func:`~derivations.wholebody.whole_body`), assembled on the robot's symbolic kinematics
(:func:`wbj.robots.kinematics.symbolic_kinematics`) into one CasADi function per stance set,
all five in one compilation unit of the robot's code (:mod:`wbj.robots.code`: written into the
compile cache on first use, compiled once per machine).
Arguments, shapes, results and input checks as :mod:`wbj.jacobians`: ``R_b`` (3, 3)
world-from-body, ``q_a`` (12,) [rad] in ``robot.joint_names`` order, ``stance`` three or four
slots; each Jacobian (3, 12).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import casadi as ca
import numpy as np

from wbj import validation
from wbj.codegen_runtime import FastFunction
from wbj.model import LEGS, N_JOINTS
from wbj.robots import code
from wbj.robots.description import RobotDescription
from wbj.robots.kinematics import symbolic_kinematics


class WholeBodyJacobians(NamedTuple):
    """All whole-body Jacobians at one configuration, each (3, 12) (as
    :class:`wbj.jacobians.WholeBodyJacobians`)."""

    cob: np.ndarray  # eq. 10, d X_B / d q_a [m/rad]
    angular: np.ndarray  # eq. 12, omega = J q'_a [rad/rad]
    com: np.ndarray  # eq. 14, d X_MG / d q_a [m/rad]
    swing: np.ndarray | None  # eq. 16, d X_SWG / d q_a [m/rad]; None with four stance feet


def jacobians_function(robot: RobotDescription, stance: tuple[str, ...]) -> ca.Function:
    """``jacobians_<name>_<stance>(R_b, q_a) -> (cob, angular, com, swing)``, each (3, 12);
    ``swing`` is zero with four stance feet."""
    from derivations.wholebody import whole_body

    q_a, terms = symbolic_kinematics(robot)
    R_b = ca.SX.sym("R_b", 3, 3)
    wb = whole_body(R_b, terms, stance)
    swing = wb.swing if wb.swing is not None else ca.SX.zeros(3, N_JOINTS)
    return ca.Function(
        f"jacobians_{robot.identifier}_{'_'.join(stance)}",
        [R_b, q_a],
        [ca.densify(m) for m in (wb.cob, wb.angular, wb.com, swing)],
        ["R_b", "q_a"],
        ["cob", "angular", "com", "swing"],
    )


class RobotJacobians:
    """``all_jacobians``, ``cob``, ``angular``, ``com``, ``swing_foot`` of one robot, as
    :mod:`wbj.jacobians`."""

    def __init__(self, robot: RobotDescription) -> None:
        self.robot = robot
        self._functions: dict[tuple[str, ...], FastFunction] = {}

    def all_jacobians(self, R_b, q_a, stance: Sequence[str]) -> WholeBodyJacobians:
        """Every whole-body Jacobian of ``stance`` at ``(R_b, q_a)`` in one call."""
        legs = validation.stance(stance)
        R = validation.rotation(R_b)
        q = validation.as_array(q_a, (N_JOINTS,), "q_a")
        f = self._functions.get(legs)
        if f is None:
            name = f"jacobians_{self.robot.identifier}_{'_'.join(legs)}"
            built = code.function(
                self.robot, "jacobians", name, lambda: jacobians_function(self.robot, legs)
            )
            f = self._functions[legs] = FastFunction(built.name(), built=built)
        f.inputs[0][:] = R.ravel(order="F")
        f.inputs[1][:] = q
        f()
        cob, angular, com, swing = (out.reshape(12, 3).T.copy() for out in f.outputs)
        if not all(np.all(np.isfinite(m)) for m in (cob, angular, com, swing)):
            raise ValueError(
                f"the Jacobians are not defined at this configuration for stance {legs}: "
                "the stance feet, seen from the body, must not be coplanar with the body origin"
            )
        return WholeBodyJacobians(cob, angular, com, swing if len(legs) == 3 else None)

    def cob(self, R_b, q_a, stance: Sequence[str]) -> np.ndarray:
        """Eq. 10: ``J_XB = ∂X_B/∂q_a`` (3, 12) [m/rad]."""
        return self.all_jacobians(R_b, q_a, stance).cob

    def angular(self, R_b, q_a, stance: Sequence[str]) -> np.ndarray:
        """Eq. 12 as angular velocity: ``ω = J q'_a`` in world axes, (3, 12) [rad/rad]."""
        return self.all_jacobians(R_b, q_a, stance).angular

    def com(self, R_b, q_a, stance: Sequence[str]) -> np.ndarray:
        """Eq. 14: ``J_XM = ∂X_MG/∂q_a`` (3, 12) [m/rad]."""
        return self.all_jacobians(R_b, q_a, stance).com

    def swing_foot(self, R_b, q_a, stance: Sequence[str], leg: str) -> np.ndarray:
        """Eq. 16: ``J_XSW = ∂X_SWG/∂q_a`` of the swing foot ``leg`` (3, 12) [m/rad]; ``leg``
        must be the one slot not in a three-foot ``stance``."""
        legs = validation.stance(stance)
        swing_leg = validation.leg(leg)
        if swing_leg in legs:
            raise ValueError(
                f"leg {swing_leg!r} is a stance leg of {legs}; the swing-foot Jacobian is "
                "defined for the one leg not in a three-foot stance"
            )
        result = self.all_jacobians(R_b, q_a, legs)
        assert result.swing is not None and [x for x in LEGS if x not in legs] == [swing_leg]
        return result.swing
