"""Seeded random configurations for checking the Jacobians: joints uniform inside their limits.

Used by the finite-difference tests (``tests/test_jacobians.py``) and notebook 02. (The
reference's sampler, :mod:`wbj.reference.sampling`, draws near the nominal posture instead.)
"""

from __future__ import annotations

import numpy as np

from wbj import kinematics
from wbj.model import JOINT_LOWER, JOINT_UPPER, LEGS, STANCE_SETS

MAX_TILT = np.deg2rad(30.0)  # [rad] largest body rotation of the samples
MAX_CONDITION = 50.0  # stance sets worse conditioned than this are resampled (and counted)


def random_rotation(rng: np.random.Generator, max_angle: float = MAX_TILT) -> np.ndarray:
    """A rotation (3, 3) about a uniformly random axis by an angle uniform in [0, max_angle]."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = rng.uniform(0.0, max_angle)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def stance_condition(q_a: np.ndarray, stance: tuple[str, ...]) -> float:
    """Worst condition number of ``FP_L,S`` (eq. 12) and ``∂L/∂X_B`` (eq. 10) at ``q_a``."""
    feet = kinematics.feet_body(q_a)[[LEGS.index(leg) for leg in stance]]
    unit = feet / np.linalg.norm(feet, axis=1)[:, None]
    return max(np.linalg.cond(feet), np.linalg.cond(unit))


def random_configurations(n: int, seed: int):
    """``n`` tuples ``(x_b, R_b, q_a, stance)``: joints uniform inside the limits, tilt ≤ 30°,
    the stance sets in turn. Returns the samples and how many were resampled because their
    stance was worse conditioned than :data:`MAX_CONDITION`."""
    rng = np.random.default_rng(seed)
    samples, rejected = [], 0
    while len(samples) < n:
        stance = STANCE_SETS[len(samples) % len(STANCE_SETS)]
        q_a = rng.uniform(JOINT_LOWER, JOINT_UPPER)
        R_b = random_rotation(rng)
        x_b = rng.uniform(-1.0, 1.0, 3)
        if stance_condition(q_a, stance) > MAX_CONDITION:
            rejected += 1
            continue
        samples.append((x_b, R_b, q_a, stance))
    return samples, rejected
