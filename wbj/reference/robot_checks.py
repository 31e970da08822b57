"""Any :class:`wbj.robots.Robot` against Pinocchio on the vendor's own URDF.

Pinocchio reads the vendor's file itself (its own parser, lumping and inertia composition); only
names come from the robot (:class:`wbj.reference.pinocchio_robot.PinocchioRobot`). The checks,
used by the tests and by notebook 07:

- :func:`kinematics_errors`: wbj's feet, COM, leg Jacobians and ∂COM/∂q_a (the robot's generated
  code) against Pinocchio's, and the total mass;
- :func:`whole_body_errors`: wbj's whole-body Jacobians (eq. 10, 12, 14, 16, the robot's
  generated code) against Pinocchio's floating base on the contact-consistent velocities
  (:func:`wbj.reference.checks.floating_base_errors`), against the paper's equations in numpy on
  Pinocchio's body kinematics (:func:`wbj.reference.control_law.whole_body_jacobians`), and
  against finite differences of trilateration (:func:`wbj.constrained.
  finite_difference_jacobians_many`);
- :func:`mass_matrix_error`: a simulation model written by wbj (``derivations/urdf.py``) against
  the vendor's URDF, both as free-floating Pinocchio models: the joint-space mass matrix.

Configurations are seeded and uniform inside the joint limits, placeholder limits (wider than a
turn) clipped to ±:data:`SANE_RANGE`, :data:`MARGIN` inside; the whole-body checks' states
(:func:`robot_states`) add a body pose, rotated up to :data:`MAX_TILT`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from wbj import constrained
from wbj.model import LEGS, STANCE_SETS
from wbj.reference import control_law
from wbj.reference.checks import floating_base_errors
from wbj.reference.pinocchio_robot import PinocchioRobot
from wbj.reference.sampling import random_rotation
from wbj.robots.robot import Robot

SANE_RANGE = np.pi  # [rad] placeholder limits are clipped to ±SANE_RANGE
MARGIN = 1e-3  # [rad] samples stay this far inside the limits
SEED = 2007
MAX_TILT = np.deg2rad(30.0)  # [rad] largest body rotation of the whole-body states
MAX_CONDITION = 100.0  # whole-body states worse conditioned than this are drawn again
# [rad] the five-point stencil's step for the whole-body checks: truncation ~h⁴ f⁽⁵⁾ (large near a
# singular stance: 7e-2 relative at h = 1e-4 on a solo12 state of condition 91), rounding
# ~ε cond / h; measured worst over 100 states × 5 stances (solo12, a1, go1, go2):
# h = 1e-5: 1.5e-6, 3e-6: 1.2e-8, 1e-6: 4.0e-9.
FD_STEP = 3e-6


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


# --- whole-body Jacobians (eq. 10, 12, 14, 16) ------------------------------------------------
class RobotState(NamedTuple):
    """One body pose and joint configuration: ``x_b`` (3,) [m], ``R_b`` (3, 3) world-from-body,
    ``q_a`` (12,) [rad] in ``robot.joint_names`` order."""

    x_b: np.ndarray
    R_b: np.ndarray
    q_a: np.ndarray


def stance_condition(robot: Robot, q_a: np.ndarray) -> float:
    """The worst condition number, over the five stance sets, of the stance feet ``FP_L,S``
    (eq. 11–12) and of their unit leg directions (``∂L/∂X_B``, eq. 9–10) at ``q_a``.

    The Jacobians of eq. 10–16 grow as it does, and two correct computations of them differ by
    rounding amplified by up to its square; at a singular stance (three feet coplanar with the
    body origin) they are not defined.
    """
    feet = robot.kinematics.feet_body(q_a)
    worst = 0.0
    for stance in STANCE_SETS:
        F = feet[[LEGS.index(leg) for leg in stance]]
        unit = F / np.linalg.norm(F, axis=1)[:, None]
        worst = max(worst, float(np.linalg.cond(F)), float(np.linalg.cond(unit)))
    return worst


class SampledStates(NamedTuple):
    """``states`` as drawn by :func:`robot_states` and ``redrawn``, how many joint draws were
    refused as worse conditioned than the bound."""

    states: list[RobotState]
    redrawn: int


def robot_states(
    robot: Robot,
    n: int = 100,
    seed: int = SEED,
    max_tilt: float = MAX_TILT,
    max_condition: float = MAX_CONDITION,
) -> SampledStates:
    """``n`` seeded states for the whole-body checks: joints uniform inside the limits (as
    :func:`samples`), drawn again while :func:`stance_condition` exceeds ``max_condition``; the
    body rotated about a uniformly random axis by up to ``max_tilt`` [rad], at
    ``robot.standing_height`` [m] above the origin give or take 5 cm on each axis."""
    rng = np.random.default_rng(seed)
    lo = np.maximum(robot.lower, -SANE_RANGE) + MARGIN
    hi = np.minimum(robot.upper, SANE_RANGE) - MARGIN
    states: list[RobotState] = []
    redrawn = 0
    while len(states) < n:
        q_a = rng.uniform(lo, hi)
        if stance_condition(robot, q_a) > max_condition:
            redrawn += 1
            continue
        R_b = random_rotation(rng, max_tilt)
        x_b = np.array([0.0, 0.0, robot.standing_height]) + rng.uniform(-0.05, 0.05, 3)
        states.append(RobotState(x_b, R_b, q_a))
    return SampledStates(states, redrawn)


class JacobianErrors(NamedTuple):
    """The worst error of each whole-body Jacobian over the states; ``swing`` is ``None`` with
    four stance feet. Units per check (:class:`WholeBodyErrors`)."""

    cob: float
    angular: float
    com: float
    swing: float | None


class WholeBodyErrors(NamedTuple):
    """wbj's whole-body Jacobians of one stance set, three ways, worst over the states:

    - ``pinocchio``: ``max |J q'_a − v_Pinocchio|`` [m/s, rad/s per unit basis velocity] on an
      orthonormal basis of the contact-consistent velocities (Pinocchio's floating base; the
      9 of 12 joint directions with three stance feet, 6 with four, that move no stance foot);
    - ``equations``: ``max |J − J_ref|`` [m/rad, rad/rad], ``J_ref`` the paper's eq. 10–16 in
      numpy on Pinocchio's body kinematics (every direction, but the same formulas);
    - ``finite_differences``: ``max |J − J_fd| / max |J_fd|`` per state (relative), ``J_fd`` the
      five-point finite difference of trilateration and eq. 11 (every direction, independent of
      eq. 10–16).
    """

    pinocchio: JacobianErrors
    equations: JacobianErrors
    finite_differences: JacobianErrors


def _worst(errors: Sequence[dict[str, float]], swing: bool) -> JacobianErrors:
    worst = {key: max(e[key] for e in errors) for key in errors[0]}
    return JacobianErrors(
        worst["cob"], worst["angular"], worst["com"], worst["swing"] if swing else None
    )


def whole_body_errors(
    robot: Robot,
    states: Sequence[RobotState],
    stances: Sequence[Sequence[str]] = STANCE_SETS,
    reference: PinocchioRobot | None = None,
    step: float = FD_STEP,
) -> dict[tuple[str, ...], WholeBodyErrors]:
    """``robot.jacobians`` at ``states`` for each of ``stances`` (keys in ``LEGS`` order) against
    Pinocchio on the vendor's URDF (``reference``, :meth:`PinocchioRobot.from_robot` by
    default) and against finite differences of trilateration on ``robot.kinematics``
    (:class:`WholeBodyErrors`)."""
    reference = PinocchioRobot.from_robot(robot) if reference is None else reference
    x = np.array([s.x_b for s in states])
    R = np.array([s.R_b for s in states])
    q = np.array([s.q_a for s in states])
    fd = constrained.finite_difference_jacobians_many(x, R, q, stances, step, robot.kinematics)
    body = [reference.body_kinematics(s.q_a) for s in states]
    out: dict[tuple[str, ...], WholeBodyErrors] = {}
    for legs, fd_stance in fd.items():
        swing = len(legs) == 3
        floating, equations, differences = [], [], []
        for k, st in enumerate(states):
            named = floating_base_errors(st.x_b, st.R_b, st.q_a, legs, reference, robot.jacobians)
            floating.append({name.split()[0]: err for name, err in named.items()})
            got = robot.jacobians.all_jacobians(st.R_b, st.q_a, legs)._asdict()
            ref = control_law.whole_body_jacobians(st.R_b, body[k], legs)
            want = {"cob": ref.cob, "angular": ref.angular, "com": ref.com, "swing": ref.swing}
            equations.append({key: float(np.abs(got[key] - want[key]).max()) for key in fd_stance})
            differences.append(
                {
                    key: float(np.abs(got[key] - J[k]).max() / np.abs(J[k]).max())
                    for key, J in fd_stance.items()
                }
            )
        out[legs] = WholeBodyErrors(
            _worst(floating, swing), _worst(equations, swing), _worst(differences, swing)
        )
    return out
