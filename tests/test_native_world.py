"""The PyBullet world's compiled state read (``wbj/native/pybullet_state.c``) against its Python
form (``World._advance``, ``_classify``, ``_read_state``): every field of every measured state
bitwise equal, step by step, on flat ground, on rough blocks (feet in the air over a block's
top), through a fall (body and shin contacts), and with two physics steps per period.

Bitwise, between two code paths, on purpose: both are the same IEEE-754 double operations in the
same order (the C compiled without fused multiply-add, :data:`wbj.native.FLAGS`), with no
library call whose result could depend on the CPU, so they agree on any x86-64 machine; a run
reproduced from the committed tables depends on it."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pybullet as pb
import pytest

from wbj import model, native
from wbj.locomotion import make_terrain
from wbj.sim import World
from wbj.sim.config import DEFAULT_CONFIG

pytestmark = pytest.mark.skipif(native.pybullet_state() is None, reason="no C compiler")

FIELDS = ("t", "x_b", "R_b", "v_b", "omega_b", "q_a", "qd_a", "tau", "foot_world",
          "contact_force", "contact_point", "in_contact", "non_foot_contact",
          "body_height")  # fmt: skip


def _assert_same_state(a, b, where: str) -> None:
    for name in FIELDS:
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert x.dtype == y.dtype and x.shape == y.shape, (where, name)
        assert np.array_equal(x, y), (where, name, x, y)
        assert np.array_equal(np.signbit(x), np.signbit(y)) if x.dtype.kind == "f" else True


def _commands(n: int, seed: int, amplitude: float) -> list[np.ndarray]:
    """``n`` servo commands wandering about the standing posture by up to ``amplitude`` [rad]."""
    rng = np.random.default_rng(seed)
    walk = np.cumsum(rng.normal(scale=amplitude / 20, size=(n, model.N_JOINTS)), axis=0)
    return list(model.Q_NOMINAL + np.clip(walk, -amplitude, amplitude))


def _step_twins(fast, slow, amplitude: float, n: int = 600, seed: int = 5) -> tuple[bool, bool]:
    """Reset both worlds and step them with the same ``n`` commands, every state compared;
    whether a foot was ever in the air, and whether a non-foot contact was ever seen."""
    _assert_same_state(fast.reset(), slow.reset(), "reset")
    seen_air = seen_non_foot = False
    zero = np.zeros(model.N_JOINTS)
    for k, q in enumerate(_commands(n, seed, amplitude)):
        fast.step(q, zero)
        slow.step(q, zero)
        a, b = fast.state(), slow.state()
        _assert_same_state(a, b, f"step {k}")
        seen_air |= not a.in_contact.all()
        seen_non_foot |= a.non_foot_contact
    return seen_air, seen_non_foot


def _twin_worlds(config=DEFAULT_CONFIG, terrain=None) -> tuple[World, World]:
    fast = World(config, terrain=terrain)
    with native.disabled():
        slow = World(config, terrain=terrain)
    assert fast._native is not None and slow._native is None
    return fast, slow


@pytest.mark.parametrize(
    ("terrain", "amplitude", "substeps"),
    [(None, 0.3, 1), ("rough", 0.6, 1), (None, 1.2, 1), (None, 0.3, 2)],
    ids=["flat", "rough", "fall", "two-substeps"],
)
def test_native_states_are_bitwise_the_python_states(terrain, amplitude, substeps):
    config = replace(DEFAULT_CONFIG, servo_substeps=substeps)
    ground = make_terrain("rough", 2, None) if terrain else None
    fast, slow = _twin_worlds(config, ground)
    with fast, slow:
        seen_air, seen_non_foot = _step_twins(fast, slow, amplitude)
    assert seen_air  # a foot left the ground: the airborne point (and the terrain's height)
    if amplitude > 1.0:
        assert seen_non_foot  # the fall: other links on the ground


def test_native_states_are_read_only_and_kept():
    """A state's arrays cannot be written, and a later step does not change them."""
    with World() as world:
        world.reset()
        q = model.Q_NOMINAL + 0.05
        world.step(q, np.zeros(model.N_JOINTS))
        state = world.state()
        kept = {name: np.array(getattr(state, name)) for name in FIELDS}
        for name in FIELDS:
            value = getattr(state, name)
            if isinstance(value, np.ndarray):
                with pytest.raises(ValueError, match="read-only"):
                    value[...] = 0
        for _ in range(20):
            world.step(q, np.zeros(model.N_JOINTS))
        for name in FIELDS:
            assert np.array_equal(np.asarray(getattr(state, name)), kept[name]), name


