"""wbj's generated simulation models and code of any robot (``python -m derivations --robot``).

For each example-robot-data quadruped (solo12 and a1 by default, the other seven ``slow``):

- the generated URDF against the vendor's, both read by Pinocchio as free-floating models: the
  joint-space mass matrix ``M(q)`` (18 × 18, joints matched by name) at seeded configurations
  inside the limits (placeholder limits clipped to ±π) and a seeded base pose, to 1e-9
  relative to its largest entry; the total mass to 1e-9 kg;
- both engines load the generated models with the robot's mass (PyBullet's ``getDynamicsInfo``
  summed over the links, MuJoCo's ``mj_getTotalmass``), and without a warning (PyBullet: its
  output while loading, captured at the file descriptors; MuJoCo: Python warnings while
  compiling and ``data.warning`` after stepping);
- the files are deterministic: the command run in a fresh process (another hash seed) writes the
  same bytes as :func:`derivations.robot_files.write_robot` in this one.

And: LittleDog's general model against its committed asset; the robot's code written into the
compile cache on first use, with its manifest; the command's arguments.
"""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from derivations.robot_files import RobotFiles, write_robot
from wbj import robots

ROOT = Path(__file__).resolve().parents[1]
REL_TOL = 1e-9  # M(q) relative to its largest entry
MASS_TOL = 1e-9  # [kg]
N_SAMPLES = 20
SANE_RANGE = np.pi  # [rad] placeholder limits are clipped to ±SANE_RANGE
MARGIN = 1e-3  # [rad] samples stay this far inside the limits
MUJOCO_STEPS = 100

DEFAULT = ("solo12", "a1")
SLOW = ("go1", "go2", "laikago", "b1", "anymal_b", "anymal_c", "hyq")
ALL = (*DEFAULT, *(pytest.param(n, marks=pytest.mark.slow) for n in SLOW))


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    """``generated(name) -> (robot, RobotFiles)``, written once per robot per module."""
    cache: dict[str, tuple[robots.Robot, RobotFiles]] = {}

    def get(name: str) -> tuple[robots.Robot, RobotFiles]:
        if name not in cache:
            robot = robots.load(name)
            cache[name] = robot, write_robot(robot, tmp_path_factory.mktemp(name))
        return cache[name]

    return get


def mass_matrix_error(vendor: str, ours: str, joint_names, lower, upper, seed: int = 2007):
    """The worst ``max |M_ours - M_vendor| / max |M_vendor|`` over seeded configurations, and
    both total masses [kg] (Pinocchio's models of the two URDFs)."""
    models = [pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer()) for path in (vendor, ours)]
    datas = [m.createData() for m in models]
    joints = [[m.joints[m.getJointId(n)] for n in joint_names] for m in models]
    v_order = [np.r_[np.arange(6), [j.idx_v for j in js]] for js in joints]
    lo = np.maximum(lower, -SANE_RANGE) + MARGIN
    hi = np.minimum(upper, SANE_RANGE) - MARGIN
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(N_SAMPLES):
        q_a = rng.uniform(lo, hi)
        base = rng.normal(size=7)
        base[3:] /= np.linalg.norm(base[3:])
        matrices = []
        for model, data, js, order in zip(models, datas, joints, v_order, strict=True):
            q = pin.neutral(model)
            q[:7] = base
            q[[j.idx_q for j in js]] = q_a
            M = pin.crba(model, data, q)
            M = np.triu(M) + np.triu(M, 1).T
            matrices.append(M[np.ix_(order, order)])
        want, got = matrices
        worst = max(worst, float(np.abs(got - want).max() / np.abs(want).max()))
    masses = [float(sum(i.mass for i in m.inertias)) for m in models]
    return worst, masses[0], masses[1]


@pytest.mark.parametrize("name", ALL)
def test_mass_matrix_matches_the_vendors_urdf(generated, name):
    robot, files = generated(name)
    err, vendor_mass, our_mass = mass_matrix_error(
        robot.urdf_path, str(files.urdf), robot.joint_names, robot.lower, robot.upper
    )
    print(f"{name}: M(q) relative error {err:.1e}")
    assert err <= REL_TOL
    assert abs(our_mass - vendor_mass) <= MASS_TOL
    assert abs(our_mass - robot.mass) <= MASS_TOL


def test_littledogs_general_model_matches_its_asset(tmp_path):
    """The general writer on ``load("littledog")`` against LittleDog's committed URDF (written
    from wbj.model by the LittleDog path, which stays)."""
    robot = robots.load("littledog")
    files = write_robot(robot, tmp_path)
    err, asset_mass, our_mass = mass_matrix_error(
        robot.urdf_path, str(files.urdf), robot.joint_names, robot.lower, robot.upper
    )
    assert err <= REL_TOL
    assert abs(our_mass - asset_mass) <= MASS_TOL


@contextlib.contextmanager
def captured_output():
    """Everything written to file descriptors 1 and 2 inside the block (C code's output too),
    as a one-element list filled on exit."""
    text: list[str] = []
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 1)
        os.dup2(sink.fileno(), 2)
        try:
            yield text
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
            sink.seek(0)
            text.append(sink.read().decode(errors="replace"))


