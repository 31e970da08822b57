"""wbj's contract API (generated code) against the independent Pinocchio + numpy reference.

Feet and COM must agree to 1e-12, the Jacobians of eq. 10–16 and the controller ticks to 1e-9,
on 100 seeded states (joints inside the limits, body rotated up to 30°) and every stance set.

The contract API (``wbj.kinematics``, ``wbj.jacobians``, ``wbj.controllers.make_tick``) is being
written alongside this file. Until a piece of it exists, the tests that need it are reported as
*xfail* (strict, and only for an ``ImportError``/``AttributeError``), never silently skipped;
once it lands they run as ordinary tests.
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest

from wbj.controllers.gains import ControllerGains
from wbj.model import LEGS, STANCE_SETS
from wbj.reference import control_law as cl
from wbj.reference.pinocchio_model import default_model
from wbj.reference.sampling import random_states

N_STATES = 100
TOL_FK = 1e-12  # [m]
TOL_JAC = 1e-9  # [m/rad], [rad/rad]
TOL_TICK = 1e-9  # [rad/s], [m]
STATES = random_states(N_STATES, seed=31337)
IDS = ["-".join(s) for s in STANCE_SETS]


def _has(module: str, *names: str) -> bool:
    try:
        mod = importlib.import_module(module)
    except ImportError:
        return False
    return all(hasattr(mod, name) for name in names)


_KIN = _has("wbj.kinematics", "feet_body", "com_body") and _has(
    "wbj.jacobians", "cob", "angular", "com", "swing_foot"
)
_TICK = _has("wbj.controllers", "make_tick")
needs_kinematics = pytest.mark.xfail(
    not _KIN,
    reason="wbj.kinematics / wbj.jacobians contract API not there yet",
    raises=(ImportError, AttributeError),
    strict=True,
)
needs_tick = pytest.mark.xfail(
    not _TICK,
    reason="wbj.controllers.make_tick not there yet",
    raises=(ImportError, AttributeError),
    strict=True,
)


def _swing(stance: tuple[str, ...]) -> str | None:
    rest = [leg for leg in LEGS if leg not in stance]
    return rest[0] if rest else None


@needs_kinematics
def test_feet_and_com_body():
    from wbj import kinematics

    robot = default_model()
    for st in STATES:
        kin = robot.body_kinematics(st.q_a)
        feet = np.asarray(kinematics.feet_body(st.q_a))
        com = np.asarray(kinematics.com_body(st.q_a))
        assert feet.shape == (4, 3) and com.shape == (3,)
        assert np.abs(feet - kin.feet).max() <= TOL_FK
        assert np.abs(com - kin.com).max() <= TOL_FK


@needs_kinematics
@pytest.mark.parametrize("stance", STANCE_SETS, ids=IDS)
def test_whole_body_jacobians(stance):
    from wbj import jacobians

    robot = default_model()
    swing = _swing(stance)
    for st in STATES:
        ref = cl.whole_body_jacobians(st.R_b, robot.body_kinematics(st.q_a), stance)
        pairs = {
            "cob (eq. 10)": (jacobians.cob(st.R_b, st.q_a, stance), ref.cob),
            "angular (eq. 12)": (jacobians.angular(st.R_b, st.q_a, stance), ref.angular),
            "com (eq. 14)": (jacobians.com(st.R_b, st.q_a, stance), ref.com),
        }
        if swing is not None:
            pairs["swing_foot (eq. 16)"] = (
                jacobians.swing_foot(st.R_b, st.q_a, stance, swing),
                ref.swing,
            )
        for name, (got, want) in pairs.items():
            got = np.asarray(got)
            assert got.shape == (3, 12), name
            err = float(np.abs(got - want).max())
            assert err <= TOL_JAC, f"{name}: |wbj - reference| = {err:.3e} at q_a={st.q_a}"


@needs_tick
@pytest.mark.parametrize("controller", cl.CONTROLLERS)
@pytest.mark.parametrize("stance", STANCE_SETS, ids=IDS)
def test_ticks(controller, stance):
    from wbj.controllers import make_tick

    gains = ControllerGains()
    tick = make_tick(controller, stance, gains=gains)
    for st in STATES:
        got = call_tick(tick, st, stance)
        want = cl.reference_tick(
            controller,
            stance,
            st.x_b,
            st.R_b,
            st.q_a,
            st.com_ref,
            st.swing_ref(stance),
            st.R_ref,
            st.q_0,
            gains=gains,
        )
        for field in ("qd_a", "com_world", "swing_world"):
            g = np.asarray(getattr(got, field))
            w = getattr(want, field)
            assert g.shape == w.shape, field
            err = float(np.abs(g - w).max())
            assert err <= TOL_TICK, f"{controller} {stance} {field}: error {err:.3e}"


def call_tick(tick, st, stance):
    """wbj's tick takes ``(x_b, R_b, q_a, com_ref, swing_ref)``; ``R_ref`` and ``q_0`` are set with
    ``set_reference`` (or passed in the call by an API that takes all seven inputs)."""
    if hasattr(tick, "set_reference"):
        tick.set_reference(st.R_ref, st.q_0)
        return tick(st.x_b, st.R_b, st.q_a, st.com_ref, st.swing_ref(stance))
    return tick(st.x_b, st.R_b, st.q_a, st.com_ref, st.swing_ref(stance), st.R_ref, st.q_0)
