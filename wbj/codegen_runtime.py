"""Load the generated CasADi functions of ``wbj/generated/``: compiled C where a compiler is
present, the serialised CasADi functions (pure, slower) where it is not.

The C source is split into *units*, one per family of functions (``kinematics``,
``jacobians``, ``tick_hybrid``, ..., ``hqp``; the manifest gives each function's unit). A unit is
compiled once per machine, the first time one of its functions is asked for, into a cache
directory (``$WBJ_CACHE_DIR``, else ``~/.cache/wbj``), keyed by the SHA-256 of its C source and
the compiler flags (:data:`COMPILE_FLAGS`: a library built with other flags is never reused).
The build is written atomically and under a lock file, so concurrent processes never load a
partial file and never build the same unit twice. :func:`compile_units` builds several units
in parallel (a driver calls it before starting its workers). Set ``WBJ_BACKEND=casadi`` to force
the pure fallback.

:class:`FastFunction` wraps one function behind CasADi's buffer interface: its inputs and outputs
live in preallocated numpy arrays and a call is a single C call, a few microseconds from Python.
"""

from __future__ import annotations

import fcntl
import functools
import hashlib
import itertools
import json
import os
import shutil
import subprocess
import tempfile
import time
from collections.abc import Iterable
from contextlib import ExitStack, contextmanager
from importlib import resources
from pathlib import Path
from typing import IO, NamedTuple

import casadi as ca
import numpy as np

BASENAME = "wbj_generated"
OPTIMISATION_LEVELS = ("-O0", "-O1", "-O2", "-O3", "-Os")
"""The optimisation levels ``$WBJ_COMPILE_OPT`` may choose (default ``-O1``)."""


def _optimisation() -> str:
    """The compiler's optimisation level: ``$WBJ_COMPILE_OPT`` if it is one of
    :data:`OPTIMISATION_LEVELS`, else ``-O1`` (with a warning if it was set to something else)."""
    level = os.environ.get("WBJ_COMPILE_OPT", "").strip()
    if level in OPTIMISATION_LEVELS:
        return level
    if level:
        import warnings

        warnings.warn(f"WBJ_COMPILE_OPT={level!r} is none of {OPTIMISATION_LEVELS}; using -O1",
                      stacklevel=2)  # fmt: skip
    return "-O1"


COMPILE_FLAGS = (_optimisation(), "-shared", "-fPIC")
"""``-O1`` by default: the 2.8 MB source compiles in ~2/3 of ``-O2``'s CPU time, and the ticks run
as fast with bitwise the same outputs (BENCHMARKS.md, the ``reproduce`` paragraph of issue 16's
section). ``$WBJ_COMPILE_OPT`` picks another level; the test suite compiles at ``-O0`` (the root
``conftest.py``: half of ``-O1``'s compile time, the same outputs bitwise, which
``tests/test_codegen_cache.py`` checks)."""


def generated_dir() -> Path:
    """The folder of the generated files inside the installed package."""
    return Path(str(resources.files("wbj") / "generated"))


@functools.cache
def manifest() -> dict:
    """The manifest written by ``python -m derivations`` (units, functions, shapes, hashes)."""
    return json.loads((generated_dir() / "manifest.json").read_text())


def units() -> tuple[str, ...]:
    """The compilation units of the generated C, in the manifest's order."""
    return tuple(manifest()["units"])


def unit_of(name: str) -> str:
    """The compilation unit of the generated function ``name``.

    Raises:
        ValueError: no generated function has that name.
    """
    for f in manifest()["functions"]:
        if f["name"] == name:
            return f["unit"]
    raise ValueError(f"no generated function {name!r}; run `python -m derivations`")


def _check_unit(unit: str) -> str:
    if unit not in manifest()["units"]:
        raise ValueError(f"unknown compilation unit {unit!r}; choose one of {units()}")
    return unit


def _cache_dir() -> Path:
    root = os.environ.get("WBJ_CACHE_DIR") or Path.home() / ".cache" / "wbj"
    return Path(root)


def _source(unit: str) -> Path:
    return generated_dir() / manifest()["units"][_check_unit(unit)]["c_source"]


@functools.cache
def _source_hash(unit: str):
    """The SHA-256 state of ``unit``'s C source as installed, read once per process (a compile,
    a warm-up and every function's first load each ask for the library's path); copy it before
    updating."""
    return hashlib.sha256(_source(unit).read_bytes())


def library_path(unit: str) -> Path:
    """Where the compiled library of ``unit``'s C source and :data:`COMPILE_FLAGS` is cached:
    its name holds the unit, and the SHA-256 of the source and the flags, so no other build is
    reused."""
    key = _source_hash(unit).copy()
    key.update(" ".join(COMPILE_FLAGS).encode())
    return _cache_dir() / f"{BASENAME}_{unit}_{key.hexdigest()[:16]}.so"


