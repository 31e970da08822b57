"""One leg's geometry for planning: closed-form inverse kinematics and the clearance of the leg's
collision cylinders (:data:`wbj.model.LEG_CYLINDERS`) above the terrain.

The leg is body → ``hip_roll`` (axis x, at ``HIP_ROLL_ORIGIN_BODY``) → ``hip_pitch`` (axis y,
offset ``HIP_PITCH_ORIGIN_HIP`` along y) → upper leg (knee at ``KNEE_ORIGIN_UPPER``) → lower leg
(foot at ``FOOT_POINT_LOWER``). The foot's y offset in the hip frame is the constant hip offset,
so the roll angle follows from the foot's (y, z) in the body frame, and pitch and knee from a
planar two-link problem in the rolled leg plane (:func:`leg_ik`). The knee branch is the
nominal posture's (front knees negative, back knees positive).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple, Protocol

import numpy as np

from wbj.kinematics import com_body
from wbj.model import (
    FOOT_POINT_LOWER,
    HIP_PITCH_ORIGIN_HIP,
    HIP_ROLL_ORIGIN_BODY,
    JOINT_LOWER,
    JOINT_UPPER,
    KNEE_ORIGIN_UPPER,
    LEG_CYLINDERS,
    LEGS,
    Q_NOMINAL,
    LegCylinder,
    leg_slice,
)
from wbj.rotations import rot_x, rot_y

__all__ = [
    "LITTLEDOG_LEGS",
    "LegGeometry",
    "LegPose",
    "LittleDogLegs",
    "leg_clearance",
    "leg_ik",
    "placed_clearance",
]

AXIS_SPACING = 0.004  # [m] the clearance is taken at points this far apart along each axis
_AROUND = 8  # terrain heights taken on a circle of one radius around each such point


class LegPose(NamedTuple):
    """A leg's joint angles for a foot point, and where its links are (body frame, SI)."""

    q: np.ndarray  # (3,) [rad] hip_roll, hip_pitch, knee
    knee_body: np.ndarray  # (3,) [m] knee axis point in the body frame
    within_limits: bool  # every angle inside the joint limits
    limit_margin: float  # [rad] smallest distance of an angle to its limit (negative outside)
    extension: float  # [-] foot's distance from the hip_pitch axis over the leg's full length


_RING = np.array(
    [[0.0, 0.0]]
    + [
        [math.cos(2 * math.pi * k / _AROUND), math.sin(2 * math.pi * k / _AROUND)]
        for k in range(_AROUND)
    ]
)  # (1 + _AROUND, 2) the point and the circle around it, unit radius


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def leg_ik(leg: str, foot_body: np.ndarray) -> LegPose | None:
    """Joint angles (roll, pitch, knee) [rad] that put ``leg``'s foot point at ``foot_body``
    (3,) [m, body frame], on the nominal knee branch; ``None`` if the point is out of reach."""
    if leg not in LEGS:
        raise ValueError(f"unknown leg {leg!r}; legs are {LEGS}")
    d = np.asarray(foot_body, dtype=float) - np.array(HIP_ROLL_ORIGIN_BODY[leg])
    h = HIP_PITCH_ORIGIN_HIP[leg][1]  # [m] signed hip offset along the hip frame's y
    r2 = d[1] ** 2 + d[2] ** 2 - h * h
    if r2 <= 0:
        return None
    w = -math.sqrt(r2)  # foot below the pitch axis in the rolled plane
    roll = _wrap(math.atan2(d[2], d[1]) - math.atan2(w, h))
    u = float(d[0])  # (u, w): foot from the pitch axis in the leg plane (x, z of the hip frame)
    l1 = -KNEE_ORIGIN_UPPER[2]
    fx, _, fz = FOOT_POINT_LOWER[leg]
    l2 = math.hypot(fx, fz)
    dist = math.hypot(u, w)
    if not abs(l1 - l2) < dist < l1 + l2:
        return None
    # knee on the circle of radius l1 about the pitch axis at distance l2 from the foot
    a = (l1 * l1 - l2 * l2 + dist * dist) / (2 * dist)
    k = math.sqrt(max(l1 * l1 - a * a, 0.0))
    ex, ez = u / dist, w / dist
    front = leg[0] == "F"
    best = None
    for sign in (1.0, -1.0):
        kx, kz = a * ex - sign * k * ez, a * ez + sign * k * ex
        pitch = _wrap(math.atan2(kx, kz) - math.atan2(0.0, -l1))
        psi = math.atan2(u - kx, w - kz) - math.atan2(fx, fz)
        knee = _wrap(psi - pitch)
        if (knee < 0) == front:
            best = (pitch, knee, kx, kz)
    if best is None:
        return None
    pitch, knee, kx, kz = best
    q = np.array([roll, pitch, knee])
    sl = leg_slice(leg)
    margin = float(np.min(np.minimum(q - JOINT_LOWER[sl], JOINT_UPPER[sl] - q)))
    knee_hip = np.array(HIP_PITCH_ORIGIN_HIP[leg]) + np.array([kx, 0.0, kz])
    knee_body = np.array(HIP_ROLL_ORIGIN_BODY[leg]) + rot_x(roll) @ knee_hip
    return LegPose(q, knee_body, margin >= 0, margin, dist / (l1 + l2))


