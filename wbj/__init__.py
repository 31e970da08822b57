"""wbj: whole-body Jacobian control of a point-foot quadruped (Shkolnik & Tedrake, ICRA 2007).

The contract (see README): ``wbj.LEGS``; ``wbj.kinematics`` and ``wbj.jacobians``;
``wbj.Case`` and ``wbj.cases.paper_case``; ``wbj.simulate``.
"""

from wbj import cases, jacobians, kinematics
from wbj.cases import Case
from wbj.controllers import CONTROLLERS
from wbj.model import LEGS
from wbj.simulate import simulate

__all__ = ["CONTROLLERS", "LEGS", "Case", "cases", "jacobians", "kinematics", "simulate"]
