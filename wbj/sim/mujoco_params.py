"""The MuJoCo-only numbers of the second engine (:class:`MujocoParams`).

Everything physical (masses, servo bandwidth, torque limit, ground spring and damper, friction,
gravity, step) is :class:`~wbj.sim.config.SimConfig`'s and is shared with PyBullet. What is here is
how MuJoCo is asked to realise it; each value was chosen by a measurement, named beside it
(``REPRODUCTION.md``, "MuJoCo: a second engine"; ``tests/test_mujoco_*.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

from wbj.sim.config import SimConfig


@dataclass(frozen=True)
class MujocoParams:
    """How MuJoCo realises a :class:`~wbj.sim.config.SimConfig`. SI units.

    Servo. PyBullet's motor is a velocity constraint solved with the contacts,
    ``qd+ = qd_cmd + omega (q_cmd - q)`` within the torque limit. MuJoCo's equivalent is a joint
    equality constraint ``q = p``, also solved with the contacts, whose reference acceleration is
    ``-b qd - k (q - p)`` (direct ``solref``). With ``b = 1 / h`` and ``k = omega / h`` (``h`` the
    physics step) one step gives ``qd+ = -omega (q - p)``, so with the target moved every step to
    ``p = q_cmd + qd_cmd / omega`` it is PyBullet's law exactly (:func:`servo_solref`). The
    constraint is near-hard (impedance ``servo_impedance``). The torque limit is an active set
    (``MujocoWorld``): a joint whose constraint torque exceeds it gets the limit torque from its
    motor instead, and the step is taken again. A stiff actuator with implicit damping was
    measured first and rejected: MuJoCo's contact solver does not see the damping, and with the
    four feet down the rigid legs drove the soft contacts unstable (open-loop body gain 6.2,
    then NaN at D = 100 N m s/rad).

    Ground. The foot and ground geoms carry the same ``solref`` and ``solimp``, so the contact's
    are theirs. ``solref`` is MuJoCo's direct form ``(-stiffness, -damping)``, which is per unit
    of the contact's effective mass (an acceleration per metre); MuJoCo has no N/m contact spring.
    ``contact_mass`` converts PyBullet's N/m and N·s/m: it is the load per foot standing on four
    feet over g. The impedance ``solimp`` is held constant at ``contact_impedance``.

    Friction. Pyramidal cones soften friction more than elliptic ones; ``impratio`` makes
    friction stiffer than the normal direction. It is chosen by the stand-still creep alone
    (:mod:`wbj.experiments.mujoco_creep`, ``results/mujoco/results/creep.md``): three stance feet
    held still creep 2.6 µm at 1, 1.2 µm at 3, 0.85 µm at 10 and within 2 % of that at 30 and
    100; 10 is the knee (the smallest value within 5 % of the least creep). A controller's slip
    never entered the choice.
    """

    integrator: str = "implicitfast"  # MuJoCo's implicit-in-velocity integrator, no Coriolis
    servo_impedance: float = 0.9999  # [-] solimp of the servo constraints: near-hard
    contact_mass: float = 0.9634  # [kg] calibrated: standing penetration equals PyBullet's
    contact_impedance: float = 0.9  # [-] solimp dmin = dmax
    cone: str = "elliptic"  # friction cone
    impratio: float = 10.0  # [-] friction-to-normal impedance ratio: the creep's knee (above)
    solver_iterations: int = 100  # [-] Newton iterations (MuJoCo's default)
    solver_tolerance: float = 1e-10  # [-]

    def __post_init__(self) -> None:
        if self.integrator not in INTEGRATORS:
            raise ValueError(f"unknown integrator {self.integrator!r}; choose one of {INTEGRATORS}")
        if self.cone not in CONES:
            raise ValueError(f"unknown cone {self.cone!r}; choose one of {CONES}")
        if not 0 < self.servo_impedance < 1:
            raise ValueError(f"servo_impedance must be in (0, 1), got {self.servo_impedance}")
        if not self.contact_mass > 0:
            raise ValueError(f"contact_mass must be > 0 [kg], got {self.contact_mass}")
        if not 0 < self.contact_impedance < 1:
            raise ValueError(f"contact_impedance must be in (0, 1), got {self.contact_impedance}")
        if not self.impratio >= 1:
            raise ValueError(f"impratio must be >= 1, got {self.impratio}")


MJCF_FILES: dict[str, str] = {"point": "littledog.xml", "ball": "littledog_ball.xml"}
"""The generated MJCF of each foot variant (``wbj.model.FOOT_RADII``), in ``wbj/assets/``
(``derivations/mjcf.py``)."""

INTEGRATORS: tuple[str, ...] = ("euler", "implicit", "implicitfast", "rk4")
CONES: tuple[str, ...] = ("pyramidal", "elliptic")

DEFAULT_MUJOCO = MujocoParams()
"""The MuJoCo settings every MuJoCo run uses."""


def contact_solref(config: SimConfig, params: MujocoParams = DEFAULT_MUJOCO) -> tuple[float, float]:
    """MuJoCo's direct ``solref`` ``(-stiffness, -damping)`` [1/s², 1/s] for the ground spring
    ``config.contact_stiffness`` [N/m] and damper ``config.contact_damping`` [N·s/m], per unit of
    ``params.contact_mass`` [kg]."""
    m = params.contact_mass
    return (-config.contact_stiffness / m, -config.contact_damping / m)


def servo_solref(config: SimConfig) -> tuple[float, float]:
    """Direct ``solref`` ``(-k, -b)`` [1/s², 1/s] of the servo constraint: ``k = omega / h``,
    ``b = 1 / h`` for the physics step ``h = dt / servo_substeps`` [s], so that one step drives
    ``qd`` to ``-omega (q - p)`` (see :class:`MujocoParams`)."""
    h = config.dt / config.servo_substeps
    return (-config.servo_bandwidth / h, -1.0 / h)
