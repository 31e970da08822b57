"""Compiled forms of the control loop's per-period Python: C beside this file, compiled once
per machine into the cache (:func:`wbj.codegen_runtime.build_library`, keyed by the source's
SHA-256 and the flags) and called through :mod:`ctypes`.

Each C function is the same arithmetic as a Python form that stays in the package, operation
for operation and in the same order, in IEEE-754 double precision: compiled with
:data:`FLAGS` (no fused multiply-add; ``sin``/``cos`` stay the libm calls Python's ``math``
makes), its results are bitwise the Python form's, so a run is the same run either way (the
tests check both on seeded inputs and on whole runs). Python falls back to its own form where
there is no compiler, under the pure backend (``WBJ_BACKEND=casadi``), with ``WBJ_NATIVE=0``,
or inside :func:`disabled`.

- ``drive.c``: the servo drive's command of one period (:class:`wbj.simulation.Drive`): the
  integration, the window and limits' clips, the anchors and the re-anchoring's Kabsch fit and
  leg solves (:data:`DRIVE`).
- ``pybullet_state.c``: the PyBullet world's measured state from PyBullet's result tuples
  (:class:`wbj.sim.World`): the joints, the feet, the contacts' classification and sums, the
  base (:data:`PYBULLET_STATE`).
- ``mujoco_state.c``: the MuJoCo world's measured state from its ``mjData``
  (:class:`wbj.sim.MujocoWorld`, the elliptic cone), built against the installed mujoco
  wheel's headers, its version in the cache key (:data:`MUJOCO_STATE`).
- ``mujoco_loop.c``: whole control periods of a case on the MuJoCo world
  (:mod:`wbj.compiled_loop`): the state read, the tick's and the kinematics' generated code, the
  drive, the log, the fall test and the servo's steps with MuJoCo's C functions, in one call
  (:data:`MUJOCO_LOOP`).
"""

from __future__ import annotations

import ctypes
import functools
import os
import re
from contextlib import contextmanager
from importlib import resources
from pathlib import Path
from types import SimpleNamespace
from typing import NamedTuple

FLAGS = ("-ffp-contract=off", "-fno-builtin")
"""Extra compiler flags of every native library, beside
:data:`wbj.codegen_runtime.COMPILE_FLAGS`: no contraction of ``a * b + c`` into a fused
multiply-add (the default of GCC where the target has one: it rounds once where Python rounds
twice), and no built-in maths (``sin`` and ``cos`` of one angle are not fused into
``sincos``)."""

_disabled = 0  # nesting depth of disabled()


def _layout(name: str) -> SimpleNamespace:
    """The offsets and sizes of ``name.c``'s blocks, read from its enums (the one place they
    are written): ``WBJ_<BLOCK>_<FIELD> = n`` becomes ``<field>`` (lower case), ``<block>_size``
    for ``SIZE``, and ``io_<field>`` for the pointer table's slots (block ``IO``).

    Raises:
        ValueError: two enums give one name.
    """
    source = (resources.files("wbj") / "native" / f"{name}.c").read_text()
    fields: dict[str, int] = {}
    for block, field, value in re.findall(r"\bWBJ_([A-Z0-9]+)_([A-Z0-9_]+)\s*=\s*(\d+)", source):
        key = f"{block}_{field}" if block == "IO" or field == "SIZE" else field
        if key.lower() in fields:
            raise ValueError(f"{name}.c: two enums give the name {key.lower()!r}")
        fields[key.lower()] = int(value)
    return SimpleNamespace(**fields)


DRIVE = _layout("drive")
"""``drive.c``'s layout: the pointer table's slots ``io_*``, the double block's offsets, the
int64 block's offsets (:func:`_layout`)."""

PYBULLET_STATE = _layout("pybullet_state")
"""``pybullet_state.c``'s layout: the pointer table's slots ``io_*``, the state block's, the
constants' and the int64 maps' offsets (:func:`_layout`)."""

MUJOCO_STATE = _layout("mujoco_state")
"""``mujoco_state.c``'s layout: the pointer table's slots ``io_*``, the state block's and the
int64 maps' offsets (:func:`_layout`)."""


MUJOCO_LOOP = _layout("mujoco_loop")
"""``mujoco_loop.c``'s layout: the pointer table's slots ``io_*``, the double block's and the
int64 block's offsets (:func:`_layout`)."""


