"""The control law of ``docs/control_law.md`` in plain numpy, on Pinocchio kinematics.

This is the independent check of wbj's generated code: it reads the robot only through
:mod:`wbj.reference.pinocchio_model` (Pinocchio on the URDF) and never imports
``wbj.kinematics``, ``wbj.jacobians``, ``wbj.generated`` or ``wbj.controllers``. Equation numbers
refer to ``paper/equations.md`` (Shkolnik & Tedrake, ICRA 2007). SI units, world axes; every
Jacobian is (3, 12) and maps ``q'_a`` [rad/s] (``JOINT_NAMES`` order) to a world-frame velocity.

Entry point: :func:`reference_tick`. For ``task-priority`` the contact-consistent basis is built
from this module's partial IK of six body twists (:func:`law_levels`, QR instead of the generated
code's Cholesky); :func:`contact_consistent_levels` builds the same levels a third way, from
Pinocchio's floating-base Jacobians and the SVD null space of the stance feet, for the tests.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np

from wbj.model import LEGS
from wbj.reference.pinocchio_model import BodyKinematics, PinocchioLittleDog, default_model

__all__ = [
    "CONTROLLERS",
    "ContactLevels",
    "ReferenceOutput",
    "WholeBodyJacobians",
    "angular_jacobian",
    "body_orientation_feedback",
    "cob_jacobian",
    "com_jacobian",
    "contact_consistent_levels",
    "damped_pinv",
    "joint_limit_task",
    "law_levels",
    "partial_ik",
    "reference_tick",
    "rotation_derivatives",
    "sigma_min_sq_bound",
    "skew",
    "swing_jacobian",
    "task_priority",
    "vee",
    "whole_body_jacobians",
]

CONTROLLERS: tuple[str, ...] = (
    "partial-ik", "partial-ik-com", "centering", "hybrid", "task-priority",
)  # fmt: skip
GAIN_NAMES: tuple[str, ...] = (
    "K_com",
    "K_swing",
    "K_rot",
    "k_center",
    "lam",
    "sigma_sing",
    "d_lim",
    "k_lim",
    "lam_lim",
)
N_GAINS = len(GAIN_NAMES)  # 9, the order of docs/control_law.md


class _HasGains(Protocol):
    K_com: float
    lam: float


GainsLike = _HasGains | Sequence[float] | np.ndarray


class ReferenceOutput(NamedTuple):
    """Result of one reference tick."""

    qd_a: np.ndarray  # (12,) [rad/s] commanded joint rates, JOINT_NAMES order
    com_world: np.ndarray  # (3,) [m] measured COM the feedback used
    swing_world: np.ndarray  # (3,) [m] measured swing foot (zeros with four stance feet)


@dataclass(frozen=True)
class WholeBodyJacobians:
    """The whole-body Jacobians of eq. 10–16 at one ``(R_b, q_a, stance)``.

    Attributes:
        cob: (3, 12) [m/rad] ``J_XB = ∂X_B/∂q_a`` (eq. 10).
        dR: (12, 3, 3) [1/rad] ``∂R_B/∂q_a,j`` for each joint ``j``, least squares (eq. 12).
        angular: (3, 12) [rad/rad] ``J_ω``, column j = ``vee((∂R_B/∂q_j) R_bᵀ)`` (eq. 12).
        com: (3, 12) [m/rad] ``J_XM`` (eq. 14).
        swing: (3, 12) [m/rad] ``J_XSW`` (eq. 16), ``None`` with four stance feet.
    """

    cob: np.ndarray
    dR: np.ndarray
    angular: np.ndarray
    com: np.ndarray
    swing: np.ndarray | None


# --- small helpers --------------------------------------------------------------------------
def vee(M: np.ndarray) -> np.ndarray:
    """Axial vector of the skew part of a (..., 3, 3) ``M``: ``½ (M32−M23, M13−M31, M21−M12)``,
    shape (..., 3)."""
    return 0.5 * np.stack(
        [M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0], M[..., 1, 0] - M[..., 0, 1]],
        axis=-1,
    )


def skew(w: np.ndarray) -> np.ndarray:
    """(3, 3) ``[w]×``, the matrix of the cross product ``w × ·``."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def sigma_min_sq_bound(M: np.ndarray) -> np.ndarray:
    """``s = 4 det(M) / tr(M)²`` for (..., 3, 3) ``M = J Jᵀ ⪰ 0``: a lower bound on its smallest
    eigenvalue ``σ_min²`` (since ``λ₂λ₃ ≤ (tr M / 2)²``), zero exactly at a singularity."""
    return 4.0 * np.linalg.det(M) / np.trace(M, axis1=-2, axis2=-1) ** 2


