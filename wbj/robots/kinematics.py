"""Body-frame kinematics of any :class:`~wbj.robots.description.Robot`: the sympy derivation of
``derivations/legs.py`` (its general leg), turned into one CasADi function per robot.

The general leg is derived once per process (sympy, every number a symbol, ~3 s; the CasADi
function ``general_leg``); a robot's function is that leg called at each leg's numbers, built in
memory (~10 ms; the symbolic terms are cached per process by the robot's name and description
hash and shared with :mod:`wbj.robots.jacobians`). Its C code is written into the compile cache
the first time its kinematics are used and compiled once per machine (:mod:`wbj.robots.code`;
a later process loads the library without deriving anything; CasADi's virtual machine under
``WBJ_BACKEND=casadi``), and called through CasADi's buffer interface. The methods have the
signatures, shapes and input checks of :mod:`wbj.kinematics` (LittleDog's, which keeps its
committed generated code).
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Any, NamedTuple

import casadi as ca
import numpy as np

from wbj import validation
from wbj.codegen_runtime import FastFunction
from wbj.model import N_JOINTS
from wbj.robots import code
from wbj.robots.description import LegChain, RobotDescription

if TYPE_CHECKING:
    from derivations.wholebody import LegTerms


class SymbolicKinematics(NamedTuple):
    """A robot's body-frame kinematics as CasADi SX in the symbol ``q_a`` (12, 1): ``terms``
    holds ``foot[slot]`` FP_L,i (3, 1) [m], ``jac[slot]`` J_leg,i (3, 3) [m/rad], ``com`` X_ML
    (3, 1) [m] and ``com_jac`` ∂X_ML/∂q_a (3, 12) [m/rad] (``derivations.wholebody.LegTerms``)."""

    q_a: ca.SX
    terms: LegTerms


GENERAL_LEG_PARAMETERS = 30
"""h, d_1, d_2, d_3, a_1, a_2, a_3, c_1, c_2, c_3: ten 3-vectors (``legs.GeneralLeg``)."""


@functools.cache
def general_leg_function() -> ca.Function:
    """``general_leg(q (3,), p (30,)) -> (foot (3,), foot_jacobian (3, 3), com_1, com_2, com_3)``:
    ``derivations.legs.general_leg`` translated to CasADi once per process."""
    from derivations import legs
    from derivations.to_casadi import sympy_to_casadi

    leg = legs.general_leg()
    q, p = ca.SX.sym("q", 3), ca.SX.sym("p", GENERAL_LEG_PARAMETERS)
    symbols, x = leg.q.col_join(leg.parameters), ca.vertcat(q, p)
    outputs = [sympy_to_casadi(m, symbols, x) for m in (leg.foot, leg.foot_jacobian)]
    outputs += [sympy_to_casadi(m, symbols, x) for m in leg.link_coms]
    return ca.Function("general_leg", [q, p], outputs)


class LegExpression(NamedTuple):
    """One leg's chain in closed form at its robot's numbers, for reading (sympy): ``q`` (3, 1)
    the joint symbols, ``foot`` FP_L,i (3, 1) [m], ``jacobian`` J_leg,i = ∂FP_L,i/∂q_i (3, 3)
    [m/rad]."""

    q: Any
    foot: Any
    jacobian: Any


DISPLAY_ZERO = 1e-9  # a number below this (an axis component ~1e-12 off ±x/±y) shows as 0


def leg_expression(robot: RobotDescription, slot: str, digits: int = 6) -> LegExpression:
    """``derivations.legs.general_leg`` at ``slot``'s numbers, each rounded to ``digits``
    significant digits (|x| < :data:`DISPLAY_ZERO` as 0), simplified: the chain as a reader
    sees it (seconds of sympy; the kinematics use the exact numbers, never this)."""
    import sympy as sp

    from derivations import legs

    leg = legs.general_leg()
    values = leg_parameters(robot.chain(slot))
    numbers = {
        symbol: (0 if abs(v) < DISPLAY_ZERO else sp.Float(float(v), digits))
        for symbol, v in zip(leg.parameters, values, strict=True)
    }
    foot = sp.simplify(leg.foot.subs(numbers))
    return LegExpression(leg.q, foot, foot.jacobian(leg.q))


def leg_parameters(chain: LegChain) -> np.ndarray:
    """(30,) the numbers of ``chain`` in ``derivations.legs.GeneralLeg.parameters`` order."""
    return np.concatenate(
        [chain.hip, chain.offsets.ravel(), chain.axes.ravel(), *(k.com for k in chain.links)]
    )


def _symbolic_kinematics(robot: RobotDescription) -> SymbolicKinematics:
    """Eq. 1's FP_L and J_leg,i = ∂FP_L,i/∂q_i of each leg, ``derivations.legs.general_leg`` at
    the leg's numbers; eq. 13's X_ML = (m_B c_B + Σ m_k p_k(q_a)) / M with each link's COM
    position p_k from the same derivation; ∂X_ML/∂q_a, CasADi's exact derivative of that sum."""
    from derivations.wholebody import LegTerms

    leg = general_leg_function()
    q_a = ca.SX.sym("q_a", N_JOINTS)
    feet, jacobians = {}, {}
    weighted = ca.SX(ca.DM(robot.body.com) * robot.body.mass)
    for i, chain in enumerate(robot.chains):
        foot, jac, *coms = leg(q_a[3 * i : 3 * i + 3], ca.DM(leg_parameters(chain)))
        feet[chain.slot], jacobians[chain.slot] = foot, jac
        for link, com in zip(chain.links, coms, strict=True):
            weighted = weighted + link.mass * com
    com = weighted / robot.mass
    return SymbolicKinematics(q_a, LegTerms(feet, jacobians, com, ca.jacobian(com, q_a)))


