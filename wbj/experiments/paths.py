"""Where the commands write and what they read by default.

The rule:

* **outputs** (``results/``, ``figures/``, GIFs) go under ``--out``, whose default is the current
  directory (:func:`default_out`), never under the installed package;
* **study specs** a command reads by default (``ensemble.toml``, ...) are package data:
  :func:`study_spec` finds one in the checkout's ``studies/`` when wbj runs from a checkout, else
  among the installed ``wbj.studies`` files; a spec path a user gives that does not exist is
  looked up there by its file name too (``wbj study studies/period.toml`` from any directory);
* **committed results** read for comparison (``results/ensemble.csv``, ``results/walk.csv``) come
  from the checkout (:data:`~wbj.experiments.REPO_ROOT`); an installed copy has none.
"""

from __future__ import annotations

import importlib.resources
from pathlib import Path

from wbj.experiments import REPO_ROOT

__all__ = ["default_out", "resolve_spec", "study_spec"]


def default_out() -> Path:
    """The default ``--out``: the current directory."""
    return Path.cwd()


def study_spec(name: str) -> Path:
    """The study spec ``name`` (a file name such as ``"ensemble.toml"``): the checkout's
    ``studies/<name>`` if there is one, else the installed package's copy.

    Raises:
        FileNotFoundError: no spec of that name in either place.
    """
    checkout = REPO_ROOT / "studies" / name
    if checkout.is_file():
        return checkout
    try:
        installed = Path(str(importlib.resources.files("wbj.studies").joinpath(name)))
    except ModuleNotFoundError:  # a checkout on the path, not installed: studies/ only
        installed = None
    if installed is not None and installed.is_file():
        return installed
    raise FileNotFoundError(f"no study spec {name!r} in {checkout.parent} or in wbj.studies")


def resolve_spec(path: Path) -> Path:
    """``path`` if it exists, else the bundled spec of its file name if there is one, else
    ``path`` (whose reading then fails with its own message)."""
    if path.exists():
        return path
    try:
        return study_spec(path.name)
    except FileNotFoundError:
        return path
