"""Generated code: byte-identical on regeneration, and the compiled and pure backends agree."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from derivations import codegen
from derivations.urdf import urdf_text
from wbj import codegen_runtime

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
    for name in ("wbj_generated.c", "wbj_generated.h"):
        head = (codegen.GENERATED_DIR / name).read_text()[:400]
        assert "DO NOT EDIT" in head and "derivations/codegen.py" in head
    manifest = json.loads((codegen.GENERATED_DIR / "manifest.json").read_text())
    assert "do not edit" in manifest["generated_by"]


_PROBE = """
import json, sys
import numpy as np
from wbj import jacobians, kinematics, codegen_runtime
from wbj.controllers import make_tick
from wbj.model import Q_NOMINAL, LEGS
q = Q_NOMINAL + 0.05
R = np.eye(3)
out = {
    "backend": codegen_runtime.backend(),
    "feet": kinematics.feet_body(q).tolist(),
    "com": jacobians.com(R, q, ("FL", "BL", "BR")).tolist(),
    "tick": make_tick("hybrid", ("FL", "BL", "BR"))(
        np.array([0, 0, 0.14]), R, q, np.r_[0, 0, 0.13, 0.05, 0, 0], np.zeros(6)
    ).qd_a.tolist(),
}
print(json.dumps(out))
"""


def _probe(backend: str) -> dict:
    env = dict(os.environ, WBJ_BACKEND=backend)
    done = subprocess.run(
        [sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_compiled_and_pure_backends_agree():
    compiled, pure = _probe("compiled"), _probe("casadi")
    assert pure["backend"] == "casadi"
    assert compiled["backend"] == codegen_runtime.backend()
    for key in ("feet", "com", "tick"):
        np.testing.assert_allclose(compiled[key], pure[key], rtol=0, atol=1e-12, err_msg=key)
