"""The experiment protocol shared by every controller and case (:class:`Protocol`).

Before a case starts, the robot is put in the same state whatever controller will run it:

1. reset in the nominal posture with the feet just touching the ground, then ``settle_time`` with
   the servos holding it;
2. three-foot cases only — with all four feet down, the COM is moved over the centroid of the
   support triangle along a minimum-jerk path (``shift_time``, then ``shift_hold``);
3. the swing foot is lifted straight up by ``case.swing_lift`` along a minimum-jerk path
   (``lift_time``, then ``lift_hold``), on three feet with the COM held over the centroid.

The preparation uses one fixed controller (``prep_controller``: partial IK with COM feedback,
which keeps the stance feet still exactly and puts the COM, not the COB, over the centroid) for
every run, so every controller starts a case from bitwise the same state. Then the case's
trajectory starts from rest (its time scaling is at rest at both ends).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

REPLICA_SCALE = 1e-9  # [rad] standard deviation of a replica's start perturbation, per joint
REPLICA_SEED = 20070410  # the replicas' seed root (the paper's conference month); replica k adds k


@dataclass(frozen=True)
class Protocol:
    """Timing of the preparation phases [s], and the controller that runs them."""

    settle_time: float = 0.5  # [s] ground springs take the load, servo sag settles
    shift_time: float = 1.0  # [s] COM to the support-triangle centroid, four feet down
    shift_hold: float = 0.3  # [s]
    lift_time: float = 0.5  # [s] swing foot straight up by case.swing_lift
    lift_hold: float = 0.3  # [s]
    prep_controller: str = "partial-ik-com"
    max_case_time: float | None = None  # [s] stop a case early (short test mode); None: whole case
    stop_after_fall: float = 0.2  # [s] keep simulating this long after a detected fall
    # Servo command policy (every controller alike): keep the integrated command within
    # SimConfig.command_window() of the measured angle (anti-windup; off only to measure its
    # effect), and re-anchor the stance legs' command to the measured stance feet each period
    # (wbj.simulation.reanchored_command; off only to measure the squeeze it removes).
    anti_windup: bool = True
    reanchor: bool = True
    # Round-off as uncertainty (issue 26): replica k > 0 starts the run from joint angles moved by
    # replica_offset(k), a seeded ~1e-9 rad per joint, physically negligible, so that a run that
    # is chaotic shows its spread; replica 0 is the unperturbed run, bit for bit.
    replica: int = 0

    def __post_init__(self) -> None:
        for name in ("settle_time", "shift_time", "shift_hold", "lift_time", "lift_hold"):
            value = getattr(self, name)
            if not (value >= 0.0 and value < float("inf")):
                raise ValueError(f"{name} must be finite and >= 0 [s], got {value}")
        if self.shift_time <= 0 or self.lift_time <= 0:
            raise ValueError("shift_time and lift_time must be > 0 [s]")
        if self.max_case_time is not None and not self.max_case_time > 0:
            raise ValueError(f"max_case_time must be > 0 [s] or None, got {self.max_case_time}")
        if isinstance(self.replica, bool) or not isinstance(self.replica, int | np.integer):
            raise ValueError(f"replica must be an integer >= 0, got {self.replica!r}")
        if self.replica < 0:
            raise ValueError(f"replica must be an integer >= 0, got {self.replica}")


DEFAULT_PROTOCOL = Protocol()


def replica_offset(replica: int, n_joints: int = 12) -> np.ndarray:
    """(n_joints,) [rad] the start perturbation of ``replica``: zeros for replica 0, else
    :data:`REPLICA_SCALE` times seeded standard normal draws (the same for the same replica on
    every machine: numpy's PCG64 and its normal sampler are platform-independent)."""
    if replica == 0:
        return np.zeros(n_joints)
    rng = np.random.default_rng([REPLICA_SEED, int(replica)])
    return REPLICA_SCALE * rng.standard_normal(n_joints)


def minimum_jerk(s: float) -> tuple[float, float]:
    """Minimum-jerk blend ``(b(s), b'(s))`` for ``s`` in [0, 1] (clipped outside), ``b(0) = 0``,
    ``b(1) = 1``, zero velocity and acceleration at both ends."""
    if s <= 0.0:
        return 0.0, 0.0
    if s >= 1.0:
        return 1.0, 0.0
    return s**3 * (10 - 15 * s + 6 * s * s), 30 * s * s * (1 - s) ** 2
