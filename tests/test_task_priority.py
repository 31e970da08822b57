"""``task-priority`` and ``hqp``: the stance constraint exact, each level exact when the levels
above leave it room, joint limits never crossed within one control period, bad input rejected.

Seeded numpy states (:func:`wbj.reference.sampling.random_states`: joints inside the limits, body
rotated up to 30°) and seeded random commands up to 0.5 m/s, every stance set.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wbj import jacobians as wbj_jacobians
from wbj.constrained import stance_velocity_residual
from wbj.controllers import ControllerGains, make_tick
from wbj.controllers.hqp import BOUND_MARGIN, HqpTick, velocity_bounds
from wbj.model import JOINT_LOWER, JOINT_UPPER, LEGS, STANCE_SETS
from wbj.reference import control_law as cl
from wbj.reference.pinocchio_model import default_model
from wbj.reference.sampling import random_states

STATES = random_states(40, seed=909)
IDS = ["-".join(s) for s in STANCE_SETS]
RESIDUAL_TOL = 1e-10  # [m/s] stance-foot velocity left by a contact-consistent q'_a
LEVEL_TOL = 1e-9  # [m/s] a level met exactly (undamped, well-conditioned)
HQP_TOL = 1e-5  # [rad/s] DAQP's solution against the closed form (its soft rows hold to ~1e-6)
EXACT = dataclasses.replace(ControllerGains(), sigma_sing=0.0, d_lim=1e-12)  # no damping, no limits
DT = 1e-3  # [s] control period


def _commands(rng: np.random.Generator, st, scale: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Random COM and swing-foot references (6,) each: positions near the state, velocities up to
    ``scale`` m/s per axis."""
    robot = default_model()
    com = robot.com_world(st.x_b, st.R_b, st.q_a)
    feet = robot.feet_world(st.x_b, st.R_b, st.q_a)
    com_ref = np.r_[com + rng.uniform(-0.02, 0.02, 3), rng.uniform(-scale, scale, 3)]
    swing_refs = np.hstack([feet + rng.uniform(-0.02, 0.02, (4, 3)),
                            rng.uniform(-scale, scale, (4, 3))])  # fmt: skip
    return com_ref, swing_refs


def _swing(stance) -> int | None:
    rest = [i for i, leg in enumerate(LEGS) if leg not in stance]
    return rest[0] if rest else None


def _task_commands(st, stance, com_ref, swing_ref, gains):
    robot = default_model()
    kin = robot.body_kinematics(st.q_a)
    v_com = com_ref[3:] + gains.K_com * (com_ref[:3] - (st.x_b + st.R_b @ kin.com))
    sw = _swing(stance)
    v_sw = np.zeros(3)
    if sw is not None:
        v_sw = swing_ref[3:] + gains.K_swing * (swing_ref[:3] - (st.x_b + st.R_b @ kin.feet[sw]))
    return kin, v_com, v_sw


@pytest.mark.parametrize("controller", ["task-priority", "hqp"])
@pytest.mark.parametrize("stance", STANCE_SETS, ids=IDS)
@pytest.mark.parametrize("gains", [ControllerGains(), EXACT], ids=["default", "undamped"])
def test_stance_feet_stay_fixed_for_any_command(controller, stance, gains):
    """The residual of the stance constraint is below 1e-10 m/s, joint-limit zone included."""
    rng = np.random.default_rng(hash((controller, stance)) % 2**32)
    tick = make_tick(controller, stance, gains=gains)
    for st in STATES:
        com_ref, swing_refs = _commands(rng, st)
        swing_ref = swing_refs[_swing(stance)] if _swing(stance) is not None else np.zeros(6)
        qd = tick(st.x_b, st.R_b, st.q_a, com_ref, swing_ref).qd_a
        res = stance_velocity_residual(st.R_b, st.q_a, qd, stance).residual
        assert res <= RESIDUAL_TOL, f"{controller} {stance}: residual {res:.2e} m/s"