def enabled() -> bool:
    """Whether the native forms may be used: the compiled backend
    (:func:`wbj.codegen_runtime.backend`), ``WBJ_NATIVE`` not ``0`` and not inside
    :func:`disabled`."""
    if _disabled or os.environ.get("WBJ_NATIVE", "1").strip() == "0":
        return False
    from wbj import codegen_runtime

    return codegen_runtime.backend() == "compiled"


@contextmanager
def disabled():
    """Use the Python forms inside this block (objects made inside it keep them)."""
    global _disabled
    _disabled += 1
    try:
        yield
    finally:
        _disabled -= 1


@functools.cache
def _library(name: str, python: bool = False,
             extra: tuple[str, ...] = ()) -> ctypes.CDLL | None:  # fmt: skip
    """The compiled ``name.c`` (``python``: loaded as a :class:`ctypes.PyDLL`, its calls made
    with the interpreter's lock held and an exception they set raised; ``extra``: more compiler
    flags, in the cache key), ``None`` without a compiler."""
    from wbj import codegen_runtime

    source = (resources.files("wbj") / "native" / f"{name}.c").read_bytes()
    path = codegen_runtime.build_library(source, f"wbj_native_{name}", FLAGS + extra)
    if path is None:
        return None
    return (ctypes.PyDLL if python else ctypes.CDLL)(str(path))


class DriveFunctions(NamedTuple):
    """``drive.c``'s two entry points, each taking the drive's pointer table."""

    command: ctypes._CFuncPtr  # wbj_drive_command(io) -> 0 done, 1 re-anchor next
    reanchor: ctypes._CFuncPtr  # wbj_drive_reanchor(io) -> 0 done, 1 SVD needed, 2 singular


def _functions(lib: ctypes.CDLL, signatures: dict[str, list]) -> list[ctypes._CFuncPtr]:
    """The functions of ``lib`` named by ``signatures`` (name -> argument types), each
    returning a C ``int``, in that order."""
    functions = []
    for name, argtypes in signatures.items():
        f = getattr(lib, name)
        f.argtypes = argtypes
        f.restype = ctypes.c_int
        functions.append(f)
    return functions


@functools.cache
def _drive() -> DriveFunctions | None:
    lib = _library("drive")
    if lib is None:
        return None
    ptr = [ctypes.c_void_p]
    return DriveFunctions(*_functions(lib, {"wbj_drive_command": ptr, "wbj_drive_reanchor": ptr}))


def drive() -> DriveFunctions | None:
    """``drive.c``'s functions, or ``None`` where the Python form is to be used
    (:func:`enabled`, or no compiler)."""
    return _drive() if enabled() else None


class PybulletStateFunctions(NamedTuple):
    """``pybullet_state.c``'s entry points (each returns 0, or raises PyBullet's malformed
    tuple as a Python exception)."""

    joints: ctypes._CFuncPtr  # wbj_pb_joints(joint_states, io, first)
    contacts: ctypes._CFuncPtr  # wbj_pb_contacts(contact_points, foot_link_states, io)
    base: ctypes._CFuncPtr  # wbj_pb_base(position, quaternion, linear, angular, io)


@functools.cache
def _pybullet_state() -> PybulletStateFunctions | None:
    lib = _library("pybullet_state", python=True)
    if lib is None:
        return None
    obj, ptr = ctypes.py_object, ctypes.c_void_p
    signatures = {
        "wbj_pb_joints": [obj, ptr, ctypes.c_int],
        "wbj_pb_contacts": [obj, obj, ptr],
        "wbj_pb_base": [obj, obj, obj, obj, ptr],
    }
    return PybulletStateFunctions(*_functions(lib, signatures))


def pybullet_state() -> PybulletStateFunctions | None:
    """``pybullet_state.c``'s functions, or ``None`` where the Python form is to be used."""
    return _pybullet_state() if enabled() else None


@functools.cache
def _mujoco_state() -> ctypes._CFuncPtr | None:
    import mujoco

    include = Path(mujoco.__file__).parent / "include"
    version = mujoco.__version__.replace(".", "_")
    lib = _library("mujoco_state", extra=(f"-I{include}", f"-DWBJ_MUJOCO_VERSION_{version}"))
    if lib is None:
        return None
    return _functions(lib, {"wbj_mj_state": [ctypes.c_void_p, ctypes.c_int]})[0]


