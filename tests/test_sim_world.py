"""World behaviour: standing still, determinism, contact forces, input validation, images."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest

from wbj import model
from wbj.sim import MeasuredState, World

ZERO = np.zeros(model.N_JOINTS)


@pytest.fixture(scope="module")
def world():
    with World() as w:
        yield w


def _finite(state: MeasuredState) -> bool:
    arrays = [state.x_b, state.R_b, state.v_b, state.omega_b, state.q_a, state.qd_a, state.tau,
              state.foot_world, state.contact_force, state.contact_point]  # fmt: skip
    return all(np.all(np.isfinite(a)) for a in arrays)


def test_reset_feet_just_touch(world: World) -> None:
    s = world.reset()
    assert np.isclose(s.foot_world[:, 2].min(), world.config.foot_radius, atol=1e-9)
    assert np.allclose(s.R_b, np.eye(3)) and np.allclose(s.v_b, 0) and s.t == 0.0
    assert np.allclose(s.q_a, model.Q_NOMINAL)
    assert _finite(s)


def test_standing_still_for_five_seconds(world: World) -> None:
    world.reset()
    s0 = world.settle(0.5)
    assert s0.in_contact.all() and not s0.non_foot_contact
    # Standing load: the ground carries the robot's weight; ~1 mm penetration per foot.
    assert np.isclose(s0.contact_force[:, 2].sum(), model.TOTAL_MASS * 9.81, rtol=1e-3)
    penetration = world.config.foot_radius - s0.foot_world[:, 2]
    assert np.all((penetration > 0.5e-3) & (penetration < 1.5e-3))
    worst_body, worst_foot = 0.0, 0.0
    for _ in range(5000):
        world.step(model.Q_NOMINAL, ZERO)
        s = world.state()
        assert s.in_contact.all() and not s.non_foot_contact
        worst_body = max(worst_body, float(np.linalg.norm(s.x_b - s0.x_b)))
        worst_foot = max(worst_foot, float(np.abs(s.contact_point - s0.contact_point).max()))
    assert worst_body < 1e-3
    assert worst_foot < 1e-3
    assert abs(s.t - s0.t - 5.0) < 1e-9
    assert _finite(s)


def test_friction_opposes_a_push(world: World) -> None:
    """Sign of the friction forces: a steady sideways push on the body is balanced by them."""
    world.reset()
    world.settle(0.3)
    push = np.array([1.0, -2.0, 0.0])  # [N] world axes, well inside the friction cone
    for _ in range(1500):  # the body sways (x, ~0.6 s period, decaying) before it settles
        pb.applyExternalForce(world.robot, -1, push.tolist(), [0, 0, 0], pb.LINK_FRAME,
                              physicsClientId=world.client)  # fmt: skip
        world.step(model.Q_NOMINAL, ZERO)
    s = world.state()
    total = s.contact_force.sum(axis=0)
    assert np.allclose(total[:2], -push[:2], atol=0.02)
    assert s.in_contact.all()


def test_determinism() -> None:
    rng = np.random.default_rng(0)
    commands = model.Q_NOMINAL + 0.05 * rng.standard_normal((300, model.N_JOINTS))
    states = []
    for _ in range(2):
        with World() as w:
            w.settle(0.1)
            for q in commands:
                w.step(q, ZERO)
            states.append(w.state())
    a, b = states
    for field in ("x_b", "R_b", "v_b", "omega_b", "q_a", "qd_a", "tau", "foot_world",
                  "contact_force", "contact_point", "in_contact"):  # fmt: skip
        assert np.array_equal(getattr(a, field), getattr(b, field)), field


def test_two_worlds_in_one_process_are_independent() -> None:
    with World() as w1, World() as w2:
        q = model.Q_NOMINAL.copy()
        q[2] += 0.2
        for _ in range(50):
            w1.step(q, ZERO)
            w2.step(model.Q_NOMINAL, ZERO)
        assert not np.array_equal(w1.state().q_a, w2.state().q_a)
        assert w1.client != w2.client


@pytest.mark.parametrize(
    ("q", "qd", "match"),
    [
        (np.zeros(11), ZERO, r"q_cmd must have shape \(12,\)"),
        (np.zeros((12, 1)), ZERO, r"q_cmd must have shape"),
        (model.Q_NOMINAL, np.zeros(13), r"qd_cmd must have shape"),
        (np.r_[np.nan, np.zeros(11)], ZERO, r"q_cmd must be finite.*FL_hip_roll"),
        (model.Q_NOMINAL, np.r_[np.zeros(5), np.inf, np.zeros(6)], r"qd_cmd must be finite.*FR_kn"),
    ],
)
def test_step_rejects_bad_input(world: World, q, qd, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        world.step(q, qd)


def test_the_command_check_tells_finite_from_not_on_its_fast_path(world: World) -> None:
    """A float64 (12,) command is finite when its sum is; a sum that overflows (every entry
    finite) or is NaN (infinities of both signs, a NaN) is told apart entry by entry."""
    world.settle(0.0, q_hold=np.full(12, 1e308))  # [rad] finite, its sum overflows: accepted
    for bad in (np.r_[np.inf, -np.inf, np.zeros(10)], np.r_[np.zeros(11), np.nan]):
        with pytest.raises(ValueError, match="q_hold must be finite"):
            world.settle(0.0, q_hold=bad)


def test_the_world_holds_a_copy_of_the_command() -> None:
    with World() as w:
        held = model.Q_NOMINAL.copy()
        w.step(held, ZERO)
        held[0] += 1.0  # [rad] the caller's array changes after the step
        assert w.snapshot().q_hold == tuple(model.Q_NOMINAL)


def test_state_is_read_only(world: World) -> None:
    s = world.state()
    with pytest.raises(ValueError):
        s.q_a[0] = 1.0


def test_render_shows_robot_and_highlight(world: World) -> None:
    world.reset()
    img = world.render(160, 120, highlight_leg="FR")
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    red = (img[:, :, 0] > 180) & (img[:, :, 1] < 80) & (img[:, :, 2] < 80)
    assert red.sum() > 10  # the highlighted leg is visible
    plain = world.render(160, 120)
    assert not ((plain[:, :, 0] > 180) & (plain[:, :, 1] < 80) & (plain[:, :, 2] < 80)).any()
    assert img.std() > 10  # not a blank image


def test_snapshot_restores_the_state_in_another_world() -> None:
    """A planning world restored from a snapshot continues like the original, to the contact
    solver's tolerance: its warm start and the friction anchors (re-made at the restored contact
    points) are not carried over. Measured after 50 ms: body 1e-5 m, joints 1.3e-4 rad."""
    with World() as a, World() as b:
        a.reset()
        a.settle(0.3)
        q_cmd = model.Q_NOMINAL.copy()
        q_cmd[model.JOINT_NAMES.index("FL_hip_pitch")] += 0.02
        for _ in range(20):
            a.step(q_cmd, ZERO)
        snap = a.snapshot()
        sb = b.restore(snap)
        sa = a.state()
        assert np.allclose(sb.x_b, sa.x_b) and np.allclose(sb.q_a, sa.q_a) and sb.t == sa.t
        for _ in range(50):
            a.step(q_cmd, ZERO)
            b.step(q_cmd, ZERO)
        assert np.abs(a.state().x_b - b.state().x_b).max() < 1e-4
        assert np.abs(a.state().q_a - b.state().q_a).max() < 5e-4
        assert b.state().in_contact.all()