def damped_pinv(J: np.ndarray, lam: float, sigma_sing: float = 0.0) -> np.ndarray:
    """Singularity-robust right pseudo-inverse ``Jᵀ (J Jᵀ + l² I)⁻¹`` of a (..., 3, n) ``J``.

    ``l² = lam² · max(0, 1 − s / sigma_sing²)`` (after Maciejewski & Klein), ``s`` the lower bound
    :func:`sigma_min_sq_bound` on the smallest eigenvalue of ``J Jᵀ`` (docs/control_law.md): zero
    damping, the exact pseudo-inverse, while ``s ≥ sigma_sing²``. ``sigma_sing = 0`` means no
    damping at all. Units: ``lam``, ``sigma_sing`` as ``J``'s entries. Leading dimensions are a
    batch (one damping per matrix); the result is (..., n, 3).
    """
    JJt = J @ np.swapaxes(J, -1, -2)  # (..., 3, 3)
    m = JJt.shape[-1]
    if sigma_sing > 0.0:
        damping_sq = lam**2 * np.maximum(0.0, 1.0 - sigma_min_sq_bound(JJt) / sigma_sing**2)
    else:
        damping_sq = np.zeros(JJt.shape[:-2])
    regularised = JJt + damping_sq[..., None, None] * np.eye(m)
    return np.swapaxes(np.linalg.solve(regularised, J), -1, -2)  # (J Jᵀ + l²I) is symmetric


def _stance_indices(stance: Sequence[str]) -> list[int]:
    legs = list(stance)
    if len(set(legs)) != len(legs) or not 3 <= len(legs) <= 4:
        raise ValueError(f"stance must be three or four distinct legs, got {stance!r}")
    for leg in legs:
        if leg not in LEGS:
            raise ValueError(f"unknown leg {leg!r} in stance; legs are {LEGS}")
    return [LEGS.index(leg) for leg in legs]


def _swing_index(stance_idx: Sequence[int]) -> int | None:
    rest = [i for i in range(len(LEGS)) if i not in stance_idx]
    return rest[0] if rest else None


def _block_diag_legs(leg_jacobians: np.ndarray) -> np.ndarray:
    """``∂FP_L/∂q_a = blockdiag(J_leg,FL … J_leg,BR)`` (12, 12)."""
    out = np.zeros((12, 12))
    for i in range(4):
        out[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] = leg_jacobians[i]
    return out


# --- eq. 10, 12, 14, 16 -----------------------------------------------------------------------
def cob_jacobian(R_b: np.ndarray, kin: BodyKinematics, stance: Sequence[str]) -> np.ndarray:
    """Eq. 10, the leg-length trick: ``J_XB = (AᵀA)⁻¹Aᵀ B blockdiag(J_leg)`` (3, 12).

    ``A`` (|S|, 3) row i = ``−(R_b FP_L,i)ᵀ / L_i`` (``∂L/∂X_B``); ``B`` (|S|, 12) row i =
    ``FP_L,iᵀ / L_i`` in leg i's columns (``∂L/∂FP_L``); ``L_i = ‖FP_L,i‖`` [m]; i ∈ S.
    """
    S = _stance_indices(stance)
    feet = kin.feet[S]  # (|S|, 3) body frame
    L = np.linalg.norm(feet, axis=1)  # (|S|,) leg lengths
    A = -(feet @ R_b.T) / L[:, None]  # rows (R_b FP_L,i)ᵀ
    B = np.zeros((len(S), 12))
    for r, i in enumerate(S):
        B[r, 3 * i : 3 * i + 3] = kin.feet[i] / L[r]
    # (AᵀA)⁻¹Aᵀ, A tall with full column rank; by SVD (np.linalg.pinv) rather than the normal
    # equations, which square A's condition number near singular stances.
    left_inverse = np.linalg.pinv(A)  # (3, |S|)
    return left_inverse @ B @ _block_diag_legs(kin.leg_jacobians)


