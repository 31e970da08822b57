"""wbj's leg chain in plain numpy, for the description's own needs (scales, the standing rule).

The kinematics API (:mod:`wbj.robots.kinematics`) uses the sympy derivation instead; this module
is the same equation (:mod:`wbj.robots.description`), evaluated directly.
"""

from __future__ import annotations

import numpy as np

from wbj.robots.description import LegChain, RobotDescription


def axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """``R(a, q)`` (3, 3): rotation by ``angle`` [rad] about the unit ``axis`` (Rodrigues)."""
    x, y, z = axis
    K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)


def foot_body(chain: LegChain, q: np.ndarray) -> np.ndarray:
    """``FP_L,i(q_i)`` (3,) [m] of one leg at its three joint angles ``q`` [rad]."""
    R1 = axis_rotation(chain.axes[0], q[0])
    R2 = R1 @ axis_rotation(chain.axes[1], q[1])
    R3 = R2 @ axis_rotation(chain.axes[2], q[2])
    d1, d2, d3 = chain.offsets
    return chain.hip + R1 @ d1 + R2 @ d2 + R3 @ d3


def feet_body(robot: RobotDescription, q_a: np.ndarray) -> np.ndarray:
    """(4, 3) [m] the four feet in the body frame, rows in slot order."""
    q = np.asarray(q_a, dtype=float)
    return np.array([foot_body(c, q[3 * i : 3 * i + 3]) for i, c in enumerate(robot.chains)])


def standing_height(chains: tuple[LegChain, ...], q_nominal: np.ndarray) -> float:
    """[m] the mean depth of the feet below the body origin at ``q_nominal`` (12,) [rad]."""
    q = np.asarray(q_nominal, dtype=float)
    return float(-np.mean([foot_body(c, q[3 * i : 3 * i + 3])[2] for i, c in enumerate(chains)]))


STANDING_KNEE_RATIO = 0.8
"""The standing rule's hip-to-foot distance, as a fraction of thigh plus shank (no SRDF)."""


def standing_posture(chain: LegChain) -> np.ndarray:
    """(3,) [rad] the standing rule for a leg without an SRDF posture.

    Abduction 0; the knee bent until the flexion joint to foot distance (in the leg's sagittal
    x-z plane) is :data:`STANDING_KNEE_RATIO` of its largest value, to the side its limits allow
    (the side of the limits' midpoint; backward for a symmetric range); the hip flexion turned
    so that the foot lies straight below the flexion joint. Raises ``ValueError`` when the
    result is outside the joint limits.
    """
    _, d2, d3 = chain.offsets
    s_knee = chain.axis_signs[2]
    mid = 0.5 * (chain.lower[2] + chain.upper[2])
    side = np.sign(mid) if mid != 0 else -s_knee

    # the knee turns d3 about a3 = ±y: its x-z components rotate by ±k, its y stays
    grid = side * np.linspace(0.0, np.pi, 3001)  # [rad], 1 mrad steps
    c, s = np.cos(chain.axis_signs[2] * grid), np.sin(chain.axis_signs[2] * grid)
    x = d2[0] + c * d3[0] + s * d3[2]
    z = d2[2] - s * d3[0] + c * d3[2]
    reaches = np.hypot(x, z)
    target = STANDING_KNEE_RATIO * reaches[0]
    knee = float(grid[int(np.argmin(np.abs(reaches - target)))])
    v = d2 + axis_rotation(chain.axes[2], knee) @ d3
    # rotate v about the flexion axis (≈ s y) until its x component is zero and z negative
    theta_y = np.arctan2(v[0], -v[2])  # R_y(theta_y) v points straight down
    flexion = float(theta_y * chain.axis_signs[1])  # R(±y, q) = R_y(±q)
    q = np.array([0.0, flexion, knee])
    if np.any(q < chain.lower) or np.any(q > chain.upper):
        raise ValueError(
            f"leg {chain.slot}: the standing rule gives {q} rad, outside the joint limits "
            f"{chain.lower}..{chain.upper}; give q_nominal through an SRDF or overrides"
        )
    return q
