"""The PyBullet world reads each physics step's contacts once (``World._classify``) and shares
its fresh per-period arrays with the measured state: check that neither shortcut changes what a
state holds."""

from __future__ import annotations

import numpy as np
import pytest

from wbj import model
from wbj.locomotion import make_terrain
from wbj.sim import World

FIELDS = ("x_b", "R_b", "v_b", "omega_b", "q_a", "qd_a", "tau", "foot_world", "contact_force",
          "contact_point", "in_contact")  # fmt: skip


def _fields(state) -> dict[str, np.ndarray]:
    return {name: np.array(getattr(state, name)) for name in FIELDS}


def _same(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> bool:
    return all(np.array_equal(a[k], b[k]) for k in FIELDS)


@pytest.mark.parametrize("terrain", [None, "rough"])
def test_state_equals_a_fresh_read_of_the_same_step(terrain):
    """The state built from the contacts classified during the step is bitwise the state read
    afresh (foot centres and contacts recomputed from PyBullet) after the same step."""
    ground = make_terrain("rough", 1, None) if terrain else None
    with World(terrain=ground) as world:
        world.reset()
        q = model.Q_NOMINAL.copy()
        q[2] += 0.05  # a knee bent a little: the body moves, the feet press and slide
        checked = 0
        for k in range(300):
            world.step(q, np.zeros(model.N_JOINTS))
            if k % 50 == 49:
                cached = world.state()
                world._classified = None  # forget the step's classification: read it again
                fresh = world._read_state()
                assert _same(_fields(cached), _fields(fresh))
                assert cached.non_foot_contact == fresh.non_foot_contact
                assert cached.body_height == fresh.body_height
                assert cached.in_contact.any()
                checked += 1
        assert checked == 6


def test_a_state_keeps_its_values_after_later_steps():
    """The state shares the world's per-period arrays (joint angles, velocities, torques): they
    are read-only, and later steps replace them instead of writing into them."""
    with World() as world:
        world.reset()
        world.settle(0.05)
        state = world.state()
        before = _fields(state)
        for name in FIELDS:
            assert not getattr(state, name).flags.writeable
        q = model.Q_NOMINAL + 0.05
        for _ in range(20):
            world.step(q, np.zeros(model.N_JOINTS))
        assert _same(before, _fields(state))
        assert not np.array_equal(world.state().q_a, state.q_a)  # the joints did move


def test_step_still_rejects_bad_commands():
    with World() as world:
        with pytest.raises(ValueError, match="shape"):
            world.step(np.zeros(11), np.zeros(model.N_JOINTS))
        bad = np.zeros(model.N_JOINTS)
        bad[4] = np.nan
        with pytest.raises(ValueError, match="finite"):
            world.step(model.Q_NOMINAL, bad)
        bad[4] = np.inf
        with pytest.raises(ValueError, match=model.JOINT_NAMES[4]):
            world.step(bad, np.zeros(model.N_JOINTS))
