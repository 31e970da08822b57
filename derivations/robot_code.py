"""The CasADi code of any :class:`~wbj.robots.robot.Robot`: C source, header and manifest per
robot, deterministically (LittleDog's committed code is :mod:`derivations.codegen`'s).

Two compilation units, as LittleDog's first two:

- ``kinematics``: ``kinematics_<id>(q_a) -> (feet_body, com_body, leg_jacobians, com_jacobian)``
  (:func:`wbj.robots.kinematics.kinematics_function`: ``derivations.legs.general_leg`` at the
  robot's numbers);
- ``jacobians``: ``jacobians_<id>_<stance>(R_b, q_a) -> (cob, angular, com, swing)`` for every
  stance set of :data:`wbj.model.STANCE_SETS` (:func:`wbj.robots.jacobians.jacobians_function`,
  eq. 10, 12, 14, 16).

``<id>`` is ``robot.identifier``; the files are ``wbj_<id>_<unit>.c`` / ``.h`` and
``manifest.json``, which records the robot's name, ``description_sha256`` (the SHA-256 of every
number of its description, ``robot.model_hash``), ``kinematics_sha256``
(``robot.description_hash``: the numbers the code depends on), the source URDF's file name and
SHA-256, the units with their C file's SHA-256 and every function's inputs and outputs.
``python -m derivations --robot NAME`` writes them (with the simulation models); other robots'
code is written on first use into the compile cache by :mod:`wbj.robots.code`, from this module.
"""

from __future__ import annotations

import hashlib
import json
import tempfile
from pathlib import Path

import casadi as ca

from derivations.codegen import c_code, signature
from wbj import model
from wbj.robots.description import RobotDescription

MANIFEST = "manifest.json"


def banner(robot: RobotDescription) -> str:
    """The comment that opens each C file of ``robot``."""
    return (
        f"/* wbj generated code for the robot {robot.name!r}: written by\n"
        " * derivations/robot_code.py (python -m derivations --robot, or wbj.robots on first\n"
        " * use) from the sympy derivations in derivations/legs.py and derivations/wholebody.py.\n"
        f" * Description sha256 {robot.model_hash}. DO NOT EDIT: regenerate instead. */\n"
    )


def unit_file(robot: RobotDescription, unit: str) -> str:
    """The C file name of ``robot``'s compilation unit ``unit``: ``wbj_<id>_<unit>.c``."""
    return f"wbj_{robot.identifier}_{unit}.c"


def robot_units(robot: RobotDescription) -> dict[str, list[ca.Function]]:
    """``robot``'s CasADi functions by compilation unit, both in a fixed order."""
    from wbj.robots.jacobians import jacobians_function
    from wbj.robots.kinematics import kinematics_function

    return {
        "kinematics": [kinematics_function(robot)],
        "jacobians": [jacobians_function(robot, stance) for stance in model.STANCE_SETS],
    }


def urdf_sha256(robot: RobotDescription) -> str:
    """SHA-256 (hex) of the bytes of ``robot``'s source URDF file."""
    return hashlib.sha256(Path(robot.urdf_path).read_bytes()).hexdigest()


def code_files(robot: RobotDescription) -> dict[str, bytes]:
    """Every file of ``robot``'s code by file name: per unit its C source and header, then
    :data:`MANIFEST`. Deterministic: the same description gives the same bytes."""
    units = robot_units(robot)
    files: dict[str, bytes] = {}
    sources: dict[str, dict[str, str]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for unit, functions in units.items():
            name = unit_file(robot, unit)
            source, header = c_code(name, functions, Path(tmp), banner(robot))
            files[name] = source
            files[Path(name).with_suffix(".h").name] = header
            sources[unit] = {
                "c_source": name,
                "header": Path(name).with_suffix(".h").name,
                "sha256": hashlib.sha256(source).hexdigest(),
            }
    manifest = {
        "generated_by": "derivations/robot_code.py (python -m derivations --robot); do not edit",
        "robot": robot.name,
        "identifier": robot.identifier,
        "description_sha256": robot.model_hash,
        "kinematics_sha256": robot.description_hash,
        "urdf_file": Path(robot.urdf_path).name,
        "urdf_sha256": urdf_sha256(robot),
        "joint_names": list(robot.joint_names),
        "casadi_version": ca.__version__,
        "units": sources,
        "functions": [signature(f, unit) for unit, fs in units.items() for f in fs],
    }
    files[MANIFEST] = (json.dumps(manifest, indent=2) + "\n").encode()
    return files
