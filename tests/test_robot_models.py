"""wbj's generated simulation models and code of any robot (``python -m derivations --robot``).

For each example-robot-data quadruped (solo12 and a1 by default, the other seven ``slow``):

- the generated URDF against the vendor's, both read by Pinocchio as free-floating models: the
  joint-space mass matrix ``M(q)`` (18 × 18, joints matched by name) at 20 seeded
  configurations inside the limits (placeholder limits clipped to ±π), each with a seeded base
  pose, to 1e-9 relative to its largest entry; the total mass to 1e-9 kg
  (:func:`wbj.reference.robot_checks.mass_matrix_error`); the generated MJCF's mass matrix in
  MuJoCo (``mj_fullM``, base at the identity orientation) against the same, to 1e-9
  (:func:`~wbj.reference.robot_checks.mujoco_mass_matrix_error`);
- both engines load the generated models with the robot's mass (PyBullet's ``getDynamicsInfo``
  summed over the links, MuJoCo's ``mj_getTotalmass``), and without a warning (PyBullet: its
  output while loading, captured at the file descriptors; MuJoCo: output and Python warnings
  while compiling and 100 steps, and ``data.warning``;
  :func:`derivations.robot_files.load_in_engines`);
- the robot stands on its four point feet: at the standing posture only the ``<slot>_foot``
  spheres touch the ground, in both engines (:func:`derivations.robot_files.standing_contacts`);
- the files are deterministic: the command run in a fresh process (another hash seed) writes the
  same bytes as :func:`derivations.robot_files.write_robot` in this one.

And: LittleDog's general model against its committed asset; the robot's code written into the
compile cache on first use, with its manifest; the command's arguments.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from derivations.robot_files import RobotFiles, load_in_engines, standing_contacts, write_robot
from wbj import robots
from wbj.reference.robot_checks import mass_matrix_error, mujoco_mass_matrix_error

ROOT = Path(__file__).resolve().parents[1]
REL_TOL = 1e-9  # M(q) relative to its largest entry
MASS_TOL = 1e-9  # [kg]
N_SAMPLES = 20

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


@pytest.mark.parametrize("name", ALL)
def test_mass_matrix_matches_the_vendors_urdf(generated, name):
    robot, files = generated(name)
    check = mass_matrix_error(robot, files.urdf, n=N_SAMPLES)
    print(f"{name}: M(q) relative error {check.relative_error:.1e}")
    assert check.relative_error <= REL_TOL
    assert abs(check.model_mass - check.vendor_mass) <= MASS_TOL
    assert abs(check.model_mass - robot.mass) <= MASS_TOL


@pytest.mark.parametrize("name", ALL)
def test_mujocos_mass_matrix_of_the_mjcf_matches_the_vendors_urdf(generated, name):
    robot, files = generated(name)
    check = mujoco_mass_matrix_error(robot, files.mjcf, n=N_SAMPLES)
    print(f"{name}: MuJoCo M(q) relative error {check.relative_error:.1e}")
    assert check.relative_error <= REL_TOL
    assert abs(check.model_mass - check.vendor_mass) <= MASS_TOL


def test_littledogs_general_model_matches_its_asset(tmp_path):
    """The general writer on ``load("littledog")`` against LittleDog's committed URDF (written
    from wbj.model by the LittleDog path, which stays)."""
    robot = robots.load("littledog")
    check = mass_matrix_error(robot, write_robot(robot, tmp_path).urdf, n=N_SAMPLES)
    assert check.relative_error <= REL_TOL
    assert abs(check.model_mass - check.vendor_mass) <= MASS_TOL


@pytest.mark.parametrize("name", ALL)
def test_both_engines_load_the_models_with_the_robots_mass(generated, name):
    import mujoco

    robot, files = generated(name)
    loaded = load_in_engines(files)
    assert loaded.pybullet_output == ""
    assert abs(loaded.pybullet_mass - robot.mass) <= MASS_TOL
    assert sorted(loaded.pybullet_joints) == sorted(robot.joint_names)
    assert loaded.mujoco_output == "" and loaded.mujoco_warnings == {}
    assert abs(loaded.mujoco_mass - robot.mass) <= MASS_TOL
    model = mujoco.MjModel.from_xml_path(str(files.mjcf))
    for slot in robot.legs:
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{slot}_foot") >= 0
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{slot}_foot") >= 0
    for joint in robot.joint_names:
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint) >= 0


@pytest.mark.parametrize("name", ALL)
def test_the_robot_stands_on_its_four_point_feet(generated, name):
    """At the standing posture, the lowest foot 0.1 mm into the ground, only the point feet touch
    it in both engines; MuJoCo finds no other contact (body and thighs excluded in the MJCF),
    PyBullet none but body-thigh pairs (its URDF cannot exclude them; the world must)."""
    robot, files = generated(name)
    contacts = standing_contacts(robot, files)
    assert list(contacts.mujoco) == sorted((f"{slot}_foot", "ground") for slot in robot.legs)
    assert sorted(set(contacts.pybullet_ground)) == sorted(robot.legs)
    assert set(contacts.pybullet_ground) <= set(robot.legs)
    thighs = {tuple(sorted((robot.root_link, c.link_names[1]))) for c in robot.chains}
    assert set(contacts.pybullet_self) <= thighs


def test_the_engine_check_sees_pybullets_warnings(tmp_path):
    """The capture works: the vendor's A1 (a base link without <inertial>) makes PyBullet warn."""
    robot = robots.load("a1")
    files = RobotFiles([], Path(robot.urdf_path), tmp_path / "unused.xml")
    (tmp_path / "unused.xml").write_text('<mujoco model="empty"/>')
    assert "No inertial data" in load_in_engines(files).pybullet_output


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

    if codegen_runtime.backend() != "compiled":
        pytest.skip("the pure CasADi backend builds the functions in memory, writes no code")
    monkeypatch.setenv("WBJ_CACHE_DIR", str(tmp_path))
    robot = robots.load("solo12")
    q = robot.q_nominal + 0.1
    feet = robot.kinematics.feet_body(q)
    folder = code.code_dir(robot)
    assert folder.parent == tmp_path / "robots"
    assert folder.name.startswith("solo12_") and (folder / "manifest.json").is_file()
    expected = np.array(kinematics_function(robot)(q)[0]).T
    np.testing.assert_allclose(feet, expected, rtol=0, atol=1e-15)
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
