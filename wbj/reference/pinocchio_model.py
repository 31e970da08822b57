"""LittleDog in Pinocchio: the independent source of kinematics for the reference controller.

Everything here is read from ``wbj/assets/littledog.urdf`` by Pinocchio: the kinematic tree, the
inertias, the joint limits and the foot points. The foot point of leg ``L`` is the centre of the
collision sphere of link ``{L}_lower_leg`` (its placement in the parent joint frame), added to the
model as an operational frame ``{L}_foot``. Nothing is taken from :mod:`wbj.model` except the
*names* (``LEGS``, ``JOINT_NAMES``) that fix the order of ``q_a``.

Conventions (SI units):

* ``q_a`` (12,) [rad]: actuated joints in ``wbj.model.JOINT_NAMES`` order (leg by leg
  ``FL, FR, BL, BR``, each ``hip_roll, hip_pitch, knee``). Pinocchio orders its joints
  ``BL, BR, FL, FR`` (alphabetically, as the URDF parser meets them); the map is made by name.
* The root is a free flyer: Pinocchio configuration ``q = [x_b (3), quaternion xyzw (4), joints]``
  (19,), velocity ``v = [v_b (3), w_b (3), joint rates]`` (18,). **The base twist ``(v_b, w_b)``
  is expressed in the body frame** (Pinocchio's LOCAL convention for the free flyer): the world
  velocity of the body origin is ``R_b @ v_b`` and the world angular velocity is ``R_b @ w_b``.
* Body-frame quantities (``feet_body`` … ``com_body_jacobian``) are computed with the body placed
  at the identity, so that world = body frame.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from importlib import resources

import numpy as np
import pinocchio as pin

from wbj.model import JOINT_NAMES, LEGS

__all__ = [
    "BodyKinematics",
    "PinocchioLittleDog",
    "com_body",
    "com_body_jacobian",
    "default_model",
    "feet_body",
    "leg_jacobians",
    "null_space_basis",
    "urdf_path",
]


def urdf_path() -> str:
    """Filesystem path of the installed package's ``wbj/assets/littledog.urdf``."""
    ref = resources.files("wbj").joinpath("assets", "littledog.urdf")
    with resources.as_file(ref) as path:  # a real file for an ordinary or editable install
        return str(path)


def null_space_basis(J: np.ndarray, rtol: float = 1e-10) -> np.ndarray:
    """(n, n − rank) orthonormal basis of the null space of ``J`` (m, n), from its SVD; singular
    values below ``rtol · s_max`` count as zero."""
    _, s, Vt = np.linalg.svd(J)
    rank = int(np.sum(s > rtol * s[0]))
    return Vt[rank:].T.copy()


@dataclass(frozen=True)
class BodyKinematics:
    """Body-frame kinematics at one joint configuration (body at the identity).

    Attributes:
        feet: (4, 3) [m] ``FP_L,i`` foot centres in the body frame, rows in ``LEGS`` order.
        leg_jacobians: (4, 3, 3) [m/rad] ``J_leg,i = ∂FP_L,i/∂q_i`` (eq. 3), columns in the leg's
            joint order ``hip_roll, hip_pitch, knee``.
        com: (3,) [m] ``X_ML``, whole-robot COM in the body frame (eq. 13).
        com_jacobian: (3, 12) [m/rad] ``∂X_ML/∂q_a`` (eq. 14), columns in ``JOINT_NAMES`` order.
    """

    feet: np.ndarray
    leg_jacobians: np.ndarray
    com: np.ndarray
    com_jacobian: np.ndarray


