"""What a run can be: the registry of run *kinds* and of named custom cases.

A kind is a function ``run(Run) -> Outcome`` named by an importable ``"module:function"`` string
(so that any worker process, on this machine or a cluster, can import it), the options it takes
with their defaults, and a check of its ``target``. Two kinds are built in:

* ``"case"`` (:mod:`~wbj.experiments.study.case_kind`): a paper case by number (1-4) or a custom
  case registered by name (:func:`register_case`), simulated by :func:`wbj.simulation.run`, on
  the run's robot (``Run.robot``: a paper case scaled to it);
* ``"walk"`` (:mod:`~wbj.experiments.study.walk_kind`): a crawl, ``target`` the terrain
  (``"flat"`` or ``"rough"``; the run's seed is the rough terrain's), on the run's robot
  (``Run.robot``: the crawl scaled to it).

Other drivers register theirs (:func:`register_kind`), for example a replay of recorded
trajectories. The registry travels with every task to the workers (:func:`snapshot`,
:func:`install`), so kinds and cases registered at run time in the client are known there too.

Shared preparation. A kind may name ``share`` (``run -> hashable``: runs with equal values share
a preparation, e.g. one robot and one case) and ``run_many`` (``runs -> list[Outcome]``); the
runner then sends such runs to one worker in one task (at most ``batch`` runs), so that the kind
can prepare once and :meth:`wbj.sim.World.snapshot` / ``restore`` the prepared state for each.

Merged runs. A kind without shared preparation may allow ``merge`` > 1: the runner then sends up
to that many of its runs in one task, independent of each other, to pay a task's fork and Dask
round trip once for them (``"case"``: 8; a walk, seconds long, goes alone).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

__all__ = [
    "CASES",
    "KINDS",
    "Kind",
    "Outcome",
    "install",
    "register_case",
    "register_kind",
    "resolve",
    "snapshot",
]


class Outcome(NamedTuple):
    """What a run gives back: its table row (scalars, SI units in the names) and, if the run
    asked to keep it, its :class:`~wbj.results.SimResult` (written to the store)."""

    row: dict[str, Any]
    result: Any = None  # wbj.results.SimResult | None


@dataclass(frozen=True)
class Kind:
    """One kind of run; every callable is an importable ``"module:function"`` string."""

    name: str
    run: str  # run(Run) -> Outcome
    options: Mapping[str, Any] = field(default_factory=dict)  # option name -> default value
    check: str | None = None  # check(Run) -> None, raises ValueError on a bad target/option
    warm: str | None = None  # warm() -> None, once per worker process before its first run
    cost: str | None = None  # cost(Run) -> float, relative wall time (longest runs go first)
    share: str | None = None  # share(Run) -> hashable: equal values may run in one task
    run_many: str | None = None  # run_many(list[Run]) -> list[Outcome] (with share)
    batch: int = 8  # [-] most runs of one task when shared
    merge: int = 1  # [-] most independent runs sent in one task (runner.singles_per_task)
    robots: bool = False  # takes Run.robot (another robot than LittleDog's committed model)


def resolve(target: str) -> Callable:
    """The object named by ``"module:attribute"`` (imported)."""
    module, _, attribute = target.partition(":")
    if not module or not attribute:
        raise ValueError(f"expected 'module:function', got {target!r}")
    obj: Any = importlib.import_module(module)
    for part in attribute.split("."):
        obj = getattr(obj, part)
    return obj


def _target(fn: str | Callable) -> str:
    if isinstance(fn, str):
        resolve(fn)  # fails now, not in a worker
        return fn
    name = f"{fn.__module__}:{fn.__qualname__}"
    if resolve(name) is not fn:
        raise ValueError(f"{name} is not importable by that name (a module-level function?)")
    return name


KINDS: dict[str, Kind] = {
    "case": Kind(
        "case",
        run="wbj.experiments.study.case_kind:run_case",
        options={"scale": 1.0, "rate": "quintic", "keep": False, "residual": False},
        check="wbj.experiments.study.case_kind:check",
        warm="wbj.experiments.study.case_kind:warm",
        cost="wbj.experiments.study.case_kind:cost",
        merge=8,  # a case run (~1 s) is short beside a task's own cost (~35 ms of CPU)
        robots=True,
    ),
    "walk": Kind(
        "walk",
        run="wbj.experiments.study.walk_kind:run_walk",
        options={"steps": 16, "option": "plain"},
        check="wbj.experiments.study.walk_kind:check",
        warm="wbj.experiments.study.case_kind:warm",
        cost="wbj.experiments.study.walk_kind:cost",
        robots=True,
    ),
}
"""Every kind of run by name."""

CASES: dict[str, str] = {
    "hold3": "wbj.experiments.sensitivity:hold_case",
    "com8_fast": "wbj.experiments.compare:com8_fast",
    "swing8_flat": "wbj.experiments.compare:swing8_flat",
}
"""Custom cases by name: ``"module:function"`` of a function ``() -> wbj.Case``."""


def register_kind(kind: Kind) -> Kind:
    """Add (or replace) a kind; its functions must be importable by name."""
    for name in ("run", "check", "warm", "cost", "share", "run_many"):
        value = getattr(kind, name)
        if value is not None:
            _target(value)
    if (kind.share is None) != (kind.run_many is None):
        raise ValueError(f"kind {kind.name!r}: share and run_many go together")
    KINDS[kind.name] = kind
    return kind


def register_case(name: str, factory: str | Callable) -> None:
    """Register a custom case: ``factory() -> wbj.Case``, a module-level function (or its
    ``"module:function"`` name). Studies then name it as a case, ``cases = ["name"]``."""
    if not isinstance(name, str) or not name or name.isdigit():
        raise ValueError(f"a custom case needs a non-numeric name, got {name!r}")
    CASES[name] = _target(factory)


class Registry(NamedTuple):
    """The registry as data, sent with every task."""

    kinds: tuple[Kind, ...]
    cases: tuple[tuple[str, str], ...]


def snapshot() -> Registry:
    """The current registry (kinds and custom cases)."""
    return Registry(tuple(KINDS.values()), tuple(sorted(CASES.items())))


def install(registry: Registry) -> None:
    """Make ``registry`` known in this process (a worker), on top of the built-in entries."""
    for kind in registry.kinds:
        KINDS[kind.name] = kind
    CASES.update(dict(registry.cases))
