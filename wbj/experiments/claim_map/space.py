"""The space of robots the paper may have simulated: :data:`SPACE`, each unknown with its range
and the reason for it.

Every coordinate maps onto inputs :func:`wbj.simulate` accepts (:func:`robot_inputs`): fields of
:class:`~wbj.sim.config.SimConfig` and :class:`~wbj.controllers.ControllerGains`, and the case's
time scale (:func:`wbj.cases.time_scaled`). A point is given in the unit cube (``u`` in [0, 1] per
coordinate, the design's and the optimiser's coordinates) and mapped linearly or log-uniformly
onto the range. Two coordinates are not one field:

* ``servo_static_stiffness`` [N·m/rad]: below :data:`RIGID_FROM` the servo is the PD family
  (``servo="pd"``, that stiffness on every joint, damping ``b = b_soft sqrt(k / k_soft)``: the
  soft model's damping ratio kept for the same inertia); from :data:`RIGID_FROM` on it is the
  rigid constraint motor (``servo="position"``), which no PD of this range reaches. The PD's
  time constant is then ``b / k``; the sampled ``servo_bandwidth`` is the rigid motor's.
* ``ground_damping_ratio`` [-]: ``contact_damping = ratio * 2 sqrt(contact_stiffness * m_foot)``
  with ``m_foot`` a quarter of the robot's mass (the default 140 N·s/m at 7000 N/m is ratio 1.0).

``servo_delay`` models the rigid motor's loop only (SimConfig refuses it for the PD): a PD robot
runs with none, and its row says so.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, NamedTuple

from wbj import model

__all__ = ["PARAMETER_NAMES", "RIGID_FROM", "SPACE", "Parameter", "RobotInputs", "robot_inputs"]

RIGID_FROM = 1000.0  # [N m/rad] static stiffness from which the servo is the rigid motor
FOOT_MASS = model.TOTAL_MASS / 4.0  # [kg] the mass a foot's ground spring carries, standing
_K_SOFT = float(model.SOFT_SERVO_STIFFNESS[0])  # [N m/rad] the soft model's hip stiffness
_B_SOFT = float(model.SOFT_SERVO_DAMPING[0])  # [N m s/rad] the soft model's damping


class Parameter(NamedTuple):
    """One unknown of the robot: its range, scale, unit and the reason for the range."""

    name: str  # the space's name (a SimConfig/ControllerGains field, or as described above)
    low: float
    high: float
    log: bool  # log-uniform between low and high
    unit: str
    reason: str

    def value(self, u: float) -> float:
        """The physical value at unit coordinate ``u`` in [0, 1]."""
        if not (0.0 <= u <= 1.0):
            raise ValueError(f"{self.name}: unit coordinate must be in [0, 1], got {u}")
        if u in (0.0, 1.0):  # the ends exactly (exp(log(x)) is not always x)
            return self.low if u == 0.0 else self.high
        if self.log:
            return math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
        return self.low + u * (self.high - self.low)


SPACE: tuple[Parameter, ...] = (
    Parameter("servo_bandwidth", 5.0, 400.0, True, "rad/s",
              "position-loop bandwidth of a hobby-class to an industrial position servo: 5 rad/s "
              "(a 0.2 s time constant, below case 3's 2 Hz task) to 400 rad/s (0.4 of the 1 kHz "
              "step, the most the constraint motor resolves); none was published"),
    Parameter("torque_limit", 0.5, 5.0, True, "N m",
              "0.5 N m: below the 0.75 N m static load of standing on three feet (the robot "
              "cannot hold itself); 5 N m: twice the default, more than any 3 kg quadruped's "
              "geared hobby motor gives; no LittleDog figure was published"),
    Parameter("servo_static_stiffness", 10.0, 10000.0, True, "N m/rad",
              "the PD family from 10 N m/rad (the soft model's 7.5, a compliant servo) to "
              "1000 N m/rad (stiff); the upper decade is the rigid constraint motor "
              "(LittleDog is 'stiff, high-impedance, position-controlled', Byl et al. 2008)"),
    Parameter("contact_stiffness", 1e3, 1e5, True, "N/m",
              "ground spring: 6.7 mm to 0.07 mm of penetration under a standing foot's 6.74 N, "
              "from a soft mat to a rigid board; the paper's SDFast contact model is not given"),
    Parameter("ground_damping_ratio", 0.3, 1.5, False, "-",
              "the ground damper as a ratio of critical for a quarter of the mass: from a "
              "bouncy contact (0.3) to an over-damped one (1.5); the default is 1.0"),
    Parameter("ground_friction", 0.3, 1.5, False, "-",
              "rubber on terrain boards: 0.3 (dusty, hard plastic) to 1.5 (clean soft rubber); "
              "the default is 1.0; no measured value is published"),
    Parameter("foot_radius_m", 0.001, 0.011, False, "m",
              "the paper's point feet (the smallest sphere Bullet handles at 1 ms, 1 mm) to "
              "LittleDog's 11 mm rubber balls (littledog.md)"),
    Parameter("task_gain", 0.0, 10.0, False, "1/s",
              "the task feedback K of COM, swing foot and body orientation, every controller "
              "alike: none (pure feedforward) to 10 1/s, above case 3's 6 rad/s task frequency"),
    Parameter("servo_delay", 0.0, 0.040, False, "s",
              "latency inside the position loop: none (a simulator's servo) to 40 ms (a slow "
              "host loop; the real robot's 'latency' of the paper)"),
    Parameter("time_scale", 0.5, 2.0, True, "-",
              "the cases run this many times faster: the paper's 'cannot follow at the speed "
              "given' depends on a speed read off its text, so half to twice its durations"),
)  # fmt: skip
"""The space, in a fixed order (the design's columns)."""

PARAMETER_NAMES: tuple[str, ...] = tuple(p.name for p in SPACE)


class RobotInputs(NamedTuple):
    """What one point of the space sets: SimConfig fields, ControllerGains fields, time scale."""

    sim: dict[str, Any]
    gains: dict[str, float]
    time_scale: float
    values: dict[str, float]  # [the parameter's unit] the point in the space's own names


def robot_inputs(unit: Mapping[str, float]) -> RobotInputs:
    """The simulator inputs of the point ``unit`` (a coordinate in [0, 1] per :data:`SPACE`
    name; every name needed, no other)."""
    missing = set(PARAMETER_NAMES) - set(unit)
    extra = set(unit) - set(PARAMETER_NAMES)
    if missing or extra:
        raise ValueError(f"a point of the space needs exactly {PARAMETER_NAMES}; "
                         f"missing {sorted(missing)}, unknown {sorted(extra)}")  # fmt: skip
    v = {p.name: p.value(float(unit[p.name])) for p in SPACE}
    n = model.N_JOINTS
    sim: dict[str, Any] = {
        "servo_bandwidth": v["servo_bandwidth"],
        "torque_limit": (v["torque_limit"],) * n,
        "contact_stiffness": v["contact_stiffness"],
        "contact_damping": v["ground_damping_ratio"]
        * 2.0
        * math.sqrt(v["contact_stiffness"] * FOOT_MASS),
        "ground_friction": v["ground_friction"],
        "foot_radius_m": v["foot_radius_m"],
    }
    k = v["servo_static_stiffness"]
    if k >= RIGID_FROM:
        sim["servo"] = "position"
        sim["servo_delay"] = v["servo_delay"]
    else:
        sim["servo"] = "pd"
        sim["servo_stiffness"] = (k,) * n
        sim["servo_damping"] = (_B_SOFT * math.sqrt(k / _K_SOFT),) * n
        sim["servo_delay"] = 0.0
    K = v["task_gain"]
    gains = {"K_com": K, "K_swing": K, "K_rot": K}
    return RobotInputs(sim, gains, v["time_scale"], v)
