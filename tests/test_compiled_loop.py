"""The case phase's compiled loop on MuJoCo (``wbj/native/mujoco_loop.c``, :mod:`wbj.compiled_loop`)
against the Python loop (:func:`wbj.simulation.case_phase` with :func:`wbj.native.disabled`).

Bitwise, between two code paths, on purpose: the C does the Python loop's IEEE-754 double
operations in the same order (compiled without fused multiply-add, :data:`wbj.native.FLAGS`),
calls the same compiled generated code for the tick and the kinematics, and the same MuJoCo C
functions, so the two agree on any x86-64 machine; the committed MuJoCo tables depend on it.
The paths the C hands back to Python (a non-finite tick or command, the re-anchoring's SVD
fallback) are forced here, as healthy runs never take them."""

from __future__ import annotations

import pickle
from dataclasses import replace

import numpy as np
import pytest

from wbj import compiled_loop as compiled_module
from wbj import native, simulation
from wbj.cases import paper_case
from wbj.controllers import DEFAULT_GAINS
from wbj.locomotion import make_terrain
from wbj.protocol import DEFAULT_PROTOCOL
from wbj.robots import load
from wbj.sim import make_world
from wbj.sim.config import DEFAULT_CONFIG
from wbj.simulation import case_phase, prepare, run, world_tick

pytestmark = pytest.mark.skipif(native.mujoco_loop() is None, reason="no C compiler")

SNAPSHOTS = dict(snapshot_times=(0.25, 1.0), snapshot_size=(48, 36), snapshot_at_fall=True)


@pytest.fixture
def loops(monkeypatch):
    """Every compiled loop the case phases of the test make (``None`` where none is made)."""
    made = []
    original = simulation.compiled_loop

    def spy(*args, **kwargs):
        loop = original(*args, **kwargs)
        made.append(loop)
        return loop

    monkeypatch.setattr(simulation, "compiled_loop", spy)
    return made


def _python_run(*args, **kwargs):
    with native.disabled():
        return run(*args, **kwargs)


def _same(a, b) -> bool:
    return pickle.dumps(a) == pickle.dumps(b)


@pytest.mark.parametrize(
    ("robot", "case", "controller", "saturates", "falls"),
    [(None, 3, "hybrid", False, False), (None, 3, "centering", True, False),
     (None, 4, "centering", True, True), ("a1", 1, "centering", True, True),
     ("solo12", 2, "partial-ik", False, False)],
)  # fmt: skip
def test_a_run_is_bitwise_the_python_loops(loops, robot, case, controller, saturates, falls):
    """The whole result (every logged array, the fall, the contact events) and the snapshots
    (at given times and at the fall), with the compiled loop (the preparation's too) and with
    the Python loop; runs whose servos saturate (the active set's retaken steps, in C) and that
    fall (the stop after the fall)."""
    rob = load(robot) if robot else None
    the_case = paper_case(case, robot=rob)
    fast = run(the_case, controller, engine="mujoco", robot=rob, **SNAPSHOTS)
    # the compiled loop ran the case phase, and the preparation's shift and lift (three feet)
    assert len(loops) == (1 if the_case.swing_leg is None else 3)
    assert all(loop is not None for loop in loops)
    slow = _python_run(the_case, controller, engine="mujoco", robot=rob, **SNAPSHOTS)
    assert _same(fast.result, slow.result)
    assert fast.snapshots.keys() == slow.snapshots.keys()
    assert all(np.array_equal(fast.snapshots[t], slow.snapshots[t]) for t in fast.snapshots)
    limit = np.array(fast.result.torque_limit)
    assert bool((np.abs(fast.result.tau) >= limit).any()) is saturates
    assert (fast.result.fall_time is not None) is falls


def _phase(robot=None, controller: str = "centering"):
    """A MuJoCo world and drive prepared for case 3, run through its case phase; the world,
    still open, the drive and the result."""
    rob = load(robot) if robot else None
    world = make_world(engine="mujoco", robot=rob)
    the_case = paper_case(3, robot=rob)
    protocol = simulation.robot_protocol(DEFAULT_PROTOCOL, rob)
    drive = prepare(world, the_case, protocol, DEFAULT_GAINS)
    result = case_phase(world, drive, the_case, controller, DEFAULT_GAINS, protocol).result
    return world, drive, result


def test_the_world_after_the_loop_is_the_python_loops():
    """After the case phase, the world and drive are as the Python loop leaves them: the same
    measured state, snapshot, torque, held command and servo flags, and the next period the
    same."""
    fast_world, fast_drive, fast = _phase()
    with native.disabled():
        slow_world, slow_drive, slow = _phase()
    try:
        assert _same(fast, slow)
        assert fast_world.snapshot() == slow_world.snapshot()
        a, b = fast_world.state(), slow_world.state()
        for name in ("x_b", "R_b", "v_b", "omega_b", "q_a", "qd_a", "tau", "foot_world",
                     "contact_force", "contact_point", "in_contact"):  # fmt: skip
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
        assert (a.t, a.non_foot_contact, a.body_height) == (b.t, b.non_foot_contact,
                                                            b.body_height)  # fmt: skip
        assert fast_world._servo_reset == slow_world._servo_reset
        assert np.array_equal(fast_drive.q_cmd, slow_drive.q_cmd)
        qd = np.full(12, 0.01)
        fast_world.step(fast_drive.q_cmd, qd)
        slow_world.step(slow_drive.q_cmd, qd)
        assert np.array_equal(fast_world.state().q_a, slow_world.state().q_a)
    finally:
        fast_world.close()
        slow_world.close()