def rotation_derivatives(
    R_b: np.ndarray, kin: BodyKinematics, stance: Sequence[str], J_XB: np.ndarray
) -> np.ndarray:
    """Eq. 12: ``∂R_B/∂q_j = −(J_XB[:, j] 1ᵀ + R_b ∂FP_L,S/∂q_j) FP_L,Sᵀ (FP_L,S FP_L,Sᵀ)⁻¹``.

    Returns (12, 3, 3) [1/rad]; ``FP_L,S`` (3, |S|) holds the stance feet as columns and
    ``∂FP_L,S/∂q_j`` (3, |S|) is column k = ``J_leg,s_k[:, j]`` when joint j is in leg s_k.
    """
    S = _stance_indices(stance)
    F = kin.feet[S].T  # (3, |S|)
    P = np.linalg.pinv(F)  # (|S|, 3) = Fᵀ (F Fᵀ)⁻¹, by SVD (F has full row rank)
    # D[:, j] = ∂FP_L,leg(j)/∂q_j, the moving foot's velocity in the body frame (3, 12), and
    # G[j] = the row of P belonging to that foot (zero when joint j is in the swing leg).
    D = np.hstack(list(kin.leg_jacobians))
    G = np.zeros((12, 3))
    for k, i in enumerate(S):
        G[3 * i : 3 * i + 3] = P[k]
    # (J_XB[:, j] 1ᵀ) P = J_XB[:, j] (1ᵀP);  (R_b ∂FP_L,S/∂q_j) P = (R_b D[:, j]) G[j]
    ones_P = np.ones(len(S)) @ P  # (3,)
    return -(np.einsum("aj,b->jab", J_XB, ones_P) + np.einsum("aj,jb->jab", R_b @ D, G))


def angular_jacobian(R_b: np.ndarray, dR: np.ndarray) -> np.ndarray:
    """Eq. 12 as an angular velocity: ``J_ω[:, j] = vee((∂R_B/∂q_j) R_bᵀ)`` (3, 12), ω world."""
    return vee(dR @ R_b.T).T


def com_jacobian(
    R_b: np.ndarray, kin: BodyKinematics, J_XB: np.ndarray, dR: np.ndarray
) -> np.ndarray:
    """Eq. 14: ``J_XM[:, j] = J_XB[:, j] + R_b ∂X_ML/∂q_j + (∂R_B/∂q_j) X_ML`` (3, 12)."""
    return J_XB + R_b @ kin.com_jacobian + np.einsum("jab,b->aj", dR, kin.com)


def swing_jacobian(
    R_b: np.ndarray, kin: BodyKinematics, J_XB: np.ndarray, dR: np.ndarray, swing_leg: str
) -> np.ndarray:
    """Eq. 16: ``J_XSW[:, j] = J_XB[:, j] + R_b ∂FP_L,sw/∂q_j + (∂R_B/∂q_j) FP_L,sw`` (3, 12);
    the middle term fills the swing leg's three columns only."""
    i = LEGS.index(swing_leg)
    J = J_XB + np.einsum("jab,b->aj", dR, kin.feet[i])
    J[:, 3 * i : 3 * i + 3] += R_b @ kin.leg_jacobians[i]
    return J


def whole_body_jacobians(
    R_b: np.ndarray, kin: BodyKinematics, stance: Sequence[str]
) -> WholeBodyJacobians:
    """Eq. 10, 12, 14 and (with three stance feet) 16 at ``(R_b, kin, stance)``."""
    S = _stance_indices(stance)
    sw = _swing_index(S)
    J_XB = cob_jacobian(R_b, kin, stance)
    dR = rotation_derivatives(R_b, kin, stance, J_XB)
    return WholeBodyJacobians(
        cob=J_XB,
        dR=dR,
        angular=angular_jacobian(R_b, dR),
        com=com_jacobian(R_b, kin, J_XB, dR),
        swing=None if sw is None else swing_jacobian(R_b, kin, J_XB, dR, LEGS[sw]),
    )


