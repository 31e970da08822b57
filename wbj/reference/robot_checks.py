"""Any :class:`wbj.robots.Robot` against Pinocchio on the vendor's own URDF.

Pinocchio reads the vendor's file itself (its own parser, lumping and inertia composition); only
names come from the robot (:class:`wbj.reference.pinocchio_robot.PinocchioRobot`). Two checks,
used by the tests and by notebook 07:

- :func:`kinematics_errors`: wbj's feet, COM, leg Jacobians and ∂COM/∂q_a (the robot's generated
  code) against Pinocchio's, and the total mass;
- :func:`mass_matrix_error`: a simulation model written by wbj (``derivations/urdf.py``) against
  the vendor's URDF, both as free-floating Pinocchio models: the joint-space mass matrix.

Configurations are seeded and uniform inside the joint limits, placeholder limits (wider than a
turn) clipped to ±:data:`SANE_RANGE`, :data:`MARGIN` inside.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from wbj.reference.pinocchio_robot import PinocchioRobot
from wbj.robots.robot import Robot

SANE_RANGE = np.pi  # [rad] placeholder limits are clipped to ±SANE_RANGE
MARGIN = 1e-3  # [rad] samples stay this far inside the limits
SEED = 2007


def samples(robot: Robot, n: int, seed: int = SEED) -> np.ndarray:
    """(n, 12) [rad] joint configurations uniform inside ``robot``'s limits (module docstring)."""
    lo = np.maximum(robot.lower, -SANE_RANGE) + MARGIN
    hi = np.minimum(robot.upper, SANE_RANGE) - MARGIN
    return np.random.default_rng(seed).uniform(lo, hi, size=(n, 12))


class KinematicsErrors(NamedTuple):
    """Worst absolute differences to Pinocchio over the samples: ``feet`` [m], ``com`` [m],
    ``leg_jacobians`` [m/rad], ``com_jacobian`` [m/rad]; ``mass`` [kg] the total mass's."""

    feet: float
    com: float
    leg_jacobians: float
    com_jacobian: float
    mass: float


def kinematics_errors(robot: Robot, n: int = 200, seed: int = SEED) -> KinematicsErrors:
    """``robot.kinematics`` against Pinocchio on ``robot.urdf_path`` at ``n`` seeded
    configurations."""
    reference = PinocchioRobot.from_urdf(robot.urdf_path, robot.joint_names, robot.foot_links)
    kin = robot.kinematics
    worst = np.zeros(4)
    for q in samples(robot, n, seed):
        ref = reference.body_kinematics(q)
        pairs = (
            (kin.feet_body(q), ref.feet),
            (kin.com_body(q), ref.com),
            (kin.leg_jacobians(q), ref.leg_jacobians),
            (kin.com_jacobian(q), ref.com_jacobian),
        )
        worst = np.maximum(worst, [float(np.abs(a - b).max()) for a, b in pairs])
    return KinematicsErrors(*(float(w) for w in worst), abs(robot.mass - reference.total_mass))


class MassMatrixCheck(NamedTuple):
    """``relative_error``: the worst ``max |M_model − M_vendor| / max |M_vendor|`` over the
    samples (``M`` the 18 × 18 joint-space mass matrix, free flyer first, joints in
    ``robot.joint_names`` order); ``vendor_mass``, ``model_mass`` [kg] Pinocchio's totals."""

    relative_error: float
    vendor_mass: float
    model_mass: float


def _mass_matrix(model: pin.Model, data: pin.Data, q: np.ndarray, order: np.ndarray) -> np.ndarray:
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T  # crba fills the upper triangle
    return M[np.ix_(order, order)]


def mass_matrix_error(
    robot: Robot, model_urdf: str | Path, n: int = 20, seed: int = SEED
) -> MassMatrixCheck:
    """The URDF ``model_urdf`` (wbj's model of ``robot``) against ``robot.urdf_path`` in
    Pinocchio at ``n`` seeded joint configurations, each with a seeded base pose."""
    models = [
        pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        for path in (robot.urdf_path, model_urdf)
    ]
    datas = [m.createData() for m in models]
    joints = []
    for m in models:
        missing = [name for name in robot.joint_names if not m.existJointName(name)]
        if missing:
            raise ValueError(f"Pinocchio's model {m.name!r} has no joints {missing}")
        joints.append([m.joints[m.getJointId(name)] for name in robot.joint_names])
    orders = [np.r_[np.arange(6), [j.idx_v for j in js]] for js in joints]
    rng = np.random.default_rng(seed + 1)
    worst = 0.0
    for q_a in samples(robot, n, seed):
        base = rng.normal(size=7)  # [m] position, then a unit quaternion (x, y, z, w)
        base[3:] /= np.linalg.norm(base[3:])
        matrices = []
        for model, data, js, order in zip(models, datas, joints, orders, strict=True):
            q = pin.neutral(model)
            q[:7] = base
            q[[j.idx_q for j in js]] = q_a
            matrices.append(_mass_matrix(model, data, q, order))
        want, got = matrices
        worst = max(worst, float(np.abs(got - want).max() / np.abs(want).max()))
    vendor, ours = (float(sum(i.mass for i in m.inertias)) for m in models)
    return MassMatrixCheck(worst, vendor, ours)


def mujoco_mass_matrix_error(
    robot: Robot, model_mjcf: str | Path, n: int = 20, seed: int = SEED
) -> MassMatrixCheck:
    """The MJCF ``model_mjcf`` (wbj's model of ``robot``) in MuJoCo against the vendor's URDF in
    Pinocchio: the 18 × 18 mass matrix at ``n`` seeded joint configurations, the base at a
    seeded position and the identity orientation (there MuJoCo's free-joint velocity, linear in
    world axes and angular in body axes, is Pinocchio's, both in body axes)."""
    import mujoco

    vendor = pin.buildModelFromUrdf(str(robot.urdf_path), pin.JointModelFreeFlyer())
    vendor_data = vendor.createData()
    joints = [vendor.joints[vendor.getJointId(name)] for name in robot.joint_names]
    order = np.r_[np.arange(6), [j.idx_v for j in joints]]
    model = mujoco.MjModel.from_xml_path(str(model_mjcf))
    data = mujoco.MjData(model)
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name) for name in robot.joint_names]
    if min(ids) < 0:
        raise ValueError(f"{model_mjcf} lacks a joint of {robot.joint_names}")
    qpos = model.jnt_qposadr[ids]
    mj_order = np.r_[np.arange(6), model.jnt_dofadr[ids]]
    rng = np.random.default_rng(seed + 1)
    M = np.zeros((model.nv, model.nv))
    worst = 0.0
    for q_a in samples(robot, n, seed):
        position = rng.normal(size=3)
        q = pin.neutral(vendor)
        q[:3] = position
        q[[j.idx_q for j in joints]] = q_a
        want = _mass_matrix(vendor, vendor_data, q, order)
        data.qpos[:] = 0.0
        data.qpos[:3], data.qpos[3] = position, 1.0
        data.qpos[qpos] = q_a
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, M)
        got = M[np.ix_(mj_order, mj_order)]
        worst = max(worst, float(np.abs(got - want).max() / np.abs(want).max()))
    vendor_mass = float(sum(i.mass for i in vendor.inertias))
    return MassMatrixCheck(worst, vendor_mass, float(mujoco.mj_getTotalmass(model)))
