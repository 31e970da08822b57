"""Physical and numerical parameters of the PyBullet world (:class:`SimConfig`)."""

from __future__ import annotations

from dataclasses import dataclass, field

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

    Servo scheme (measured, see ``tests/test_sim_servo.py``). The hardware PD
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

    Wall time of one 1 ms control period, measured on the shared 2-core machine: physics step +
    servo ~75 µs with four feet down when the machine was idle; under load from other processes
    146 µs (step only), 317 µs with ``state()`` (its Python/numpy overhead is the main cost, to be
    vectorised), and ~1 ms with all four legs in the air (mass matrix + per-leg predictor).
    """

    # --- integration ---------------------------------------------------------------------
    dt: float = 1e-3  # [s] physics and control period; the paper's controller runs at 1 kHz
    solver_iterations: int = 50  # [-] PyBullet's default LCP iterations; converges for 4 contacts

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
    rolling_friction: float = 0.0  # [m] point feet: no rolling resistance
    spinning_friction: float = 0.0  # [m] point feet: no torsional friction

    # --- servos (wbj.model, hardware values) ---------------------------------------------
    servo_stiffness: tuple[float, ...] = field(
        default_factory=lambda: _tuple12(model.SERVO_STIFFNESS)
    )  # [N m/rad] k per joint, (12,) JOINT_NAMES order: 7.5, 7.5, 6.7 per leg
    servo_damping: tuple[float, ...] = field(
        default_factory=lambda: _tuple12(model.SERVO_DAMPING)
    )  # [N m s/rad] b per joint, (12,): 0.32
    torque_limit: tuple[float, ...] = field(
        default_factory=lambda: _tuple12(model.TORQUE_LIMIT)
    )  # [N m] per joint, (12,): 0.68 hips, 1.0 knee (motor data)
    implicit_swing_damping: bool = True  # servo scheme, see the class docstring
    # Physics sub-steps per control period, PD re-evaluated at each; 1 in production. 8 or more
    # (0.125 ms) gives the converged explicit-PD reference the implicit scheme is checked against.
    servo_substeps: int = 1  # [-]
    # The swing predictor's joint-space inertia M changes slowly with the leg's angles; it is
    # recomputed every this many physics steps (10 ms) and reused in between. Measured: the swing
    # knee step response is unchanged to 1e-6 rad against recomputing every step, at a fraction of
    # the cost (calculateMassMatrix dominates a swing period otherwise).
    swing_inertia_period: int = 10  # [steps]

    # --- bodies --------------------------------------------------------------------------
    link_damping: float = 0.0  # [1/s] PyBullet's default 0.04 drag removed: no air drag

    def __post_init__(self) -> None:
        if not self.dt > 0:
            raise ValueError(f"dt must be positive, got {self.dt}")
        for name in ("servo_stiffness", "servo_damping", "torque_limit"):
            if len(getattr(self, name)) != model.N_JOINTS:
                raise ValueError(f"{name} must have {model.N_JOINTS} entries")
        if self.swing_inertia_period < 1:
            raise ValueError(f"swing_inertia_period must be >= 1, got {self.swing_inertia_period}")
        if self.servo_substeps < 1:
            raise ValueError(f"servo_substeps must be >= 1, got {self.servo_substeps}")
        if self.contact_stiffness <= 0 or self.contact_damping < 0:
            raise ValueError("contact_stiffness must be > 0 and contact_damping >= 0")


DEFAULT_CONFIG = SimConfig()
