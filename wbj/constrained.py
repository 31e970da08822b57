"""Constrained kinematics of a point-foot robot: the body pose implied by fixed stance feet.

The paper's Jacobians (eq. 10, 12, 14, 16) are derivatives of these functions of ``q_a`` with the
stance feet ``FP_G,S`` held fixed in the world, so they are what the Jacobians are checked against
by finite differences:

- eq. 8 (trilateration): ``X_B`` is the point whose distances to the stance feet are the leg
  lengths ``L_i(q_a) = ‖FP_L,i(q_a)‖`` (least squares with four feet; the root with the body above
  the feet);
- eq. 11: ``R_B = (FP_G,S − X_B 1ᵀ) FP_L,S⁺``, the least-squares body orientation (a rotation when
  the configuration is consistent, a general matrix after a perturbation of ``q_a``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple, Protocol

import numpy as np

from wbj import kinematics, validation
from wbj.model import LEGS, N_JOINTS


class BodyKinematics(Protocol):
    """What the constrained kinematics read: :mod:`wbj.kinematics` (LittleDog, the default) or
    any robot's ``robot.kinematics`` (:class:`wbj.robots.kinematics.RobotKinematics`)."""

    def feet_body(self, q_a) -> np.ndarray: ...  # (4, 3) [m]

    def com_body(self, q_a) -> np.ndarray: ...  # (3,) [m]


class BodyPose(NamedTuple):
    """Body position [m] (3,) and the least-squares orientation matrix (3, 3) of eq. 11."""

    x_b: np.ndarray
    R_b: np.ndarray


def trilaterate(
    feet_world: np.ndarray, lengths: np.ndarray, x_guess: np.ndarray, iterations: int = 50
) -> np.ndarray:
    """Eq. 8: the point at distances ``lengths`` (k,) from ``feet_world`` (k, 3), k ≥ 3.

    Gauss–Newton on ``‖x − FP_G,i‖ − L_i`` from ``x_guess`` (3,) (start above the feet to get the
    root with the body above them). Converges to machine precision near a consistent pose.
    """
    x = np.array(x_guess, dtype=float)
    for _ in range(iterations):
        diff = x - feet_world
        dist = np.linalg.norm(diff, axis=1)
        residual = dist - lengths
        A = diff / dist[:, None]  # ∂L/∂X_B, eq. 9
        step = np.linalg.lstsq(A, residual, rcond=None)[0]
        x = x - step
        if np.abs(step).max() < 1e-16:
            break
    return x


def body_pose(
    q_a,
    stance: Sequence[str],
    feet_world_stance: np.ndarray,
    x_guess: np.ndarray,
    kin: BodyKinematics | None = None,
) -> BodyPose:
    """The body pose that ``q_a`` implies with the stance feet fixed at ``feet_world_stance``.

    Args:
        q_a: joint angles (12,) [rad].
        stance: three or four stance legs.
        feet_world_stance: (|S|, 3) world positions of the stance feet, in ``stance`` order.
        x_guess: (3,) starting point of the trilateration (the current body position).
        kin: the robot's kinematics (default :mod:`wbj.kinematics`, LittleDog).
    """
    kin = kinematics if kin is None else kin
    legs = validation.stance(stance)
    q = validation.as_array(q_a, (N_JOINTS,), "q_a")
    G = validation.as_array(feet_world_stance, (len(legs), 3), "feet_world_stance")
    feet_body = kin.feet_body(q)[[LEGS.index(leg) for leg in legs]]  # (|S|, 3)
    lengths = np.linalg.norm(feet_body, axis=1)
    x_b = trilaterate(G, lengths, x_guess)
    F = feet_body.T  # FP_L,S, (3, |S|)
    R_b = (G.T - x_b[:, None]) @ np.linalg.pinv(F)  # eq. 11 solved for R_B
    return BodyPose(x_b, R_b)


class ConstrainedPoints(NamedTuple):
    """World-frame points implied by ``q_a`` with the stance feet fixed."""

    x_b: np.ndarray  # (3,) COB
    R_b: np.ndarray  # (3, 3) least-squares orientation
    com_world: np.ndarray  # (3,) eq. 13
    feet_world: np.ndarray  # (4, 3) eq. 1 (stance rows equal the fixed feet)


def constrained_points(
    q_a,
    stance: Sequence[str],
    feet_world_stance: np.ndarray,
    x_guess: np.ndarray,
    kin: BodyKinematics | None = None,
) -> ConstrainedPoints:
    """COB, orientation, COM and feet in the world as functions of ``q_a`` (stance feet fixed);
    ``kin`` as :func:`body_pose`."""
    kin = kinematics if kin is None else kin
    pose = body_pose(q_a, stance, feet_world_stance, x_guess, kin)
    feet = kin.feet_body(q_a)
    com = kin.com_body(q_a)
    return ConstrainedPoints(
        pose.x_b, pose.R_b, pose.x_b + pose.R_b @ com, pose.x_b + feet @ pose.R_b.T
    )


