"""A robot's generated code in the compile cache: written on first use, compiled once per machine.

LittleDog's code is committed (``wbj/generated/``); any other robot's is generated the first time
its kinematics or Jacobians are used, by the same writer as ``python -m derivations --robot``
(``derivations/robot_code.py``: C source, header and manifest per unit), into

    <cache>/robots/<id>_<key>/  wbj_<id>_kinematics.c/.h, wbj_<id>_jacobians.c/.h, manifest.json

and, beside them, each controller unit (``tick_hybrid``, ..., ``hqp``:
``derivations.robot_code.CONTROLLER_UNITS``) the first time that controller is used:
``wbj_<id>_<unit>.c/.h`` and its own manifest ``<unit>.json`` (:func:`unit_code`).

``<cache>`` is :func:`wbj.codegen_runtime.cache_dir`, ``<id>`` the robot's identifier and
``<key>`` the first 16 hex digits of ``robot.model_hash`` (every number of the description), so a
changed robot gets new code. The folder is written under its lock file (the compile cache's
locks, :func:`wbj.codegen_runtime.locked`), the manifest last: a folder with a manifest is
complete, and a second process waits rather than writes it twice. Each unit's C compiles with
:func:`wbj.codegen_runtime.build_library` into ``<cache>/wbj_<id>_<unit>_<key>.so`` (keyed by the
source's SHA-256 and the flags). A process that finds the code and the libraries cached loads
them without the sympy derivation. Under the pure backend (``WBJ_BACKEND=casadi``, or no
compiler) the functions are built in memory instead.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import casadi as ca

from wbj import codegen_runtime
from wbj.io import write_bytes
from wbj.robots.description import RobotDescription

MANIFEST = "manifest.json"  # as derivations.robot_code.MANIFEST
KEY_DIGITS = 16  # hex digits of robot.model_hash in the folder name


class RobotCode(NamedTuple):
    """A robot's generated code: its folder and its parsed manifest (units, functions,
    hashes)."""

    directory: Path
    manifest: dict

    def source(self, unit: str) -> Path:
        """The C source of ``unit`` (one the manifest lists)."""
        return self.directory / self.manifest["units"][unit]["c_source"]


def code_dir(robot: RobotDescription) -> Path:
    """Where ``robot``'s code lives in the compile cache (see the module docstring)."""
    key = robot.model_hash[:KEY_DIGITS]
    return codegen_runtime.cache_dir() / "robots" / f"{robot.identifier}_{key}"


KINEMATICS_UNITS = ("kinematics", "jacobians")
"""The units of :data:`MANIFEST` (the others are controller units, one manifest each)."""


def _complete(directory: Path, manifest_name: str = MANIFEST) -> dict | None:
    """The manifest ``manifest_name`` of ``directory`` when every C file it lists is there with
    its SHA-256."""
    path = directory / manifest_name
    if not path.exists():
        return None
    manifest = json.loads(path.read_text())
    for unit in manifest["units"].values():
        source = directory / unit["c_source"]
        if not source.exists() or hashlib.sha256(source.read_bytes()).hexdigest() != unit["sha256"]:
            return None
    return manifest


def write_code(robot: RobotDescription, directory: Path) -> list[Path]:
    """Write ``robot``'s code files (``derivations.robot_code.code_files``) into ``directory``,
    each whole, the manifest last; returns their paths in that order."""
    from derivations.robot_code import code_files

    files = code_files(robot)
    order = [name for name in files if name != MANIFEST] + [MANIFEST]
    return [write_bytes(directory / name, files[name]) for name in order]


def robot_code(robot: RobotDescription) -> RobotCode:
    """``robot``'s code in the compile cache, generated now (under the lock) if it is not there
    or not whole."""
    directory = code_dir(robot)
    manifest = _complete(directory)
    if manifest is None:
        with codegen_runtime.locked(directory):
            manifest = _complete(directory)
            if manifest is None:
                write_code(robot, directory)
                manifest = _complete(directory)
                assert manifest is not None
    return RobotCode(directory, manifest)


def unit_code(robot: RobotDescription, unit: str) -> RobotCode:
    """The code of ``robot``'s ``unit``: :func:`robot_code` for the kinematics and Jacobians; a
    controller unit's own files (``derivations.robot_code.controller_files``: C source, header,
    manifest ``<unit>.json`` last), generated now under the folder's lock if not there or not
    whole. The manifest of the result lists ``unit`` only.

    Raises:
        ValueError: ``unit`` is no unit of a robot's code.
    """
    if unit in KINEMATICS_UNITS:
        return robot_code(robot)
    from derivations.robot_code import CONTROLLER_UNITS, controller_files, controller_manifest

    if unit not in CONTROLLER_UNITS:
        units = (*KINEMATICS_UNITS, *CONTROLLER_UNITS)
        raise ValueError(f"unknown unit {unit!r} of a robot's code; choose one of {units}")
    directory, name = code_dir(robot), controller_manifest(unit)
    manifest = _complete(directory, name)
    if manifest is None:
        with codegen_runtime.locked(directory):
            manifest = _complete(directory, name)
            if manifest is None:
                files = controller_files(robot, unit)
                for file_name in [n for n in files if n != name] + [name]:
                    write_bytes(directory / file_name, files[file_name])
                manifest = _complete(directory, name)
                assert manifest is not None
    return RobotCode(directory, manifest)


_LIBRARIES: dict[tuple[str, str], Path | None] = {}


def library(robot: RobotDescription, unit: str) -> Path | None:
    """The compiled library of ``robot``'s ``unit`` (generated and built on first use); ``None``
    without a C compiler. Looked up once per process and cache folder.

    Raises:
        wbj.codegen_runtime.CompileError: the compiler failed.
    """
    key = (str(code_dir(robot)), unit)  # the cache folder (it moves with $WBJ_CACHE_DIR)
    if key not in _LIBRARIES:
        source = unit_code(robot, unit).source(unit).read_bytes()
        _LIBRARIES[key] = codegen_runtime.build_library(source, f"wbj_{robot.identifier}_{unit}")
    return _LIBRARIES[key]


def function(
    robot: RobotDescription, unit: str, name: str, build: Callable[[], ca.Function]
) -> ca.Function:
    """``robot``'s function ``name`` of ``unit``: from its compiled library, or ``build()`` (the
    same function in memory) under the pure backend or without a compiler."""
    if codegen_runtime.backend() == "compiled":
        path = library(robot, unit)
        if path is not None:
            return codegen_runtime.external(name, path)
    return build()