def _compiler() -> str | None:
    return os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")


@contextmanager
def _locked(library: Path):
    """Hold an exclusive lock on ``library``'s lock file (blocks while another process builds)."""
    with open(library.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


class CompileError(RuntimeError):
    """The C compiler failed on a generated unit (the message holds its output)."""


_POLL_S = 0.02  # [s] how often a parallel build looks for a finished compiler


class _Build(NamedTuple):
    """One compiler at work on one unit."""

    unit: str
    library: Path  # where the library goes once built
    tmp: str  # the file the compiler writes
    process: subprocess.Popen
    log: IO[bytes]  # the compiler's output (a file: a pipe could fill and stall it)

    def discard(self) -> None:
        self.log.close()
        Path(self.tmp).unlink(missing_ok=True)


def _start(unit: str, library: Path, compiler: str) -> _Build:
    """Start the compiler on ``unit``'s source, writing a temporary file beside ``library``."""
    fd, tmp = tempfile.mkstemp(dir=library.parent, suffix=".so.tmp")
    os.close(fd)
    log = tempfile.TemporaryFile()
    process = subprocess.Popen(
        [compiler, *COMPILE_FLAGS, "-o", tmp, str(_source(unit)), "-lm"],
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    return _Build(unit, library, tmp, process, log)


def compile_units(names: Iterable[str], jobs: int | None = None) -> list[Path]:
    """Build the libraries of the units ``names`` that are not cached yet, up to ``jobs``
    compilers at a time (default: one per CPU), the largest source first; returns their paths,
    in the order given.

    Raises:
        ValueError: an unknown unit.
        CompileError: no C compiler, no writable cache, or the compiler failed.
    """
    wanted = list(dict.fromkeys(_check_unit(u) for u in names))
    pending = [u for u in wanted if not library_path(u).exists()]
    if not pending:
        return [library_path(u) for u in wanted]
    compiler = _compiler()
    if compiler is None:
        raise CompileError("no C compiler (set CC, or install cc/gcc)")
    try:
        _cache_dir().mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CompileError(f"cache directory {_cache_dir()} is not writable: {exc}") from exc
    jobs = max(1, jobs or os.cpu_count() or 1)
    # one global order (largest first, then by name) in which every process takes the lock
    # files, so two processes never deadlock; the largest first shortens the parallel build
    pending.sort(key=lambda u: (-_source(u).stat().st_size, u))
    with ExitStack() as stack:
        running: list[_Build] = []
        while pending or running:
            while pending and len(running) < jobs:
                unit = pending.pop(0)
                library = library_path(unit)
                stack.enter_context(_locked(library))
                if library.exists():  # built by another process while this one waited
                    continue
                running.append(_start(unit, library, compiler))
            if not running:
                break
            done = [build for build in running if build.process.poll() is not None]
            if not done:
                time.sleep(_POLL_S)
                continue
            for build in done:
                running.remove(build)
                if build.process.returncode != 0:
                    build.log.seek(0)
                    text = build.log.read().decode(errors="replace")[-2000:]
                    build.discard()
                    for other in running:
                        other.process.kill()
                        other.process.wait()
                        other.discard()
                    raise CompileError(f"compiling unit {build.unit!r} failed:\n{text}")
                os.replace(build.tmp, build.library)
                build.log.close()
    return [library_path(u) for u in wanted]


def _library(unit: str) -> Path:
    """The compiled library of ``unit``, built now if it is not cached."""
    library = library_path(unit)
    if not library.exists():
        compile_units([unit], jobs=1)
    return library


@functools.cache
def backend() -> str:
    """``"compiled"`` (the C libraries) or ``"casadi"`` (the serialised pure fallback).

    Compiled when ``WBJ_BACKEND`` is not ``casadi`` and the smallest unit, ``kinematics``,
    builds (a compiler is present and the cache is writable); then every unit is compiled C, so
    one process never mixes the two backends (they agree to ~1e-12, not bitwise)."""
    if os.environ.get("WBJ_BACKEND", "").lower() == "casadi":
        return "casadi"
    try:
        _library("kinematics")
    except (CompileError, OSError):
        return "casadi"
    return "compiled"


def is_ready(unit: str) -> bool:
    """``unit``'s functions load without compiling: the pure backend, or its library cached."""
    return backend() == "casadi" or library_path(unit).exists()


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
    """The generated CasADi function ``name`` from the active backend (compiled: its unit's
    library, built on first use)."""
    unit = unit_of(name)
    if backend() == "compiled":
        return external(name, _library(unit))
    return _serialised()[name]


_EXTERNALS: dict[int, tuple[ca.Function, Path]] = {}  # id -> (the function, kept; its library)


def external(name: str, library: Path) -> ca.Function:
    """CasADi's ``external`` of the function ``name`` in the compiled ``library``, its library
    remembered (:func:`library_of`: a compiled loop calls the same code without CasADi)."""
    f = ca.external(name, str(library))
    _EXTERNALS[id(f)] = (f, Path(library))
    return f


def library_of(f: ca.Function) -> Path | None:
    """The compiled library ``f`` was loaded from by :func:`external`, else ``None`` (a function
    in memory, under the pure backend)."""
    entry = _EXTERNALS.get(id(f))
    return entry[1] if entry is not None and entry[0] is f else None


class FastFunction:
    """One generated function behind CasADi's buffer interface.

    ``inputs[i]`` and ``outputs[i]`` are flat float64 arrays in CasADi's column-major order; the
    inputs are views into one array, :attr:`input_block`, so one check covers them all. Write the
    inputs in place, then :meth:`__call__` evaluates into the outputs.
    """

    def __init__(self, name: str, built: ca.Function | None = None) -> None:
        """``name``: a generated function's; ``built``: any CasADi function to wrap instead (a
        robot's kinematics built in memory, :mod:`wbj.robots.kinematics`)."""
        self.name = name
        self.function = built if built is not None else function(name)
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

    @property
    def library(self) -> Path | None:
        """The compiled library this function's code is in (:func:`library_of`), else ``None``."""
        return library_of(self.function)


def cache_dir() -> Path:
    """The compile cache: ``$WBJ_CACHE_DIR``, else ``~/.cache/wbj`` (not created here)."""
    return _cache_dir()


@contextmanager
def locked(path: Path):
    """Hold the exclusive lock of ``path`` (its ``.lock`` file, created with its folder), as
    every build of the cache does: a second process blocks until the first is done."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with _locked(path):
        yield


def library_for(source: bytes, stem: str, flags: tuple[str, ...] = ()) -> Path:
    """Where the library of the C ``source`` is cached: ``<cache>/<stem>_<key>.so``, the key
    the SHA-256 of the source, :data:`COMPILE_FLAGS` and any extra ``flags`` (a changed source,
    or other flags, gets a new library)."""
    key = hashlib.sha256(source)
    key.update(" ".join(COMPILE_FLAGS + tuple(flags)).encode())
    return _cache_dir() / f"{stem}_{key.hexdigest()[:16]}.so"


def build_library(source: bytes, stem: str, flags: tuple[str, ...] = ()) -> Path | None:
    """The compiled library of the C ``source`` (:func:`library_for`), built now with
    :data:`COMPILE_FLAGS` and the extra ``flags`` if it is not cached: atomically, under its
    lock file, so concurrent processes build it once and never load a partial file. ``None``
    when there is no compiler.

    Raises:
        CompileError: the compiler failed on the source.
    """
    library = library_for(source, stem, flags)
    if library.exists():
        return library
    compiler = _compiler()
    if compiler is None:
        return None
    with locked(library):
        if library.exists():
            return library
        fd, c_path = tempfile.mkstemp(dir=library.parent, suffix=".c.tmp")
        os.close(fd)
        Path(c_path).write_bytes(source)
        fd, so_tmp = tempfile.mkstemp(dir=library.parent, suffix=".so.tmp")
        os.close(fd)
        try:
            result = subprocess.run(
                [compiler, *COMPILE_FLAGS, *flags, "-x", "c", "-o", so_tmp, c_path, "-lm"],
                capture_output=True,
                text=True,
            )
            if result.returncode != 0:
                raise CompileError(f"compiling {stem!r} failed:\n{result.stdout}{result.stderr}")
            os.replace(so_tmp, library)
        finally:
            Path(c_path).unlink(missing_ok=True)
            Path(so_tmp).unlink(missing_ok=True)
    return library


def compiled(f: ca.Function) -> ca.Function:
    """``f`` (a function built at run time) as compiled C, or ``f`` itself under the pure
    backend (:func:`backend`) or without a compiler.

    The C is CasADi's code for ``f``, compiled once per machine by :func:`build_library` into
    the cache directory as ``wbj_rt_<name>_<key>.so``, the key the SHA-256 of that source and
    the flags (so a function whose numbers change gets a new library). A robot's own code is
    generated into files first (:mod:`wbj.robots.code`) and compiled by the same
    :func:`build_library`.

    Raises:
        CompileError: the compiler failed on the source (never expected: the code is CasADi's).
    """
    if backend() != "compiled":
        return f
    with tempfile.TemporaryDirectory() as tmp:
        name = f"wbj_rt_{f.name()}.c"
        cg = ca.CodeGenerator(name, {"with_header": False, "with_export": True})
        cg.add(f)
        cg.generate(tmp + os.sep)
        source = (Path(tmp) / name).read_bytes()
    library = build_library(source, f"wbj_rt_{f.name()}")
    return f if library is None else external(f.name(), library)