def finite_difference_jacobians(
    x_b, R_b, q_a, stance: Sequence[str], step: float = 1e-4, kin: BodyKinematics | None = None
) -> dict[str, np.ndarray]:
    """Finite-difference Jacobians (3, 12) of the constrained kinematics at a consistent pose.

    Fourth-order central differences (five-point stencil, truncation error O(step⁴)). Keys:
    ``cob``, ``angular``, ``com`` and, with three stance feet, ``swing``. The stance feet are fixed
    where ``(x_b, R_b, q_a)`` puts them. ``kin`` as :func:`body_pose`.
    """
    kin = kinematics if kin is None else kin
    legs = validation.stance(stance)
    x = validation.as_array(x_b, (3,), "x_b")
    R = validation.rotation(R_b)
    q = validation.as_array(q_a, (N_JOINTS,), "q_a")
    feet_world = x + kin.feet_body(q) @ R.T
    G = feet_world[[LEGS.index(leg) for leg in legs]]
    swing = [LEGS.index(leg) for leg in LEGS if leg not in legs]

    def sample(j: int, h: float) -> np.ndarray:
        dq = np.zeros(N_JOINTS)
        dq[j] = h
        p = constrained_points(q + dq, legs, G, x, kin)
        parts = [p.x_b, p.com_world, p.R_b.ravel()]
        if swing:
            parts.append(p.feet_world[swing[0]])
        return np.concatenate(parts)

    columns = []
    for j in range(N_JOINTS):
        d = (
            -sample(j, 2 * step) + 8 * sample(j, step) - 8 * sample(j, -step) + sample(j, -2 * step)
        ) / (12 * step)
        columns.append(d)
    D = np.array(columns).T  # (rows, 12)
    out = {"cob": D[0:3], "com": D[3:6]}
    W = np.einsum("abj,cb->acj", D[6:15].reshape(3, 3, N_JOINTS), R)  # (∂R/∂q_j) R_bᵀ
    out["angular"] = 0.5 * np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])
    if swing:
        out["swing"] = D[15:18]
    return out


def trilaterate_many(
    feet_world: np.ndarray, lengths: np.ndarray, x_guess: np.ndarray, iterations: int = 50
) -> np.ndarray:
    """:func:`trilaterate` for ``n`` problems at once: ``feet_world`` (n, k, 3) [m], ``lengths``
    (n, k) [m], ``x_guess`` (n, 3) [m] -> (n, 3) [m].

    The same Gauss–Newton iteration, each problem stopped as :func:`trilaterate` stops it (its
    step below 1e-16 m, or ``iterations``); the step solved batched (``A`` square with three
    feet, the normal equations with four) instead of by ``lstsq``: the step's rounding differs,
    not the root it converges to.
    """
    x = np.array(x_guess, dtype=float)
    active = np.arange(len(x))
    for _ in range(iterations):
        diff = x[active, None, :] - feet_world[active]  # (m, k, 3)
        dist = np.linalg.norm(diff, axis=2)
        residual = (dist - lengths[active])[..., None]
        A = diff / dist[..., None]  # ∂L/∂X_B, eq. 9
        if A.shape[1] == 3:
            step = np.linalg.solve(A, residual)[..., 0]
        else:
            At = np.swapaxes(A, 1, 2)
            step = np.linalg.solve(At @ A, At @ residual)[..., 0]
        x[active] -= step
        active = active[np.abs(step).max(axis=1) >= 1e-16]
        if active.size == 0:
            break
    return x


