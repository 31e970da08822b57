"""The LittleDog model: one place for every number the rest of wbj reads.

All values are SI (metres, kilograms, radians, N·m) and come from ``littledog.md`` (MIT's
``little_dog.sd`` model and Boston Dynamics' hardware configuration). Frames: body frame x forward,
y left, z up, origin at the centre of body (COB).

Each leg is the chain body → ``hip_roll`` (axis x) → hip link → ``hip_pitch`` (axis y) → upper leg
→ ``knee`` (axis y) → lower leg → foot point.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

LEGS: tuple[str, ...] = ("FL", "FR", "BL", "BR")
"""Leg order used everywhere: front left, front right, back left, back right."""

JOINTS_PER_LEG: tuple[str, ...] = ("hip_roll", "hip_pitch", "knee")
JOINT_NAMES: tuple[str, ...] = tuple(f"{leg}_{joint}" for leg in LEGS for joint in JOINTS_PER_LEG)
"""The 12 actuated joints in ``q_a`` order: leg by leg, ``(hip_roll, hip_pitch, knee)``."""

N_JOINTS = len(JOINT_NAMES)  # 12

STANCE_SETS: tuple[tuple[str, ...], ...] = (
    ("FL", "FR", "BL", "BR"),
    ("FR", "BL", "BR"),  # FL swing
    ("FL", "BL", "BR"),  # FR swing
    ("FL", "FR", "BR"),  # BL swing
    ("FL", "FR", "BL"),  # BR swing
)
"""Every stance set the Jacobians are defined for (three or four feet down), in ``LEGS`` order."""


def _side(leg: str) -> float:
    return 1.0 if leg[1] == "L" else -1.0


def _front(leg: str) -> bool:
    return leg[0] == "F"


# --- geometry [m] -------------------------------------------------------------------------
HIP_ROLL_ORIGIN_BODY: dict[str, tuple[float, float, float]] = {
    leg: (0.101 if _front(leg) else -0.101, 0.03625 * _side(leg), 0.0) for leg in LEGS
}
"""hip_roll joint origin in the body frame [m]."""

HIP_PITCH_ORIGIN_HIP: dict[str, tuple[float, float, float]] = {
    # The converted URDF has -0.0207 for BR alone, almost certainly a typo: the symmetric value.
    leg: (0.0, 0.0236 * _side(leg), 0.0)
    for leg in LEGS
}
"""hip_pitch joint origin in the hip link frame [m]."""

KNEE_ORIGIN_UPPER: tuple[float, float, float] = (0.0, 0.0, -0.0751)
"""knee joint origin in the upper-leg frame [m] (every leg)."""

FOOT_POINT_LOWER: dict[str, tuple[float, float, float]] = {
    leg: (-0.0265 if _front(leg) else 0.0265, 0.0, -0.0985) for leg in LEGS
}
"""Foot point (centre of the foot sphere) in the lower-leg frame [m]."""

FOOT_RADIUS = 0.001  # [m] point foot (the paper's "point-feet contacts"), see FOOT_RADII
BALL_FOOT_RADIUS = 0.011  # [m] LittleDog's rubber ball: body height 0.146 m − foot depth 0.135 m
FOOT_RADII: dict[str, float] = {"point": FOOT_RADIUS, "ball": BALL_FOOT_RADIUS}
"""Collision radius [m] of each foot variant. The kinematics hold the foot *centre* fixed; a ball
of radius r rolls on the ground, moving its centre by r·Δθ as the lower leg turns, so the default
is a point foot: the smallest sphere Bullet's contact handles robustly at 1 ms (1 mm; the spring
still takes the load at ~1 mm of penetration). The 11 mm ball is kept for the hardware comparison.
"""
URDF_FILES: dict[str, str] = {"point": "littledog.urdf", "ball": "littledog_ball.urdf"}
"""The generated URDF of each foot variant, in ``wbj/assets/`` (``derivations/urdf.py``)."""


# --- collision shapes [m] -----------------------------------------------------------------
# littledog.md gives no link dimensions beyond the joint origins; the shapes below are chosen, each
# with its reason. Every robot file (URDF, MJCF) is generated from these numbers.
BODY_BOX = (0.24, 0.08, 0.05)  # [m] body box, full sizes along body x, y, z, centred on the COB
"""Chosen (littledog.md publishes no body dimension): 0.24 m spans the hip_roll origins
(x = ±0.101 m) with 1.9 cm to spare; 0.05 m thick. The width 0.08 m reaches just past the
hip_roll axes (|y| = 0.03625 m) and leaves the upper legs, which hang in the hip_pitch planes
(|y| = 0.0599 m), 1.2 cm of room at zero hip roll: with it the upper leg first touches the body
at an inward hip roll of -0.49 rad (hip pitch 0 or 1 rad; -0.59 at -1 rad), inside the joint
range of ±0.6 rad the hardware allows (hard stop 0.59). The box used before, 0.10 m wide, was
touched at -0.04 rad, 0.14 rad inward from the nominal posture: a range the hardware has and a
body that wide could not leave (measured with ``getClosestPoints``, tests/test_collision.py)."""

LEG_RADIUS = 0.008  # [m] radius of the leg links' collision (and visual) cylinders
"""Chosen (no published figure): the radius the independent review of the crawl measured its
clearances against, and the legs' visual cylinders'."""

SHIN_FOOT_GAP = 0.02  # [m] the shin cylinder ends this far from the foot centre, along the shin
"""Chosen: the last 2 cm of the lower leg belong to the foot (the real foot is a rubber ball on
the shin's end; the point-foot model puts its contact at that ball's centre). With the cylinder
ending 2 cm above the foot centre, the point foot stays the lowest point of the leg for every
shin tilt up to 60 deg from vertical (the cylinder's lowest rim is then 3.1 mm above the foot
centre); in the crawl's stance the shins tilt ~17 deg."""

