"""The MuJoCo world is the PyBullet world's robot: it stands still, its servo is first order at the
same bandwidth and rigid, its ground has PyBullet's penetration, its feet do not creep, and it
returns the same measured state through the same interface."""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import numpy as np
import pytest

from wbj import model
from wbj.sim import ENGINES, MujocoWorld, TerrainBox, World, make_world
from wbj.sim.config import DEFAULT_CONFIG, SimConfig

ZERO = np.zeros(model.N_JOINTS)
KNEE = model.JOINT_NAMES.index("FR_knee")
STEP = 0.3  # [rad] knee step command
WEIGHT = model.TOTAL_MASS * DEFAULT_CONFIG.gravity  # [N]


class Standing(NamedTuple):
    """A robot standing still for 3 s after a 0.5 s settle."""

    start: object  # MeasuredState after the settle
    end: object  # MeasuredState 3 s later
    body_travel: float  # [m] largest body displacement over the 3 s
    penetration: np.ndarray  # (4,) [m] of each foot into the ground at the end


def _stand(world) -> Standing:
    world.reset()
    start = world.settle(0.5)
    travel = 0.0
    for _ in range(30):
        s = world.settle(0.1)
        travel = max(travel, float(np.abs(s.x_b - start.x_b).max()))
    return Standing(start, s, travel, world.config.foot_radius - s.foot_world[:, 2])


@pytest.fixture(scope="module")
def standing() -> dict[str, Standing]:
    out = {}
    for engine in ENGINES:
        with make_world(DEFAULT_CONFIG, engine) as w:
            out[engine] = _stand(w)
    return out


def test_factory_builds_each_engine_and_rejects_others() -> None:
    with make_world(engine="mujoco") as w:
        assert isinstance(w, MujocoWorld)
    with make_world() as w:
        assert isinstance(w, World)
    with pytest.raises(ValueError, match="engine"):
        make_world(engine="ode")


def test_stands_still_on_four_loaded_feet(standing: dict[str, Standing]) -> None:
    s = standing["mujoco"]
    assert s.body_travel < 1e-6  # [m] over 3 s
    assert np.abs(s.end.v_b).max() < 1e-6 and np.abs(s.end.qd_a).max() < 1e-5
    assert s.end.in_contact.all() and not s.end.non_foot_contact
    # the feet carry the weight, evenly (the robot is symmetric), with no net horizontal force
    assert s.end.contact_force.sum(axis=0) == pytest.approx([0.0, 0.0, WEIGHT], abs=1e-3)
    assert s.end.contact_force[:, 2] == pytest.approx(np.full(4, WEIGHT / 4), abs=1e-3)
    # the servos hold the posture and carry the weight far below their limit
    assert np.abs(s.end.q_a - model.Q_NOMINAL).max() < 1e-4
    assert 0.1 < np.abs(s.end.tau).max() < 0.5 * max(DEFAULT_CONFIG.torque_limit)
    # the contact point is on the ground below the foot
    assert np.abs(s.end.contact_point[:, 2]).max() < 1e-6
    assert np.abs(s.end.contact_point[:, :2] - s.end.foot_world[:, :2]).max() < 1e-6


def test_feet_do_not_creep_standing(standing: dict[str, Standing]) -> None:
    """REPRODUCTION.md §2 measures creep as the feet's horizontal travel over 3 s standing."""
    s = standing["mujoco"]
    creep = np.linalg.norm(s.end.foot_world[:, :2] - s.start.foot_world[:, :2], axis=1)
    assert creep.max() < 1e-6  # [m]


def test_ground_penetration_under_standing_load_is_pybullets(
    standing: dict[str, Standing],
) -> None:
    mj, pb = standing["mujoco"].penetration, standing["pybullet"].penetration
    assert pb == pytest.approx(np.full(4, WEIGHT / 4 / DEFAULT_CONFIG.contact_stiffness), rel=0.02)
    assert mj == pytest.approx(pb, rel=0.01)


