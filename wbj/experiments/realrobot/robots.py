"""The real-robot experiment's robots and grid: the mismatches (:class:`Mismatch`,
:data:`ROBOTS`), a recording, a row of the table, the grid of runs (:class:`Grid`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from wbj.results import SimResult
from wbj.sim.config import DEFAULT_CONFIG, SimConfig

FEEDBACK = "feedback"  # mode: the hybrid controller closes the loop on the (delayed) state
FEEDFORWARD = "feedforward"  # mode: open-loop replay of the recorded hybrid servo command
CONTROLLER = "hybrid"  # the paper recorded and ran the hybrid controller


def _ground(factor: float) -> dict[str, float]:
    return {"contact_stiffness": DEFAULT_CONFIG.contact_stiffness * factor,
            "contact_damping": DEFAULT_CONFIG.contact_damping * math.sqrt(factor)}  # fmt: skip


ROBOTS: dict[str, dict[str, object]] = {
    "nominal": {},
    "leg mass +10 %": {"leg_mass_scale": 1.1},
    "leg mass -10 %": {"leg_mass_scale": 0.9},
    "body mass +10 %": {"body_mass_scale": 1.1},
    "body mass -10 %": {"body_mass_scale": 0.9},
    "ground x0.5": _ground(0.5),
    "ground x2": _ground(2.0),
    "servo x0.5": {"servo_bandwidth": 0.5 * DEFAULT_CONFIG.servo_bandwidth},
    "ball feet 11 mm": {"foot": "ball"},
    "friction 0.4": {"ground_friction": 0.4},
    "friction 0.15": {"ground_friction": 0.15},
}
"""The robots the recorded command is replayed on: SimConfig fields replaced on the model the
command was made for (the ground's damper scaled by the square root of its spring; friction: the
foot-ground product, the foot's coefficient being 1.0)."""


@dataclass(frozen=True)
class Mismatch:
    """A difference between the world the command was made for and the one it runs in.

    Attributes:
        robot: a name of :data:`ROBOTS`: the robot the run is on.
        latency: [s] age of the state and reference the feedback controller sees; a multiple of
            the control period ``dt`` (rounded to one). Ignored by an open-loop replay.
        servo_delay: [s] delay inside the servo's position loop (``SimConfig.servo_delay``).
    """

    robot: str = "nominal"
    latency: float = 0.0
    servo_delay: float = 0.0

    def __post_init__(self) -> None:
        if self.robot not in ROBOTS:
            raise ValueError(f"unknown robot {self.robot!r}; choose one of {tuple(ROBOTS)}")
        for name in ("latency", "servo_delay"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be finite and >= 0 [s], got {value}")

    def latency_steps(self, dt: float) -> int:
        """The latency in whole control periods of ``dt`` [s]."""
        return round(self.latency / dt)

    def sim_config(self, base: SimConfig = DEFAULT_CONFIG) -> SimConfig:
        """``base`` with the robot's fields and the servo delay replaced."""
        return replace(base, **ROBOTS[self.robot], servo_delay=self.servo_delay)


NOMINAL = Mismatch()


class Recording(NamedTuple):
    """A feedback run and the servo command it sent, sample by sample (SI units).

    ``q_cmd[k]`` (rad) and ``qd_cmd[k]`` (rad/s), shape (n, 12), are what went to the servos in
    control period ``k`` of the case (``qd_cmd`` is the controller's joint velocity, which differs
    from the finite difference of ``q_cmd`` by rounding, and where ``q_cmd`` was clipped at a joint
    limit). ``q_cmd_start`` (12,) is the command the preparation left in place.
    """

    result: SimResult
    q_cmd: np.ndarray
    qd_cmd: np.ndarray
    q_cmd_start: np.ndarray


@dataclass(frozen=True)
class RowResult:
    """One row of ``results/realrobot.csv``: a run's scalar metrics (SI units, in the names)."""

    case: str
    mode: str  # FEEDBACK or FEEDFORWARD
    sweep: str  # "robot", "latency" or "servo delay": which table the row belongs to
    robot: str  # a name of ROBOTS
    latency_ms: float  # [ms] of the feedback loop (state and reference)
    servo_delay_ms: float  # [ms] inside the servo's position loop
    rms_m: float  # tracking RMS over the samples before a fall [m]
    fell: bool
    fall_time_s: float  # [s] case time of the fall; NaN if it did not fall
    fall_reason: str  # "" if it did not fall
    max_stance_slip_m: float  # [m] largest horizontal displacement of a stance foot
    body_rotation_rms_rad: float  # [rad]
    oscillation_rms_rad: float  # [rad] joint angles faster than a 20 ms average (oscillation)
    oscillation_joint: str  # the joint where it is largest
    oscillation_hz: float  # [Hz] that joint's dominant frequency of it
    squeeze_end_n: float  # [N] internal squeeze of the stance feet, last 100 ms
    # [s] last simulated case time: a run stops 0.2 s after a fall, except the recording (the
    # nominal feedback row), which simulates the whole case so that the replay has every command
    t_end_s: float
    duration_s: float  # [s] commanded case duration (cut to the grid's max_case_time)


@dataclass(frozen=True)
class Grid:
    """The experiment grid: cases, robots (:data:`ROBOTS`), feedback latencies [s] and servo
    delays [s]; ``max_case_time`` [s] cuts every case short (quick mode) or ``None``;
    ``engine``: the physics engine of every run (:data:`wbj.sim.ENGINES`)."""

    cases: tuple[int, ...] = (1, 2, 3)
    robots: tuple[str, ...] = tuple(ROBOTS)
    latencies: tuple[float, ...] = (0.010, 0.020, 0.040)
    servo_delays: tuple[float, ...] = (0.005, 0.010, 0.015, 0.020)
    max_case_time: float | None = None
    engine: str = "pybullet"


FULL_GRID = Grid()
QUICK_GRID = Grid(cases=(3,), robots=("nominal", "ground x0.5"), latencies=(0.020,),
                  servo_delays=(0.010,), max_case_time=0.3)  # fmt: skip
