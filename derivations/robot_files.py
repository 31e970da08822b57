"""Every file wbj generates for one robot: its CasADi code and its simulation URDF and MJCF.

``python -m derivations --robot NAME_OR_PATH [--out DIR]`` calls :func:`write_robot`. Without
``--out`` the files go to the robot's folder in the compile cache
(:func:`wbj.robots.code.code_dir`, under its lock), where the first use of the robot's kinematics
would write the same code: running the command there prepares a machine.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

from derivations.mjcf import robot_mjcf_text
from derivations.urdf import robot_urdf_text
from wbj import codegen_runtime
from wbj.io import write_bytes
from wbj.robots import code
from wbj.robots.description import RobotDescription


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