def finite_difference_jacobians_many(
    x_b: np.ndarray,
    R_b: np.ndarray,
    q_a: np.ndarray,
    stances: Sequence[Sequence[str]],
    step: float = 1e-4,
    kin: BodyKinematics | None = None,
) -> dict[tuple[str, ...], dict[str, np.ndarray]]:
    """:func:`finite_difference_jacobians` at ``n`` consistent poses and several stances at once.

    Args:
        x_b: (n, 3) [m] body positions; ``R_b`` (n, 3, 3) world-from-body rotations; ``q_a``
            (n, 12) [rad] joints; the stance feet are fixed where each pose puts them.
        stances: stance sets, each three or four legs.
        step: [rad] the five-point stencil's step (truncation error O(step⁴)).
        kin: the robot's kinematics (default :mod:`wbj.kinematics`, LittleDog).

    Returns, per stance set (normalised to ``LEGS`` order), the keys of
    :func:`finite_difference_jacobians`, each (n, 3, 12): the same stencil, trilateration
    (:func:`trilaterate_many`) and eq. 11 on the ``n × 12 × 4`` perturbed configurations, whose
    kinematics are evaluated once for every stance.
    """
    kin = kinematics if kin is None else kin
    q = np.asarray(q_a, dtype=float)
    n = len(q)
    q = validation.as_array(q, (n, N_JOINTS), "q_a")
    x = validation.as_array(x_b, (n, 3), "x_b")
    R = np.asarray(R_b, dtype=float)
    if R.shape != (n, 3, 3):
        raise ValueError(f"R_b must have shape {(n, 3, 3)}, got {R.shape}")
    R = np.stack([validation.rotation(r) for r in R])
    feet_world = x[:, None, :] + np.einsum(
        "nij,nkj->nki", R, np.stack([kin.feet_body(c) for c in q])
    )
    offsets = np.array([2.0, 1.0, -1.0, -2.0]) * step
    weights = np.array([-1.0, 8.0, -8.0, 1.0]) / (12.0 * step)  # d/dq at the offsets above
    perturbed = q[:, None, None, :] + offsets[None, None, :, None] * np.eye(N_JOINTS)[:, None, :]
    flat = perturbed.reshape(-1, N_JOINTS)  # (n·12·4, 12): state, joint, stencil point
    m = len(flat) // n
    feet = np.stack([kin.feet_body(c) for c in flat])  # (n·48, 4, 3) [m] body frame
    com = np.stack([kin.com_body(c) for c in flat])  # (n·48, 3) [m] body frame
    x_rep = np.repeat(x, m, axis=0)
    out: dict[tuple[str, ...], dict[str, np.ndarray]] = {}
    for stance in stances:
        legs = validation.stance(stance)
        S = [LEGS.index(leg) for leg in legs]
        swing = [LEGS.index(leg) for leg in LEGS if leg not in legs]
        G = np.repeat(feet_world[:, S], m, axis=0)  # (n·48, |S|, 3) the fixed stance feet
        F = feet[:, S]  # (n·48, |S|, 3) rows FP_L,i
        x_p = trilaterate_many(G, np.linalg.norm(F, axis=2), x_rep)
        R_p = (np.swapaxes(G, 1, 2) - x_p[:, :, None]) @ np.linalg.pinv(np.swapaxes(F, 1, 2))
        parts = [x_p, x_p + np.einsum("nij,nj->ni", R_p, com), R_p.reshape(-1, 9)]
        if swing:
            parts.append(x_p + np.einsum("nij,nj->ni", R_p, feet[:, swing[0]]))
        values = np.concatenate(parts, axis=1).reshape(n, N_JOINTS, len(offsets), -1)
        D = np.einsum("njsr,s->nrj", values, weights)  # (n, rows, 12)
        W = np.einsum("nabj,ncb->nacj", D[:, 6:15].reshape(n, 3, 3, N_JOINTS), R)  # dR/dq_j R_bᵀ
        result = {
            "cob": D[:, 0:3],
            "com": D[:, 3:6],
            "angular": 0.5
            * np.stack(
                [W[:, 2, 1] - W[:, 1, 2], W[:, 0, 2] - W[:, 2, 0], W[:, 1, 0] - W[:, 0, 1]], 1
            ),
        }
        if swing:
            result["swing"] = D[:, 15:18]
        out[legs] = result
    return out


class StanceResidual(NamedTuple):
    """How far a joint velocity is from keeping the stance feet still (the body free)."""

    residual: float  # [m/s] RMS over the stance feet of the least-squares foot velocity
    body_velocity: np.ndarray  # (3,) [m/s] the best-fitting body linear velocity
    body_angular_velocity: np.ndarray  # (3,) [rad/s] the best-fitting body angular velocity


def stance_velocity_residual(R_b, q_a, qd_a, stance: Sequence[str]) -> StanceResidual:
    """The stance-foot velocity a joint velocity implies when the body moves as well as it can.

    Foot i moves at ``v + ω × (R_B FP_L,i) + R_B J_leg,i q'_i`` (eq. 1 differentiated); the body
    twist ``(v, ω)`` is chosen by least squares over the stance feet and the remaining foot
    velocity is the residual of the contact constraint: zero for a contact-consistent ``q'_a``.
    """
    legs = validation.stance(stance)
    R = validation.rotation(R_b)
    q = validation.as_array(q_a, (N_JOINTS,), "q_a")
    qd = validation.as_array(qd_a, (N_JOINTS,), "qd_a")
    feet = kinematics.feet_body(q)
    leg_jacobians = kinematics.leg_jacobians(q)
    rows, rhs = [], []
    for leg in legs:
        i = LEGS.index(leg)
        r = R @ feet[i]
        skew_r = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        rows.append(np.hstack([np.eye(3), -skew_r]))  # v + ω × r = v − [r]× ω
        rhs.append(-(R @ (leg_jacobians[i] @ qd[3 * i : 3 * i + 3])))
    A, b = np.vstack(rows), np.concatenate(rhs)
    twist = np.linalg.lstsq(A, b, rcond=None)[0]
    foot_velocity = A @ twist - b
    return StanceResidual(
        float(np.sqrt(np.mean(foot_velocity.reshape(-1, 3) ** 2 * 3))), twist[:3], twist[3:]
    )
