"""Content addresses: a run's key is the hash of its inputs and of the code that computes it.

``run_key(run, code)`` = SHA-256 (hex, first 32 digits) of the canonical JSON of
:meth:`Run.inputs` (resolved SimConfig, gains, protocol, options with defaults, kind, target,
controller, seed, time scale) and of :func:`code_digest`: the package version, every file of
``wbj/generated/`` and ``wbj/assets/`` (generated code, robot files), the library source a run
executes (every ``wbj`` module but the drivers, figures and reference/peer code) and the
modules of the kinds and custom cases it names. A change to any of those gives new keys, so the
runner computes again; labels and the run's position in the study do not enter.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import json
from collections.abc import Iterable
from importlib import metadata
from pathlib import Path

from wbj.experiments.study.spec import Run

__all__ = ["code_digest", "run_key"]

PACKAGE = Path(__file__).resolve().parents[2]
_NOT_RUN = ("experiments", "figures", "reference", "peers", "bench.py", "__main__.py")
"""Parts of ``wbj`` that compute no run (drivers, drawing, the Pinocchio reference, peers)."""


def _version() -> str:
    try:
        return metadata.version("wbj")
    except metadata.PackageNotFoundError:  # pragma: no cover - a source tree without install
        return "unknown"


def _files() -> list[Path]:
    files = [
        p for sub in ("generated", "assets") for p in (PACKAGE / sub).rglob("*") if p.is_file()
    ]
    for p in PACKAGE.rglob("*.py"):
        rel = p.relative_to(PACKAGE)
        if rel.parts[0] not in _NOT_RUN and "__pycache__" not in rel.parts:
            files.append(p)
    return sorted(set(files))


def _module_file(target: str) -> Path | None:
    spec = importlib.util.find_spec(target.partition(":")[0])
    if spec is None or not spec.origin or not Path(spec.origin).is_file():
        return None  # a built-in or frozen module: its code comes with the Python version
    return Path(spec.origin)


@functools.lru_cache(maxsize=32)
def _digest(extra: tuple[str, ...]) -> str:
    h = hashlib.sha256(f"wbj {_version()}\n".encode())
    files = _files() + [f for f in (_module_file(t) for t in extra) if f is not None]
    for path in sorted(set(files)):
        rel = path.relative_to(PACKAGE.parent) if path.is_relative_to(PACKAGE.parent) else path
        h.update(f"{rel}\n".encode())
        h.update(hashlib.sha256(path.read_bytes()).digest())
    return h.hexdigest()


def code_digest(targets: Iterable[str] = ()) -> str:
    """The digest of the code a run executes; ``targets``: the ``"module:function"`` names of its
    kind and custom case (their modules join the digest)."""
    return _digest(tuple(sorted(set(targets))))


def run_key(run: Run, code: str) -> str:
    """The content address of ``run`` computed by ``code`` (:func:`code_digest`)."""
    text = json.dumps({"inputs": run.inputs(), "code": code}, sort_keys=True, allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()[:32]
