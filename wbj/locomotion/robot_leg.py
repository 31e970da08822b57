"""Any robot's legs for the crawl's planners: closed-form inverse kinematics of wbj's chain and
the clearance of the leg's simulated collision shapes above the terrain (:class:`RobotLegs`, a
:class:`~wbj.locomotion.leg.LegGeometry`; LittleDog's own is :data:`~wbj.locomotion.leg.
LITTLEDOG_LEGS`).

The chain (:mod:`wbj.robots.description`) is ``FP = h + R(a_1, q_1) (d_1 + R(a_2, q_2) (d_2 +
R(a_3, q_3) d_3))`` with ``a_1 = s_1 x``, ``a_2 = s_2 y``, ``a_3 = s_3 y`` (``s_k = ±1``, the
axis signs). With ``φ_k = s_k q_k``: the rotations about y keep the y component, so in the frame
rolled by ``φ_1`` the foot's y is the constant ``h_y = d_1y + d_2y + d_3y``, which fixes the roll
(the foot below the flexion axis); in the rolled x-z plane, written as complex numbers ``x + i
z`` (a rotation about y by φ multiplies by ``e^{-iφ}``), ``u + i w = e^{-iφ_2} (A + e^{-iφ_3}
B)`` with ``A = d_2x + i d_2z``, ``B = d_3x + i d_3z``: a planar two-link problem. Of its two
knee solutions the one bent to the side of the standing posture's knee is taken (the nominal
branch, as LittleDog's :func:`~wbj.locomotion.leg.leg_ik`).

The clearance is :func:`~wbj.locomotion.leg.leg_clearance`'s rule on the robot's simulated
shapes of the thigh and shank (:func:`wbj.robots.collision.simulation_shapes`, the point foot
left out): a cylinder as itself, a box as the cylinder around its longest side (radius half its
cross-section's diagonal: conservative), a sphere as a cylinder of length zero.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from wbj.locomotion.leg import _RING, AXIS_SPACING, LegPose, _wrap, placed_clearance
from wbj.model import LEGS
from wbj.rotations import rot_x, rot_y

if TYPE_CHECKING:
    from wbj.robots import Robot

__all__ = ["RobotLegs"]

_AXIS_TOLERANCE = 1e-9  # [-] a joint axis this close to ±x (abduction) or ±y (flexion, knee)


class _Shape(NamedTuple):
    """One leg shape as a cylinder: sampled axis points relative to its joint (body axes at the
    zero configuration), radius, ring."""

    joint: int  # 1 thigh (flexion joint), 2 shank (knee joint)
    axis: np.ndarray  # (n, 3) [m]
    radius: float  # [m]
    ring: np.ndarray  # (1 + _AROUND, 2) [m]


class _Chain(NamedTuple):
    signs: tuple[float, float, float]
    hip: np.ndarray  # (3,) [m]
    d1: np.ndarray
    d2: np.ndarray
    d3: np.ndarray
    lower: np.ndarray  # (3,) [rad]
    upper: np.ndarray
    knee_side: float  # +1 or -1: the nominal knee's bend, relative to the straight leg
    shapes: tuple[_Shape, ...]


def _shape(joint: int, kind: str, size, center, rotation, spacing: float) -> _Shape:
    """The cylinder standing in for one collision shape (module docstring)."""
    center = np.asarray(center, dtype=float)
    if kind == "cylinder":
        axis, half, radius = rotation[:, 2], size[1] / 2, size[0]
    elif kind == "box":
        k = int(np.argmax(size))
        axis, half = rotation[:, k], size[k] / 2
        radius = math.hypot(*(v / 2 for i, v in enumerate(size) if i != k))
    elif kind == "sphere":
        axis, half, radius = np.array([0.0, 0.0, 1.0]), 0.0, size[0]
    else:
        raise ValueError(f"unknown collision shape kind {kind!r}")
    n = max(2, math.ceil(2 * half / spacing) + 1)
    s = np.linspace(-1.0, 1.0, n)[:, None]
    points = center + s * half * np.asarray(axis, dtype=float)
    ring = radius * _RING
    for arr in (points, ring):
        arr.setflags(write=False)
    return _Shape(joint, points, float(radius), ring)


class RobotLegs:
    """A :class:`~wbj.locomotion.leg.LegGeometry` of ``robot`` (module docstring).

    Args:
        robot: a :class:`wbj.robots.Robot`.
        joint_lower, joint_upper: (12,) [rad] the limits the planner keeps inside (the robot's
            :class:`~wbj.robots.scales.Scales`).
        spacing: [m] the clearance's axis points lie this far apart (LittleDog's
            :data:`~wbj.locomotion.leg.AXIS_SPACING` scaled to the leg).

    Raises:
        ValueError: a joint axis that is not ±x (abduction) or ±y (flexion, knee), limits of a
            wrong shape, or a spacing that is not > 0.
    """

    def __init__(self, robot: Robot, joint_lower: np.ndarray, joint_upper: np.ndarray,
                 spacing: float = AXIS_SPACING) -> None:  # fmt: skip
        from wbj.robots.collision import POINT_FOOT_RULE, simulation_shapes

        lower = np.asarray(joint_lower, dtype=float)
        upper = np.asarray(joint_upper, dtype=float)
        if lower.shape != (12,) or upper.shape != (12,):
            raise ValueError(f"joint limits must be (12,) [rad], got {lower.shape}, {upper.shape}")
        if not (math.isfinite(spacing) and spacing > 0):
            raise ValueError(f"spacing must be finite and > 0 [m], got {spacing}")
        shapes = simulation_shapes(robot)
        chains = []
        for i, c in enumerate(robot.chains):
            wanted = (np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), np.array([0, 1.0, 0]))
            for k, (axis, sign, unit) in enumerate(zip(c.axes, c.axis_signs, wanted, strict=True)):
                if np.max(np.abs(np.asarray(axis) - sign * unit)) > _AXIS_TOLERANCE:
                    raise ValueError(
                        f"{robot.name}'s leg {c.slot} joint {k} axis {np.round(axis, 6).tolist()} "
                        f"is not {'±x' if k == 0 else '±y'}: the crawl's leg IK needs them exact"
                    )
            d1, d2, d3 = (np.asarray(d, dtype=float) for d in c.offsets)
            signs = tuple(float(s) for s in c.axis_signs)
            knee = signs[2] * float(robot.q_nominal[3 * i + 2]) - self._straight(d2, d3)
            own = tuple(
                _shape(int(s.owner[-1]), s.kind, s.size, s.center, s.rotation, spacing)
                for s in shapes
                if s.owner in (f"{c.slot}:1", f"{c.slot}:2") and s.source != POINT_FOOT_RULE
            )
            chains.append(_Chain(signs, np.asarray(c.hip, float), d1, d2, d3,
                                 lower[3 * i : 3 * i + 3], upper[3 * i : 3 * i + 3],
                                 1.0 if _wrap(knee) >= 0 else -1.0, own))  # fmt: skip
        self._chains = dict(zip(LEGS, chains, strict=True))
        self.nominal_com = np.array(robot.kinematics.com_body(robot.q_nominal), dtype=float)
        self.nominal_com.setflags(write=False)

    @staticmethod
    def _straight(d2: np.ndarray, d3: np.ndarray) -> float:
        """[rad] the knee angle φ_3 at which thigh and shank point the same way in the x-z
        plane, ``arg B - arg A`` (the bend is measured from it)."""
        return math.atan2(float(d3[2]), float(d3[0])) - math.atan2(float(d2[2]), float(d2[0]))

    def frames(self, leg: str, q: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """``[(p_k, R_k)]`` for k = 0, 1, 2: joint k's position (3,) [m] and the rotation (3, 3)
        of the link it moves, body frame, at joint angles ``q`` (3,) [rad]; then the foot
        point (3,) and the shank's rotation."""
        c = self._chains[leg]
        r0 = rot_x(c.signs[0] * float(q[0]))
        p1 = c.hip + r0 @ c.d1
        r1 = r0 @ rot_y(c.signs[1] * float(q[1]))
        p2 = p1 + r1 @ c.d2
        r2 = r1 @ rot_y(c.signs[2] * float(q[2]))
        return [(c.hip, r0), (p1, r1), (p2, r2), (p2 + r2 @ c.d3, r2)]

    def ik(self, leg: str, foot_body: np.ndarray) -> LegPose | None:
        """Joint angles (abduction, flexion, knee) [rad] that put ``leg``'s foot point at
        ``foot_body`` (3,) [m, body frame], on the nominal knee branch; ``None`` if the point
        is out of reach."""
        if leg not in LEGS:
            raise ValueError(f"unknown leg {leg!r}; legs are {LEGS}")
        c = self._chains[leg]
        p = np.asarray(foot_body, dtype=float) - c.hip
        hy = float(c.d1[1] + c.d2[1] + c.d3[1])  # [m] the foot's y in the rolled frame
        r2 = float(p[1] ** 2 + p[2] ** 2) - hy * hy
        if r2 <= 0:
            return None
        vz = -math.sqrt(r2)  # the foot below the flexion axis
        phi1 = _wrap(math.atan2(float(p[2]), float(p[1])) - math.atan2(vz, hy))
        target = complex(float(p[0]) - float(c.d1[0]), vz - float(c.d1[2]))  # u + i w
        a = complex(float(c.d2[0]), float(c.d2[2]))
        b = complex(float(c.d3[0]), float(c.d3[2]))
        l1, l2, dist = abs(a), abs(b), abs(target)
        if not abs(l1 - l2) < dist < l1 + l2:
            return None
        beta = self._straight(c.d2, c.d3)  # |A + e^{-iφ3} B|² = l1² + l2² + 2 l1 l2 cos(φ3 - β)
        bend = math.acos(max(-1.0, min(1.0, (dist * dist - l1 * l1 - l2 * l2) / (2 * l1 * l2))))
        phi3 = beta + c.knee_side * bend  # the nominal branch
        two = a + complex(math.cos(phi3), -math.sin(phi3)) * b
        phi2 = math.atan2(two.imag, two.real) - math.atan2(target.imag, target.real)
        q = np.array([_wrap(phi1) * c.signs[0], _wrap(phi2) * c.signs[1], _wrap(phi3) * c.signs[2]])
        margin = float(np.min(np.minimum(q - c.lower, c.upper - q)))
        knee = self.frames(leg, q)[2][0]
        return LegPose(q, knee, margin >= 0, margin, dist / (l1 + l2))

    def clearance(self, terrain, leg: str, q: np.ndarray, x_b: np.ndarray,
                  R_b: np.ndarray) -> float:  # fmt: skip
        """[m] smallest height of ``leg``'s thigh and shank shapes (surface) above the terrain
        under them, joint angles ``q`` (3,) [rad], body pose ``x_b`` (3,) [m], ``R_b`` (3, 3):
        :func:`~wbj.locomotion.leg.leg_clearance`'s rule (``inf`` for a leg without shapes)."""
        shapes = self._chains[leg].shapes
        if not shapes:
            return math.inf
        frames = self.frames(leg, q)
        return placed_clearance(terrain, [(*frames[s.joint], s) for s in shapes], x_b, R_b)