def _physical_velocities(st, stance, qd):
    """World COM and feet velocities of the whole-body motion that ``qd`` implies with the stance
    feet fixed (the best-fitting body twist), from Pinocchio's floating base."""
    robot = default_model()
    twist = stance_velocity_residual(st.R_b, st.q_a, qd, stance)
    v = robot.velocity(st.R_b, twist.body_velocity, twist.body_angular_velocity, qd)
    com = robot.com_jacobian_world(st.x_b, st.R_b, st.q_a) @ v
    feet = [robot.foot_jacobian(st.x_b, st.R_b, st.q_a, leg) @ v for leg in LEGS]
    return com, np.array(feet)


@pytest.mark.parametrize("stance", STANCE_SETS, ids=IDS)
def test_each_level_is_met_exactly_when_it_has_room(stance):
    """Undamped: the COM moves at v_com and the swing foot at v_sw, physically (Pinocchio's floating
    base, stance feet fixed); and q'_a is the closest to the partial-IK reference among the
    contact-consistent joint velocities that meet both (the KKT solution)."""
    rng = np.random.default_rng(7)
    robot = default_model()
    tick = make_tick("task-priority", stance, gains=EXACT, cob_offset=np.zeros(3))
    sw = _swing(stance)
    for st in STATES:
        com_ref, swing_refs = _commands(rng, st)
        swing_ref = swing_refs[sw] if sw is not None else np.zeros(6)
        qd = tick(st.x_b, st.R_b, st.q_a, com_ref, swing_ref).qd_a
        kin, v_com, v_sw = _task_commands(st, stance, com_ref, swing_ref, EXACT)
        com_velocity, feet_velocity = _physical_velocities(st, stance, qd)
        assert np.abs(com_velocity - v_com).max() <= LEVEL_TOL
        if sw is not None:
            assert np.abs(feet_velocity[sw] - v_sw).max() <= LEVEL_TOL
        # lowest level: min ‖Q y − q'_ref‖ subject to the task rows, by its KKT system
        levels = cl.contact_consistent_levels(robot, st.x_b, st.R_b, st.q_a, stance)
        omega = EXACT.K_rot * cl.vee(np.eye(3) @ st.R_b.T)  # the tick's default R_ref
        qd_ref = cl.partial_ik(st.R_b, kin, stance, v_com, v_sw, omega, EXACT.lam, 0.0)
        A = levels.A_com if sw is None else np.vstack([levels.A_com, levels.A_swing])
        b = v_com if sw is None else np.r_[v_com, v_sw]
        m, t = A.shape[1], A.shape[0]
        kkt = np.block([[np.eye(m), A.T], [A, np.zeros((t, t))]])
        y = np.linalg.solve(kkt, np.r_[levels.Q.T @ qd_ref, b])[:m]
        assert np.abs(qd - levels.Q @ y).max() <= 1e-8


def test_reference_returns_the_reference_when_it_meets_every_level():
    """If the lowest level's q'_ref already meets the COM and swing commands, q'_a = q'_ref."""
    rng = np.random.default_rng(3)
    robot = default_model()
    for stance in STANCE_SETS:
        for st in STATES[:10]:
            levels = cl.contact_consistent_levels(robot, st.x_b, st.R_b, st.q_a, stance)
            y_ref = rng.normal(size=levels.Q.shape[1])
            v_sw = None if levels.A_swing is None else levels.A_swing @ y_ref
            qd = cl.task_priority(levels, levels.A_com @ y_ref, v_sw, levels.Q @ y_ref, 0.01, 0.0)
            np.testing.assert_allclose(qd, levels.Q @ y_ref, atol=1e-10)


@pytest.mark.parametrize("stance", STANCE_SETS, ids=IDS)
def test_swing_level_is_least_squares_inside_the_com_null_space(stance):
    """A large swing command: the COM level stays exact (strict priority) and the swing level is
    the least-squares solution inside the COM level's null space."""
    if _swing(stance) is None:
        pytest.skip("no swing level with four stance feet")
    robot = default_model()
    st = STATES[0]
    levels = cl.contact_consistent_levels(robot, st.x_b, st.R_b, st.q_a, stance)
    v_com = np.array([0.1, -0.05, 0.02])
    v_sw = np.array([3.0, 2.0, -4.0])  # [m/s]
    qd = cl.task_priority(levels, v_com, v_sw, np.zeros(12), 0.01, 0.0)
    y = levels.Q.T @ qd
    assert np.abs(levels.A_com @ y - v_com).max() <= LEVEL_TOL
    # least squares on the swing level inside the COM level's null space
    P = np.linalg.pinv(levels.A_com)
    N = np.eye(len(y)) - P @ levels.A_com
    best = P @ v_com + np.linalg.pinv(levels.A_swing @ N) @ (v_sw - levels.A_swing @ P @ v_com)
    np.testing.assert_allclose(levels.A_swing @ y, levels.A_swing @ best, atol=1e-9)


