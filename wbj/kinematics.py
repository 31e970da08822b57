"""Body-frame kinematics of the robot (generated code): feet and the whole-robot COM.

Paper eq. 1 (``FP_L``) and eq. 13 (``X_ML``). ``q_a`` is the (12,) joint vector in
:data:`wbj.model.JOINT_NAMES` order [rad]; results in metres, body frame (x forward, y left, z up).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from wbj import validation
from wbj.codegen_runtime import FastFunction
from wbj.model import N_JOINTS

_kinematics: FastFunction | None = None


def _evaluate(q_a) -> FastFunction:
    global _kinematics
    q = validation.as_array(q_a, (N_JOINTS,), "q_a")
    if _kinematics is None:
        _kinematics = FastFunction("kinematics")
    _kinematics.inputs[0][:] = q
    _kinematics()
    return _kinematics


def _feet_and_com(q_a) -> tuple[np.ndarray, np.ndarray]:
    f = _evaluate(q_a)
    feet = f.outputs[0].reshape(4, 3).copy()  # column-major (3, 4) == rows of (4, 3)
    return feet, f.outputs[1].copy()


def feet_body(q_a) -> np.ndarray:
    """``FP_L``: the four foot centres in the body frame [m], (4, 3), rows in ``LEGS`` order."""
    return _feet_and_com(q_a)[0]


def com_body(q_a) -> np.ndarray:
    """``X_ML``: the whole-robot centre of mass in the body frame [m], (3,)."""
    return _feet_and_com(q_a)[1]


def leg_jacobians(q_a) -> np.ndarray:
    """``J_leg,i = ∂FP_L,i/∂q_i`` of the four legs [m/rad], (4, 3, 3), ``LEGS`` order (eq. 3)."""
    # column-major (3, 12) = four (3, 3) blocks side by side
    return _evaluate(q_a).outputs[2].reshape(4, 3, 3).transpose(0, 2, 1).copy()


class WorldPoints(NamedTuple):
    """Feet and COM in the world frame [m] for a body pose."""

    feet_world: np.ndarray  # (4, 3) FP_G, rows in LEGS order (eq. 1)
    com_world: np.ndarray  # (3,) X_MG (eq. 13)


def world_points(x_b, R_b, q_a) -> WorldPoints:
    """Eq. 1 and 13: ``FP_G = X_B + R_B FP_L`` and ``X_MG = X_B + R_B X_ML``."""
    x = validation.as_array(x_b, (3,), "x_b")
    R = validation.rotation(R_b)
    feet, com = _feet_and_com(q_a)
    return WorldPoints(x + feet @ R.T, x + R @ com)
