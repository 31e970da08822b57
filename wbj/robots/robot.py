"""``Robot``: a robot's description with its kinematics and whole-body Jacobians attached."""

from __future__ import annotations

import functools
from dataclasses import dataclass

from wbj.robots.description import RobotDescription
from wbj.robots.jacobians import RobotJacobians
from wbj.robots.kinematics import RobotKinematics


@dataclass(frozen=True, eq=False)
class Robot(RobotDescription):
    """A :class:`~wbj.robots.description.RobotDescription` (every number, contract attributes)
    plus ``kinematics`` (as :mod:`wbj.kinematics`) and ``jacobians`` (as :mod:`wbj.jacobians`),
    each built on first use."""

    @functools.cached_property
    def kinematics(self) -> RobotKinematics:
        """Body-frame feet, COM, leg Jacobians and world points (eq. 1, 3, 13)."""
        return RobotKinematics(self)

    @functools.cached_property
    def jacobians(self) -> RobotJacobians:
        """The whole-body Jacobians eq. 10, 12, 14, 16 for any stance of 3 or 4 legs."""
        return RobotJacobians(self)
