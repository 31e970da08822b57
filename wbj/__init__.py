"""wbj: whole-body Jacobian control of a point-foot quadruped (Shkolnik & Tedrake, ICRA 2007).

The contract (see README): ``wbj.LEGS``; ``wbj.kinematics`` and ``wbj.jacobians``;
``wbj.Case`` and ``wbj.cases.paper_case``; ``wbj.simulate`` (:mod:`wbj.simulation`).
The simulator (PyBullet) is imported only when ``wbj.simulate`` is first used.
"""

from wbj import cases, jacobians, kinematics
from wbj.cases import Case
from wbj.controllers import CONTROLLERS
from wbj.model import LEGS

__all__ = ["CONTROLLERS", "LEGS", "Case", "cases", "jacobians", "kinematics", "simulate"]


_LAZY_MODULES = ("compliance", "metrics", "results", "robots", "sim", "simulation")
"""Submodules reachable as ``wbj.<name>`` after ``import wbj``, imported on first use (the
simulator's PyBullet among them; ``wbj.robots.load`` for any URDF quadruped)."""


def __getattr__(name: str):
    if name == "simulate":
        from wbj.simulation import simulate

        return simulate
    if name in _LAZY_MODULES:
        import importlib

        return importlib.import_module(f"wbj.{name}")
    raise AttributeError(f"module 'wbj' has no attribute {name!r}")
