"""pin-pink (QP differential IK, daqp via qpsolvers) on wbj's three-stance-feet task.

The task is the one wbj's hybrid controller solves with three stance feet: a COM position target
and a swing-foot position target (soft, unit cost each), with the three stance feet held by
**hard** equality constraints (position only, world axes) and the joint limits as inequality
constraints. One IK iteration per :meth:`PinkPeer.step`, starting from the configuration given to
:meth:`PinkPeer.setup`; the step includes pink's kinematics update (``Configuration.update``),
as a wbj tick includes its kinematics.

pink's ``FrameTask`` constrains a frame's full pose, which would freeze the robot when used as an
equality constraint on three feet; :class:`FootPositionTask` is the position-only point task.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pink
import pinocchio as pin
from pink.limits import ConfigurationLimit
from pink.tasks import ComTask, Task

from wbj.model import LEGS
from wbj.reference.pinocchio_model import PinocchioLittleDog

__all__ = ["FootPositionTask", "PinkPeer"]


class FootPositionTask(Task):
    """Position of a point frame in the world: error ``p − p_target`` (3,) [m], Jacobian the
    linear rows of the LOCAL_WORLD_ALIGNED frame Jacobian (3, nv)."""

    def __init__(self, frame: str, cost: float = 1.0, gain: float = 1.0) -> None:
        super().__init__(cost=cost, gain=gain)
        self.frame = frame
        self.target = np.zeros(3)  # [m] world

    def compute_error(self, configuration: pink.Configuration) -> np.ndarray:
        """(3,) [m] current minus target position, world axes."""
        return configuration.get_transform_frame_to_world(self.frame).translation - self.target

    def compute_jacobian(self, configuration: pink.Configuration) -> np.ndarray:
        """(3, nv) ``∂p/∂q`` in Pinocchio's tangent space."""
        model, data = configuration.model, configuration.data
        fid = model.getFrameId(self.frame)
        J = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return J[:3]

    def __repr__(self) -> str:
        return f"FootPositionTask(frame={self.frame!r}, cost={self.cost}, gain={self.gain})"


class PinkPeer:
    """One pink IK step on the stance/COM/swing task.

    Args:
        dt: [s] the step's duration; pink returns ``v = Δq / dt``.
        damping: Tikhonov regularisation of the QP (pink's ``damping``).
        solver: the qpsolvers backend (``"daqp"``).
    """

    name = "pink (daqp)"

    def __init__(self, dt: float = 1e-3, damping: float = 1e-6, solver: str = "daqp") -> None:
        self.robot = PinocchioLittleDog()  # its own model and data (frames {leg}_foot added)
        self.dt = dt
        self.damping = damping
        self.solver = solver
        self.limits = [ConfigurationLimit(self.robot.model)]
        self.com_task = ComTask(cost=1.0)
        self.swing_task: FootPositionTask | None = None
        self.stance_tasks: list[FootPositionTask] = []
        self.q = pin.neutral(self.robot.model)
        self.configuration = pink.Configuration(self.robot.model, self.robot.data, self.q)

    def setup(
        self, q_a: np.ndarray, R_b: np.ndarray, x_b: np.ndarray, stance: Sequence[str]
    ) -> None:
        """Start from ``(x_b [m], R_b, q_a [rad])``; hold the ``stance`` feet where they are."""
        stance = tuple(stance)
        self.q = self.robot.configuration(x_b, R_b, q_a)
        self.configuration.update(self.q)
        self.stance_tasks = []
        for leg in stance:
            task = FootPositionTask(f"{leg}_foot")
            task.target = self.configuration.get_transform_frame_to_world(task.frame).translation
            self.stance_tasks.append(task)
        swing = [leg for leg in LEGS if leg not in stance]
        self.swing_task = FootPositionTask(f"{swing[0]}_foot") if swing else None

    def step(self, com_target: np.ndarray, swing_target: np.ndarray) -> np.ndarray:
        """One IK iteration toward ``com_target`` and ``swing_target`` (3,) [m] world.

        Returns the full Pinocchio velocity ``v`` (18,): base twist (body frame) then joints in
        Pinocchio's order; see :meth:`joint_rates` for ``q'_a`` in ``JOINT_NAMES`` order.
        """
        self.configuration.update(self.q)
        self.com_task.set_target(np.asarray(com_target, dtype=float))
        tasks: list[Task] = [self.com_task]
        if self.swing_task is not None:
            self.swing_task.target = np.asarray(swing_target, dtype=float)
            tasks.append(self.swing_task)
        return pink.solve_ik(
            self.configuration,
            tasks,
            self.dt,
            solver=self.solver,
            damping=self.damping,
            limits=self.limits,
            constraints=self.stance_tasks,
            safety_break=False,
        )

    def joint_rates(self, v: np.ndarray) -> np.ndarray:
        """(12,) [rad/s] ``q'_a`` in ``JOINT_NAMES`` order from a velocity ``v`` (18,)."""
        return v[self.robot.v_index]
