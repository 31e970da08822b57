"""Generated code: byte-identical on regeneration, and the compiled and pure backends agree."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from derivations import codegen
from derivations.urdf import urdf_text

REPO = Path(__file__).resolve().parent.parent


def test_regeneration_is_byte_identical(tmp_path):
    """What ``python -m derivations`` writes equals the committed files, byte for byte."""
    written = codegen.generate(tmp_path)
    for path in written:
        committed = codegen.GENERATED_DIR / path.name
        assert committed.read_bytes() == path.read_bytes(), f"{path.name} differs: regenerate"
    urdf = (REPO / "wbj" / "assets" / "littledog.urdf").read_text()
    assert urdf == urdf_text(), "wbj/assets/littledog.urdf differs: regenerate"


def test_generated_files_say_do_not_edit():
    manifest = json.loads((codegen.GENERATED_DIR / "manifest.json").read_text())
    assert "do not edit" in manifest["generated_by"]
    sources = [codegen.GENERATED_DIR / u["c_source"] for u in manifest["units"].values()]
    assert len(sources) == len(codegen.all_units()) >= 8
    for source in sources:
        for path in (source, source.with_suffix(".h")):
            head = path.read_text()[:400]
            assert "DO NOT EDIT" in head and "derivations/codegen.py" in head, path.name


def test_the_folder_holds_exactly_the_manifest():
    """Every C file is a unit of the manifest with its SHA-256, every function names its unit,
    and no file of an earlier layout is left behind."""
    import hashlib

    manifest = json.loads((codegen.GENERATED_DIR / "manifest.json").read_text())
    expected = {"manifest.json", f"{codegen.BASENAME}.casadi"}
    for unit in manifest["units"].values():
        source = codegen.GENERATED_DIR / unit["c_source"]
        assert hashlib.sha256(source.read_bytes()).hexdigest() == unit["sha256"], source.name
        expected |= {source.name, source.with_suffix(".h").name}
    assert {p.name for p in codegen.GENERATED_DIR.iterdir() if p.is_file()} == expected
    assert {f["unit"] for f in manifest["functions"]} == set(manifest["units"])


_PROBE = """
import json
import numpy as np
from wbj import jacobians, kinematics, codegen_runtime
from wbj.controllers import CONTROLLERS, make_tick
from wbj.model import Q_NOMINAL, STANCE_SETS
from wbj.reference.sampling import random_states
out = {"backend": codegen_runtime.backend(), "feet": [], "com": [], "jacobians": [], "tick": []}
for st in random_states(4, seed=99):
    out["feet"].append(kinematics.feet_body(st.q_a).tolist())
    out["com"].append(kinematics.com_body(st.q_a).tolist())
    for stance in STANCE_SETS:
        J = jacobians.all_jacobians(st.R_b, st.q_a, stance)
        out["jacobians"].append([m.tolist() for m in (J.cob, J.angular, J.com)])
        for c in CONTROLLERS:
            tick = make_tick(c, stance, R_ref=st.R_ref, q_0=st.q_0)
            qd = tick(st.x_b, st.R_b, st.q_a, st.com_ref, st.swing_ref(stance)).qd_a
            out["tick"].append(qd.tolist())
print(json.dumps(out))
"""


def _probe(backend: str) -> dict:
    env = dict(os.environ, WBJ_BACKEND=backend)
    done = subprocess.run(
        [sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_compiled_and_pure_backends_agree():
    """The compiled C (-O2) and CasADi's virtual machine evaluate the same expression graph in
    double precision, in possibly different operation orders: agreement to 1e-12 on O(1) values
    (kinematics, Jacobians of every stance, ticks of every paper controller, rotated bodies)."""
    compiled = _probe("compiled")
    if compiled["backend"] != "compiled":
        pytest.skip(
            "no C compiler or no writable cache here: only the pure CasADi backend is available, "
            "so there is no second backend to compare it with"
        )
    pure = _probe("casadi")
    assert pure["backend"] == "casadi"
    for key in ("feet", "com", "jacobians", "tick"):
        a, b = np.asarray(compiled[key]), np.asarray(pure[key])
        assert a.shape == b.shape and a.size > 0, key
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12, err_msg=key)