@pytest.mark.parametrize("stance", STANCE_SETS, ids=IDS)
def test_hqp_equals_task_priority_away_from_the_limits(stance):
    """With no bound active, the hierarchical QP is the strict hierarchy (undamped)."""
    rng = np.random.default_rng(11)
    tp = make_tick("task-priority", stance, gains=EXACT)
    hqp = make_tick("hqp", stance, gains=EXACT)
    sw = _swing(stance)
    checked = 0
    for st in STATES:
        com_ref, swing_refs = _commands(rng, st, scale=0.05)
        swing_ref = swing_refs[sw] if sw is not None else np.zeros(6)
        a = tp(st.x_b, st.R_b, st.q_a, com_ref, swing_ref).qd_a
        lo, hi = velocity_bounds(st.q_a, DT)
        if np.any(a <= lo + 1e-3) or np.any(a >= hi - 1e-3):
            continue  # a bound would be active
        b = hqp(st.x_b, st.R_b, st.q_a, com_ref, swing_ref).qd_a
        assert np.abs(a - b).max() <= HQP_TOL
        checked += 1
    assert checked >= len(STATES) // 2


@pytest.mark.parametrize("stance", STANCE_SETS, ids=IDS)
def test_hqp_never_commands_past_a_limit_within_one_period(stance):
    """Joints put at, or within 1e-4 rad of, a limit and large commands: ``q + q' dt`` stays inside
    the limits and ``|q'| ≤ v_max``; the stance feet stay fixed."""
    rng = np.random.default_rng(5)
    v_max = 2.0  # [rad/s] small, so that the velocity bounds bind too
    tick = HqpTick("hqp", stance, dt=DT, v_max=v_max)
    sw = _swing(stance)
    for st in STATES:
        q = st.q_a.copy()
        pick = rng.choice(12, size=4, replace=False)
        to_upper = rng.random(4) < 0.5
        gap = rng.choice([0.0, 1e-6, 1e-4], size=4)
        q[pick] = np.where(to_upper, JOINT_UPPER[pick] - gap, JOINT_LOWER[pick] + gap)
        com_ref, swing_refs = _commands(rng, st, scale=2.0)
        swing_ref = swing_refs[sw] if sw is not None else np.zeros(6)
        qd = tick(st.x_b, st.R_b, q, com_ref, swing_ref).qd_a
        q_next = q + qd * DT
        assert np.all(q_next <= JOINT_UPPER + 1e-12) and np.all(q_next >= JOINT_LOWER - 1e-12)
        assert np.abs(qd).max() <= v_max + 1e-9
        if _legs_regular(q, stance):  # else the basis carries partial IK's damping (see docs)
            assert stance_velocity_residual(st.R_b, q, qd, stance).residual <= RESIDUAL_TOL


def _legs_regular(q_a: np.ndarray, stance) -> bool:
    """No stance leg inside the damping zone of its pseudo-inverse (``s ≥ sigma_sing²``)."""
    J = default_model().body_kinematics(q_a).leg_jacobians[[LEGS.index(leg) for leg in stance]]
    s = cl.sigma_min_sq_bound(J @ np.swapaxes(J, -1, -2))
    return bool(np.all(s >= ControllerGains().sigma_sing ** 2))


def test_velocity_bounds_never_cross():
    q = np.concatenate([JOINT_UPPER[:6] + 0.5, JOINT_LOWER[6:] - 1e-7])  # past the limits
    lo, hi = velocity_bounds(q, DT, 20.0)
    assert np.all(lo <= hi)
    assert np.all(hi[:6] <= -20.0 + BOUND_MARGIN)  # back toward the limit at full speed
    assert np.all(lo[6:] > 0)