# --- partial IK (eq. 2-3), joint limits ------------------------------------------------------
def body_orientation_feedback(R_b: np.ndarray, R_ref: np.ndarray, K_rot: float) -> np.ndarray:
    """``ω = K_rot · vee(skew(R_ref R_bᵀ))`` (3,) [rad/s], world axes (``sin θ`` times the axis)."""
    return K_rot * vee(R_ref @ R_b.T)


def partial_ik(
    R_b: np.ndarray,
    kin: BodyKinematics,
    stance: Sequence[str],
    v_com: np.ndarray,
    v_sw: np.ndarray,
    omega: np.ndarray,
    lam: float,
    sigma_sing: float,
) -> np.ndarray:
    """Eq. 2–3, leg by leg: ``FP'_L,i = R_bᵀ (FP'_G,i − X'_B − ω × (R_b FP_L,i))``,
    ``q'_i = pinv(J_leg,i) FP'_L,i`` with the singularity-robust pseudo-inverse (``lam``,
    ``sigma_sing``, see :func:`damped_pinv`).

    ``FP'_G,i = 0`` for stance legs and ``v_sw`` [m/s] for the swing leg; ``X'_B = v_com`` [m/s];
    ``omega`` [rad/s] world. Returns ``q'_PIK`` (12,) [rad/s].
    """
    S = _stance_indices(stance)
    feet_world_rel = kin.feet @ R_b.T  # (4, 3) rows R_b FP_L,i
    foot_velocity_world = np.zeros((4, 3))  # FP'_G: stance feet fixed
    for i in range(4):
        if i not in S:
            foot_velocity_world[i] = v_sw
    # rows: FP'_G,i − X'_B − ω × (R_b FP_L,i), then rotated into the body frame (· R_b = R_bᵀ ·)
    fp_dot_body = (foot_velocity_world - v_com - feet_world_rel @ skew(omega).T) @ R_b
    pinv_legs = damped_pinv(kin.leg_jacobians, lam, sigma_sing)  # (4, 3, 3)
    return np.einsum("iab,ib->ia", pinv_legs, fp_dot_body).reshape(12)


def joint_limit_task(
    q_a: np.ndarray,
    qd_task: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    d_lim: float,
    k_lim: float,
    lam_lim: float,
) -> np.ndarray:
    """Joint-limit task on top of every controller (paper's form), per joint j:

    ``m_j = min(hi−q, q−lo)``; ``a_j = clip(1 − m_j/d_lim, 0, 1)``; ``v_j = k_lim (hi − d_lim − q)``
    if the upper limit is nearer (ties included), else ``k_lim (lo + d_lim − q)``;
    ``w_j = a_j² / (a_j² + lam_lim²)``; output ``w_j v_j + (1 − w_j) q'_task,j`` (12,) [rad/s].
    """
    to_upper = upper - q_a
    to_lower = q_a - lower
    margin = np.minimum(to_upper, to_lower)
    a = np.clip(1.0 - margin / d_lim, 0.0, 1.0)
    v = np.where(to_upper <= to_lower, k_lim * (upper - d_lim - q_a), k_lim * (lower + d_lim - q_a))
    w = a**2 / (a**2 + lam_lim**2)
    return w * v + (1.0 - w) * qd_task


# --- strict task priority in the contact-consistent space -------------------------------------
@dataclass(frozen=True)
class ContactLevels:
    """The task levels of ``task-priority`` in coordinates ``y`` of ``q'_a = Q y``.

    Attributes:
        Q: (12, m) orthonormal basis of the joint velocities that keep every stance foot fixed
            for some body twist (m = 9 with three stance feet, 6 with four).
        A_com: (3, m) [m/s per unit y] world COM velocity.
        A_swing: (3, m) world swing-foot velocity, ``None`` with four stance feet.
    """

    Q: np.ndarray
    A_com: np.ndarray
    A_swing: np.ndarray | None


