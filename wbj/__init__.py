"""wbj: whole-body Jacobian control of a point-foot quadruped (Shkolnik & Tedrake, ICRA 2007)."""

from wbj.model import LEGS

__all__ = ["LEGS"]
