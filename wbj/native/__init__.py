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
"""

from __future__ import annotations

import ctypes
import functools
import os
from contextlib import contextmanager
from importlib import resources
from typing import NamedTuple

FLAGS = ("-ffp-contract=off", "-fno-builtin")
"""Extra compiler flags of every native library, beside
:data:`wbj.codegen_runtime.COMPILE_FLAGS`: no contraction of ``a * b + c`` into a fused
multiply-add (the default of GCC where the target has one: it rounds once where Python rounds
twice), and no built-in maths (``sin`` and ``cos`` of one angle are not fused into
``sincos``)."""

_disabled = 0  # nesting depth of disabled()


class DriveLayout(NamedTuple):
    """Where :mod:`drive.c`'s arguments live (its ``WBJ_IO_*``, ``WBJ_D_*``, ``WBJ_N_*``)."""

    # the pointer table's slots
    io_d: int = 0
    io_n: int = 1
    io_q_cmd: int = 2
    io_qd: int = 3
    io_kin_q: int = 4
    io_kin_feet: int = 5
    io_kin_jac: int = 6
    io_size: int = 7
    # the double block's offsets
    q_a: int = 0
    max_error: int = 12
    lower: int = 24
    upper: int = 36
    x_b: int = 48
    R_b: int = 51
    feet: int = 60
    fz: int = 72
    anchors: int = 76
    rotation: int = 88
    q_next: int = 97
    dt: int = 109
    anchor_force: int = 110
    d_size: int = 111
    # the int64 block's offsets
    anti_windup: int = 0
    reanchor: int = 1
    latch: int = 2
    has_rotation: int = 3
    k: int = 4
    stance: int = 5
    n_size: int = 9


DRIVE = DriveLayout()
"""The layout of ``drive.c``'s blocks (kept in step with its enums; tests check a run)."""


class PybulletStateLayout(NamedTuple):
    """Where :mod:`pybullet_state.c`'s arguments live (its ``WBJ_IO_*``, ``WBJ_S_*``,
    ``WBJ_C_*``, ``WBJ_M_*``)."""

    # the pointer table's slots
    io_s: int = 0
    io_c: int = 1
    io_m: int = 2
    io_in_contact: int = 3  # (4) bool
    io_size: int = 4
    # the state block's offsets
    x_b: int = 0
    R_b: int = 3
    v_b: int = 12
    omega_b: int = 15
    q: int = 18
    qd: int = 30
    tau: int = 42
    feet: int = 54
    force: int = 66
    point: int = 78
    non_foot: int = 90
    s_size: int = 91
    # the constants' offsets
    foot_point: int = 0
    reach2: int = 12
    c_size: int = 13
    # the int64 maps' offsets: then n_links link entries, then n_ground body ids
    n_joints: int = 0
    n_links: int = 1
    n_ground: int = 2
    link_leg: int = 3


PYBULLET_STATE = PybulletStateLayout()
"""The layout of ``pybullet_state.c``'s blocks (kept in step with its enums)."""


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
def _library(name: str, python: bool = False) -> ctypes.CDLL | None:
    """The compiled ``name.c`` (``python``: loaded as a :class:`ctypes.PyDLL`, its calls made
    with the interpreter's lock held and an exception they set raised), ``None`` without a
    compiler."""
    from wbj import codegen_runtime

    source = (resources.files("wbj") / "native" / f"{name}.c").read_bytes()
    path = codegen_runtime.build_library(source, f"wbj_native_{name}", FLAGS)
    if path is None:
        return None
    return (ctypes.PyDLL if python else ctypes.CDLL)(str(path))


class DriveFunctions(NamedTuple):
    """``drive.c``'s two entry points, each taking the drive's pointer table."""

    command: ctypes._CFuncPtr  # wbj_drive_command(io) -> 0 done, 1 re-anchor next
    reanchor: ctypes._CFuncPtr  # wbj_drive_reanchor(io) -> 0 done, 1 SVD needed, 2 singular


@functools.cache
def _drive() -> DriveFunctions | None:
    lib = _library("drive")
    if lib is None:
        return None
    functions = []
    for name in ("wbj_drive_command", "wbj_drive_reanchor"):
        f = getattr(lib, name)
        f.argtypes = [ctypes.c_void_p]
        f.restype = ctypes.c_int
        functions.append(f)
    return DriveFunctions(*functions)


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
    functions = []
    for name, argtypes in signatures.items():
        f = getattr(lib, name)
        f.argtypes = argtypes
        f.restype = ctypes.c_int
        functions.append(f)
    return PybulletStateFunctions(*functions)


def pybullet_state() -> PybulletStateFunctions | None:
    """``pybullet_state.c``'s functions, or ``None`` where the Python form is to be used."""
    return _pybullet_state() if enabled() else None
