"""The case phase's control loop on the MuJoCo world, compiled (``wbj/native/mujoco_loop.c``).

:func:`wbj.simulation.case_phase` runs its 1 kHz loop through a :class:`CompiledLoop` where
:func:`compiled_loop` gives one: many periods per call, each the measured state, the period's
references, the controller's tick (its generated function), the drive's command, the log's row
and the fall test, and MuJoCo's steps with the servo's active set, with no Python in between.
Every operation is the Python loop's, in the same order (the compiled state read and drive,
:mod:`wbj.native`, called from C; the generated tick and kinematics, the same machine code
CasADi calls; MuJoCo's own C functions), so a run is bitwise the Python loop's
(``tests/test_compiled_loop.py``).

What the Python loop still does: the first period (the tick latches its COB offset), the
snapshots, a fall's bookkeeping, and the rare periods the C hands back (a non-finite tick or
command, which raise as in Python; the re-anchoring's SVD fallback). The preparation's COM shift
and lift (:func:`wbj.simulation.prepare`) run through the same loop, their log a scratch one. A
loop is made only where every part has its compiled form: MuJoCo with the compiled state read
(the elliptic cone), the position servo without delay, flat ground (no terrain), a generated
tick (not ``hqp``), the compiled drive; elsewhere :func:`compiled_loop` is ``None`` and the
Python loop runs.
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from wbj import native
from wbj.controllers import Tick
from wbj.model import N_JOINTS

if TYPE_CHECKING:
    from wbj.sim.mujoco_world import MujocoWorld

# The loop's drive and log are wbj.simulation's Drive and RunLog (not imported: simulation, the
# loop's one user, imports this module).

_CODES = native.MUJOCO_LOOP
DONE, FALLEN = _CODES.done, _CODES.fallen  # mujoco_loop.c's return codes (WBJ_CODE_*)
TICK_NOT_FINITE, REANCHOR_PYTHON = _CODES.tick_not_finite, _CODES.reanchor_python
COMMAND_NOT_FINITE = _CODES.command_not_finite

NO_PERIOD = -1  # CompiledLoop.force_handoff's "never"


class CompiledLoop:
    """Whole control periods of one case phase in C, on the world, drive, tick, references and
    log of :func:`wbj.simulation.case_phase` (:func:`compiled_loop` makes one).

    :meth:`run` runs periods up to a given one; the world's bookkeeping (clock, step count,
    torque, held command, the servo's reset flag) is handed to the C before and taken back
    after, so the world and the drive are, between calls, as the Python loop leaves them."""

    def __init__(self, world: MujocoWorld, drive, tick: Tick, rows: np.ndarray,
                 hold: np.ndarray, log, tracked_com: bool, cos_max_tilt: float,
                 min_height: float) -> None:  # fmt: skip
        functions = native.mujoco_loop()
        if functions is None or getattr(world, "_adv", None) is None:
            raise ValueError("no compiled loop here: the world's period is not compiled")
        self._functions = functions
        self.world, self.drive, self.log = world, drive, log
        lay = native.MUJOCO_LOOP
        # the world's blocks (servo, torque limits, ids: MujocoWorld._advance_setup), copied
        self._D = D = world._adv_d.copy()
        self._N = N = world._adv_n.copy()
        D[lay.cos_max_tilt] = cos_max_tilt
        D[lay.min_height] = min_height
        N[lay.tracked_com] = tracked_com
        N[lay.reanchor] = drive.reanchor
        N[lay.force_handoff] = NO_PERIOD
        state, drive_lay = native.MUJOCO_STATE, native.DRIVE
        offsets = {"s_x_b": state.x_b, "s_r_b": state.r_b, "s_feet": state.feet,
                   "s_force": state.force, "s_point": state.point, "s_q": state.q,
                   "s_non_foot": state.non_foot, "dr_q_a": drive_lay.q_a,
                   "dr_x_b": drive_lay.x_b, "dr_r_b": drive_lay.r_b, "dr_feet": drive_lay.feet,
                   "dr_fz": drive_lay.fz}  # fmt: skip
        for name, value in offsets.items():
            N[getattr(lay, name)] = value
        self._saved = np.empty_like(world._saved)
        self._rows = np.ascontiguousarray(rows, dtype=float)
        self._hold = np.ascontiguousarray(hold, dtype=float)
        if self._rows.ndim != 2 or self._rows.shape[1] != 6 or self._hold.shape != (6,):
            raise ValueError("rows must be (n, 6) and hold (6,)")
        self._tick = native.GeneratedCall(tick._f)
        self._kin = native.GeneratedCall(drive._kin_native)
        drive_fns = native.drive()
        address = ctypes.addressof
        slots = dict(world._adv_slots)
        slots.update({
            lay.io_d: D.ctypes.data, lay.io_n: N.ctypes.data, lay.io_saved: self._saved.ctypes.data,
            lay.io_state: ctypes.cast(world._native, ctypes.c_void_p).value,
            lay.io_state_io: world._io, lay.io_state_s: world._s.ctypes.data,
            lay.io_command: ctypes.cast(drive_fns.command, ctypes.c_void_p).value,
            lay.io_reanchor: ctypes.cast(drive_fns.reanchor, ctypes.c_void_p).value,
            lay.io_drive_io: drive._io, lay.io_drive_d: drive._d.ctypes.data,
            lay.io_drive_qd: drive._qd.ctypes.data, lay.io_q_cmd: drive.q_cmd.ctypes.data,
            lay.io_kin: self._kin.address, lay.io_kin_arg: address(self._kin.arg),
            lay.io_kin_res: address(self._kin.res), lay.io_kin_iw: address(self._kin.iw),
            lay.io_kin_w: address(self._kin.w),
            lay.io_tick: self._tick.address, lay.io_tick_arg: address(self._tick.arg),
            lay.io_tick_res: address(self._tick.res), lay.io_tick_iw: address(self._tick.iw),
            lay.io_tick_w: address(self._tick.w),
            lay.io_rows: self._rows.ctypes.data, lay.io_hold: self._hold.ctypes.data,
        })  # fmt: skip
        for name in ("actual", "com", "q_a", "q_cmd", "qd_cmd", "tau", "x_b", "body_height",
                     "R_b", "contact_force", "contact_point", "non_foot_contact"):  # fmt: skip
            array = getattr(log, name)
            if not array.flags.c_contiguous:
                raise ValueError(f"the log's {name} must be C-contiguous")
            slot = "log_non_foot" if name == "non_foot_contact" else f"log_{name.lower()}"
            slots[getattr(lay, f"io_{slot}")] = array.ctypes.data
        self._io_table = (ctypes.c_void_p * lay.io_size)(*(slots[i] for i in range(lay.io_size)))
        self._io = ctypes.addressof(self._io_table)

    @property
    def done(self) -> int:
        """The next period to run: every period before it is done (logged and stepped)."""
        return int(self._N[native.MUJOCO_LOOP.next])

    @property
    def qd_cmd(self) -> np.ndarray:
        """(12,) [rad/s] the last tick's joint velocity (the drive's input)."""
        return self.drive._qd

    def force_handoff(self, k: int) -> None:
        """Hand the re-anchoring of period ``k`` to Python as if the fit had needed the SVD
        (``NO_PERIOD``: never): the tests' way to run that path on a healthy run."""
        self._N[native.MUJOCO_LOOP.force_handoff] = k

    def run(self, k_start: int, k_end: int, report_fall: bool) -> int:
        """Run periods ``k_start``, … up to ``k_end`` (excluded); return :data:`DONE` at
        ``k_end``, :data:`FALLEN` right after a period that fell (with ``report_fall``), or what
        is left to Python in period :attr:`done` (:data:`TICK_NOT_FINITE`,
        :data:`REANCHOR_PYTHON`: :meth:`finish` after the drive's Python re-anchoring,
        :data:`COMMAND_NOT_FINITE`)."""
        self._give(k_start)
        code = self._functions.loop(self._io, k_end, int(report_fall))
        self._take(k_start)
        return code

    def finish(self) -> int:
        """End period :attr:`done` after :data:`REANCHOR_PYTHON`: the log, the fall test and the
        world's step; :data:`FALLEN`, :data:`DONE` or :data:`COMMAND_NOT_FINITE`."""
        k = self.done
        self._give(k)
        code = self._functions.finish(self._io)
        self._take(k)
        return code

    def periods(self, k_start: int, k_end: int, report_fall: bool,
                python_period: Callable[[int], object]) -> tuple[int, bool]:  # fmt: skip
        """:meth:`run` with what the C hands back done as the Python loop does it: the
        re-anchoring by the drive's Python and :meth:`finish`; a non-finite tick by
        ``python_period(k)`` (the Python loop's period ``k``, whose tick raises its error), a
        non-finite command by ``World.step`` (which raises its error). Returns the last period
        run and whether it fell (with ``report_fall``)."""
        code = self.run(k_start, k_end, report_fall)
        if code == REANCHOR_PYTHON:
            self.drive._reanchor_python()
            code = self.finish()
        if code == TICK_NOT_FINITE:  # the Python tick raises its error on this period
            python_period(self.done)
        if code == COMMAND_NOT_FINITE:  # World.step raises its error on this command
            self.world.step(self.drive.q_cmd, self.qd_cmd)
        if code in (TICK_NOT_FINITE, COMMAND_NOT_FINITE):
            raise RuntimeError(f"the compiled loop handed back period {self.done} (code {code}), "
                               "which Python then ran without an error")  # fmt: skip
        return self.done - 1, code == FALLEN

    def _give(self, k: int) -> None:
        """The world's bookkeeping to the C, which starts at period ``k``."""
        lay, world = native.MUJOCO_LOOP, self.world
        self._N[lay.next] = k
        self._N[lay.step_count] = world._step_count
        self._N[lay.servo_reset] = world._servo_reset
        self._D[lay.tau : lay.tau + N_JOINTS] = world._tau

    def _take(self, k: int) -> None:
        """The world's bookkeeping back from the C, after it ran from period ``k``: as
        ``MujocoWorld._advance`` leaves it."""
        lay, world = native.MUJOCO_LOOP, self.world
        world._servo_reset = bool(self._N[lay.servo_reset])
        if self.done == k:
            return
        world._periods_done(int(self._N[lay.step_count]), self.drive.q_cmd.copy(),
                            self._D[lay.tau : lay.tau + N_JOINTS].copy())  # fmt: skip