def mujoco_state() -> ctypes._CFuncPtr | None:
    """``mujoco_state.c``'s ``wbj_mj_state(io, valid)``, or ``None`` where the Python form is
    to be used (:func:`enabled`, no compiler, or no headers in the mujoco wheel)."""
    if not enabled():
        return None
    import mujoco

    if not (Path(mujoco.__file__).parent / "include" / "mujoco" / "mujoco.h").is_file():
        return None
    return _mujoco_state()


class MujocoLoopFunctions(NamedTuple):
    """``mujoco_loop.c``'s entry points, each taking the loop's pointer table."""

    loop: ctypes._CFuncPtr  # wbj_mj_loop(io, k_end, report_fall) -> a WBJ_CODE_*
    finish: ctypes._CFuncPtr  # wbj_mj_finish(io) -> a WBJ_CODE_*
    advance: ctypes._CFuncPtr  # wbj_mj_advance(io, q_cmd, qd_cmd) -> 0: the world's period


@functools.cache
def _mujoco_loop() -> MujocoLoopFunctions | None:
    import mujoco

    include = Path(mujoco.__file__).parent / "include"
    version = mujoco.__version__.replace(".", "_")
    lib = _library("mujoco_loop", extra=(f"-I{include}", f"-DWBJ_MUJOCO_VERSION_{version}"))
    if lib is None:
        return None
    ptr = ctypes.c_void_p
    signatures = {"wbj_mj_loop": [ptr, ctypes.c_longlong, ctypes.c_int], "wbj_mj_finish": [ptr],
                  "wbj_mj_advance": [ptr, ptr, ptr]}  # fmt: skip
    return MujocoLoopFunctions(*_functions(lib, signatures))


def mujoco_loop() -> MujocoLoopFunctions | None:
    """``mujoco_loop.c``'s functions, or ``None`` where the Python loop is to be used (as
    :func:`mujoco_state`)."""
    return _mujoco_loop() if mujoco_state() is not None else None


@functools.cache
def mujoco_functions() -> dict[str, int] | None:
    """The addresses of the MuJoCo C functions a compiled loop calls (``mj_step``,
    ``mj_kinematics``, ``mj_comPos``, ``mj_getState``, ``mj_setState``), from the wheel's
    ``libmujoco`` (the library its Python binding is linked to, already loaded: the same
    copy), or ``None`` where the wheel has no such library."""
    import mujoco

    libraries = sorted(Path(mujoco.__file__).parent.glob("libmujoco.so*"))
    if not libraries:
        return None
    lib = ctypes.CDLL(str(libraries[-1]))
    names = ("mj_step", "mj_kinematics", "mj_comPos", "mj_getState", "mj_setState")
    return {n: ctypes.cast(getattr(lib, n), ctypes.c_void_p).value for n in names}


class GeneratedCall:
    """A generated function's C entry point and its argument tables, to call it from C as
    CasADi does (``f(arg, res, iw, w, 0)``): the same compiled code, on the
    :class:`~wbj.codegen_runtime.FastFunction`'s own input and output arrays.

    Raises:
        ValueError: the function has no compiled library (:attr:`FastFunction.library`).
    """

    def __init__(self, fast) -> None:
        library = fast.library
        if library is None:
            raise ValueError(f"{fast.name} has no compiled library")
        lib = ctypes.CDLL(str(library))
        name = fast.function.name()
        self.address = ctypes.cast(getattr(lib, name), ctypes.c_void_p).value
        sizes = [ctypes.c_longlong() for _ in range(4)]
        work = getattr(lib, f"{name}_work")
        work.restype = ctypes.c_int
        if work(*(ctypes.byref(x) for x in sizes)):
            raise ValueError(f"{name}_work failed")
        n_arg, n_res, n_iw, n_w = (max(1, x.value) for x in sizes)
        self.arg = (ctypes.c_void_p * n_arg)(*(a.ctypes.data for a in fast.inputs))
        self.res = (ctypes.c_void_p * n_res)(*(r.ctypes.data for r in fast.outputs))
        self.iw = (ctypes.c_longlong * n_iw)()
        self.w = (ctypes.c_double * n_w)()
        self.fast = fast  # its arrays live as long as these tables
