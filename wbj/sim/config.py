"""Physical and numerical parameters of the PyBullet world (:class:`SimConfig`)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from wbj import model


def _tuple12(values) -> tuple[float, ...]:
    return tuple(float(v) for v in values)


@dataclass(frozen=True)
class SimConfig:
    """Every physical parameter of the simulation, SI units.

    Ground model. PyBullet's ``contactStiffness``/``contactDamping`` on the four foot (lower-leg)
    links turn the contact into a spring-damper; Bullet converts them to ERP/CFM
    (``erp = dt k / (dt k + d)``, ``cfm = 1 / (dt k + d)``), so they are physical N/m and N·s/m
    and the damper is integrated implicitly. The plane keeps Bullet's default (infinite stiffness,
    0.1 N·s/m damping): springs in series, so the foot's stiffness is the contact's. Measured with
    the robot standing on four feet (6.74 N each): penetration 0.97 mm; on three feet (~9 N):
    ~1.3 mm.

    Stiff servo (``servo="position"``, the default; ``tests/test_sim_servo.py``). PyBullet's
    ``POSITION_CONTROL`` motor is a velocity constraint solved with the contacts: each physics
    step the joint velocity is driven to ``qd_cmd + servo_bandwidth (q_cmd - q)`` with at most
    ``torque_limit`` of torque. Measured: first order with the time constant
    ``1 / servo_bandwidth`` on a lifted leg, no limit cycle; rigid under a static load (> 1e3
    N·m/rad); standing sag 2e-5 rad. Because the legs are then rigid, the contact solver's
    iterations let the feet creep on the ground unless static friction is anchored
    (``friction_anchor``).

    Compliant servo (``servo="pd"``, the ``soft`` variant of :data:`CONFIGS`). The PD
    ``tau = k (q_cmd - q) + b (qd_cmd - qd)``, clipped at the torque limit, is applied as a joint
    torque. Evaluated explicitly at the 1 ms step it is unstable for an unloaded leg: the smallest
    joint-space inertia of a free leg is 4.3e-5 kg·m² (knee ~5.4e-5), so ``b dt / I ≈ 6-7.5 > 2``.
    Measured on a lifted knee (0.3 rad step command): the explicit 1 ms PD never settles, it falls
    into a torque-saturated limit cycle of ±0.2 rad. Python-side sub-stepping of the PD converges
    only from 6 sub-steps (0.17 ms) up, and one PyBullet step plus a PD evaluation costs
    ~50-70 µs, so it would cost 300-550 µs per 1 ms control period; PyBullet's own
    ``numSubSteps`` keeps a TORQUE_CONTROL torque constant across sub-steps, and its
    ``PD_CONTROL``/``STABLE_PD_CONTROL`` modes were slower or did not converge here.
    Chosen scheme (``implicit_swing_damping=True``): the damping term of a leg whose foot is *not*
    in contact is evaluated implicitly (backward Euler in the velocity, the stiffness term at the
    current angle): with the leg's 3x3 joint-space inertia ``M`` (body held fixed: the stance legs
    hold it) and its gravity torque ``g``,
    ``(M + dt B) qd+ = M qd + dt (K (q_cmd - q) + B qd_cmd + g)``, ``tau = K (q_cmd - q)
    + B (qd_cmd - qd+)``, then clipped. It is the same continuous-time law with the same gains
    and limits, and reproduces the converged sub-stepped step response of a lifted leg (to
    within ~1e-3 rad), at one physics step per period. A leg whose foot is in contact carries the
    body's inertia and the (implicit) ground damper, so its effective inertia is large and the
    explicit PD is stable at 1 ms (measured: standing, joint velocities < 1e-4 rad/s; identical to
    8 sub-steps within 1e-5 m). Known limit: the velocity-product (Coriolis) terms are left out of
    the swing predictor, and a foot *sliding* on the ground is treated as in contact (explicit).
    Set ``implicit_swing_damping=False`` to get the plain explicit PD (for measurements only).

    Wall time of one 1 ms control period (``wbj.timing.measure_period``, printed by
    ``python -m wbj bench``): with the stiff servo, a whole period of the hybrid (state, tick,
    servo command, step, log, fall test) costs 2.4-2.6x PyBullet's bare step (~290 µs against
    ~115 µs on the shared 2-core machine; BENCHMARKS.md, "The control period against the bare
    physics step"); the PD variant costs more, its swing legs' implicit damping runs in Python.
    """

    # --- integration ---------------------------------------------------------------------
    # [s] physics and control period: chosen, the paper gives no rate (studies/period.toml runs
    # every case at 0.5 and 2 ms; REPRODUCTION.md section 2)
    dt: float = 1e-3
    # [-] PyBullet's default LCP iterations: 50 and 100 agree within 0.04 mm on the paper cases
    # (studies/solver.toml)
    solver_iterations: int = 50

    # --- gravity -------------------------------------------------------------------------
    gravity: float = 9.81  # [m/s^2] standard gravity, along -z of the world

    # --- ground contact ------------------------------------------------------------------
    # PyBullet multiplies the two bodies' lateral friction coefficients: 1.0 * 1.0 = 1.0, the usual
    # value for rubber feet on the terrain boards (no measured value is published).
    ground_friction: float = 1.0  # [-] lateral friction coefficient of the plane
    foot_friction: float = 1.0  # [-] lateral friction coefficient of the foot links
    # Spring: 6.74 N standing load per foot / 7000 N/m = 0.96 mm penetration (~1.3 mm on 3 feet).
    contact_stiffness: float = 7000.0  # [N/m] normal spring of a foot on the ground
    # Damper: critical for ~0.7 kg per foot, 2 sqrt(k m) = 2 sqrt(7000 * 0.69) = 139 N s/m.
    contact_damping: float = 140.0  # [N s/m] normal damper of a foot on the ground
    restitution: float = 0.0  # [-] no bounce: the spring-damper alone defines the impact
    # Static friction as a stick constraint: Bullet anchors a persisting contact at the point where
    # it began and releases the anchor only when the friction cone is left (slip). Without it the
    # iterative solver lets rigid, position-servoed legs creep: measured standing on four feet,
    # the feet splay 1.5 mm in 3 s (0.45 mm with 4x the solver iterations, at twice the cost);
    # with it, 0.0 mm, at the same cost.
    friction_anchor: bool = True
    rolling_friction: float = 0.0  # [m] point feet: no rolling resistance
    spinning_friction: float = 0.0  # [m] point feet: no torsional friction

    # --- servos ---------------------------------------------------------------------------
    # "position" (default): LittleDog is a stiff, position-controlled robot (littledog.md; Byl et
    # al., ISER 2008). Modelled by PyBullet's constraint-based POSITION_CONTROL motor, solved
    # implicitly inside the contact solver: each physics step the joint velocity is driven to
    # ``qd_cmd + servo_bandwidth (q_cmd - q)`` with at most ``torque_limit`` of torque. Statically
    # it is rigid up to the torque limit (measured stiffness in tests/test_sim_servo.py); its
    # position loop is first order with the time constant 1 / servo_bandwidth.
    # "pd": the compliant variant, tau = k (q_cmd - q) + b (qd_cmd - qd) applied as a torque (see
    # the class docstring for its implicit swing damping); used with SOFT_SERVO_CONFIG.
    servo: str = "position"
    # [rad/s] position-loop bandwidth of the stiff servo: 100 rad/s (16 Hz, time constant 10 ms),
    # PyBullet's default position gain (0.1 per 1 ms step). Chosen, not published: ten times the
    # fastest task in the paper's cases (case 3's 1 s figure-8, about 2 Hz), and a sensitivity
    # run halves and doubles it (python -m wbj sensitivity).
    servo_bandwidth: float = 100.0
    servo_stiffness: tuple[float, ...] = field(
        default_factory=lambda: _tuple12(model.SOFT_SERVO_STIFFNESS)
    )  # [N m/rad] k per joint of the "pd" servo, (12,) JOINT_NAMES order
    servo_damping: tuple[float, ...] = field(
        default_factory=lambda: _tuple12(model.SOFT_SERVO_DAMPING)
    )  # [N m s/rad] b per joint of the "pd" servo, (12,)
    torque_limit: tuple[float, ...] = field(
        default_factory=lambda: _tuple12(model.TORQUE_LIMIT)
    )  # [N m] per joint, (12,): see wbj.model.TORQUE_LIMIT for the source and the choice
    implicit_swing_damping: bool = True  # "pd" servo scheme, see the class docstring
    # Physics sub-steps per control period, servo re-evaluated at each; 1 in production. 8 or
    # more (0.125 ms) gives the converged explicit-PD reference the implicit scheme is checked
    # against.
    servo_substeps: int = 1  # [-]
    # The swing predictor's joint-space inertia M changes slowly with the leg's angles; it is
    # recomputed every this many physics steps (10 ms) and reused in between. Measured: the swing
    # knee step response is unchanged to 1e-6 rad against recomputing every step, at a fraction of
    # the cost (calculateMassMatrix dominates a swing period otherwise).
    swing_inertia_period: int = 10  # [steps]

    # Latency inside the position loop [s]: the stiff servo's ``servo_bandwidth (q_cmd - q)`` term
    # sees the joint angle this long ago (a multiple of the physics step; 0: the implicit,
    # undelayed motor). With a delay the term is computed from the delayed angle and the motor
    # only drives the velocity, ``q' -> qd_cmd + servo_bandwidth (q_cmd - q(t - servo_delay))``.
    # No published figure: a hardware-mismatch study only (python -m wbj realrobot); the default
    # servo has none.
    servo_delay: float = 0.0

    # --- feet ------------------------------------------------------------------------------
    foot: str = (
        "point"  # "point" (1 mm sphere, the default) or "ball" (11 mm): wbj.model.FOOT_RADII
    )
    # [m] a foot sphere of this radius instead of the variant's (None: FOOT_RADII[foot]): the
    # world loads the point-foot URDF with its spheres set to this radius (wbj.sim.world.urdf_for).
    # For studies over the foot (1-11 mm: the paper's point feet to LittleDog's rubber balls).
    foot_radius_m: float | None = None

    # --- bodies --------------------------------------------------------------------------
    link_damping: float = 0.0  # [1/s] PyBullet's default 0.04 drag removed: no air drag
    # Mass mismatch of the simulated robot against the model the controllers use (wbj.model):
    # the body's and each leg link's mass and inertia are scaled by these at load (PyBullet
    # changeDynamics). 1.0 (the default): the URDF's masses, which are the model's.
    body_mass_scale: float = 1.0  # [-]
    leg_mass_scale: float = 1.0  # [-]

    @property
    def foot_radius(self) -> float:
        """[m] collision radius of the feet: ``foot_radius_m``, else ``FOOT_RADII[foot]``."""
        if self.foot_radius_m is not None:
            return self.foot_radius_m
        return model.FOOT_RADII[self.foot]

    def servo_delay_steps(self) -> int:
        """The servo delay in physics steps (``dt / servo_substeps``), rounded."""
        return round(self.servo_delay * self.servo_substeps / self.dt)

    def command_window(self) -> np.ndarray:
        """(12,) [rad] how far the integrated position command may run ahead of the measured
        angle (anti-windup, :class:`wbj.simulation.Drive`).

        PD servo: ``tau_max / k``, the error at which it saturates. Position servo: the error at
        which its position loop alone would ask for the joint's velocity limit,
        ``VELOCITY_LIMIT / servo_bandwidth``. A command further ahead only saturates the servo
        and unwinds later as a burst.
        """
        if self.servo == "pd":
            return np.array(self.torque_limit) / np.array(self.servo_stiffness)
        return np.full(model.N_JOINTS, model.VELOCITY_LIMIT / self.servo_bandwidth)

    def __post_init__(self) -> None:
        if self.servo not in SERVOS:
            raise ValueError(f"unknown servo {self.servo!r}; choose one of {SERVOS}")
        if self.foot not in model.FOOT_RADII:
            raise ValueError(f"unknown foot {self.foot!r}; choose one of {tuple(model.FOOT_RADII)}")
        if not (self.servo_bandwidth > 0 and self.servo_bandwidth * self.dt <= 1.0):
            raise ValueError(
                f"servo_bandwidth must be in (0, 1/dt] [rad/s], got {self.servo_bandwidth}"
            )
        if any(not t > 0 for t in self.torque_limit):
            raise ValueError("torque_limit must be > 0 [N m] for every joint")
        if not self.dt > 0:
            raise ValueError(f"dt must be positive, got {self.dt}")
        for name in ("servo_stiffness", "servo_damping", "torque_limit"):
            if len(getattr(self, name)) != model.N_JOINTS:
                raise ValueError(f"{name} must have {model.N_JOINTS} entries")
        if self.swing_inertia_period < 1:
            raise ValueError(f"swing_inertia_period must be >= 1, got {self.swing_inertia_period}")
        if self.servo_substeps < 1:
            raise ValueError(f"servo_substeps must be >= 1, got {self.servo_substeps}")
        for name in ("body_mass_scale", "leg_mass_scale"):
            value = getattr(self, name)
            if not (value > 0 and value < float("inf")):
                raise ValueError(f"{name} must be finite and > 0, got {value}")
        if not (self.servo_delay >= 0 and self.servo_delay < float("inf")):
            raise ValueError(f"servo_delay must be finite and >= 0 [s], got {self.servo_delay}")
        if self.servo_delay > 0 and self.servo != "position":
            raise ValueError("servo_delay is the position servo's; servo must be 'position'")
        if self.foot_radius_m is not None and not 0 < self.foot_radius_m <= MAX_FOOT_RADIUS:
            raise ValueError(f"foot_radius_m must be in (0, {MAX_FOOT_RADIUS}] [m] or None, "
                             f"got {self.foot_radius_m}")  # fmt: skip
        if self.contact_stiffness <= 0 or self.contact_damping < 0:
            raise ValueError("contact_stiffness must be > 0 and contact_damping >= 0")


SERVOS: tuple[str, ...] = ("position", "pd")

MAX_FOOT_RADIUS = 0.02  # [m] largest foot sphere: the shin's collision cylinder ends 2 cm above it

DEFAULT_CONFIG = SimConfig()
"""The default model: stiff position servos, point feet."""

BALL_FOOT_CONFIG = SimConfig(foot="ball")
"""The default servos on LittleDog's 11 mm rubber balls (the hardware comparison)."""

