"""Seeded random states for the reference tests and the benchmark.

Joint configurations are drawn around the nominal standing posture and kept strictly inside the
joint limits read from the URDF by Pinocchio; body rotations are drawn with a uniformly random axis
and an angle up to a bound (30° by default).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wbj.model import LEGS, Q_NOMINAL
from wbj.reference.pinocchio_model import PinocchioLittleDog, default_model

__all__ = ["State", "random_q_a", "random_rotation", "random_states", "rotation_about"]


def rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    """(3, 3) rotation by ``angle`` [rad] about the unit ``axis`` (Rodrigues' formula)."""
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)


def random_rotation(rng: np.random.Generator, max_angle: float = np.deg2rad(30.0)) -> np.ndarray:
    """(3, 3) rotation about a uniformly random axis by an angle uniform in [0, max_angle] [rad]."""
    axis = rng.normal(size=3)
    return rotation_about(axis, rng.uniform(0.0, max_angle))


def random_q_a(
    rng: np.random.Generator,
    spread: float = 0.5,
    margin: float = 1e-3,
    robot: PinocchioLittleDog | None = None,
) -> np.ndarray:
    """(12,) [rad] ``Q_NOMINAL + U(−spread, spread)``, clipped to ``[lo + margin, hi − margin]``."""
    robot = default_model() if robot is None else robot
    q = Q_NOMINAL + rng.uniform(-spread, spread, size=12)
    return np.clip(q, robot.lower + margin, robot.upper - margin)


@dataclass(frozen=True)
class State:
    """One measured state with commands, the inputs of a controller tick (SI units, world axes)."""

    x_b: np.ndarray  # (3,) [m]
    R_b: np.ndarray  # (3, 3)
    q_a: np.ndarray  # (12,) [rad]
    com_ref: np.ndarray  # (6,) [m, m/s]
    swing_refs: np.ndarray  # (4, 6) [m, m/s] a swing-foot reference for each leg, LEGS order
    R_ref: np.ndarray  # (3, 3)
    q_0: np.ndarray  # (12,) [rad]

    def swing_ref(self, stance: tuple[str, ...]) -> np.ndarray:
        """(6,) swing-foot reference for the leg not in ``stance`` (zeros with four feet)."""
        swing = [i for i, leg in enumerate(LEGS) if leg not in stance]
        return self.swing_refs[swing[0]].copy() if swing else np.zeros(6)


def _worst_stance_condition(robot: PinocchioLittleDog, q_a: np.ndarray) -> float:
    feet = robot.body_kinematics(q_a).feet
    directions = feet / np.linalg.norm(feet, axis=1)[:, None]
    return max(float(np.linalg.cond(np.delete(directions, i, axis=0))) for i in range(4))


def random_states(
    n: int,
    seed: int = 0,
    max_angle: float = np.deg2rad(30.0),
    spread: float = 0.5,
    max_condition: float = 100.0,
) -> list[State]:
    """``n`` seeded states: joints near nominal, body rotated up to ``max_angle`` [rad], body
    0.12–0.16 m high, references a few centimetres and up to 0.1 m/s away from the nominal feet/COM.

    Joint configurations where some three feet are nearly coplanar with the COB (condition number
    of the unit leg directions, eq. 10's ``∂L/∂X_B``, above ``max_condition``) are drawn again:
    there the Jacobians of eq. 10–16 grow as the condition number and two correct implementations
    differ by rounding amplified by its square (measured: 3.8e-9 rad/s between wbj and the reference
    at a stance whose leg directions have condition ~1e3; at most 1.8e-10 over 300 states × 15
    controller-stance pairs under the default limit of 100),
    so a 1e-9 comparison there measures rounding, not the law.
    """
    rng = np.random.default_rng(seed)
    robot = default_model()
    out = []
    for _ in range(n):
        q_a = random_q_a(rng, spread=spread, robot=robot)
        while _worst_stance_condition(robot, q_a) > max_condition:
            q_a = random_q_a(rng, spread=spread, robot=robot)
        R_b = random_rotation(rng, max_angle)
        x_b = np.array(
            [rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(0.12, 0.16)]
        )
        kin = robot.body_kinematics(q_a)
        com = x_b + R_b @ kin.com
        feet = x_b + kin.feet @ R_b.T  # (4, 3)
        out.append(
            State(
                x_b=x_b,
                R_b=R_b,
                q_a=q_a,
                com_ref=np.concatenate(
                    [com + rng.uniform(-0.02, 0.02, 3), rng.uniform(-0.1, 0.1, 3)]
                ),
                swing_refs=np.hstack(
                    [feet + rng.uniform(-0.02, 0.02, (4, 3)), rng.uniform(-0.1, 0.1, (4, 3))]
                ),
                R_ref=random_rotation(rng, np.deg2rad(10.0)),
                q_0=random_q_a(rng, spread=0.2, robot=robot),
            )
        )
    return out
