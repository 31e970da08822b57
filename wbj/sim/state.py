"""The measured state of the simulated robot (:class:`MeasuredState`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def touches(distance: float, normal_force: float) -> bool:
    """Whether a contact point the engine reports is a real contact: the surfaces touch or
    penetrate (``distance <= 0`` [m]) or the contact carries a normal force (``> 0`` [N]). Both
    engines report points inside a contact margin (PyBullet's collision margin, MuJoCo's geom
    margin) before the surfaces meet; such a near miss is not a contact, and a non-foot one is
    not a fall (issue 26). Every engine's non-foot test is this one."""
    return distance <= 0.0 or normal_force > 0.0


def over_ground(point: np.ndarray, in_contact: np.ndarray, ground_height) -> np.ndarray:
    """The contact points (4, 3) [m] with each airborne foot's (``in_contact`` false) put on
    its ground: ``z = ground_height(x, y)`` of its foot's ``x, y`` (the engines' compiled reads
    leave ``z = 0``, the plane's); a read-only copy, or ``point`` itself when every foot is
    down."""
    if in_contact.all():
        return point
    point = point.copy()
    for leg in range(4):
        if not in_contact[leg]:
            point[leg, 2] = ground_height(float(point[leg, 0]), float(point[leg, 1]))
    point.setflags(write=False)
    return point


@dataclass(frozen=True)
class MeasuredState:
    """Everything the simulation measures after a control period. SI units, world axes.

    Rows of the ``(4, 3)`` arrays are in ``wbj.LEGS`` order; ``(12,)`` arrays in
    ``wbj.model.JOINT_NAMES`` order. No entry is ever NaN. The arrays are read-only.
    """

    t: float  # [s] simulated time since the last reset
    x_b: np.ndarray  # (3,) [m] body (COB) position in the world
    R_b: np.ndarray  # (3, 3) world-from-body rotation
    v_b: np.ndarray  # (3,) [m/s] body linear velocity, world axes
    omega_b: np.ndarray  # (3,) [rad/s] body angular velocity, world axes
    q_a: np.ndarray  # (12,) [rad] joint angles
    qd_a: np.ndarray  # (12,) [rad/s] joint velocities
    tau: np.ndarray  # (12,) [N m] joint torques applied during the last period
    foot_world: np.ndarray  # (4, 3) [m] foot-sphere centres in the world
    contact_force: np.ndarray  # (4, 3) [N] total ground force on each foot (normal + friction)
    contact_point: np.ndarray  # (4, 3) [m] ground contact point; airborne: foot centre projected
    in_contact: np.ndarray  # (4,) bool, foot pressed on the ground (normal force > 0)
    non_foot_contact: bool  # a link other than a foot touches the ground, or the robot itself
    # (a contact point that touches: :func:`touches`)
    body_height: float  # [m] body origin above the ground directly below it

    def __post_init__(self) -> None:
        for value in (
            self.x_b, self.R_b, self.v_b, self.omega_b, self.q_a, self.qd_a, self.tau,
            self.foot_world, self.contact_force, self.contact_point, self.in_contact,
        ):  # fmt: skip
            if isinstance(value, np.ndarray):
                value.setflags(write=False)

    @classmethod
    def _of_read_only(cls, **fields) -> MeasuredState:
        """The state of ``fields`` (every field, by name) without ``__init__``'s per-field
        work (~1 µs where ``MeasuredState(...)`` takes ~10 µs): for an engine's compiled read
        only, which guarantees that every array is read-only already (views of one read-only
        block; tests/test_native_world.py checks the states it makes)."""
        state = object.__new__(cls)
        state.__dict__.update(fields)
        return state