@pytest.mark.parametrize("controller", ["task-priority", "hqp"])
@pytest.mark.parametrize(
    ("args", "match"),
    [
        ({"x_b": np.array([0.0, np.nan, 0.1])}, "x_b"),
        ({"q_a": np.zeros(11)}, "q_a"),
        ({"R_b": np.eye(2)}, "R_b"),
        ({"com_ref": np.zeros(5)}, "com_ref"),
        ({"swing_ref": np.full(6, np.inf)}, "swing_ref"),
    ],
)
def test_bad_input_raises_value_error(controller, args, match):
    st = STATES[0]
    call = {"x_b": st.x_b, "R_b": st.R_b, "q_a": st.q_a, "com_ref": st.com_ref,
            "swing_ref": st.swing_ref(("FL", "BL", "BR"))}  # fmt: skip
    call.update(args)
    tick = make_tick(controller, ("FL", "BL", "BR"))
    with pytest.raises(ValueError, match=match):
        tick(**call)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"controller": "qp"}, "unknown controller"),
        ({"stance": ("FL", "FR")}, "stance"),
        ({"stance": ("FL", "FR", "XX")}, "unknown leg"),
        ({"dt": 0.0}, "dt"),
        ({"dt": float("nan")}, "dt"),
        ({"v_max": -1.0}, "v_max"),
        ({"cob_offset": np.zeros(2)}, "cob_offset"),
    ],
)
def test_bad_construction_raises_value_error(kwargs, match):
    args = {"controller": "hqp", "stance": ("FL", "BL", "BR")}
    args.update(kwargs)
    controller, stance = args.pop("controller"), args.pop("stance")
    with pytest.raises(ValueError, match=match):
        make_tick(controller, stance, **args)


def test_packed_equals_call():
    from wbj.controllers import pack

    st = STATES[1]
    stance = ("FL", "FR", "BR")
    for controller in ("task-priority", "hqp"):
        tick = make_tick(controller, stance)
        args = (st.x_b, st.R_b, st.q_a, st.com_ref, st.swing_ref(stance))
        np.testing.assert_array_equal(tick.packed(pack(*args)), tick(*args).qd_a)


@pytest.mark.parametrize("stance", STANCE_SETS, ids=IDS)
def test_law_levels_equal_the_floating_base_levels(stance):
    """Away from leg singularities the law's basis (partial IK of six twists) spans Pinocchio's
    floating-base null space of the stance feet, and eq. 14/16 on it are the floating-base COM and
    swing-foot Jacobians: the paper's Jacobians are exact on the contact-consistent space."""
    robot = default_model()
    g = ControllerGains()
    for st in STATES[:20]:
        kin = robot.body_kinematics(st.q_a)
        law = cl.law_levels(st.R_b, kin, stance, g.lam, g.sigma_sing)
        fb = cl.contact_consistent_levels(robot, st.x_b, st.R_b, st.q_a, stance)
        np.testing.assert_allclose(law.Q @ law.Q.T, fb.Q @ fb.Q.T, atol=1e-10)
        np.testing.assert_allclose(law.A_com @ law.Q.T, fb.A_com @ fb.Q.T, atol=1e-10)
        if law.A_swing is not None:
            np.testing.assert_allclose(law.A_swing @ law.Q.T, fb.A_swing @ fb.Q.T, atol=1e-10)


# ------------------------------------------------------------------ issue 18's corrections
@pytest.mark.parametrize("stance", STANCE_SETS, ids=IDS)
def test_hqp_bounds_the_velocity_the_servo_drives(stance):
    """With the servo's own term ω (q_cmd − q) the driven velocity q'_a (1 + ω dt) + ω (q_cmd − q)
    stays within v_max and within the position limits over one period, although the command
    runs ahead of the joints by up to 0.1 rad."""
    rng = np.random.default_rng(18)
    omega, v_max = 100.0, 20.0  # [rad/s] the default servo's bandwidth; the URDF's limit
    tick = HqpTick("hqp", stance, dt=DT, servo_bandwidth=omega)
    sw = _swing(stance)
    for st in STATES[:20]:
        q = st.q_a.copy()
        q_cmd = q + rng.uniform(-0.1, 0.1, 12)
        tick.set_servo_command(q_cmd)
        com_ref, swing_refs = _commands(rng, st, scale=2.0)
        swing_ref = swing_refs[sw] if sw is not None else np.zeros(6)
        qd = tick(st.x_b, st.R_b, q, com_ref, swing_ref).qd_a
        driven = qd * (1 + omega * DT) + omega * (q_cmd - q)
        assert np.abs(driven).max() <= v_max + 1e-6
        q_next = q + driven * DT
        assert np.all(q_next <= JOINT_UPPER + 1e-9) and np.all(q_next >= JOINT_LOWER - 1e-9)