class PinocchioLittleDog:
    """The URDF as a free-floating Pinocchio model, with foot frames and the ``q_a`` map.

    Args:
        path: URDF file; the installed package's ``wbj/assets/littledog.urdf`` by default.
    """

    def __init__(self, path: str | None = None) -> None:
        path = urdf_path() if path is None else path
        model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
        geom = pin.buildGeomFromUrdf(model, path, pin.GeometryType.COLLISION)

        self.foot_frame_ids: list[int] = []
        self.foot_radius: dict[str, float] = {}
        for leg in LEGS:
            link = f"{leg}_lower_leg"
            spheres = [
                obj
                for obj in geom.geometryObjects
                if model.frames[obj.parentFrame].name == link
                and type(obj.geometry).__name__ == "Sphere"
            ]
            if len(spheres) != 1:
                raise ValueError(f"expected one collision sphere on {link}, found {len(spheres)}")
            sphere = spheres[0]
            # GeometryObject.placement is relative to the parent *joint* frame, as Frame's is.
            frame = pin.Frame(
                f"{leg}_foot",
                sphere.parentJoint,
                sphere.parentFrame,
                sphere.placement,
                pin.FrameType.OP_FRAME,
            )
            self.foot_frame_ids.append(model.addFrame(frame, False))
            self.foot_radius[leg] = float(sphere.geometry.radius)

        self.model = model
        self.data = model.createData()
        joints = [model.joints[model.getJointId(name)] for name in JOINT_NAMES]
        if any(j.nq != 1 or j.nv != 1 for j in joints):
            raise ValueError("every actuated joint must be a 1-DoF joint")
        self.q_index = np.array([j.idx_q for j in joints])  # (12,) q_a[k] -> q[q_index[k]]
        self.v_index = np.array([j.idx_v for j in joints])  # (12,) q'_a[k] -> v[v_index[k]]
        self.lower = model.lowerPositionLimit[self.q_index].copy()  # [rad] (12,)
        self.upper = model.upperPositionLimit[self.q_index].copy()  # [rad] (12,)
        self.total_mass = float(sum(inertia.mass for inertia in model.inertias))  # [kg]
        self._leg_columns = [self.v_index[3 * i : 3 * i + 3] for i in range(len(LEGS))]

    # --- configurations -------------------------------------------------------------------
    def configuration(self, x_b: np.ndarray, R_b: np.ndarray, q_a: np.ndarray) -> np.ndarray:
        """Pinocchio configuration (19,) from body position ``x_b`` (3,) [m], world-from-body
        rotation ``R_b`` (3, 3) and joints ``q_a`` (12,) [rad] in ``JOINT_NAMES`` order."""
        q = pin.neutral(self.model)
        q[:3] = x_b
        q[3:7] = pin.Quaternion(np.asarray(R_b, dtype=float)).normalized().coeffs()  # x y z w
        q[self.q_index] = q_a
        return q

    def velocity(
        self, R_b: np.ndarray, xd_b: np.ndarray, omega_b: np.ndarray, qd_a: np.ndarray
    ) -> np.ndarray:
        """Pinocchio velocity (18,) from the world-frame body velocity ``xd_b`` [m/s], world-frame
        angular velocity ``omega_b`` [rad/s] and joint rates ``qd_a`` (12,) [rad/s]."""
        v = np.zeros(self.model.nv)
        v[:3] = R_b.T @ xd_b  # free-flyer twist is in the body frame
        v[3:6] = R_b.T @ omega_b
        v[self.v_index] = qd_a
        return v

    def split_velocity(
        self, R_b: np.ndarray, v: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Inverse of :meth:`velocity`: ``(xd_b world (3,), omega_b world (3,), qd_a (12,))``."""
        return R_b @ v[:3], R_b @ v[3:6], v[self.v_index]

    # --- body-frame quantities --------------------------------------------------------------
    def body_kinematics(self, q_a: np.ndarray) -> BodyKinematics:
        """All body-frame quantities at ``q_a`` (12,) [rad] from one kinematics pass."""
        model, data = self.model, self.data
        q = self.configuration(np.zeros(3), np.eye(3), q_a)
        pin.computeJointJacobians(model, data, q)  # also the forward kinematics
        pin.updateFramePlacements(model, data)
        feet = np.empty((4, 3))
        leg_jac = np.empty((4, 3, 3))
        for i, fid in enumerate(self.foot_frame_ids):
            feet[i] = data.oMf[fid].translation
            J = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            leg_jac[i] = J[:3, self._leg_columns[i]]
        Jcom = pin.jacobianCenterOfMass(model, data, q, False)
        com = data.com[0].copy()
        return BodyKinematics(feet, leg_jac, com, Jcom[:, self.v_index].copy())

    # --- floating-base quantities (for the tests) -------------------------------------------
    def _kinematics(self, x_b: np.ndarray, R_b: np.ndarray, q_a: np.ndarray) -> np.ndarray:
        q = self.configuration(x_b, R_b, q_a)
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        return q

    def feet_world(self, x_b: np.ndarray, R_b: np.ndarray, q_a: np.ndarray) -> np.ndarray:
        """(4, 3) [m] ``FP_G``, foot centres in the world frame (eq. 1)."""
        self._kinematics(x_b, R_b, q_a)
        return np.array([self.data.oMf[fid].translation for fid in self.foot_frame_ids])

    def foot_jacobian(
        self, x_b: np.ndarray, R_b: np.ndarray, q_a: np.ndarray, leg: str
    ) -> np.ndarray:
        """(3, 18) [m per unit of v]: world-frame velocity of foot ``leg`` = ``J @ v``
        (Pinocchio LOCAL_WORLD_ALIGNED, linear rows)."""
        self._kinematics(x_b, R_b, q_a)
        fid = self.foot_frame_ids[LEGS.index(leg)]
        J = pin.getFrameJacobian(self.model, self.data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return J[:3].copy()

    def contact_jacobian(
        self, x_b: np.ndarray, R_b: np.ndarray, q_a: np.ndarray, stance: tuple[str, ...]
    ) -> np.ndarray:
        """(3|S|, 18): stacked world-frame linear-velocity Jacobians of the stance feet."""
        return np.vstack([self.foot_jacobian(x_b, R_b, q_a, leg) for leg in stance])

    def com_jacobian_world(self, x_b: np.ndarray, R_b: np.ndarray, q_a: np.ndarray) -> np.ndarray:
        """(3, 18): world-frame COM velocity = ``J @ v`` (``pin.jacobianCenterOfMass``)."""
        q = self.configuration(x_b, R_b, q_a)
        return pin.jacobianCenterOfMass(self.model, self.data, q, False).copy()

    def com_world(self, x_b: np.ndarray, R_b: np.ndarray, q_a: np.ndarray) -> np.ndarray:
        """(3,) [m] whole-robot COM in the world frame (``pin.centerOfMass``)."""
        q = self.configuration(x_b, R_b, q_a)
        return pin.centerOfMass(self.model, self.data, q, False).copy()

    def contact_motion_basis(
        self,
        x_b: np.ndarray,
        R_b: np.ndarray,
        q_a: np.ndarray,
        stance: tuple[str, ...],
        rtol: float = 1e-10,
    ) -> np.ndarray:
        """(18, k) orthonormal basis of the velocities ``v`` that keep the stance feet fixed.

        The null space of :meth:`contact_jacobian` from its SVD (singular values below
        ``rtol * s_max`` count as zero); ``k = 18 - 3|S|`` at a regular configuration.
        """
        return null_space_basis(self.contact_jacobian(x_b, R_b, q_a, stance), rtol)


@functools.lru_cache(maxsize=1)
def default_model() -> PinocchioLittleDog:
    """The shared model loaded from the installed package's URDF (built once)."""
    return PinocchioLittleDog()


def feet_body(q_a: np.ndarray) -> np.ndarray:
    """(4, 3) [m] ``FP_L``: foot centres in the body frame, rows in ``LEGS`` order (eq. 1)."""
    return default_model().body_kinematics(q_a).feet


def leg_jacobians(q_a: np.ndarray) -> np.ndarray:
    """(4, 3, 3) [m/rad] ``J_leg,i = ∂FP_L,i/∂q_i`` for each leg in ``LEGS`` order (eq. 3)."""
    return default_model().body_kinematics(q_a).leg_jacobians


def com_body(q_a: np.ndarray) -> np.ndarray:
    """(3,) [m] ``X_ML``: whole-robot COM in the body frame (eq. 13)."""
    return default_model().body_kinematics(q_a).com


def com_body_jacobian(q_a: np.ndarray) -> np.ndarray:
    """(3, 12) [m/rad] ``∂X_ML/∂q_a`` (eq. 14), columns in ``JOINT_NAMES`` order."""
    return default_model().body_kinematics(q_a).com_jacobian
