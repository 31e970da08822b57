"""The compiled libraries of the generated units (wbj.codegen_runtime): the cache key holds the
unit's C source and the compiler flags, a unit is compiled when first used and only then, two
processes building one unit at once leave one library, and a failing compiler is an error
naming the unit."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import textwrap

import pytest

from wbj import codegen_runtime
from wbj.controllers import ALL_CONTROLLERS, generated_units


def test_the_cache_key_holds_the_unit_and_the_compiler_flags(monkeypatch, tmp_path):
    monkeypatch.setenv("WBJ_CACHE_DIR", str(tmp_path))
    current = codegen_runtime.library_path("kinematics")
    assert current.parent == tmp_path
    assert current == codegen_runtime.library_path("kinematics")  # one source and flags
    others = {codegen_runtime.library_path(u) for u in codegen_runtime.units()}
    assert len(others) == len(codegen_runtime.units())  # one library per unit
    for other in (("-O2", "-shared", "-fPIC"), ("-O1", "-shared", "-fPIC", "-ffast-math")):
        if other == codegen_runtime.COMPILE_FLAGS:
            continue
        monkeypatch.setattr(codegen_runtime, "COMPILE_FLAGS", other)
        assert codegen_runtime.library_path("kinematics").parent == tmp_path
        assert codegen_runtime.library_path("kinematics") != current


def test_every_function_and_controller_has_a_unit():
    names = [f["name"] for f in codegen_runtime.manifest()["functions"]]
    assert {codegen_runtime.unit_of(n) for n in names} == set(codegen_runtime.units())
    for controller in ALL_CONTROLLERS:
        assert set(generated_units(controller)) <= set(codegen_runtime.units()), controller
    with pytest.raises(ValueError, match="no generated function"):
        codegen_runtime.unit_of("tick_hybrid_FL")
    with pytest.raises(ValueError, match="unknown compilation unit"):
        codegen_runtime.compile_units(["tick_nonsense"])
    with pytest.raises(ValueError, match="unknown controller"):
        generated_units("nonsense")


def _python(code: str, cache, **env) -> subprocess.CompletedProcess:
    environ = dict(os.environ, WBJ_CACHE_DIR=str(cache), **env)
    environ.pop("WBJ_BACKEND", None)
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], env=environ,
                          capture_output=True, text=True, timeout=300)  # fmt: skip


def _have_compiler() -> bool:
    return codegen_runtime._compiler() is not None


@pytest.mark.skipif(not _have_compiler(), reason="no C compiler: only the pure backend exists")
def test_a_unit_is_compiled_when_first_used_and_only_then(tmp_path):
    """Forward kinematics calls the ``kinematics`` unit only: a fresh cache then holds its
    library and no other (so a paper case never compiles task-priority or hqp)."""
    done = _python(
        """
        from wbj import codegen_runtime, kinematics
        from wbj.model import Q_NOMINAL
        kinematics.feet_body(Q_NOMINAL)
        print(codegen_runtime.backend())
        """,
        tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split()[-1] == "compiled"
    built = sorted(p.name for p in tmp_path.glob("*.so"))
    assert built == [codegen_runtime.library_path("kinematics").name], built
    assert not list(tmp_path.glob("*.tmp"))


@pytest.mark.skipif(not _have_compiler(), reason="no C compiler: only the pure backend exists")
def test_two_processes_building_one_unit_leave_one_library(tmp_path):
    """Both processes start together; the lock file makes the second wait for the first's
    build and load it: both evaluate, one library, no temporary file left."""
    code = """
        from wbj import codegen_runtime
        [path] = codegen_runtime.compile_units(["kinematics"])
        print(path)
        """
    environ = dict(os.environ, WBJ_CACHE_DIR=str(tmp_path))
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", textwrap.dedent(code)],
            env=environ,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for _ in range(2)
    ]
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), [err for _, err in outs]
    paths = {out.split()[-1] for out, _ in outs}
    assert len(paths) == 1
    assert sorted(p.name for p in tmp_path.glob("*.so")) == [os.path.basename(paths.pop())]
    assert not list(tmp_path.glob("*.tmp"))


def test_a_failing_compiler_is_an_error_naming_the_unit(tmp_path):
    """``compile_units`` raises with the unit's name and leaves nothing in the cache; the
    process then runs on the pure backend."""
    done = _python(
        """
        from wbj import codegen_runtime
        try:
            codegen_runtime.compile_units(["kinematics", "jacobians"])
        except codegen_runtime.CompileError as exc:
            print("error:", exc)
        print(codegen_runtime.backend())
        """,
        tmp_path,
        CC="false",
    )
    assert done.returncode == 0, done.stderr
    assert re.search(r"error: compiling unit '(kinematics|jacobians)' failed", done.stdout)
    assert done.stdout.split()[-1] == "casadi"
    assert not list(tmp_path.glob("*.so")) and not list(tmp_path.glob("*.tmp"))


@pytest.mark.skipif(not _have_compiler(), reason="no C compiler: only the pure backend exists")
def test_the_tests_optimisation_level_gives_the_defaults_outputs_bitwise(monkeypatch, tmp_path):
    """The suite compiles at ``-O0`` (the root conftest.py's ``$WBJ_COMPILE_OPT``); the default
    is ``-O1``. The kinematics and the hybrid's ticks built at both levels give bitwise the same
    outputs on seeded states and references, so every number the suite checks holds for the
    default build too."""
    import casadi as ca
    import numpy as np

    from wbj.controllers import DEFAULT_GAINS
    from wbj.model import STANCE_SETS
    from wbj.reference.sampling import random_states

    units = ["kinematics", "tick_hybrid"]
    libraries = {}
    for level in ("-O0", "-O1"):
        monkeypatch.setenv("WBJ_CACHE_DIR", str(tmp_path / level))
        monkeypatch.setattr(codegen_runtime, "COMPILE_FLAGS", (level, "-shared", "-fPIC"))
        libraries[level] = dict(zip(units, codegen_runtime.compile_units(units), strict=True))
    rng = np.random.default_rng(29)
    states = random_states(20, seed=29)
    functions = [f for f in codegen_runtime.manifest()["functions"] if f["unit"] in units]
    assert len(functions) == 1 + len(STANCE_SETS)
    compared = 0
    for f in functions:
        a, b = (ca.external(f["name"], str(libraries[level][f["unit"]])) for level in libraries)
        stance = tuple(f["name"].split("_")[2:]) if f["unit"] != "kinematics" else ()
        for st in states:
            value = {"x_b": st.x_b, "R_b": st.R_b, "q_a": st.q_a, "com_ref": st.com_ref,
                     "swing_ref": st.swing_ref(stance), "R_ref": st.R_ref, "q_0": st.q_0,
                     "cob_offset": rng.uniform(-0.02, 0.02, 3),
                     "gains": DEFAULT_GAINS.as_array()}  # fmt: skip
            args = [value[i["name"]] for i in f["inputs"]]
            for x, y in zip(a.call(args), b.call(args), strict=True):
                x, y = np.asarray(x), np.asarray(y)
                assert np.all(np.isfinite(x)), f["name"]
                # bitwise on any x86-64 CPU: the units are built without -march (SSE2 scalar),
                # and GCC neither reassociates (no -ffast-math) nor forms FMAs there
                assert np.array_equal(x, y), f["name"]
                compared += x.size
    assert compared > 1000


def test_a_hand_written_librarys_key_holds_its_extra_flags(monkeypatch, tmp_path):
    """``build_library``'s extra flags (the native forms' ``-ffp-contract=off``) are part of
    the key: the same source built without them is another library, and both run."""
    monkeypatch.setenv("WBJ_CACHE_DIR", str(tmp_path))
    source = b"double wbj_test_fma(double a, double b, double c) { return a * b + c; }\n"
    plain = codegen_runtime.build_library(source, "wbj_test")
    strict = codegen_runtime.build_library(source, "wbj_test", ("-ffp-contract=off",))
    assert plain is not None and strict is not None
    assert plain != strict and plain.exists() and strict.exists()
    assert strict == codegen_runtime.library_for(source, "wbj_test", ("-ffp-contract=off",))
    assert strict == codegen_runtime.build_library(source, "wbj_test", ("-ffp-contract=off",))
