"""Every file wbj generates for one robot: its CasADi code and its simulation URDF and MJCF.

``python -m derivations --robot NAME_OR_PATH [--out DIR]`` calls :func:`write_robot`. Without
``--out`` the files go to the robot's folder in the compile cache
(:func:`wbj.robots.code.code_dir`, under its lock), where the first use of the robot's kinematics
would write the same code: running the command there prepares a machine.

:func:`load_in_engines` loads the written models in PyBullet and MuJoCo (what the tests and
notebook 07 check: each engine's total mass and anything it printed or warned);
:func:`standing_contacts` lists what touches at the standing posture in each.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import NamedTuple

import numpy as np

from derivations.mjcf import robot_mjcf_text
from derivations.urdf import robot_urdf_text
from wbj import codegen_runtime
from wbj.io import write_bytes
from wbj.robots import code, collision
from wbj.robots.description import RobotDescription
from wbj.robots.robot import Robot


class RobotFiles(NamedTuple):
    """The paths written for one robot: ``code`` its C sources, headers and manifest (manifest
    last), ``urdf`` and ``mjcf`` its simulation models (``<id>.urdf``, ``<id>.xml``)."""

    code: list[Path]
    urdf: Path
    mjcf: Path

    def paths(self) -> list[Path]:
        """Every path, the models first."""
        return [self.urdf, self.mjcf, *self.code]


def model_files(robot: RobotDescription) -> dict[str, bytes]:
    """The simulation models of ``robot`` by file name: ``<id>.urdf`` and ``<id>.xml``."""
    return {
        f"{robot.identifier}.urdf": robot_urdf_text(robot).encode(),
        f"{robot.identifier}.xml": robot_mjcf_text(robot).encode(),
    }


def _write(robot: RobotDescription, out_dir: Path) -> RobotFiles:
    models = [write_bytes(out_dir / name, data) for name, data in model_files(robot).items()]
    return RobotFiles(code.write_code(robot, out_dir), models[0], models[1])


def write_robot(robot: RobotDescription, out_dir: Path | None = None) -> RobotFiles:
    """Write ``robot``'s code and models into ``out_dir`` (default: its compile-cache folder,
    under the lock); deterministic (the same description gives the same bytes)."""
    if out_dir is None:
        out_dir = code.code_dir(robot)
        with codegen_runtime.locked(out_dir):
            return _write(robot, out_dir)
    return _write(robot, Path(out_dir))


MUJOCO_STEPS = 100  # steps of 1 ms taken after loading (the robot falls; nothing may warn)


@contextlib.contextmanager
def captured_output() -> Iterator[list[str]]:
    """Everything written to the file descriptors 1 and 2 inside the block (a C library's
    output too), as a one-element list filled on exit."""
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


class EngineLoad(NamedTuple):
    """The simulation models as each engine loads them: ``pybullet_mass`` [kg] the sum of
    ``getDynamicsInfo`` masses over the base and links (DIRECT mode, inertias from the file),
    ``pybullet_joints`` its joint names, ``pybullet_output`` what it printed while loading;
    ``mujoco_mass`` [kg] ``mj_getTotalmass``, ``mujoco_output`` what it printed or warned while
    compiling and stepping, ``mujoco_warnings`` the nonzero ``data.warning`` counters after
    :data:`MUJOCO_STEPS` steps (by warning index)."""

    pybullet_mass: float
    pybullet_joints: tuple[str, ...]
    pybullet_output: str
    mujoco_mass: float
    mujoco_output: str
    mujoco_warnings: dict[int, int]


def load_in_engines(files: RobotFiles) -> EngineLoad:
    """Load ``files.urdf`` in PyBullet and ``files.mjcf`` in MuJoCo (then step it)."""
    import mujoco
    import pybullet as pb

    cid = pb.connect(pb.DIRECT)
    try:
        with captured_output() as pb_output:
            body = pb.loadURDF(
                str(files.urdf), flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid
            )
        n = pb.getNumJoints(body, physicsClientId=cid)
        pb_mass = sum(pb.getDynamicsInfo(body, k, physicsClientId=cid)[0] for k in range(-1, n))
        joints = tuple(pb.getJointInfo(body, j, physicsClientId=cid)[1].decode() for j in range(n))
    finally:
        pb.disconnect(cid)
    with warnings.catch_warnings(record=True) as caught, captured_output() as mj_output:
        warnings.simplefilter("always")
        model = mujoco.MjModel.from_xml_path(str(files.mjcf))
        data = mujoco.MjData(model)
        for _ in range(MUJOCO_STEPS):
            mujoco.mj_step(model, data)
    mj_text = mj_output[0] + "".join(f"{w.category.__name__}: {w.message}\n" for w in caught)
    counters = {i: int(w.number) for i, w in enumerate(data.warning) if w.number}
    return EngineLoad(
        float(pb_mass),
        joints,
        pb_output[0],
        float(mujoco.mj_getTotalmass(model)),
        mj_text,
        counters,
    )


STANDING_DEPTH = 1e-4  # [m] how far the lowest foot is pressed into the ground for the check


class StandingContacts(NamedTuple):
    """What touches at the standing posture, the robot level with its lowest foot pressed
    :data:`STANDING_DEPTH` into a ground plane: ``mujoco`` the geom pairs in contact (sorted
    names; ``<slot>_foot`` are the point feet); ``pybullet_ground`` for each PyBullet contact with
    the ground, the slot whose foot point it is at (within the foot radius plus 1 mm), else the
    link's name; ``pybullet_self`` the link pairs in contact with each other (self-collision on,
    parent and child excluded, as :class:`wbj.sim.World` loads LittleDog). Contacts are points of
    zero or negative distance (PyBullet also lists nearer ones)."""

    mujoco: tuple[tuple[str, str], ...]
    pybullet_ground: tuple[str, ...]
    pybullet_self: tuple[tuple[str, str], ...]


def _base_height(robot: Robot, foot_radius: float) -> float:
    feet = robot.kinematics.feet_body(robot.q_nominal)
    return float(-feet[:, 2].min() + foot_radius - STANDING_DEPTH)


def standing_contacts(
    robot: Robot, files: RobotFiles, foot_radius: float = collision.POINT_FOOT_RADIUS
) -> StandingContacts:
    """The contacts of both engines' models of ``robot`` at ``robot.q_nominal`` (see
    :class:`StandingContacts`); ``foot_radius`` [m] the models' point feet's."""
    import mujoco
    import pybullet as pb

    height = _base_height(robot, foot_radius)
    model = mujoco.MjModel.from_xml_path(str(files.mjcf))
    data = mujoco.MjData(model)
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in robot.joint_names]
    data.qpos[:] = 0.0
    data.qpos[2], data.qpos[3] = height, 1.0
    data.qpos[model.jnt_qposadr[ids]] = robot.q_nominal
    mujoco.mj_forward(model, data)

    def geom(g: int) -> str:
        return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom {g}"

    pairs = sorted(tuple(sorted((geom(c.geom1), geom(c.geom2)))) for c in data.contact[: data.ncon])
    feet = robot.kinematics.world_points(np.array([0.0, 0.0, height]), np.eye(3), robot.q_nominal)
    cid = pb.connect(pb.DIRECT)
    try:
        plane = pb.createMultiBody(
            0, pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid), physicsClientId=cid
        )
        flags = (
            pb.URDF_USE_INERTIA_FROM_FILE
            | pb.URDF_USE_SELF_COLLISION
            | pb.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
        )
        body = pb.loadURDF(str(files.urdf), [0, 0, height], flags=flags, physicsClientId=cid)
        names = {-1: robot.root_link}
        for j in range(pb.getNumJoints(body, physicsClientId=cid)):
            info = pb.getJointInfo(body, j, physicsClientId=cid)
            names[j] = info[12].decode()
            slot = robot.joint_names.index(info[1].decode())
            pb.resetJointState(body, j, robot.q_nominal[slot], physicsClientId=cid)
        pb.performCollisionDetection(physicsClientId=cid)
        ground = []
        for c in pb.getContactPoints(body, plane, physicsClientId=cid):
            if c[8] > 0.0:  # PyBullet also lists points closer than its threshold
                continue
            gaps = np.linalg.norm(feet.feet_world - np.array(c[5]), axis=1)
            near = int(np.argmin(gaps))
            at_foot = gaps[near] <= foot_radius + 1e-3
            ground.append(robot.legs[near] if at_foot else names[c[3]])
        own = {
            tuple(sorted((names[c[3]], names[c[4]])))
            for c in pb.getContactPoints(body, body, physicsClientId=cid)
            if c[8] <= 0.0
        }
    finally:
        pb.disconnect(cid)
    return StandingContacts(tuple(pairs), tuple(sorted(ground)), tuple(sorted(own)))