def _patched_run(monkeypatch, before_first_run) -> list:
    """Make every compiled loop call ``before_first_run(loop)`` before its first :meth:`run`;
    the list the loops made are put in."""
    original = simulation.compiled_loop
    made = []

    def patched(*args, **kwargs):
        loop = original(*args, **kwargs)
        assert loop is not None
        first = loop.run
        calls = []

        def run_once_patched(k_start, k_end, report_fall):
            if not calls:
                before_first_run(loop)
            calls.append(k_start)
            return first(k_start, k_end, report_fall)

        loop.run = run_once_patched
        made.append(loop)
        return loop

    monkeypatch.setattr(simulation, "compiled_loop", patched)
    return made


def test_a_reanchoring_handed_to_python_gives_the_same_run(monkeypatch):
    """The hand-back of the re-anchoring (as the SVD fallback does it), in each of the run's
    three loops: the C stops after the kinematics, Python re-anchors, the C ends the period;
    the run is bitwise the Python loop's."""
    handed = []
    reanchor = simulation.Drive._reanchor_python

    def counted(self):
        handed.append(1)
        return reanchor(self)

    monkeypatch.setattr(simulation.Drive, "_reanchor_python", counted)
    made = _patched_run(monkeypatch, lambda loop: loop.force_handoff(40))
    the_case = paper_case(3)
    fast = run(the_case, "hybrid", engine="mujoco").result
    assert len(made) == 3 and handed == [1] * 3  # the shift's, the lift's, the case's
    monkeypatch.undo()
    slow = _python_run(the_case, "hybrid", engine="mujoco").result
    assert _same(fast, slow)


def test_a_non_finite_tick_in_the_loop_raises_the_python_ticks_error(monkeypatch):
    def poison(loop):  # every gain NaN: the tick's output is NaN from finite inputs
        loop._tick.fast.inputs[8][:] = np.nan

    _patched_run(monkeypatch, poison)
    with pytest.raises(ValueError, match="non-finite joint velocity from finite inputs"):
        run(paper_case(3), "hybrid", engine="mujoco")


def test_a_non_finite_command_in_the_loop_raises_the_worlds_error(monkeypatch):
    def poison(loop):  # an infinite period, no limits, no re-anchoring: an infinite command
        lay, d = native.DRIVE, loop.drive._d
        loop.drive._n[lay.reanchor] = 0
        loop._N[native.MUJOCO_LOOP.reanchor] = 0
        d[lay.dt] = np.inf
        d[lay.lower : lay.lower + 12] = -np.inf
        d[lay.upper : lay.upper + 12] = np.inf
        d[lay.max_error : lay.max_error + 12] = np.inf

    _patched_run(monkeypatch, poison)
    with pytest.raises(ValueError, match="q_cmd"):
        run(paper_case(3), "hybrid", engine="mujoco")


def _loop_for(engine="mujoco", controller="hybrid", config=DEFAULT_CONFIG, terrain=None):
    the_case = paper_case(3)
    with make_world(config, engine, terrain=terrain) as world:
        drive = prepare(world, the_case, DEFAULT_PROTOCOL, DEFAULT_GAINS)
        refs = simulation.case_references(world, the_case, DEFAULT_PROTOCOL)
        tick = world_tick(world, controller, the_case.stance, DEFAULT_GAINS)
        log = simulation.RunLog(len(refs.t), world.config.torque_limit)
        rows = np.concatenate([refs.desired, refs.velocity], axis=1)
        return compiled_module.compiled_loop(world, drive, tick, rows, refs.com_hold, log,
                                             False, 0.7, 0.07)  # fmt: skip


def test_the_loop_is_made_only_where_every_part_is_compiled():
    assert _loop_for() is not None
    assert _loop_for(engine="pybullet") is None
    assert _loop_for(controller="hqp") is None  # a QP tick in Python
    assert _loop_for(config=replace(DEFAULT_CONFIG, servo="pd")) is None
    assert _loop_for(terrain=make_terrain("rough", seed=0)) is None  # the ground's height
    with native.disabled():
        assert _loop_for() is None


def test_the_timing_runs_the_compiled_loop_on_mujoco():
    """``wbj.timing.measure_period`` times the loop the runs use: the compiled one on MuJoCo."""
    from wbj.timing import measure_period

    timing = measure_period(n=40, engine="mujoco")
    assert timing.compiled
    assert np.isfinite(timing.period_us) and timing.period_us > 0
    assert not measure_period(n=20, engine="pybullet").compiled
