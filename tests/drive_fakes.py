"""Stand-ins for what a :class:`wbj.simulation.Drive` reads from its world and its tick, shared
by the drive's tests (tests/test_reanchor.py, tests/test_native_drive.py)."""

from __future__ import annotations

import numpy as np

from wbj.controllers.tick import TickOutput
from wbj.sim.robot_model import sim_robot


class FakeWorld:
    """The attributes a Drive reads (LittleDog's robot, or ``robot``'s, as a World with
    ``robot=`` carries), and the commands it sends (:attr:`sent`)."""

    class config:
        dt = 1e-3  # [s]
        servo = "position"
        servo_bandwidth = 100.0  # [1/s]

        @staticmethod
        def command_window() -> float:
            return 0.05  # [rad]

    def __init__(self, robot=None) -> None:
        self.sim_robot = sim_robot(robot)
        self.sent: list[np.ndarray] = []

    def step(self, q_cmd, qd_cmd) -> None:
        self.sent.append(np.array(q_cmd))


class FakeTick:
    """A tick of stance ``stance`` (leg indices) that always returns the joint velocity ``qd``."""

    def __init__(self, stance, qd) -> None:
        self.stance_indices = tuple(stance)
        self.qd = qd

    def __call__(self, *args) -> TickOutput:
        return TickOutput(self.qd, np.zeros(3), np.zeros(3))
