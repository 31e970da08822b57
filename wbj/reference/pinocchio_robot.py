"""Any URDF quadruped in Pinocchio: the independent check of :mod:`wbj.robots`.

Pinocchio reads the vendor's URDF itself (its own parser, its own lumping of fixed joints, its own
inertia composition). Only *names* are taken from the :class:`~wbj.robots.description.Robot`: the
12 joint names (the order of ``q_a``) and the four foot links (Pinocchio makes a frame of each
link). The root is a free flyer, conventions as :mod:`wbj.reference.pinocchio_model`:
configuration ``[x_b (3), quaternion xyzw (4), joints]``, velocity ``v = [v_b (3), w_b (3), joint
rates]`` with the base twist in the **body** frame. The body-frame quantities
(:meth:`PinocchioRobot.body_kinematics`) place the body at the identity, so world = body frame;
the floating-base ones (:meth:`PinocchioRobot.foot_jacobian` … :meth:`contact_motion_basis`, the
same methods as :class:`~wbj.reference.pinocchio_model.PinocchioLittleDog`'s) take the body pose
``(x_b, R_b)`` and are what :func:`wbj.reference.checks.floating_base_errors` reads.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from wbj.model import LEGS
from wbj.reference.pinocchio_model import BodyKinematics, null_space_basis

if TYPE_CHECKING:
    from wbj.robots.description import RobotDescription

__all__ = ["BodyKinematics", "PinocchioRobot"]


@dataclass(frozen=True, eq=False)
class PinocchioRobot:
    """A URDF as a free-floating Pinocchio model with the ``q_a`` map and the foot frames.

    Build with :meth:`from_urdf`. ``total_mass`` [kg] is Pinocchio's (sum over its bodies).
    """

    model: pin.Model
    data: pin.Data
    q_index: np.ndarray  # (12,) q_a[k] -> q[q_index[k]]
    v_index: np.ndarray  # (12,) q'_a[k] -> v[v_index[k]]
    foot_frames: tuple[int, ...]
    total_mass: float

    @classmethod
    def from_urdf(
        cls, path: str, joint_names: Sequence[str], foot_links: Sequence[str]
    ) -> PinocchioRobot:
        """Load ``path`` (no meshes: the kinematic and inertial model only)."""
        model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        joints = []
        for name in joint_names:
            if not model.existJointName(name):
                raise ValueError(f"Pinocchio's model of {path} has no joint {name!r}")
            joints.append(model.joints[model.getJointId(name)])
        frames = []
        for link in foot_links:
            if not model.existFrame(link):
                raise ValueError(f"Pinocchio's model of {path} has no frame {link!r}")
            frames.append(model.getFrameId(link))
        return cls(
            model,
            model.createData(),
            np.array([j.idx_q for j in joints]),
            np.array([j.idx_v for j in joints]),
            tuple(frames),
            float(sum(inertia.mass for inertia in model.inertias)),
        )

    @classmethod
    def from_robot(cls, robot: RobotDescription) -> PinocchioRobot:
        """The vendor's URDF of ``robot`` (``robot.urdf_path``) with its joint and foot names."""
        return cls.from_urdf(robot.urdf_path, robot.joint_names, robot.foot_links)

    def configuration(
        self,
        q_a: np.ndarray,
        x_b: np.ndarray | None = None,
        R_b: np.ndarray | None = None,
    ) -> np.ndarray:
        """Pinocchio configuration (nq,) with joints ``q_a`` (12,) [rad], the body at ``x_b``
        (3,) [m] with world-from-body rotation ``R_b`` (3, 3); the identity pose by default."""
        q = pin.neutral(self.model)
        if x_b is not None:
            q[:3] = x_b
        if R_b is not None:
            q[3:7] = pin.Quaternion(np.asarray(R_b, dtype=float)).normalized().coeffs()  # xyzw
        q[self.q_index] = q_a
        return q

    def body_kinematics(self, q_a: np.ndarray) -> BodyKinematics:
        """Feet (4, 3) [m], leg Jacobians (4, 3, 3) [m/rad], COM (3,) [m] and ∂COM/∂q_a (3, 12)
        [m/rad] in the body frame, from one Pinocchio pass."""
        model, data = self.model, self.data
        q = self.configuration(q_a)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        feet = np.empty((4, 3))
        leg_jacobians = np.empty((4, 3, 3))
        for i, fid in enumerate(self.foot_frames):
            feet[i] = data.oMf[fid].translation
            J = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            leg_jacobians[i] = J[:3, self.v_index[3 * i : 3 * i + 3]]
        J_com = pin.jacobianCenterOfMass(model, data, q, False)
        return BodyKinematics(
            feet, leg_jacobians, data.com[0].copy(), J_com[:, self.v_index].copy()
        )

    # --- floating-base quantities (the body at (x_b, R_b)) ---------------------------------
    def _kinematics(self, x_b: np.ndarray, R_b: np.ndarray, q_a: np.ndarray) -> np.ndarray:
        q = self.configuration(q_a, x_b, R_b)
        pin.computeJointJacobians(self.model, self.data, q)  # also the forward kinematics
        pin.updateFramePlacements(self.model, self.data)
        return q

    def feet_world(self, x_b: np.ndarray, R_b: np.ndarray, q_a: np.ndarray) -> np.ndarray:
        """(4, 3) [m] ``FP_G``, the foot frames' origins in the world frame, slot order (eq. 1)."""
        self._kinematics(x_b, R_b, q_a)
        return np.array([self.data.oMf[fid].translation for fid in self.foot_frames])

    def foot_jacobian(
        self, x_b: np.ndarray, R_b: np.ndarray, q_a: np.ndarray, leg: str
    ) -> np.ndarray:
        """(3, nv): world-frame velocity [m/s] of foot ``leg`` (a slot of ``LEGS``) = ``J @ v``
        (Pinocchio's frame Jacobian, LOCAL_WORLD_ALIGNED, linear rows)."""
        self._kinematics(x_b, R_b, q_a)
        fid = self.foot_frames[LEGS.index(leg)]
        J = pin.getFrameJacobian(self.model, self.data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return J[:3].copy()

    def contact_jacobian(
        self, x_b: np.ndarray, R_b: np.ndarray, q_a: np.ndarray, stance: Sequence[str]
    ) -> np.ndarray:
        """(3|S|, nv): the stance feet's :meth:`foot_jacobian` stacked in ``stance`` order."""
        return np.vstack([self.foot_jacobian(x_b, R_b, q_a, leg) for leg in stance])

    def com_jacobian_world(self, x_b: np.ndarray, R_b: np.ndarray, q_a: np.ndarray) -> np.ndarray:
        """(3, nv): world-frame COM velocity [m/s] = ``J @ v`` (``pin.jacobianCenterOfMass``)."""
        q = self.configuration(q_a, x_b, R_b)
        return pin.jacobianCenterOfMass(self.model, self.data, q, False).copy()

    def com_world(self, x_b: np.ndarray, R_b: np.ndarray, q_a: np.ndarray) -> np.ndarray:
        """(3,) [m] whole-robot COM in the world frame (``pin.centerOfMass``)."""
        q = self.configuration(q_a, x_b, R_b)
        return pin.centerOfMass(self.model, self.data, q, False).copy()

    def contact_motion_basis(
        self,
        x_b: np.ndarray,
        R_b: np.ndarray,
        q_a: np.ndarray,
        stance: Sequence[str],
        rtol: float = 1e-10,
    ) -> np.ndarray:
        """(nv, k) orthonormal basis of the velocities ``v`` that keep the stance feet fixed:
        the SVD null space of :meth:`contact_jacobian` (:func:`null_space_basis`, singular values
        below ``rtol · s_max`` count as zero); ``k = nv − 3|S|`` at a regular configuration."""
        return null_space_basis(self.contact_jacobian(x_b, R_b, q_a, stance), rtol)
