"""Any URDF quadruped in Pinocchio: the independent check of :mod:`wbj.robots`.

Pinocchio reads the vendor's URDF itself (its own parser, its own lumping of fixed joints, its own
inertia composition). Only *names* are taken from the :class:`~wbj.robots.description.Robot`: the
12 joint names (the order of ``q_a``) and the four foot links (Pinocchio makes a frame of each
link). The body is a free flyer placed at the identity, so world = body frame.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from wbj.reference.pinocchio_model import BodyKinematics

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

    def configuration(self, q_a: np.ndarray) -> np.ndarray:
        """Pinocchio configuration with the body at the identity and joints ``q_a`` [rad]."""
        q = pin.neutral(self.model)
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
