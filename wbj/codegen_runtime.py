"""Load the generated CasADi functions of ``wbj/generated/``: compiled C where a compiler is
present, the serialised CasADi functions (pure, slower) where it is not.

The compiled library is built once per machine and source file into a cache directory
(``$WBJ_CACHE_DIR``, else ``~/.cache/wbj``), keyed by the SHA-256 of the C source and the compiler
flags (:data:`COMPILE_FLAGS`: a library built with other flags is never reused), and written
atomically so concurrent processes never load a partial file. Set ``WBJ_BACKEND=casadi`` to force
the pure fallback.

:class:`FastFunction` wraps one function behind CasADi's buffer interface: its inputs and outputs
live in preallocated numpy arrays and a call is a single C call, a few microseconds from Python.
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
import os
import shutil
import subprocess
import tempfile
from importlib import resources
from pathlib import Path

import casadi as ca
import numpy as np

BASENAME = "wbj_generated"
COMPILE_FLAGS = ("-O1", "-shared", "-fPIC")
"""``-O1``: the 2.8 MB source compiles in ~2/3 of ``-O2``'s CPU time, and the ticks run as fast
with bitwise the same outputs (BENCHMARKS.md, the ``reproduce`` paragraph of issue 16's section)."""


def generated_dir() -> Path:
    """The folder of the generated files inside the installed package."""
    return Path(str(resources.files("wbj") / "generated"))


@functools.cache
def manifest() -> dict:
    """The manifest written by ``python -m derivations`` (functions, shapes, source hash)."""
    return json.loads((generated_dir() / "manifest.json").read_text())


def _cache_dir() -> Path:
    root = os.environ.get("WBJ_CACHE_DIR") or Path.home() / ".cache" / "wbj"
    return Path(root)


def library_path() -> Path:
    """Where the compiled library of the generated C source and :data:`COMPILE_FLAGS` is cached:
    its name holds the SHA-256 of the source and the flags, so no other build is reused."""
    source = generated_dir() / f"{BASENAME}.c"
    key = hashlib.sha256(source.read_bytes())
    key.update(" ".join(COMPILE_FLAGS).encode())
    return _cache_dir() / f"{BASENAME}_{key.hexdigest()[:16]}.so"


def _compile() -> Path | None:
    """Path of the compiled library, building it if needed; ``None`` without a C compiler."""
    source = generated_dir() / f"{BASENAME}.c"
    library = library_path()
    if library.exists():
        return library
    compiler = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        return None
    try:
        library.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=library.parent, suffix=".so")
    except OSError:  # no writable cache: use the pure fallback rather than fail
        return None
    os.close(fd)
    try:
        subprocess.run(
            [compiler, *COMPILE_FLAGS, "-o", tmp, str(source), "-lm"],
            check=True,
            capture_output=True,
        )
        os.replace(tmp, library)
    except (OSError, subprocess.CalledProcessError):
        Path(tmp).unlink(missing_ok=True)
        return None
    return library


@functools.cache
def backend() -> str:
    """``"compiled"`` (the C library) or ``"casadi"`` (the serialised pure fallback)."""
    if os.environ.get("WBJ_BACKEND", "").lower() == "casadi":
        return "casadi"
    return "compiled" if _compile() is not None else "casadi"


@functools.cache
def _serialised() -> dict[str, ca.Function]:
    data = (generated_dir() / f"{BASENAME}.casadi").read_text()
    deserializer = ca.StringDeserializer(data)
    functions = {}
    for _ in manifest()["functions"]:
        f = deserializer.unpack()
        functions[f.name()] = f
    return functions


@functools.cache
def function(name: str) -> ca.Function:
    """The generated CasADi function ``name`` from the active backend."""
    names = [f["name"] for f in manifest()["functions"]]
    if name not in names:
        raise ValueError(f"no generated function {name!r}; run `python -m derivations`")
    if backend() == "compiled":
        return ca.external(name, str(_compile()))
    return _serialised()[name]


class FastFunction:
    """One generated function behind CasADi's buffer interface.

    ``inputs[i]`` and ``outputs[i]`` are flat float64 arrays in CasADi's column-major order; the
    inputs are views into one array, :attr:`input_block`, so one check covers them all. Write the
    inputs in place, then :meth:`__call__` evaluates into the outputs.
    """

    def __init__(self, name: str) -> None:
        self.name = name
        self.function = function(name)
        f = self.function
        sizes = [f.nnz_in(i) for i in range(f.n_in())]
        self.input_block = np.zeros(sum(sizes))
        offsets = np.concatenate([[0], np.cumsum(sizes)])
        self.inputs = [self.input_block[a:b] for a, b in itertools.pairwise(offsets)]
        self.outputs = [np.zeros(f.nnz_out(i)) for i in range(f.n_out())]
        self._buffer, self._eval = f.buffer()
        for i, arr in enumerate(self.inputs):
            self._buffer.set_arg(i, memoryview(arr))
        for i, arr in enumerate(self.outputs):
            self._buffer.set_res(i, memoryview(arr))

    def __call__(self) -> None:
        self._eval()