def contact_consistent_levels(
    robot: PinocchioLittleDog,
    x_b: np.ndarray,
    R_b: np.ndarray,
    q_a: np.ndarray,
    stance: Sequence[str],
) -> ContactLevels:
    """The stance constraint's null space and the task Jacobians on it, from Pinocchio alone.

    ``V`` (18, k): the SVD null space of the stacked stance-foot Jacobians (floating base,
    :meth:`PinocchioLittleDog.contact_motion_basis`); its joint rows ``V_a = Q R`` (QR) give the
    orthonormal joint-space basis ``Q`` and the whole-body velocity of ``y``, ``V R⁻¹ y``. The COM
    and swing-foot rows are ``pin.jacobianCenterOfMass`` and the swing foot's frame Jacobian times
    ``V R⁻¹``.
    """
    S = _stance_indices(stance)
    sw = _swing_index(S)
    legs = tuple(LEGS[i] for i in S)
    V = robot.contact_motion_basis(x_b, R_b, q_a, legs)  # (18, k)
    Q, R = np.linalg.qr(V[robot.v_index])  # joint rows (12, k) = Q R
    V_y = V @ np.linalg.inv(R)  # whole-body velocity of y
    A_com = robot.com_jacobian_world(x_b, R_b, q_a) @ V_y
    A_swing = None
    if sw is not None:
        A_swing = robot.foot_jacobian(x_b, R_b, q_a, LEGS[sw]) @ V_y
    return ContactLevels(Q, A_com, A_swing)


def law_levels(
    R_b: np.ndarray,
    kin: BodyKinematics,
    stance: Sequence[str],
    lam: float,
    sigma_sing: float,
) -> ContactLevels:
    """The levels of ``task-priority`` exactly as ``docs/control_law.md`` defines them.

    The basis spans the partial-IK solutions (:func:`partial_ik`, damped as there) of the six unit
    body twists, with the swing foot held, plus the swing leg's three unit joint velocities
    (three stance feet): the range of the law's ``Z``; orthonormalised by QR. The task rows are
    eq. 14 and 16 (:func:`whole_body_jacobians`) times the basis.
    """
    S = _stance_indices(stance)
    sw = _swing_index(S)
    columns = []
    for k in range(6):
        twist = np.eye(6)[k]
        columns.append(partial_ik(R_b, kin, stance, twist[:3], np.zeros(3), twist[3:], lam,
                                  sigma_sing))  # fmt: skip
    if sw is not None:
        columns += [np.eye(12)[3 * sw + j] for j in range(3)]
    Q, _ = np.linalg.qr(np.array(columns).T)  # (12, m)
    jac = whole_body_jacobians(R_b, kin, stance)
    return ContactLevels(Q, jac.com @ Q, None if jac.swing is None else jac.swing @ Q)


