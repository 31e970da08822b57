"""Bad input gets a clear ``ValueError``; near a singularity the answer stays bounded."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wbj import jacobians, kinematics
from wbj.controllers import CONTROLLERS, make_tick
from wbj.model import LEGS, Q_NOMINAL

R = np.eye(3)
STANCE3 = ("FL", "BL", "BR")
JACOBIANS = (jacobians.cob, jacobians.angular, jacobians.com)

bad_shapes = (
    st.lists(st.integers(0, 14), min_size=0, max_size=3)
    .map(tuple)
    .filter(lambda s: s not in ((12,), (3, 3)))
)
non_finite = st.sampled_from([np.nan, np.inf, -np.inf])


@settings(max_examples=50, deadline=None)
@given(shape=bad_shapes)
def test_wrong_q_a_shape(shape):
    q = np.zeros(shape)
    for f in (kinematics.feet_body, kinematics.com_body):
        with pytest.raises(ValueError, match="q_a must have shape"):
            f(q)
    for f in JACOBIANS:
        with pytest.raises(ValueError, match="q_a must have shape"):
            f(R, q, STANCE3)


@settings(max_examples=50, deadline=None)
@given(index=st.integers(0, 11), value=non_finite)
def test_non_finite_q_a(index, value):
    q = Q_NOMINAL.copy()
    q[index] = value
    with pytest.raises(ValueError, match="q_a must be finite"):
        kinematics.feet_body(q)
    with pytest.raises(ValueError, match="q_a must be finite"):
        jacobians.com(R, q, STANCE3)


@settings(max_examples=30, deadline=None)
@given(index=st.integers(0, 8), value=non_finite)
def test_non_finite_rotation(index, value):
    Rb = np.eye(3)
    Rb.flat[index] = value
    with pytest.raises(ValueError, match="R_b must be finite"):
        jacobians.cob(Rb, Q_NOMINAL, STANCE3)


@settings(max_examples=30, deadline=None)
@given(scale=st.floats(1.1, 10.0))
def test_not_a_rotation(scale):
    with pytest.raises(ValueError, match="rotation matrix"):
        jacobians.cob(scale * np.eye(3), Q_NOMINAL, STANCE3)


@settings(max_examples=50, deadline=None)
@given(stance=st.lists(st.sampled_from(LEGS), min_size=0, max_size=2, unique=True))
def test_fewer_than_three_stance_feet(stance):
    for f in JACOBIANS:
        with pytest.raises(ValueError, match="at least three stance feet"):
            f(R, Q_NOMINAL, stance)


@settings(max_examples=50, deadline=None)
@given(name=st.text(min_size=0, max_size=4).filter(lambda s: s not in LEGS))
def test_unknown_leg(name):
    with pytest.raises(ValueError, match="unknown leg"):
        jacobians.cob(R, Q_NOMINAL, ("FL", "BL", name))
    with pytest.raises(ValueError, match="unknown leg"):
        jacobians.swing_foot(R, Q_NOMINAL, STANCE3, name)


def test_repeated_leg_and_string_stance():
    with pytest.raises(ValueError, match="repeated leg"):
        jacobians.cob(R, Q_NOMINAL, ("FL", "FL", "BR"))
    with pytest.raises(ValueError, match="sequence of leg names"):
        jacobians.cob(R, Q_NOMINAL, "FLBLBR")


def test_swing_foot_must_not_be_a_stance_leg():
    with pytest.raises(ValueError, match="stance leg"):
        jacobians.swing_foot(R, Q_NOMINAL, STANCE3, "FL")
    with pytest.raises(ValueError, match="stance leg"):
        jacobians.swing_foot(R, Q_NOMINAL, LEGS, "FR")


def _tick_args():
    return (np.array([0, 0, 0.146]), np.eye(3), Q_NOMINAL.copy(), np.zeros(6), np.zeros(6))


@pytest.mark.parametrize("controller", CONTROLLERS)
@settings(max_examples=20, deadline=None)
@given(which=st.integers(0, 4), value=non_finite, data=st.data())
def test_tick_rejects_non_finite(controller, which, value, data):
    tick = make_tick(controller, STANCE3)
    args = list(_tick_args())
    flat = args[which].reshape(-1)
    flat[data.draw(st.integers(0, flat.size - 1))] = value
    names = ("x_b", "R_b", "q_a", "com_ref", "swing_ref")
    with pytest.raises(ValueError, match=f"{names[which]} must be finite"):
        tick(*args)


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_tick_rejects_wrong_shapes(controller):
    tick = make_tick(controller, LEGS)
    args = list(_tick_args())
    args[2] = Q_NOMINAL[:11]
    with pytest.raises(ValueError, match="q_a must have shape"):
        tick(*args)
    args = list(_tick_args())
    args[3] = 0.0
    with pytest.raises(ValueError, match="com_ref must have shape"):
        tick(*args)


def test_unknown_controller():
    with pytest.raises(ValueError, match="unknown controller"):
        make_tick("magic", STANCE3)


@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("knee", [0.0, 1e-9, 1e-4])
def test_tick_bounded_at_a_straight_knee(controller, knee):
    """A straight knee makes J_leg singular; the damped pseudo-inverses keep q'_a bounded."""
    q = Q_NOMINAL.copy()
    q[1], q[2] = 0.0, knee  # FL: leg straight down, knee straight
    x_b, R_b, _, com_ref, swing_ref = _tick_args()
    com_ref[3:] = [0.05, 0.0, 0.0]  # 5 cm/s COM command
    out = make_tick(controller, LEGS)(x_b, R_b, q, com_ref, swing_ref)
    assert np.all(np.isfinite(out.qd_a))
    assert np.abs(out.qd_a).max() < 1e3  # [rad/s] bounded: ‖J⁺‖ ≤ 1 / (2 lam)


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_packed_fast_path_equals_the_call(controller):
    from wbj.controllers.tick import pack, unpack

    tick = make_tick(controller, STANCE3)
    args = _tick_args()
    args[3][3:] = [0.05, 0.0, 0.0]
    packed = pack(*args)
    np.testing.assert_array_equal(tick.packed(packed), tick(*args).qd_a)
    for got, want in zip(unpack(packed), args, strict=True):
        np.testing.assert_array_equal(got, want)
    bad = packed.copy()
    bad[12] = np.nan
    with pytest.raises(ValueError, match="q_a must be finite"):
        tick.packed(bad)
    with pytest.raises(ValueError, match="packed tick input must have shape"):
        unpack(packed[:30])