FOOT_CONTACT_TOLERANCE = 0.003  # [m]
"""A contact on a lower-leg link counts as the foot's when it lies within the foot radius plus
this of the foot centre (the ground spring's penetration is ~1 mm); anywhere else on the lower
leg (the shin cylinder) it is a non-foot contact. Chosen below the 12 mm between the foot centre
and the nearest point of the shin cylinder."""


class LegCylinder(NamedTuple):
    """One collision cylinder of a leg link: axis from ``start`` to ``end`` in the link frame."""

    link: str  # "upper_leg" or "lower_leg"
    start: tuple[float, float, float]  # [m] axis start, link frame
    end: tuple[float, float, float]  # [m] axis end, link frame
    radius: float  # [m]
    reason: str  # why it is there and this long


def _shin_end(leg: str) -> tuple[float, float, float]:
    foot = np.array(FOOT_POINT_LOWER[leg])
    end = foot * (1.0 - SHIN_FOOT_GAP / float(np.linalg.norm(foot)))
    return (float(end[0]), float(end[1]), float(end[2]))


LEG_CYLINDERS: dict[str, tuple[LegCylinder, ...]] = {
    leg: (
        LegCylinder(
            "upper_leg",
            (0.0, 0.0, 0.0),
            KNEE_ORIGIN_UPPER,
            LEG_RADIUS,
            "hip_pitch axis to knee axis (littledog.md joint origins): the whole upper leg",
        ),
        LegCylinder(
            "lower_leg",
            (0.0, 0.0, 0.0),
            _shin_end(leg),
            LEG_RADIUS,
            "knee axis towards the foot point (littledog.md), ending SHIN_FOOT_GAP short of it",
        ),
    )
    for leg in LEGS
}
"""The legs' collision cylinders, per leg. The hip link has none (it is the hip_roll to
hip_pitch motor block inside the body box's corner). Self-collision is on between every pair of
links except a link and its parent (``URDF_USE_SELF_COLLISION_EXCLUDE_PARENT``): upper and lower
leg of one leg share the knee and never count; body and upper leg do, when an inward hip roll
swings the upper leg into the body box (see ``BODY_BOX``)."""


# --- inertia ------------------------------------------------------------------------------
@dataclass(frozen=True)
class LinkInertia:
    """Rigid-body inertia of one link, in that link's frame."""

    mass: float  # [kg]
    com: tuple[float, float, float]  # [m] centre of mass in the link frame
    inertia_diag: tuple[float, float, float]  # [kg m^2] Ixx, Iyy, Izz about the COM


BODY_INERTIA = LinkInertia(1.8, (0.0, 0.0, 0.0), (0.001625, 0.009178, 0.008794))


def hip_inertia(leg: str) -> LinkInertia:
    """Hip link inertia; its COM is offset outward (+y on the left legs)."""
    return LinkInertia(0.0623, (0.0, 0.0029 * _side(leg), 0.0), (4e-6, 1.5e-5, 1.5e-5))


