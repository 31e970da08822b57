"""Write the CasADi functions of wbj into ``wbj/generated/``, deterministically.

Outputs (all committed, all "do not edit"):

- ``wbj_generated_<unit>.c`` / ``.h``: C code of one *unit* of functions (CasADi's code
  generator), one unit per family: ``kinematics``, ``jacobians``, each controller's ticks
  (``tick_hybrid``, ...) and ``hqp`` (:func:`all_units`). :mod:`wbj.codegen_runtime` compiles a
  unit once per machine, the first time one of its functions is used, so a run compiles only
  what it calls and separate units compile in parallel (the two task-priority and hqp units are
  half of the C source and most of its compile time; a paper case never calls them);
- ``wbj_generated.casadi``: the same functions serialised by CasADi, the pure-Python fallback
  used where no C compiler is present;
- ``manifest.json``: the units, each with its C file and that file's SHA-256 (the key of the
  compiled-library cache), and the functions, their unit, inputs and outputs with shapes.

Running the derivation twice gives byte-identical files; CI checks that the committed files equal a
fresh regeneration.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path

import casadi as ca

from derivations import controllers
from derivations.wholebody import leg_terms, whole_body
from wbj import model
from wbj.io import write_bytes

GENERATED_DIR = Path(__file__).resolve().parent.parent / "wbj" / "generated"
BASENAME = "wbj_generated"
BANNER = (
    "/* wbj generated code: written by derivations/codegen.py (python -m derivations) from the\n"
    " * sympy derivations in derivations/legs.py, derivations/wholebody.py and\n"
    " * derivations/controllers.py. DO NOT EDIT: regenerate instead. */\n"
)


def kinematics_function() -> ca.Function:
    """``kinematics(q_a) -> (feet_body (3, 4), com_body (3,), leg_jacobians (3, 12))``: eq. 1's
    FP_L, eq. 13's X_ML and the four J_leg,i side by side."""
    q_a = ca.SX.sym("q_a", 12)
    terms = leg_terms(q_a)
    feet = ca.horzcat(*[terms.foot[leg] for leg in model.LEGS])
    leg_jacobians = ca.densify(ca.horzcat(*[terms.jac[leg] for leg in model.LEGS]))
    return ca.Function(
        "kinematics",
        [q_a],
        [feet, terms.com, leg_jacobians],
        ["q_a"],
        ["feet_body", "com_body", "leg_jacobians"],
    )


def jacobians_function(stance: tuple[str, ...]) -> ca.Function:
    """``jacobians_<stance>(R_b, q_a) -> (cob, angular, com, swing)``, each (3, 12).

    eq. 10, 12 (as angular velocity), 14 and 16; ``swing`` is zero with four stance feet.
    """
    R_b, q_a = ca.SX.sym("R_b", 3, 3), ca.SX.sym("q_a", 12)
    wb = whole_body(R_b, leg_terms(q_a), stance)
    swing = wb.swing if wb.swing is not None else ca.SX.zeros(3, 12)
    outputs = [ca.densify(m) for m in (wb.cob, wb.angular, wb.com, swing)]
    return ca.Function(
        controllers.function_name("jacobians", stance),
        [R_b, q_a],
        outputs,
        ["R_b", "q_a"],
        ["cob", "angular", "com", "swing"],
    )


def all_units() -> dict[str, list[ca.Function]]:
    """Every generated function by compilation unit, both in a fixed order: ``kinematics``,
    ``jacobians`` (one function per stance set), ``tick_<controller>`` for each controller of
    :data:`derivations.controllers.CONTROLLERS` (``-`` as ``_``), ``hqp``."""
    units = {"kinematics": [kinematics_function()]}
    units["jacobians"] = [jacobians_function(stance) for stance in model.STANCE_SETS]
    for controller in controllers.CONTROLLERS:
        ticks = [controllers.tick(controller, stance) for stance in model.STANCE_SETS]
        units[f"tick_{controller.replace('-', '_')}"] = ticks
    units["hqp"] = [controllers.hqp_terms(stance) for stance in model.STANCE_SETS]
    return units


def unit_file(unit: str) -> str:
    """The C file name of compilation unit ``unit``."""
    return f"{BASENAME}_{unit}.c"


def _c_code(unit: str, functions: list[ca.Function], tmp: Path) -> tuple[bytes, bytes]:
    """The C source and header of one unit, each with :data:`BANNER`, generated in ``tmp``."""
    name = unit_file(unit)
    cwd = os.getcwd()
    os.chdir(tmp)
    try:
        cg = ca.CodeGenerator(name, {"with_header": True, "with_export": True})
        for f in functions:
            cg.add(f)
        cg.generate()
    finally:
        os.chdir(cwd)
    source = BANNER.encode() + (tmp / name).read_bytes()
    header = BANNER.encode() + (tmp / name).with_suffix(".h").read_bytes()
    return source, header


def _signature(f: ca.Function, unit: str) -> dict:
    def io(names, sizes):
        return [{"name": n, "shape": list(s)} for n, s in zip(names, sizes, strict=True)]

    return {
        "name": f.name(),
        "unit": unit,
        "inputs": io(f.name_in(), [f.size_in(i) for i in range(f.n_in())]),
        "outputs": io(f.name_out(), [f.size_out(i) for i in range(f.n_out())]),
    }


def generate(out_dir: Path = GENERATED_DIR) -> list[Path]:
    """Generate every file of ``wbj/generated/`` into ``out_dir``; returns the paths written.

    Files of an earlier layout (``wbj_generated*.c`` / ``.h`` that no unit writes) are removed,
    so the folder holds exactly what the manifest lists."""
    out_dir.mkdir(parents=True, exist_ok=True)
    units = all_units()
    files: dict[Path, bytes] = {}
    sources: dict[str, dict[str, str]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for unit, functions in units.items():
            source, header = _c_code(unit, functions, Path(tmp))
            c_path = out_dir / unit_file(unit)
            files[c_path] = source
            files[c_path.with_suffix(".h")] = header
            sources[unit] = {"c_source": c_path.name, "sha256": hashlib.sha256(source).hexdigest()}
    serializer = ca.StringSerializer()
    for functions in units.values():
        for f in functions:
            serializer.pack(f)
    files[out_dir / f"{BASENAME}.casadi"] = serializer.encode().encode()
    manifest = {
        "generated_by": "derivations/codegen.py (python -m derivations); do not edit",
        "casadi_version": ca.__version__,
        "units": sources,
        "functions": [_signature(f, unit) for unit, fs in units.items() for f in fs],
    }
    files[out_dir / "manifest.json"] = (json.dumps(manifest, indent=2) + "\n").encode()
    for stale in sorted({*out_dir.glob(f"{BASENAME}*.c"), *out_dir.glob(f"{BASENAME}*.h")}):
        if stale not in files:
            stale.unlink()
    for path, data in files.items():
        write_bytes(path, data)
    return list(files)