_SYMBOLIC: dict[tuple[str, str], SymbolicKinematics] = {}


def symbolic_kinematics(robot: RobotDescription) -> SymbolicKinematics:
    """:func:`_symbolic_kinematics`, built once per process per (name, description hash)."""
    key = (robot.name, robot.description_hash)
    if key not in _SYMBOLIC:
        _SYMBOLIC[key] = _symbolic_kinematics(robot)
    return _SYMBOLIC[key]


def kinematics_function(robot: RobotDescription) -> ca.Function:
    """``kinematics_<name>(q_a) -> (feet_body (3, 4), com_body (3,), leg_jacobians (3, 12),
    com_jacobian (3, 12))`` (:func:`symbolic_kinematics`), as the generated ``kinematics``
    of LittleDog plus ∂X_ML/∂q_a."""
    q_a, terms = symbolic_kinematics(robot)
    slots = [c.slot for c in robot.chains]
    outputs = [
        ca.horzcat(*[terms.foot[s] for s in slots]),
        terms.com,
        ca.horzcat(*[terms.jac[s] for s in slots]),
        terms.com_jac,
    ]
    return ca.Function(
        f"kinematics_{robot.identifier}",
        [q_a],
        [ca.densify(o) for o in outputs],
        ["q_a"],
        ["feet_body", "com_body", "leg_jacobians", "com_jacobian"],
    )


class WorldPoints(NamedTuple):
    """Feet and COM in the world frame [m] for a body pose (fields of
    :class:`wbj.kinematics.WorldPoints`; this layer sits below that module)."""

    feet_world: np.ndarray  # (4, 3) FP_G, rows in slot order (eq. 1)
    com_world: np.ndarray  # (3,) X_MG (eq. 13)


class RobotKinematics:
    """``feet_body``, ``com_body``, ``leg_jacobians``, ``world_points`` (and ``com_jacobian``)
    of one robot, as :mod:`wbj.kinematics`. ``q_a`` (12,) [rad] in ``robot.joint_names`` order."""

    def __init__(self, robot: RobotDescription) -> None:
        self.robot = robot
        function = code.function(
            robot,
            "kinematics",
            f"kinematics_{robot.identifier}",
            lambda: kinematics_function(robot),
        )
        self._f = FastFunction(function.name(), built=function)

    def _evaluate(self, q_a) -> FastFunction:
        self._f.inputs[0][:] = validation.as_array(q_a, (N_JOINTS,), "q_a")
        self._f()
        return self._f

    def _feet_and_com(self, q_a) -> tuple[np.ndarray, np.ndarray]:
        f = self._evaluate(q_a)
        return f.outputs[0].reshape(4, 3).copy(), f.outputs[1].copy()

    def feet_body(self, q_a) -> np.ndarray:
        """``FP_L``: the four foot points in the body frame [m], (4, 3), rows in slot order."""
        return self._feet_and_com(q_a)[0]

    def com_body(self, q_a) -> np.ndarray:
        """``X_ML``: the whole-robot centre of mass in the body frame [m], (3,) (eq. 13)."""
        return self._feet_and_com(q_a)[1]

    def leg_jacobians(self, q_a) -> np.ndarray:
        """``J_leg,i = ∂FP_L,i/∂q_i`` [m/rad], (4, 3, 3), slot order (eq. 3)."""
        return self._evaluate(q_a).outputs[2].reshape(4, 3, 3).transpose(0, 2, 1).copy()

    def com_jacobian(self, q_a) -> np.ndarray:
        """``∂X_ML/∂q_a`` [m/rad], (3, 12), body frame."""
        return self._evaluate(q_a).outputs[3].reshape(12, 3).T.copy()

    def world_points(self, x_b, R_b, q_a) -> WorldPoints:
        """Eq. 1 and 13: ``FP_G = X_B + R_B FP_L`` and ``X_MG = X_B + R_B X_ML``."""
        x = validation.as_array(x_b, (3,), "x_b")
        R = validation.rotation(R_b)
        feet, com = self._feet_and_com(q_a)
        return WorldPoints(x + feet @ R.T, x + R @ com)
