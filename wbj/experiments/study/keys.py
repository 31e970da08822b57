"""Content addresses: a run's key is the hash of its inputs and of the code that computes it.

``run_key(run, code)`` = SHA-256 (hex, first 32 digits) of the canonical JSON of
:meth:`Run.inputs` (resolved SimConfig, gains, protocol, options with defaults, kind, target,
controller, seed, time scale) and of :func:`code_digest`: the package version, every file of
``wbj/generated/`` and ``wbj/assets/`` (generated code, robot files), and the source of every
module the run can execute: the modules of its kind and custom case and, transitively, every
``wbj`` module they import (:func:`code_closure`, read with :mod:`ast`: every ``import``
statement, at module level and inside functions alike, each module's enclosing packages, and the
lazy submodules of ``wbj``'s facade). A change to any of those gives new keys, so the runner
computes again; a change elsewhere (a walk's planner for a case run, a figure, another driver)
keeps them, so a long study survives work on unrelated code. Labels and the run's position in
the study do not enter.

A run of another robot than LittleDog's committed model (``Run.robot``) also runs code that
``derivations/`` writes for it into the compile cache (its ticks, kinematics, URDF and MJCF), so
its key also holds :func:`robot_code_digest`, the digest of ``derivations/``'s source; LittleDog's
keys do not (its generated code is committed under ``wbj/generated/``, in the code digest).
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib.util
import json
from collections.abc import Iterable
from importlib import metadata
from pathlib import Path

from wbj.experiments.study.spec import Run

__all__ = ["code_closure", "code_digest", "robot_code_digest", "run_key"]

PACKAGE = Path(__file__).resolve().parents[2]
_LAZY = "_LAZY_MODULES"
"""A package's tuple of submodule names that its ``__getattr__`` imports by name on first use."""
_OUTSIDE = "_OUTSIDE_RUNS"
"""A module's tuple of modules it imports only where no run goes (a viewer, an export: e.g.
``SimResult.to_html``); they stay out of the importing module's closure, so that work on them
keeps every run's key."""


def _version() -> str:
    try:
        return metadata.version("wbj")
    except metadata.PackageNotFoundError:  # pragma: no cover - a source tree without install
        return "unknown"


def _data_files() -> list[Path]:
    """The files beside the modules that a run executes or reads: the generated code, the
    robot assets, and the C of :mod:`wbj.native` (compiled at run time, so a changed C source
    is a changed run)."""
    data = [p for sub in ("generated", "assets") for p in (PACKAGE / sub).rglob("*") if p.is_file()]
    return data + sorted((PACKAGE / "native").glob("*.c"))


def _wbj_file(module: str) -> Path | None:
    """The source file of the ``wbj`` module ``module`` (``None``: not a module of wbj)."""
    pieces = module.split(".")
    if pieces[0] != "wbj":
        return None
    base = PACKAGE.joinpath(*pieces[1:])
    for path in (base / "__init__.py", base.with_suffix(".py")):
        if path.is_file():
            return path
    return None


def _module_name(path: Path) -> str:
    parts = ("wbj", *path.relative_to(PACKAGE).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported(path: Path, package: str) -> set[str]:
    """The modules named by the imports of ``path`` (``from a import b`` names ``a`` and, where
    it is a module, ``a.b``); ``package``: the module's package, for relative imports."""
    found: set[str] = set()
    tree = ast.parse(path.read_text(), str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            found.add(base)
            found |= {f"{base}.{a.name}" for a in node.names}
        elif isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == _LAZY for t in node.targets
        ):
            names = ast.literal_eval(node.value)
            found |= {f"{package}.{name}" for name in names}
    outside = _outside_runs(tree)
    return {m for m in found if not any(m == o or m.startswith(o + ".") for o in outside)}


def _outside_runs(tree: ast.Module) -> tuple[str, ...]:
    """The module-level ``_OUTSIDE_RUNS`` tuple of ``tree`` (empty where it has none)."""
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == _OUTSIDE for t in node.targets
        ):
            return tuple(ast.literal_eval(node.value))
    return ()


def _closure_files(start: Iterable[Path]) -> set[Path]:
    """``start`` and every ``wbj`` source file reachable from it by imports."""
    todo = list(start)
    seen: set[Path] = set()
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        inside = path.is_relative_to(PACKAGE)
        name = _module_name(path) if inside else ""
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        modules = _imported(path, package)
        if inside:  # importing a module runs its enclosing packages' __init__ first
            pieces = name.split(".")
            modules |= {".".join(pieces[:i]) for i in range(1, len(pieces))}
        todo += [f for f in (_wbj_file(m) for m in modules) if f is not None and f not in seen]
    return seen


def _module_file(target: str) -> Path | None:
    spec = importlib.util.find_spec(target.partition(":")[0])
    if spec is None or not spec.origin or not Path(spec.origin).is_file():
        return None  # a built-in or frozen module: its code comes with the Python version
    return Path(spec.origin)


def code_closure(targets: Iterable[str] = ()) -> list[Path]:
    """Every source file a run of the kinds and cases ``targets`` (``"module:function"``) can
    execute: their modules and the ``wbj`` modules they import, transitively; sorted."""
    starts = [f for f in (_module_file(t) for t in targets) if f is not None]
    starts.append(PACKAGE / "__init__.py")  # a worker imports wbj before any kind
    return sorted(_closure_files(starts))


@functools.lru_cache(maxsize=32)
def _digest(extra: tuple[str, ...]) -> str:
    h = hashlib.sha256(f"wbj {_version()}\n".encode())
    for path in sorted(set(_data_files()) | set(code_closure(extra))):
        rel = path.relative_to(PACKAGE.parent) if path.is_relative_to(PACKAGE.parent) else path
        h.update(f"{rel}\n".encode())
        h.update(hashlib.sha256(path.read_bytes()).digest())
    return h.hexdigest()


def code_digest(targets: Iterable[str] = ()) -> str:
    """The digest of the code a run executes; ``targets``: the ``"module:function"`` names of its
    kind and custom case (their modules join the digest)."""
    return _digest(tuple(sorted(set(targets))))


@functools.lru_cache(maxsize=1)
def robot_code_digest() -> str:
    """The digest of ``derivations/``'s Python source (what writes another robot's generated
    code and simulation files); ``""`` where the checkout has no ``derivations/``."""
    folder = PACKAGE.parent / "derivations"
    if not folder.is_dir():  # pragma: no cover - an installed wheel without derivations
        return ""
    h = hashlib.sha256()
    for path in sorted(folder.rglob("*.py")):
        h.update(f"{path.relative_to(folder)}\n".encode())
        h.update(hashlib.sha256(path.read_bytes()).digest())
    return h.hexdigest()


def run_key(run: Run, code: str) -> str:
    """The content address of ``run`` computed by ``code`` (:func:`code_digest`; a robot's run
    also by :func:`robot_code_digest`)."""
    content = {"inputs": run.inputs(), "code": code}
    if run.robot:
        content["robot_code"] = robot_code_digest()
    text = json.dumps(content, sort_keys=True, allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()[:32]
