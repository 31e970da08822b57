"""The per-sample log of a walk (:class:`WalkLog`), one row per 1 ms control period."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from wbj.sim.state import MeasuredState

__all__ = ["PHASES", "WalkLog", "WalkTrace"]

PHASES: tuple[str, ...] = ("shift", "swing", "settle", "replay", "hold", "load")
"""Phase names, indexed by ``WalkTrace.phase``: COM shift (four feet), swing (three feet), settle
after touchdown (four feet), open-loop replay of a planned step, the feedback hold between
replayed steps (four feet), load transfer onto the foot just down (three feet controlled, four
down)."""


class WalkTrace(NamedTuple):
    """A walk's samples as arrays (SI units, world frame; ``N`` samples, ``LEGS`` order)."""

    t: np.ndarray  # (N,) [s] since the walk began (after the settle)
    com: np.ndarray  # (N, 3) [m] measured COM
    com_ref: np.ndarray  # (N, 3) [m] commanded COM (NaN during an open-loop replay)
    x_b: np.ndarray  # (N, 3) [m] body position
    R_b: np.ndarray  # (N, 3, 3) world-from-body rotation
    body_height: np.ndarray  # (N,) [m] body above the ground below it
    contact_point: np.ndarray  # (N, 4, 3) [m]
    normal_force: np.ndarray  # (N, 4) [N] vertical contact force on each foot
    stance: np.ndarray  # (N, 4) bool, the feet the gait has down (support polygon)
    phase: np.ndarray  # (N,) int, index into PHASES
    step: np.ndarray  # (N,) int, the step being made
    non_foot_contact: np.ndarray  # (N,) bool
    q_a: np.ndarray | None = None  # (N, 12) [rad] measured joints (None: a trace made without)
    contact_force: np.ndarray | None = None  # (N, 4, 3) [N] ground force on each foot, world


class WalkLog:
    """Collects one row per control period; :meth:`trace` gives the arrays."""

    def __init__(self) -> None:
        self._rows: list[tuple] = []

    def __len__(self) -> int:
        return len(self._rows)

    def put(
        self,
        t: float,
        state: MeasuredState,
        com: np.ndarray,
        com_ref: np.ndarray | None,
        stance: np.ndarray,
        phase: str,
        step: int,
    ) -> None:
        """Record the state the controller saw at walk time ``t`` [s] and what the gait did."""
        ref = np.full(3, np.nan) if com_ref is None else np.asarray(com_ref[:3], dtype=float)
        self._rows.append(
            (
                t,
                np.array(com, dtype=float),
                ref,
                state.x_b,
                state.R_b,
                float(getattr(state, "body_height", state.x_b[2])),
                state.contact_point,
                state.contact_force[:, 2].copy(),
                np.array(stance, dtype=bool),
                PHASES.index(phase),
                step,
                bool(state.non_foot_contact),
                np.array(state.q_a, dtype=float),
                np.array(state.contact_force, dtype=float),
            )
        )

    def trace(self) -> WalkTrace:
        """The samples so far as a :class:`WalkTrace`."""
        if not self._rows:
            return _empty_trace()
        cols = list(zip(*self._rows, strict=True))
        return WalkTrace(
            t=np.array(cols[0]),
            com=np.array(cols[1]),
            com_ref=np.array(cols[2]),
            x_b=np.array(cols[3]),
            R_b=np.array(cols[4]),
            body_height=np.array(cols[5]),
            contact_point=np.array(cols[6]),
            normal_force=np.array(cols[7]),
            stance=np.array(cols[8]),
            phase=np.array(cols[9]),
            step=np.array(cols[10]),
            non_foot_contact=np.array(cols[11]),
            q_a=np.array(cols[12]),
            contact_force=np.array(cols[13]),
        )


def _empty_trace() -> WalkTrace:
    """A :class:`WalkTrace` with no samples (a walk that failed before its first period)."""
    return WalkTrace(
        t=np.zeros(0),
        com=np.zeros((0, 3)),
        com_ref=np.zeros((0, 3)),
        x_b=np.zeros((0, 3)),
        R_b=np.zeros((0, 3, 3)),
        body_height=np.zeros(0),
        contact_point=np.zeros((0, 4, 3)),
        normal_force=np.zeros((0, 4)),
        stance=np.zeros((0, 4), dtype=bool),
        phase=np.zeros(0, dtype=int),
        step=np.zeros(0, dtype=int),
        non_foot_contact=np.zeros(0, dtype=bool),
        q_a=np.zeros((0, 12)),
        contact_force=np.zeros((0, 4, 3)),
    )