def compiled_loop(world, drive, tick, rows: np.ndarray, hold: np.ndarray, log,
                  tracked_com: bool, cos_max_tilt: float,
                  min_height: float) -> CompiledLoop | None:  # fmt: skip
    """A :class:`CompiledLoop` for this case phase, or ``None`` where a part has no compiled
    form (the module's docstring) and the Python loop is to run.

    Args:
        world: the case's world (any engine; a loop only for a :class:`MujocoWorld`).
        drive: its :class:`wbj.simulation.Drive`, prepared.
        tick: the case's controller tick (:func:`wbj.simulation.world_tick`).
        rows: (n, 6) the tracked point's reference per sample, position [m] and velocity [m/s].
        hold: (6,) the other task's held reference.
        log: the :class:`wbj.simulation.RunLog` of ``n`` samples the loop writes.
        tracked_com: the rows are the COM's (else the swing foot's).
        cos_max_tilt: [-] the fall test's cos of the largest tilt.
        min_height: [m] the fall test's lowest body height.
    """
    if getattr(world, "engine", None) != "mujoco" or native.mujoco_loop() is None:
        return None
    if world._adv is None or world._native is None:  # the world's period, its state read
        return None
    if world.terrain is not None or type(tick) is not Tick or tick._f.library is None:
        return None
    if drive._native is None or drive._kin_native.library is None:
        return None
    return CompiledLoop(world, drive, tick, rows, hold, log, tracked_com, cos_max_tilt,
                        min_height)  # fmt: skip