def test_hqp_is_damped_near_a_singular_com_level():
    """At a posture where the undamped hierarchy (σ_sing = 0) asks hundreds of rad/s for a 0.3 m/s
    vertical COM command (the COM level near rank loss), the damped one (the default gains)
    stays at the order of the command; the velocity bounds are lifted (v_max huge) so that only
    the damping can bound it."""
    st = STATES[0]
    q = st.q_a.copy()
    q[2::3] = np.sign(st.q_a[2::3]) * 0.3  # [rad] every knee 0.3 rad from straight
    com_ref = np.r_[default_model().com_world(st.x_b, st.R_b, q), 0.0, 0.0, 0.3]
    undamped = dataclasses.replace(ControllerGains(), sigma_sing=0.0)
    wild = make_tick("hqp", LEGS, undamped, v_max=1e6)(st.x_b, st.R_b, q, com_ref, np.zeros(6))
    tame = make_tick("hqp", LEGS, v_max=1e6)(st.x_b, st.R_b, q, com_ref, np.zeros(6))
    assert np.abs(wild.qd_a).max() > 100.0  # the posture is near-singular for this command
    assert np.abs(tame.qd_a).max() < 20.0


@pytest.mark.parametrize("stance", STANCE_SETS, ids=IDS)
def test_task_priority_keeps_the_com_level_when_a_joint_is_in_its_limit_zone(stance):
    """Corrected rule (issue 18): the limits are the hierarchy's top level, and the levels below
    it keep their strict order. With a stance hip pitch 0.05 rad inside its zone, the COM
    velocity the tick commands does not depend on the lower levels (the swing-foot command, the
    body-orientation reference of the partial-IK level), and the joint is pushed back toward its
    zone's edge. Before, the blend was applied after the hierarchy and projected back into the
    stance constraint, so a lower level's change moved the COM."""
    rng = np.random.default_rng(31)
    gains = dataclasses.replace(ControllerGains(), sigma_sing=0.0)  # undamped task levels
    sw = _swing(stance)
    checked = 0
    for st in STATES:
        q = st.q_a.copy()
        j = int(rng.choice([3 * LEGS.index(leg) + 1 for leg in stance]))  # a stance hip pitch
        q[j] = JOINT_UPPER[j] - 0.05  # 0.05 rad inside the 0.15 rad zone
        if not _legs_regular(q, stance):
            continue
        com_ref, swing_refs = _commands(rng, st, scale=0.05)
        swing_ref = swing_refs[sw] if sw is not None else np.zeros(6)
        other_swing = swing_ref + np.r_[0.0, 0.0, 0.0, 0.3, -0.2, 0.1]
        base = make_tick("task-priority", stance, gains=gains)
        turned = make_tick("task-priority", stance, gains=gains, R_ref=_rot_x(0.2))
        qd = base(st.x_b, st.R_b, q, com_ref, swing_ref).qd_a
        variants = [turned(st.x_b, st.R_b, q, com_ref, swing_ref).qd_a]
        if sw is not None:
            variants.append(base(st.x_b, st.R_b, q, com_ref, other_swing).qd_a)
        J_com = wbj_jacobians.com(st.R_b, q, stance)
        for other in variants:
            assert np.abs(other - qd).max() > 1e-4  # the lower level did change the command
            np.testing.assert_allclose(J_com @ other, J_com @ qd, atol=1e-9)
        assert stance_velocity_residual(st.R_b, q, qd, stance).residual <= RESIDUAL_TOL
        assert qd[j] < 0  # pushed back toward the zone's edge
        checked += 1
    assert checked >= len(STATES) // 4


def _rot_x(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