SOFT_SERVO_CONFIG = SimConfig(
    servo="pd", torque_limit=_tuple12(model.SOFT_TORQUE_LIMIT), foot="ball"
)
"""The earlier, compliant model: PD servos k = 7.5/7.5/6.7 N m/rad, b = 0.32 N m s/rad, limits
0.68/0.68/1.0 N m, on 11 mm balls. Kept as a named alternative, never the default."""


def _ground(factor: float) -> SimConfig:
    """The default robot on a ground spring ``factor`` times the default's, its damper scaled by
    ``sqrt(factor)`` (the same damping ratio for the same mass)."""
    return replace(DEFAULT_CONFIG, contact_stiffness=DEFAULT_CONFIG.contact_stiffness * factor,
                   contact_damping=DEFAULT_CONFIG.contact_damping * factor**0.5)  # fmt: skip


ENSEMBLE: dict[str, SimConfig] = {
    "stiff": DEFAULT_CONFIG,
    "stiff-ground-x0.5": _ground(0.5),
    "stiff-ground-x3": _ground(3.0),
    "stiff-ground-x10": _ground(10.0),
    "stiff-servo-x0.5": replace(DEFAULT_CONFIG, servo_bandwidth=50.0),
    "stiff-servo-x2": replace(DEFAULT_CONFIG, servo_bandwidth=200.0),
    "stiff-mu-0.5": replace(DEFAULT_CONFIG, ground_friction=0.5),
    "stiff-ball": BALL_FOOT_CONFIG,
}
"""The plausible robots around the default that each verdict's margin must survive
(``studies/ensemble.toml``, :mod:`wbj.experiments.ensemble`): the ground spring ×0.5–×10 (no
measured value; its damper scaled by √), the servo bandwidth ×0.5–×2 (chosen, not published),
friction μ = 0.5 (rubber on the terrain boards, unmeasured), and LittleDog's 11 mm balls instead
of point feet."""

CONFIGS: dict[str, SimConfig] = {
    "stiff": DEFAULT_CONFIG,
    "stiff-ball": BALL_FOOT_CONFIG,
    "soft": SOFT_SERVO_CONFIG,
    **ENSEMBLE,
}
"""The named model configurations: the three the report compares, and the ensemble's."""