def limit_level(
    Q: np.ndarray,
    q_a: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    d_lim: float,
    k_lim: float,
    lam_lim: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The joint-limit task as the top level of ``task-priority`` (docs/control_law.md):
    ``(y_L, N_L)``, (m,) and (m, m).

    Per joint j (``a_j``, ``v_j`` of :func:`joint_limit_task`), the row ``b_j = a_j Q_j`` asks
    ``b_j y = a_j v_j``, taken one joint at a time in the null space of the ones before, damped by
    ``lam_lim``: ``y += N b_jᵀ (a_j v_j − b_j y) / (b_j N b_jᵀ + lam_lim²)``,
    ``N −= N b_jᵀ b_j N / (b_j N b_jᵀ + lam_lim²)``, from ``y = 0``, ``N = I``.
    """
    m = Q.shape[1]
    y, N = np.zeros(m), np.eye(m)
    to_upper, to_lower = upper - q_a, q_a - lower
    a = np.clip(1.0 - np.minimum(to_upper, to_lower) / d_lim, 0.0, 1.0)
    v = np.where(to_upper <= to_lower, k_lim * (upper - d_lim - q_a), k_lim * (lower + d_lim - q_a))
    for j in range(len(q_a)):
        b = a[j] * Q[j]
        Nb = N @ b
        denom = b @ Nb + lam_lim**2
        y = y + Nb * ((a[j] * v[j] - b @ y) / denom)
        N = N - np.outer(Nb, Nb) / denom
    return y, N


def task_priority(
    levels: ContactLevels,
    v_com: np.ndarray,
    v_sw: np.ndarray,
    qd_ref: np.ndarray,
    lam: float,
    sigma_sing: float,
    top: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """Strict recursive priority below a top level (docs/control_law.md), returns
    ``q'_a = Q (y_L + N_L z)`` (12,).

    ``y_L, N_L = top`` (the joint-limit level, :func:`limit_level`; default ``0, I``). With
    ``A_k = A_task N_L``, ``z_0 = 0``, ``M_0 = I``, for each level k (COM, swing foot with three
    stance feet): ``z_k = z_{k−1} + (A_k M_{k−1})⁺ (x'_k − A_task y_L − A_k z_{k−1})``,
    ``M_k = M_{k−1} − (A_k M_{k−1})⁺ (A_k M_{k−1})`` (⁺ = :func:`damped_pinv`); then the
    partial-IK reference, ``z = z_K + M_K (Qᵀ q'_ref − y_L − z_K)``.
    """
    m = levels.Q.shape[1]
    y0, N0 = (np.zeros(m), np.eye(m)) if top is None else top
    z, M = np.zeros(m), np.eye(m)
    tasks = [(levels.A_com, v_com)]
    if levels.A_swing is not None:
        tasks.append((levels.A_swing, v_sw))
    for A, target in tasks:
        AM = A @ N0 @ M
        P = damped_pinv(AM, lam, sigma_sing)
        z = z + P @ (target - A @ y0 - A @ N0 @ z)
        M = M - P @ AM
    z = z + M @ (levels.Q.T @ qd_ref - y0 - z)
    return levels.Q @ (y0 + N0 @ z)


# --- one tick -----------------------------------------------------------------------------------
def _gains_array(gains: GainsLike) -> np.ndarray:
    """The (9,) gain vector; a ``ControllerGains``-like object is read by field name."""
    if all(hasattr(gains, name) for name in GAIN_NAMES):
        values = [getattr(gains, name) for name in GAIN_NAMES]
    else:
        values = gains  # type: ignore[assignment]
    arr = np.asarray(values, dtype=float).reshape(-1)
    if arr.shape != (N_GAINS,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"gains must be {N_GAINS} finite numbers {GAIN_NAMES}, got {values!r}")
    return arr


def _vector(name: str, value: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != shape or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite array of shape {shape}, got {arr.shape}")
    return arr


def reference_tick(
    controller: str,
    stance: Sequence[str],
    x_b: np.ndarray,
    R_b: np.ndarray,
    q_a: np.ndarray,
    com_ref: np.ndarray,
    swing_ref: np.ndarray,
    R_ref: np.ndarray,
    q_0: np.ndarray,
    gains: GainsLike,
    robot: PinocchioLittleDog | None = None,
    cob_offset: np.ndarray | None = None,
) -> ReferenceOutput:
    """One controller tick of ``docs/control_law.md``.

    Args:
        controller: one of :data:`CONTROLLERS`.
        stance: three or four leg names; the swing leg is the one not in it.
        x_b: (3,) [m] measured COB position, world.
        R_b: (3, 3) measured world-from-body rotation.
        q_a: (12,) [rad] measured joints, ``JOINT_NAMES`` order.
        com_ref: (6,) desired COM position [m] then velocity [m/s].
        swing_ref: (6,) desired swing-foot position [m] then velocity [m/s] (ignored, four feet).
        R_ref: (3, 3) desired body orientation (partial-IK orientation feedback).
        q_0: (12,) [rad] favoured posture of workspace centering.
        gains: ``ControllerGains`` or its (8,) vector
            ``K_com, K_swing, K_rot, k_center, lam, sigma_sing, d_lim, k_lim, lam_lim``.
        robot: the Pinocchio model (the shared default one if ``None``).
        cob_offset: (3,) [m] COB reference minus COM reference (partial IK's task); ``None``
            means ``x_b − com_world`` of this state, what a :class:`wbj.controllers.Tick` latches
            at its first tick.

    Returns:
        ``ReferenceOutput(qd_a (12,) [rad/s], com_world (3,) [m], swing_world (3,) [m])``.
    """
    if controller not in CONTROLLERS:
        raise ValueError(f"unknown controller {controller!r}; choose one of {CONTROLLERS}")
    K_com, K_swing, K_rot, k_center, lam, sigma_sing, d_lim, k_lim, lam_lim = _gains_array(gains)
    x_b = _vector("x_b", x_b, (3,))
    R_b = _vector("R_b", R_b, (3, 3))
    q_a = _vector("q_a", q_a, (12,))
    com_ref = _vector("com_ref", com_ref, (6,))
    swing_ref = _vector("swing_ref", swing_ref, (6,))
    R_ref = _vector("R_ref", R_ref, (3, 3))
    q_0 = _vector("q_0", q_0, (12,))
    S = _stance_indices(stance)
    sw = _swing_index(S)
    robot = default_model() if robot is None else robot

    kin = robot.body_kinematics(q_a)

    # task commands with feedback: x'_cmd = x'_des + K (x_des − x_measured)
    com_world = x_b + R_b @ kin.com  # eq. 13
    v_com = com_ref[3:] + K_com * (com_ref[:3] - com_world)
    if sw is None:
        swing_world = np.zeros(3)
        v_sw = np.zeros(3)
    else:
        swing_world = x_b + R_b @ kin.feet[sw]  # eq. 15
        v_sw = swing_ref[3:] + K_swing * (swing_ref[:3] - swing_world)
    omega = body_orientation_feedback(R_b, R_ref, K_rot)
    offset = x_b - com_world if cob_offset is None else _vector("cob_offset", cob_offset, (3,))
    v_cob = com_ref[3:] + K_com * (com_ref[:3] + offset - x_b)  # partial IK's own task, the COB

    levels = None
    if controller == "partial-ik":
        qd_task = partial_ik(R_b, kin, stance, v_cob, v_sw, omega, lam, sigma_sing)
    elif controller == "partial-ik-com":
        qd_task = partial_ik(R_b, kin, stance, v_com, v_sw, omega, lam, sigma_sing)
    elif controller == "task-priority":
        qd_ref = partial_ik(R_b, kin, stance, v_com, v_sw, omega, lam, sigma_sing)
        levels = law_levels(R_b, kin, stance, lam, sigma_sing)
        top = limit_level(levels.Q, q_a, robot.lower, robot.upper, d_lim, k_lim, lam_lim)
        qd_task = task_priority(levels, v_com, v_sw, qd_ref, lam, sigma_sing, top)
    else:
        if controller == "centering":
            qd_ref = -k_center * (q_a - q_0)
        else:  # hybrid: dynamic redundancy resolution
            qd_ref = partial_ik(R_b, kin, stance, v_com, v_sw, omega, lam, sigma_sing)
        jac = whole_body_jacobians(R_b, kin, stance)
        eye = np.eye(12)
        if jac.swing is None:  # four stance feet: no swing task
            qd_1 = qd_ref
        else:  # eq. 17, swing foot below the COM
            P_sw = damped_pinv(jac.swing, lam, sigma_sing)
            qd_1 = P_sw @ v_sw + (eye - P_sw @ jac.swing) @ qd_ref
        P_com = damped_pinv(jac.com, lam, sigma_sing)
        qd_task = P_com @ v_com + (eye - P_com @ jac.com) @ qd_1

    if levels is not None:  # task priority: the limits are its top level already
        qd_a = qd_task
    else:
        qd_a = joint_limit_task(q_a, qd_task, robot.lower, robot.upper, d_lim, k_lim, lam_lim)
    return ReferenceOutput(qd_a, com_world, swing_world)