UPPER_LEG_INERTIA = LinkInertia(0.1279, (0.0, 0.0, -0.0166), (8.2e-5, 8.9e-5, 1.5e-5))
LOWER_LEG_INERTIA = LinkInertia(0.0464, (0.0, 0.0, -0.0202), (3.8e-5, 3.5e-5, 4e-6))

TOTAL_MASS = BODY_INERTIA.mass + 4 * (
    hip_inertia("FL").mass + UPPER_LEG_INERTIA.mass + LOWER_LEG_INERTIA.mass
)  # [kg] 2.7464


# --- joint limits [rad], actuators --------------------------------------------------------
def _limits(leg: str) -> tuple[tuple[float, float], ...]:
    if _front(leg):
        return ((-0.6, 0.6), (-3.5, 2.4), (-3.1, 1.0))
    return ((-0.6, 0.6), (-2.4, 3.5), (-1.0, 3.1))


JOINT_LOWER = np.array([lim[0] for leg in LEGS for lim in _limits(leg)])  # [rad], (12,)
JOINT_UPPER = np.array([lim[1] for leg in LEGS for lim in _limits(leg)])  # [rad], (12,)
JOINT_LOWER.setflags(write=False)
JOINT_UPPER.setflags(write=False)

# The compliant-servo variant ("soft" in wbj.sim.config). These numbers once stood in
# littledog.md as "example hardware gains"; they could not be traced to a published source and
# are inconsistent with the hardware facts (littledog.md, correction of 2026-12-14). They are kept
# only as a named alternative configuration and for the sensitivity study, never as the default.
SOFT_SERVO_STIFFNESS = np.tile([7.5, 7.5, 6.7], 4)  # [N m/rad] PD gain k per joint, (12,)
SOFT_SERVO_DAMPING = np.tile([0.32, 0.32, 0.32], 4)  # [N m s/rad] PD gain b per joint, (12,)
SOFT_TORQUE_LIMIT = np.tile([0.68, 0.68, 1.0], 4)  # [N m] per joint, (12,)

# Torque limit of the default (stiff) servo. No published LittleDog motor or gearbox figure was
# found (searched: the MIT/Drake LittleDog URDF has no effort limits; one public pydrake model
# gives "effort" 300/445/106 with no unit or source, impossible as N m for a 2.7 kg robot). The
# value is chosen: 2.5 N m, 3.3x the largest static joint torque of standing on three feet
# (0.75 N m, a back hip pitch after the COM shift; results/sensitivity.md, "stand on 3 feet"),
# because LittleDog's published dynamic motions (bounding, climbing steps; Byl et al., ISER
# 2008) need several times the static load. The soft variant's 0.68 N m hip limit is below that
# static need: with it, even the stiff servo saturates standing on three feet. Every run reports
# its peak |tau| / tau_max per joint group; the sensitivity study halves the limit and tries
# 0.68/0.68/1.0 N m.
TORQUE_LIMIT = np.tile([2.5, 2.5, 2.5], 4)  # [N m] per joint, (12,)
VELOCITY_LIMIT = 20.0  # [rad/s] written to the URDF; the position servo's command window uses it
for _arr in (SOFT_SERVO_STIFFNESS, SOFT_SERVO_DAMPING, SOFT_TORQUE_LIMIT, TORQUE_LIMIT):
    _arr.setflags(write=False)


# --- nominal posture ----------------------------------------------------------------------
def _nominal(leg: str) -> tuple[float, float, float]:
    roll = 0.1 * _side(leg)
    return (roll, 1.0, -1.55) if _front(leg) else (roll, -1.0, 1.55)


Q_NOMINAL = np.array([v for leg in LEGS for v in _nominal(leg)])  # [rad], (12,)
Q_NOMINAL.setflags(write=False)
"""Nominal standing posture of MIT's later LittleDog models (feet ≈0.135 m below the COB)."""


def leg_index(leg: str) -> int:
    """Position of ``leg`` in :data:`LEGS`; ``ValueError`` for an unknown leg."""
    try:
        return LEGS.index(leg)
    except ValueError:
        raise ValueError(f"unknown leg {leg!r}; legs are {LEGS}") from None


def leg_slice(leg: str) -> slice:
    """The three entries of ``q_a`` (or columns of a Jacobian) that belong to ``leg``."""
    i = leg_index(leg)
    return slice(3 * i, 3 * i + 3)