def test_the_rotation_is_pybullets():
    """Bullet's quaternion-to-matrix (``btMatrix3x3::setRotation``) replicated in C: bitwise
    PyBullet's on unit, near-identity and unnormalised quaternions."""
    with World() as world:
        rng = np.random.default_rng(11)
        lay = native.PYBULLET_STATE
        for i in range(3000):
            quat = rng.normal(size=4)
            if i % 3 == 0:
                quat = quat * 1e-3 + np.array([0.0, 0.0, 0.0, 1.0])
            elif i % 3 == 1:
                quat /= np.linalg.norm(quat)
            quat = tuple(quat.tolist())
            world._native.base((0.0, 0.0, 0.0), quat, (0.0,) * 3, (0.0,) * 3, world._io)
            r_b = world._s[lay.r_b : lay.r_b + 9]
            assert np.array_equal(r_b, pb.getMatrixFromQuaternion(quat)), quat


def test_a_malformed_tuple_raises_instead_of_crashing():
    with World() as world:
        nat, io = world._native, world._io
        with pytest.raises(TypeError):
            nat.base((0.0, 0.0, "x"), (0.0, 0.0, 0.0, 1.0), (0.0,) * 3, (0.0,) * 3, io)
        with pytest.raises(SystemError):  # PyTuple_GetItem on a list
            nat.joints([(0.0, 0.0, (), 0.0)] * 12, io, 1)
        with pytest.raises(IndexError):
            nat.joints(((0.0, 0.0),) * 12, io, 1)


def test_the_python_form_is_used_where_native_is_off(monkeypatch):
    monkeypatch.setenv("WBJ_NATIVE", "0")
    assert native.pybullet_state() is None and native.drive() is None
    with World() as world:
        assert world._native is None
    monkeypatch.delenv("WBJ_NATIVE")
    with native.disabled():
        assert native.pybullet_state() is None
    assert native.pybullet_state() is not None


# ---------------------------------------------------------------------------------- MuJoCo
def _twin_mujoco(terrain=None, **params):
    from wbj.sim import MujocoWorld
    from wbj.sim.mujoco_params import DEFAULT_MUJOCO

    mj = replace(DEFAULT_MUJOCO, **params)
    fast = MujocoWorld(DEFAULT_CONFIG, terrain=terrain, params=mj)
    with native.disabled():
        slow = MujocoWorld(DEFAULT_CONFIG, terrain=terrain, params=mj)
    return fast, slow


@pytest.mark.skipif(native.mujoco_state() is None, reason="no C compiler or MuJoCo headers")
@pytest.mark.parametrize(
    ("terrain", "amplitude"), [(None, 0.3), ("rough", 0.6), (None, 1.2)],
    ids=["flat", "rough", "fall"],
)  # fmt: skip
def test_native_mujoco_states_are_bitwise_the_python_states(terrain, amplitude):
    ground = make_terrain("rough", 2, None) if terrain else None
    fast, slow = _twin_mujoco(terrain=ground)
    assert fast._native is not None and slow._native is None
    with fast, slow:
        seen_air, seen_non_foot = _step_twins(fast, slow, amplitude)
        fast.fix_base(0.4)  # a recompiled model: the compiled read follows the new data
        slow.fix_base(0.4)
        zero = np.zeros(model.N_JOINTS)
        for q in _commands(50, 6, amplitude):
            fast.step(q, zero)
            slow.step(q, zero)
            _assert_same_state(fast.state(), slow.state(), "fixed base")
    assert seen_air
    if amplitude > 1.0:
        assert seen_non_foot


@pytest.mark.skipif(native.mujoco_state() is None, reason="no C compiler or MuJoCo headers")
def test_the_pyramidal_cone_keeps_the_python_read():
    fast, slow = _twin_mujoco(cone="pyramidal")
    with fast, slow:
        assert fast._native is None
