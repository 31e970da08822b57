"""Whole-body Jacobians of a point-foot quadruped with three or four feet down (generated code).

Each function maps joint velocities ``q'_a`` (12,) [rad/s] to a world-frame velocity (3,): it
returns a (3, 12) numpy array [m/rad, or rad/rad for :func:`angular`]. Arguments: ``R_b`` the
(3, 3) world-from-body rotation, ``q_a`` the (12,) joint angles [rad] in
:data:`wbj.model.JOINT_NAMES` order, ``stance`` a sequence of three or four leg names. The stance
feet are held fixed in the world; the swing leg's columns of the COB, rotation and COM Jacobians
are zero (eq. 10). Equations of Shkolnik & Tedrake (ICRA 2007) as corrected in
``paper/equations.md``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from wbj import validation
from wbj.codegen_runtime import FastFunction
from wbj.model import LEGS, N_JOINTS

_functions: dict[tuple[str, ...], FastFunction] = {}


class WholeBodyJacobians(NamedTuple):
    """All whole-body Jacobians at one configuration, each (3, 12)."""

    cob: np.ndarray  # eq. 10, d X_B / d q_a [m/rad]
    angular: np.ndarray  # eq. 12, omega = J q'_a [rad/rad]
    com: np.ndarray  # eq. 14, d X_MG / d q_a [m/rad]
    swing: np.ndarray | None  # eq. 16, d X_SWG / d q_a [m/rad]; None with four stance feet


def all_jacobians(R_b, q_a, stance: Sequence[str]) -> WholeBodyJacobians:
    """Every whole-body Jacobian of ``stance`` at ``(R_b, q_a)`` in one generated call."""
    legs = validation.stance(stance)
    R = validation.rotation(R_b)
    q = validation.as_array(q_a, (N_JOINTS,), "q_a")
    f = _functions.get(legs)
    if f is None:
        f = _functions[legs] = FastFunction("jacobians_" + "_".join(legs))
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


def cob(R_b, q_a, stance: Sequence[str]) -> np.ndarray:
    """Eq. 10: ``J_XB = ∂X_B/∂q_a``, the centre-of-body Jacobian (3, 12) [m/rad]."""
    return all_jacobians(R_b, q_a, stance).cob


def angular(R_b, q_a, stance: Sequence[str]) -> np.ndarray:
    """Eq. 12 as angular velocity: ``ω = J q'_a`` in world axes, (3, 12) [rad/rad].

    Column j is ``vee`` of the skew part of ``(∂R_B/∂q_a,j) R_bᵀ``.
    """
    return all_jacobians(R_b, q_a, stance).angular


def com(R_b, q_a, stance: Sequence[str]) -> np.ndarray:
    """Eq. 14: ``J_XM = ∂X_MG/∂q_a``, the whole-robot COM Jacobian (3, 12) [m/rad]."""
    return all_jacobians(R_b, q_a, stance).com


def swing_foot(R_b, q_a, stance: Sequence[str], leg: str) -> np.ndarray:
    """Eq. 16: ``J_XSW = ∂X_SWG/∂q_a`` of the swing foot ``leg``, (3, 12) [m/rad].

    ``leg`` must be the one leg not in ``stance`` (three stance feet).
    """
    legs = validation.stance(stance)
    swing_leg = validation.leg(leg)
    if swing_leg in legs:
        raise ValueError(
            f"leg {swing_leg!r} is a stance leg of {legs}; the swing-foot Jacobian is defined for "
            f"the one leg not in a three-foot stance"
        )
    result = all_jacobians(R_b, q_a, legs)
    assert result.swing is not None and [x for x in LEGS if x not in legs] == [swing_leg]
    return result.swing