def link_frames(leg: str, q: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """``{"upper_leg": (origin, R), "lower_leg": (origin, R)}``: each link's frame in the body
    frame for joint angles ``q`` (3,) [rad]."""
    roll, pitch, knee = (float(v) for v in q)
    r_hip = rot_x(roll)
    o_upper = np.array(HIP_ROLL_ORIGIN_BODY[leg]) + r_hip @ np.array(HIP_PITCH_ORIGIN_HIP[leg])
    r_upper = r_hip @ rot_y(pitch)
    o_lower = o_upper + r_upper @ np.array(KNEE_ORIGIN_UPPER)
    r_lower = r_upper @ rot_y(knee)
    return {"upper_leg": (o_upper, r_upper), "lower_leg": (o_lower, r_lower)}


def _heights(terrain, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Terrain top [m] at the points ``x``, ``y`` (arrays of one shape): the terrain's vectorised
    ``heights_at`` where it has one, else ``height_at`` point by point."""
    many = getattr(terrain, "heights_at", None)
    if many is not None:
        return many(x, y)
    flat = [
        terrain.height_at(float(a), float(b)) for a, b in zip(x.ravel(), y.ravel(), strict=True)
    ]
    return np.array(flat).reshape(x.shape)


class _CylinderSamples(NamedTuple):
    """Where :func:`leg_clearance` samples one cylinder, computed once per cylinder."""

    link: str  # "upper_leg" or "lower_leg"
    axis: np.ndarray  # (n, 3) [m] points along the axis, every ~AXIS_SPACING, link frame
    radius: float  # [m]
    ring: np.ndarray  # (1 + _AROUND, 2) [m] the point and the circle of one radius around it


def _cylinder_samples(shape: LegCylinder) -> _CylinderSamples:
    a, b = np.array(shape.start), np.array(shape.end)
    n = max(2, math.ceil(float(np.linalg.norm(b - a)) / AXIS_SPACING) + 1)
    s = np.linspace(0.0, 1.0, n)[:, None]
    axis = a + s * (b - a)
    ring = shape.radius * _RING
    for arr in (axis, ring):
        arr.setflags(write=False)
    return _CylinderSamples(shape.link, axis, shape.radius, ring)


_SAMPLES: dict[str, tuple[_CylinderSamples, ...]] = {
    leg: tuple(_cylinder_samples(shape) for shape in LEG_CYLINDERS[leg]) for leg in LEGS
}


def leg_clearance(terrain, leg: str, q: np.ndarray, x_b: np.ndarray, R_b: np.ndarray) -> float:
    """[m] smallest height of ``leg``'s collision cylinders (surface, not axis) above the terrain
    under them, for joint angles ``q`` (3,) [rad] and body pose ``x_b`` (3,) [m], ``R_b`` (3, 3).

    At points every :data:`AXIS_SPACING` along each cylinder's axis: the point's height minus
    the radius, less the highest terrain top within one radius of the point horizontally (the
    terrain at the point and at :data:`_AROUND` points on that circle). Conservative: the
    cylinder's cross-section reaches at most one radius below and beside its axis. Negative: the
    cylinder would be inside the terrain. (The axis points and the circle are those of
    :data:`_SAMPLES`, computed once per cylinder.)
    """
    frames = link_frames(leg, q)
    return placed_clearance(terrain, [(*frames[s.link], s) for s in _SAMPLES[leg]], x_b, R_b)


def placed_clearance(terrain, placed: Sequence[tuple[np.ndarray, np.ndarray, Any]],
                     x_b: np.ndarray, R_b: np.ndarray) -> float:  # fmt: skip
    """[m] :func:`leg_clearance`'s rule for shapes already placed on their links: ``placed`` is
    ``(origin (3,) [m], rot (3, 3), samples)`` per shape, the link's frame in the body and the
    shape's samples (``axis`` (n, 3) [m] in the link frame, ``radius`` [m], ``ring`` (k, 2) [m]);
    body pose ``x_b`` (3,) [m], ``R_b`` (3, 3). Any robot's legs share it
    (:meth:`wbj.locomotion.robot_leg.RobotLegs.clearance`)."""
    x_b = np.asarray(x_b, dtype=float)
    R_b = np.asarray(R_b, dtype=float)
    bottoms, xs, ys = [], [], []  # per shape: its points' lowest rim height, the ring's x, y
    for origin, rot, shape in placed:
        points = x_b + (origin + shape.axis @ rot.T) @ R_b.T  # (n, 3) world
        bottoms.append(points[:, 2] - shape.radius)
        xs.append(points[:, :1] + shape.ring[None, :, 0])
        ys.append(points[:, 1:2] + shape.ring[None, :, 1])
    # the terrain under every shape's points in one look-up (point by point: no rounding
    # depends on how the points are grouped)
    tops = _heights(terrain, np.concatenate(xs), np.concatenate(ys)).max(axis=1)
    return float((np.concatenate(bottoms) - tops).min())


class LegGeometry(Protocol):
    """What the crawl's planners need of a robot's legs (LittleDog's: :data:`LITTLEDOG_LEGS`;
    any robot's: :class:`wbj.locomotion.robot_leg.RobotLegs`)."""

    nominal_com: np.ndarray  # (3,) [m] the whole-robot COM in the body frame, standing posture

    def ik(self, leg: str, foot_body: np.ndarray) -> LegPose | None:
        """As :func:`leg_ik`: the leg's joint angles for its foot point at ``foot_body``."""
        ...

    def clearance(self, terrain, leg: str, q: np.ndarray, x_b: np.ndarray,
                  R_b: np.ndarray) -> float:  # fmt: skip
        """As :func:`leg_clearance`: [m] the leg's collision shapes' height above ``terrain``."""
        ...


class LittleDogLegs:
    """LittleDog's :class:`LegGeometry`: :func:`leg_ik` and :func:`leg_clearance` (the committed
    model's closed form and cylinders), unchanged."""

    def __init__(self) -> None:
        self.nominal_com = com_body(Q_NOMINAL)
        self.nominal_com.setflags(write=False)

    def ik(self, leg: str, foot_body: np.ndarray) -> LegPose | None:
        return leg_ik(leg, foot_body)

    def clearance(self, terrain, leg: str, q: np.ndarray, x_b: np.ndarray,
                  R_b: np.ndarray) -> float:  # fmt: skip
        return leg_clearance(terrain, leg, q, x_b, R_b)


LITTLEDOG_LEGS = LittleDogLegs()
"""LittleDog's legs, the planners' default."""
