"""PlaCo (QP whole-body IK) on wbj's three-stance-feet task.

Same task as :mod:`wbj.peers.pink_peer`: COM and swing-foot position targets as soft tasks (unit
weight), the three stance feet as **hard** position tasks, joint limits on, floating base free.
One ``KinematicsSolver.solve`` per :meth:`PlacoPeer.step` from the configuration given to
:meth:`PlacoPeer.setup`; the step includes ``RobotWrapper.update_kinematics``.

PlaCo's position task acts on a frame origin, and the foot centre is not a frame of the URDF. The
peer therefore loads a copy of ``wbj/assets/littledog.urdf`` with one massless link
``{leg}_foot`` per leg, fixed to ``{leg}_lower_leg`` at the collision sphere's centre (read from
the URDF by Pinocchio). Pinocchio's URDF parser merges fixed joints into frames, so the kinematic
tree, joints and inertias are those of the original file.
"""

from __future__ import annotations

import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin
import placo

from wbj.model import JOINT_NAMES, LEGS
from wbj.reference.pinocchio_model import PinocchioLittleDog, urdf_path

__all__ = ["PlacoPeer", "urdf_with_foot_frames"]


def urdf_with_foot_frames(directory: str) -> str:
    """Write ``littledog.urdf`` plus fixed ``{leg}_foot`` links into ``directory``; its path."""
    robot = PinocchioLittleDog()
    text = Path(urdf_path()).read_text()
    extra = []
    for leg, fid in zip(LEGS, robot.foot_frame_ids, strict=True):
        x, y, z = (float(c) for c in robot.model.frames[fid].placement.translation)
        extra.append(
            f'  <link name="{leg}_foot"/>\n'
            f'  <joint name="{leg}_foot_fixed" type="fixed">\n'
            f'    <parent link="{leg}_lower_leg"/>\n    <child link="{leg}_foot"/>\n'
            f'    <origin xyz="{x!r} {y!r} {z!r}" rpy="0 0 0"/>\n  </joint>\n'
        )
    head, tail = text.rsplit("</robot>", 1)
    path = Path(directory) / "littledog_feet.urdf"
    path.write_text(head + "".join(extra) + "</robot>" + tail)
    return str(path)


class PlacoPeer:
    """One PlaCo IK step on the stance/COM/swing task.

    Args:
        dt: [s] the solver's time step (``KinematicsSolver.dt``); ``step`` returns ``Δq / dt``.
    """

    name = "PlaCo"

    def __init__(self, dt: float = 1e-3) -> None:
        self._tmp = tempfile.TemporaryDirectory(prefix="wbj-placo-")
        self.robot = placo.RobotWrapper(
            urdf_with_foot_frames(self._tmp.name), placo.Flags.ignore_collisions
        )
        self.dt = dt
        self.v_index = np.array([self.robot.get_joint_v_offset(n) for n in JOINT_NAMES])
        self.q_index = np.array([self.robot.get_joint_offset(n) for n in JOINT_NAMES])
        self.q = self.robot.state.q.copy()
        self.solver: placo.KinematicsSolver | None = None
        self.com_task = None
        self.swing_task = None

    def setup(
        self, q_a: np.ndarray, R_b: np.ndarray, x_b: np.ndarray, stance: Sequence[str]
    ) -> None:
        """Start from ``(x_b [m], R_b, q_a [rad])``; hold the ``stance`` feet where they are."""
        stance = tuple(stance)
        q = self.robot.state.q.copy()
        q[:3] = x_b
        q[3:7] = pin.Quaternion(np.asarray(R_b, dtype=float)).normalized().coeffs()  # x y z w
        q[self.q_index] = q_a
        self.q = q
        self.robot.state.q = q.copy()
        self.robot.update_kinematics()

        solver = placo.KinematicsSolver(self.robot)
        solver.mask_fbase(False)  # the body is free; the stance feet hold it
        solver.enable_joint_limits(True)
        solver.enable_velocity_limits(False)
        solver.dt = self.dt
        for leg in stance:
            frame = f"{leg}_foot"
            p = self.robot.get_T_world_frame(frame)[:3, 3].copy()
            solver.add_position_task(frame, p).configure(f"stance_{leg}", "hard", 1.0)
        self.com_task = solver.add_com_task(self.robot.com_world())
        self.com_task.configure("com", "soft", 1.0)
        swing = [leg for leg in LEGS if leg not in stance]
        self.swing_task = None
        if swing:
            frame = f"{swing[0]}_foot"
            p = self.robot.get_T_world_frame(frame)[:3, 3].copy()
            self.swing_task = solver.add_position_task(frame, p)
            self.swing_task.configure("swing", "soft", 1.0)
        self.solver = solver

    def step(self, com_target: np.ndarray, swing_target: np.ndarray) -> np.ndarray:
        """One IK iteration toward ``com_target`` and ``swing_target`` (3,) [m] world.

        Returns ``Δq / dt`` (18,), PlaCo's (= Pinocchio's) velocity layout; :meth:`joint_rates`
        gives ``q'_a`` in ``JOINT_NAMES`` order.
        """
        assert self.solver is not None, "call setup() first"
        self.robot.state.q = self.q  # every step starts from the measured configuration
        self.robot.update_kinematics()
        self.com_task.target_world = np.asarray(com_target, dtype=float)
        if self.swing_task is not None:
            self.swing_task.target_world = np.asarray(swing_target, dtype=float)
        return self.solver.solve(False) / self.dt

    def joint_rates(self, v: np.ndarray) -> np.ndarray:
        """(12,) [rad/s] ``q'_a`` in ``JOINT_NAMES`` order from a velocity ``v`` (18,)."""
        return v[self.v_index]