def test_ground_is_a_spring_in_the_load() -> None:
    """Penetration grows with the load as a spring of ``contact_stiffness`` [N/m] does: standing
    at g and at 1.5 g (the load per foot from 6.7 to 10.1 N), within 5 %."""
    pens = []
    for g in (DEFAULT_CONFIG.gravity, 1.5 * DEFAULT_CONFIG.gravity):
        with MujocoWorld(replace(DEFAULT_CONFIG, gravity=g)) as w:
            w.reset()
            s = w.settle(0.5)
            pens.append(float(np.mean(w.config.foot_radius - s.foot_world[:, 2])))
    stiffness = 0.5 * WEIGHT / 4 / (pens[1] - pens[0])  # [N/m]
    assert stiffness == pytest.approx(DEFAULT_CONFIG.contact_stiffness, rel=0.05)


def _knee_step(world, duration: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    """Knee error q - q_cmd [rad] and knee torque [N m] per period after a step, on a stand."""
    world.fix_base(0.4)
    q_cmd = model.Q_NOMINAL.copy()
    q_cmd[KNEE] += STEP
    err, tau = [], []
    for _ in range(round(duration / world.config.dt)):
        world.step(q_cmd, ZERO)
        s = world.state()
        assert not s.in_contact.any()
        err.append(s.q_a[KNEE] - q_cmd[KNEE])
        tau.append(s.tau[KNEE])
    return np.array(err), np.array(tau)


def test_servo_is_first_order_at_pybullets_bandwidth_on_a_lifted_leg() -> None:
    with MujocoWorld() as mj, World() as pb:
        err, _ = _knee_step(mj)
        err_pb, _ = _knee_step(pb)
    w, dt = DEFAULT_CONFIG.servo_bandwidth, DEFAULT_CONFIG.dt
    discrete = -STEP * (1.0 - w * dt) ** np.arange(1, err.size + 1)  # pole 1 - w dt
    assert np.abs(err - discrete).max() < 1e-3 * STEP
    assert np.abs(err - err_pb).max() < 1e-3 * STEP
    t = np.arange(1, err.size + 1) * dt
    assert t[np.argmax(np.abs(err) < STEP * np.exp(-1))] == pytest.approx(1.0 / w, rel=0.15)
    assert np.all(np.diff(np.abs(err)) < 1e-7)  # monotone: no limit cycle
    assert np.ptp(err[-100:]) < 1e-6


def test_servo_is_rigid_under_a_static_load() -> None:
    """Hang a leg on the stand and change gravity tenfold: the knee torque changes by the lower
    leg's weight times its lever; the servo deflects by d tau / k."""

    def knee(g: float) -> tuple[float, float]:
        with MujocoWorld(replace(DEFAULT_CONFIG, gravity=g)) as w:
            w.fix_base(0.4)
            for _ in range(400):
                w.step(model.Q_NOMINAL, ZERO)
            s = w.state()
            return float(s.q_a[KNEE]), float(s.tau[KNEE])

    (q1, t1), (q2, t2) = knee(9.81), knee(98.1)
    assert abs(t2 - t1) > 0.03  # the load changed
    assert abs(t2 - t1) / abs(q2 - q1) > 1e4  # [N m/rad]
    assert abs(q2 - model.Q_NOMINAL[KNEE]) < 5e-3


def test_servo_saturates_at_its_torque_limit() -> None:
    limited = replace(DEFAULT_CONFIG, torque_limit=tuple([0.05] * model.N_JOINTS))
    with MujocoWorld(limited) as w:
        _, tau = _knee_step(w, duration=0.05)
    assert np.abs(tau).max() == pytest.approx(0.05, rel=1e-9)
    assert np.abs(tau[:10]) == pytest.approx(np.full(10, 0.05), rel=1e-9)  # saturated at first


def test_the_soft_pd_variant_runs() -> None:
    soft = SimConfig(servo="pd", foot="ball")
    with MujocoWorld(soft) as w:
        w.reset()
        s = w.settle(0.5)
    assert s.in_contact.all() and not s.non_foot_contact
    assert s.contact_force[:, 2].sum() == pytest.approx(WEIGHT, rel=1e-3)


def test_snapshot_restores_in_another_world_of_either_engine() -> None:
    with MujocoWorld() as a, MujocoWorld() as b, World() as c:
        a.reset()
        a.settle(0.3)
        q_cmd = model.Q_NOMINAL.copy()
        q_cmd[model.JOINT_NAMES.index("FL_hip_pitch")] += 0.02
        for _ in range(20):
            a.step(q_cmd, ZERO)
        snap = a.snapshot()
        sa, sb, sc = a.state(), b.restore(snap), c.restore(snap)
        for s in (sb, sc):
            assert np.allclose(s.x_b, sa.x_b, atol=1e-12) and np.allclose(s.q_a, sa.q_a)
            assert np.allclose(s.R_b, sa.R_b, atol=1e-12) and s.t == sa.t
        # PyBullet's link transforms agree with MuJoCo's to ~1e-8 m
        assert np.allclose(sb.foot_world, sa.foot_world, atol=1e-12)
        assert np.allclose(sc.foot_world, sa.foot_world, atol=1e-7)
        assert np.array_equal(sb.in_contact, sa.in_contact)
        assert np.allclose(sb.omega_b, sa.omega_b) and np.allclose(sb.v_b, sa.v_b)
        for _ in range(50):
            a.step(q_cmd, ZERO)
            b.step(q_cmd, ZERO)
        assert np.abs(a.state().x_b - b.state().x_b).max() < 1e-6
        assert np.abs(a.state().q_a - b.state().q_a).max() < 1e-5


class _Platform:
    """A terrain of one 2 cm platform under the four feet."""

    def boxes(self) -> tuple[TerrainBox, ...]:
        return (TerrainBox((0.0, 0.0, 0.01), (0.10, 0.10, 0.01), (0.5, 0.5, 0.5, 1.0)),)

    def height_at(self, x: float, y: float) -> float:
        return 0.02 if abs(x) <= 0.10 and abs(y) <= 0.10 else 0.0


def test_terrain_boxes_are_ground() -> None:
    with MujocoWorld(terrain=_Platform()) as w:
        s = w.reset()
        assert np.isclose(s.foot_world[:, 2].min(), 0.02 + w.config.foot_radius, atol=1e-9)
        s = w.settle(0.5)
    assert s.in_contact.all() and not s.non_foot_contact
    assert s.foot_world[:, 2] == pytest.approx(np.full(4, 0.02 + 0.0010 - 0.00097), abs=5e-5)
    assert s.contact_force[:, 2].sum() == pytest.approx(WEIGHT, rel=1e-3)
    assert w.ground_height(0.05, 0.0) == 0.02


def test_a_body_on_the_ground_is_a_non_foot_contact() -> None:
    with MujocoWorld() as w:
        w.reset()
        snap = w.snapshot()
        low = snap._replace(base_position=(0.0, 0.0, 0.02))  # the body box through the ground
        s = w.restore(low)
        assert s.non_foot_contact
        w.step(model.Q_NOMINAL, ZERO)
        assert w.state().non_foot_contact


def test_state_is_read_only_and_bad_input_is_rejected() -> None:
    with MujocoWorld() as w:
        s = w.reset()
        with pytest.raises(ValueError):
            s.q_a[0] = 1.0
        with pytest.raises(ValueError, match="shape"):
            w.step(np.zeros(11), ZERO)
        with pytest.raises(ValueError, match="finite"):
            w.step(np.full(12, np.nan), ZERO)
        with pytest.raises(ValueError, match="duration"):
            w.settle(-1.0)


def test_repeats_are_bitwise_equal() -> None:
    def run() -> np.ndarray:
        with MujocoWorld() as w:
            w.reset()
            q = model.Q_NOMINAL.copy()
            q[0] += 0.05
            for _ in range(200):
                w.step(q, ZERO)
            return np.concatenate([w.state().x_b, w.state().q_a, w.state().contact_force.ravel()])

    assert np.array_equal(run(), run())


def test_render_draws_the_robot() -> None:
    with MujocoWorld() as w:
        w.reset()
        img = w.render(160, 120, highlight_leg="FR")
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8 and img.std() > 10
    assert ((img[:, :, 0] > 180) & (img[:, :, 1] < 80) & (img[:, :, 2] < 80)).any()


def test_the_configs_mismatches_reach_the_mujoco_robot() -> None:
    """Mass scales, the friction product and the servo delay act as in PyBullet's world."""
    heavy = replace(DEFAULT_CONFIG, body_mass_scale=1.2, leg_mass_scale=0.5)
    with MujocoWorld(heavy) as w:
        legs = model.TOTAL_MASS - model.BODY_INERTIA.mass
        expect = 1.2 * model.BODY_INERTIA.mass + 0.5 * legs
        assert float(w.mj_model.body_mass.sum()) == pytest.approx(expect, rel=1e-12)
        w.reset()
        s = w.settle(0.3)
        assert s.contact_force[:, 2].sum() == pytest.approx(expect * 9.81, rel=1e-3)
    slippery = replace(DEFAULT_CONFIG, ground_friction=0.4)
    with MujocoWorld(slippery) as w:
        m = w.mj_model
        touching = [g for g in range(m.ngeom) if m.geom_contype[g]]
        assert np.all(m.geom_friction[touching, 0] == pytest.approx(0.4))
    delayed = replace(DEFAULT_CONFIG, servo_delay=0.005)
    with MujocoWorld(delayed) as mj, World(delayed) as pb, MujocoWorld() as prompt:
        err, _ = _knee_step(mj, 0.2)
        err_pb, _ = _knee_step(pb, 0.2)
        err_prompt, _ = _knee_step(prompt, 0.2)
    assert np.abs(err - err_prompt).max() > 0.1 * STEP  # the delay changes the response
    assert np.abs(err - err_pb).max() < 1e-3 * STEP  # as PyBullet's delayed servo
    with pytest.raises(ValueError, match="rolling_friction"):
        MujocoWorld(replace(DEFAULT_CONFIG, rolling_friction=0.01))


def test_impratio_is_the_knee_of_the_committed_creep_curve():
    """MuJoCo's impratio is chosen by the stand-still creep alone (issue 26): the committed
    measurement's knee is the value every MuJoCo run uses."""
    import pandas as pd

    from wbj.experiments import REPO_ROOT
    from wbj.experiments.mujoco_creep import Creep, choose
    from wbj.sim.mujoco_params import DEFAULT_MUJOCO

    table = pd.read_csv(REPO_ROOT / "results" / "mujoco" / "results" / "creep.csv")
    rows = [Creep(*r) for r in table.itertuples(index=False)]
    assert choose(rows) == DEFAULT_MUJOCO.impratio
    assert choose([Creep(1.0, 2e-6, 0.0), Creep(3.0, 1.02e-6, 0.0), Creep(10.0, 1e-6, 0.0)]) == 3.0


def test_a_bare_period_moves_the_physics_as_a_period_does() -> None:
    """The same servo command through bare_period and through step, no joint saturating: the
    same physics, bit for bit (World.bare_period's twin, the floor wbj.timing measures)."""
    q_cmd = model.Q_NOMINAL + 0.02  # [rad] legs in the air: moved well inside the torque limit

    def joints(bare: bool) -> np.ndarray:
        with MujocoWorld() as w:
            w.reset()
            w.fix_base(0.4)
            stand = w.settle(0.1).q_a
            for _ in range(50):
                if bare:
                    w.bare_period(q_cmd.tolist(), ZERO.tolist())
                else:
                    w.step(q_cmd, ZERO)
                    assert np.abs(w.state().tau).max() < 0.9 * min(w.config.torque_limit)
            d = w.mj_data
            assert np.abs(d.qpos - stand).max() > 1e-2
            return np.concatenate([d.qpos, d.qvel, d.xpos.ravel()])

    assert np.array_equal(joints(False), joints(True))
    with (
        MujocoWorld(replace(DEFAULT_CONFIG, servo="pd")) as w,
        pytest.raises(ValueError, match="position"),
    ):
        w.bare_period(model.Q_NOMINAL.tolist(), ZERO.tolist())


def test_every_servo_is_back_on_after_a_saturated_step() -> None:
    """A retaken step leaves the saturated joints' constraints off and their motors on; the next
    step that saturates nothing runs with every servo constraint on and no motor torque."""
    limited = replace(DEFAULT_CONFIG, torque_limit=tuple([0.5] * model.N_JOINTS))
    with MujocoWorld(limited) as w:
        w.reset()
        w.fix_base(0.4)  # the legs in the air: a held posture needs little torque
        d = w.mj_data
        far = model.Q_NOMINAL.copy()
        far[KNEE] += 1.0  # [rad] a jump the limit cannot follow in a step
        w.step(far, ZERO)
        assert abs(w.state().tau[KNEE]) == pytest.approx(0.5, rel=1e-9)
        assert d.ne < model.N_JOINTS  # the knee's constraint was off in the retaken step
        for _ in range(200):  # hold where the knee is: nothing saturates
            w.step(w.state().q_a, ZERO)
        assert np.abs(w.state().tau).max() < 0.5
        assert d.ne == model.N_JOINTS and not d.ctrl.any() and d.eq_active.all()


def _contacts_numpy(w: MujocoWorld) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """The contact read as it was before it moved to plain floats (numpy per contact, the
    elliptic cone's rows read per contact): ``(force, point, in_contact, non_foot)``."""
    d = w.mj_data
    feet = d.site_xpos[w._sites].copy()
    force, point_sum, normal_sum, non_foot = np.zeros((4, 3)), np.zeros((4, 3)), [0.0] * 4, False
    con = d.contact
    for i in range(d.ncon):
        g1, g2 = con.geom[i]
        adr = con.efc_address[i]
        ground_first = g1 in w._ground_geoms
        leg = w._foot_geom_to_leg.get(g2 if ground_first else g1)
        if leg is None or (g1 if ground_first else g2) not in w._ground_geoms:
            fn = float(d.efc_force[adr]) if adr >= 0 else 0.0
            non_foot = non_foot or (con.dist[i] <= 0.0 or fn > 0.0)
            continue
        if adr < 0:
            continue
        f_local = d.efc_force[adr : adr + 3]
        frame = con.frame[i].reshape(3, 3)
        f_world = f_local @ frame
        force[leg] += f_world if ground_first else -f_world
        if f_local[0] > 0.0:
            half = (-0.5 if ground_first else 0.5) * con.dist[i]
            point_sum[leg] += f_local[0] * (con.pos[i] + half * frame[0])
            normal_sum[leg] += f_local[0]
    point = feet.copy()
    for leg in range(4):
        if normal_sum[leg] > 0.0:
            point[leg] = point_sum[leg] / normal_sum[leg]
        else:
            point[leg, 2] = w.ground_height(feet[leg, 0], feet[leg, 1])
    return force, point, np.array([n > 0.0 for n in normal_sum]), non_foot


_CONTACT_TOL = 1e-12  # [N], [m] and relative: a few ulps of forces up to ~30 N, points ~1 m


def test_the_contact_read_in_floats_matches_its_numpy_form() -> None:
    """The state read's contacts in plain floats against the numpy form they replaced, over feet
    loaded and lifted, on terrain boxes, and the body on the ground. Two code paths: on the
    machine that wrote them they agree bit for bit (the committed MuJoCo tables came back
    byte-identical), but numpy's ``f_local @ frame`` may take a BLAS kernel with fused
    multiply-adds on another x86-64 CPU, so they are held to :data:`_CONTACT_TOL` here."""
    checked = 0

    def check(w: MujocoWorld) -> None:
        nonlocal checked
        s = w.state()
        force, point, in_contact, non_foot = _contacts_numpy(w)
        np.testing.assert_allclose(s.contact_force, force, rtol=_CONTACT_TOL, atol=_CONTACT_TOL)
        np.testing.assert_allclose(s.contact_point, point, rtol=_CONTACT_TOL, atol=_CONTACT_TOL)
        assert np.array_equal(s.in_contact, in_contact) and s.non_foot_contact == non_foot
        checked += w.mj_data.ncon

    with MujocoWorld(terrain=_Platform()) as w:
        w.reset()
        lifted = model.Q_NOMINAL.copy()
        lifted[KNEE] += STEP  # the FR foot off the ground
        for k in range(300):
            w.step(model.Q_NOMINAL if k < 150 else lifted, ZERO)
            check(w)
        assert not w.state().in_contact.all()
    with MujocoWorld() as w:
        w.reset()
        w.restore(w.snapshot()._replace(base_position=(0.0, 0.0, 0.02)))  # the body in the ground
        for _ in range(20):
            w.step(model.Q_NOMINAL, ZERO)
            check(w)
        assert w.state().non_foot_contact
    assert checked > 1000