@pytest.mark.parametrize("name", ALL)
def test_pybullet_loads_the_model_with_the_robots_mass(generated, name):
    import pybullet as pb

    robot, files = generated(name)
    cid = pb.connect(pb.DIRECT)
    try:
        with captured_output() as output:
            body = pb.loadURDF(
                str(files.urdf), flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid
            )
        links = range(-1, pb.getNumJoints(body, physicsClientId=cid))
        mass = sum(pb.getDynamicsInfo(body, k, physicsClientId=cid)[0] for k in links)
        names = [
            pb.getJointInfo(body, j, physicsClientId=cid)[1].decode()
            for j in range(pb.getNumJoints(body, physicsClientId=cid))
        ]
    finally:
        pb.disconnect(cid)
    assert output[0] == ""
    assert abs(mass - robot.mass) <= MASS_TOL
    assert sorted(names) == sorted(robot.joint_names)


@pytest.mark.parametrize("name", ALL)
def test_mujoco_loads_the_model_with_the_robots_mass(generated, name):
    import mujoco

    robot, files = generated(name)
    with warnings.catch_warnings(record=True) as caught, captured_output() as output:
        warnings.simplefilter("always")
        model = mujoco.MjModel.from_xml_path(str(files.mjcf))
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        for _ in range(MUJOCO_STEPS):
            mujoco.mj_step(model, data)
    assert not caught and output[0] == ""
    assert [w.number for w in data.warning] == [0] * len(data.warning)
    assert np.all(np.isfinite(data.qpos))
    assert abs(mujoco.mj_getTotalmass(model) - robot.mass) <= MASS_TOL
    for slot in robot.legs:
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{slot}_foot") >= 0
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{slot}_foot") >= 0
    for joint in robot.joint_names:
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint) >= 0


@pytest.mark.parametrize("name", ALL)
def test_the_command_writes_the_same_bytes_in_a_fresh_process(generated, name, tmp_path):
    _, files = generated(name)
    env = {**os.environ, "PYTHONPATH": str(ROOT), "PYTHONHASHSEED": "12345"}
    subprocess.run(
        [sys.executable, "-m", "derivations", "--robot", name, "--out", str(tmp_path)],
        check=True,
        cwd=ROOT,
        env=env,
        capture_output=True,
    )
    ours = {p.name: p.read_bytes() for p in files.paths()}
    fresh = {p.name: p.read_bytes() for p in sorted(tmp_path.iterdir())}
    assert sorted(fresh) == sorted(ours)
    for file, data in ours.items():
        assert fresh[file] == data, file


def test_the_manifest_records_the_robot(generated):
    robot, files = generated("solo12")
    manifest = json.loads(files.code[-1].read_text())
    assert files.code[-1].name == "manifest.json"
    assert manifest["robot"] == "solo12"
    assert manifest["description_sha256"] == robot.model_hash
    assert manifest["kinematics_sha256"] == robot.description_hash
    assert manifest["urdf_file"] == "solo12.urdf"
    assert len(manifest["urdf_sha256"]) == 64
    assert manifest["joint_names"] == list(robot.joint_names)
    assert sorted(manifest["units"]) == ["jacobians", "kinematics"]
    names = [f["name"] for f in manifest["functions"]]
    assert names[0] == "kinematics_solo12" and "jacobians_solo12_FR_BL_BR" in names
    for unit in manifest["units"].values():
        assert (files.code[0].parent / unit["c_source"]).is_file()
        assert (files.code[0].parent / unit["header"]).is_file()


def test_code_is_written_into_the_cache_on_first_use(monkeypatch, tmp_path):
    from wbj import codegen_runtime
    from wbj.robots import code
    from wbj.robots.kinematics import kinematics_function

    monkeypatch.setenv("WBJ_CACHE_DIR", str(tmp_path))
    robot = robots.load("solo12")
    q = robot.q_nominal + 0.1
    feet = robot.kinematics.feet_body(q)
    folder = code.code_dir(robot)
    assert folder.parent == tmp_path / "robots"
    assert folder.name.startswith("solo12_") and (folder / "manifest.json").is_file()
    expected = np.array(kinematics_function(robot)(q)[0]).T
    np.testing.assert_allclose(feet, expected, rtol=0, atol=1e-15)
    if codegen_runtime.backend() == "compiled":
        (library,) = tmp_path.glob("wbj_solo12_kinematics_*.so")
        stamp = (folder / "manifest.json").stat().st_mtime_ns, library.stat().st_mtime_ns
        code._LIBRARIES.clear()
        robots.load("solo12").kinematics.feet_body(q)  # cached: nothing written again
        after = (folder / "manifest.json").stat().st_mtime_ns, library.stat().st_mtime_ns
        assert after == stamp


def test_the_commands_arguments():
    from derivations.__main__ import main

    with pytest.raises(SystemExit):
        main(["--out", "somewhere"])  # --out needs --robot
    with pytest.raises(ValueError, match="unknown robot"):
        main(["--robot", "no_such_robot", "--out", "somewhere"])
