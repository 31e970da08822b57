"""The generated MJCF as MuJoCo loads it (in the style of MuJoCo Menagerie's model tests): it is the
committed file, it loads at the model's mass with no warning, its joints are the model's, and
MuJoCo's own kinematics give wbj.kinematics' feet and COM."""

from __future__ import annotations

import subprocess
import sys

import mujoco
import numpy as np
import pytest

from derivations.mjcf import MJCF_FILES, mjcf_text
from wbj import kinematics, model
from wbj.sampling import random_configurations
from wbj.sim import mjcf_path

FEET = tuple(MJCF_FILES)


@pytest.mark.parametrize("foot", FEET)
def test_committed_mjcf_is_the_generated_one(foot: str) -> None:
    assert mjcf_path(foot).read_text() == mjcf_text(foot)
    assert mjcf_text(foot) == mjcf_text(foot)


@pytest.mark.parametrize("foot", FEET)
def test_loads_at_the_model_mass_with_no_warning(foot: str) -> None:
    m = mujoco.MjModel.from_xml_path(str(mjcf_path(foot)))
    assert (m.nq, m.nv, m.nu) == (7 + model.N_JOINTS, 6 + model.N_JOINTS, model.N_JOINTS)
    assert m.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert float(m.body_mass.sum()) == pytest.approx(model.TOTAL_MASS, abs=1e-12)
    d = mujoco.MjData(m)
    for _ in range(200):  # the robot falls onto the ground and lands: contacts, servos, limits
        mujoco.mj_step(m, d)
    assert np.all(d.warning.number == 0), d.warning.number
    assert np.all(np.isfinite(d.qpos))


def test_no_warning_is_printed() -> None:
    """MuJoCo prints some warnings from C: load and step in a subprocess and read its output."""
    code = (
        "import mujoco\n"
        "from wbj.sim import mjcf_path, MujocoWorld\n"
        "for foot in ('point', 'ball'):\n"
        "    m = mujoco.MjModel.from_xml_path(str(mjcf_path(foot)))\n"
        "    d = mujoco.MjData(m)\n"
        "    mujoco.mj_step(m, d)\n"
        "w = MujocoWorld(); w.settle(0.01); w.close()\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    lines = (out.stdout + out.stderr).splitlines()
    bad = [ln for ln in lines if ("warn" in ln.lower() or "error" in ln.lower())
           and "pybullet build time" not in ln]  # fmt: skip
    assert not bad, bad


def test_joints_axes_limits_and_servos_are_the_models() -> None:
    m = mujoco.MjModel.from_xml_path(str(mjcf_path()))
    for k, name in enumerate(model.JOINT_NAMES):
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        assert j >= 0, name
        assert m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
        axis = (1.0, 0.0, 0.0) if name.endswith("hip_roll") else (0.0, 1.0, 0.0)
        assert tuple(m.jnt_axis[j]) == axis
        assert m.jnt_limited[j]
        assert tuple(m.jnt_range[j]) == (model.JOINT_LOWER[k], model.JOINT_UPPER[k])
        assert m.dof_damping[m.jnt_dofadr[j]] == 0.0 and m.dof_armature[m.jnt_dofadr[j]] == 0.0
        a = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        assert m.actuator_trnid[a, 0] == j
        assert tuple(m.actuator_forcerange[a]) == (-model.TORQUE_LIMIT[k], model.TORQUE_LIMIT[k])


def test_collision_pairs_are_pybullets() -> None:
    """Robot geoms touch the ground and each other, except a body and its parent (PyBullet's
    self-collision with EXCLUDE_PARENT); the ground touches only the robot; visual geoms touch
    nothing. The collision shapes are wbj.model's: the body box, LEG_CYLINDERS, the feet."""
    m = mujoco.MjModel.from_xml_path(str(mjcf_path()))
    ground = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ground")
    robot = [
        g for g in range(m.ngeom) if g != ground and (m.geom_contype[g] or m.geom_conaffinity[g])
    ]

    def collide(a: int, b: int) -> bool:
        ab = m.geom_contype[a] & m.geom_conaffinity[b]
        ba = m.geom_contype[b] & m.geom_conaffinity[a]
        return bool(ab or ba)

    assert all(collide(g, ground) for g in robot)
    assert all(collide(a, b) for a in robot for b in robot)
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_FILTERPARENT == 0  # parent pairs off
    body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "body")
    assert tuple(2 * m.geom_size[body]) == pytest.approx(model.BODY_BOX, abs=1e-15)
    n_cylinders = sum(len(c) for c in model.LEG_CYLINDERS.values())
    assert len(robot) == 1 + n_cylinders + 4
    for leg in model.LEGS:
        for shape in model.LEG_CYLINDERS[leg]:
            g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_{shape.link}")
            assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER
            length = float(np.linalg.norm(np.subtract(shape.end, shape.start)))
            assert tuple(m.geom_size[g, :2]) == pytest.approx((shape.radius, length / 2), 1e-12)
            mid = (np.add(shape.start, shape.end)) / 2
            assert m.geom_pos[g] == pytest.approx(mid, abs=1e-15)
    feet = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_foot") for leg in model.LEGS}
    assert feet <= set(robot)
    for leg in model.LEGS:
        g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_foot")
        assert m.geom_size[g, 0] == model.FOOT_RADIUS
    ball = mujoco.MjModel.from_xml_path(str(mjcf_path("ball")))
    g = mujoco.mj_name2id(ball, mujoco.mjtObj.mjOBJ_GEOM, "FL_foot")
    assert ball.geom_size[g, 0] == model.BALL_FOOT_RADIUS


def test_feet_and_com_equal_wbj_kinematics() -> None:
    """MuJoCo's forward kinematics at 100 seeded states (joints uniform inside the limits, body
    rotated up to 30 deg): the foot sites and the whole-robot COM in the body frame equal
    wbj.kinematics' to 1e-9 m."""
    m = mujoco.MjModel.from_xml_path(str(mjcf_path()))
    d = mujoco.MjData(m)
    body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "body")
    sites = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{leg}_foot") for leg in model.LEGS]
    qadr = [m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)]
            for n in model.JOINT_NAMES]  # fmt: skip
    samples, _ = random_configurations(100, seed=14)
    worst_feet = worst_com = 0.0
    for x_b, R_b, q_a, _stance in samples:
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, R_b.reshape(-1))
        d.qpos[:3], d.qpos[3:7], d.qpos[qadr] = x_b, quat, q_a
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        R = d.xmat[body].reshape(3, 3)
        feet_body = (d.site_xpos[sites] - d.xpos[body]) @ R
        com_body = R.T @ (d.subtree_com[body] - d.xpos[body])
        worst_feet = max(worst_feet, np.abs(feet_body - kinematics.feet_body(q_a)).max())
        worst_com = max(worst_com, np.abs(com_body - kinematics.com_body(q_a)).max())
    assert worst_feet < 1e-9
    assert worst_com < 1e-9
