"""The layout is the architecture: no import in ``wbj`` runs up a layer, none goes in a circle.

Every ``import`` statement of every module is read (module level and inside functions alike, since
a deferred import is still a dependency). A part of the package sits on one layer of
:data:`LAYERS`; a module may import its own part and the parts of lower layers only. Parts that
share a layer are siblings and never import each other.
"""

from __future__ import annotations

import ast
import pathlib
from collections import defaultdict

import pytest

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / "wbj"

PARTS: dict[str, tuple[str, ...]] = {
    "model": ("model", "io", "codegen_runtime", "native", "validation", "rotations", "generated"),
    "robots": ("robots",),
    "kinematics": ("kinematics", "jacobians", "constrained", "sampling"),
    "controllers": ("controllers",),
    "metrics": ("metrics",),
    "sim": ("sim",),
    "reference": ("reference", "peers"),
    "cases": ("cases", "protocol"),
    "results": ("results", "report"),
    "simulation": ("simulation", "compiled_loop", "compliance", "timing"),
    "locomotion": ("locomotion",),
    "figures": ("figures",),
    "replay": ("replay",),
    "experiments": ("experiments", "bench", "__main__", "cli"),  # cli: the drivers' one parser
}
"""Each part of the design's layer picture, as the subpackages and top-level modules of ``wbj``
it holds. Inside a part, modules import each other freely."""

LAYERS: tuple[tuple[str, ...], ...] = (
    ("model",),  # the ground floor: numbers, generated-code loader, input checks
    ("robots",),  # Robot descriptions from URDFs (LittleDog one of many), their kinematics
    ("kinematics",),  # the contract API
    ("controllers", "metrics", "sim", "reference"),  # ticks, pure metrics, engines, Pinocchio
    ("cases",),  # cases and the preparation, as data
    ("results",),  # SimResult and the claims
    ("simulation",),  # the 1 kHz loop
    ("locomotion",),  # the crawl on the same ticks
    ("figures", "replay"),  # every figure; the 3D replays
    ("experiments",),  # the drivers
)
"""Parts, lowest layer first. Parts that share a layer are siblings and never import each
other."""

DOORS: dict[tuple[str, str], str] = {
    ("wbj.results", "wbj.replay"): "SimResult.to_html, deferred: a thin door to the replay",
}
"""The only imports allowed up a layer, each deferred inside one method, with its reason."""

RANK = {part: rank for rank, parts in enumerate(LAYERS) for part in parts}
PART_OF = {piece: part for part, pieces in PARTS.items() for piece in pieces}


def _module_name(path: pathlib.Path) -> str:
    parts = ("wbj", *path.relative_to(PACKAGE).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _part(module: str) -> str | None:
    """The part of ``wbj`` that ``module`` belongs to (``None`` for the package facade)."""
    pieces = module.split(".")
    return PART_OF.get(pieces[1], pieces[1]) if len(pieces) > 1 else None


def _imports(path: pathlib.Path) -> set[str]:
    """Every ``wbj`` module named by an import in ``path`` (``from wbj import x`` names
    ``wbj.x``)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("wbj.")}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module == "wbj":
                found |= {f"wbj.{a.name}" for a in node.names}
            elif node.module.startswith("wbj."):
                found.add(node.module)
    return found


def _graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = defaultdict(set)
    for path in sorted(PACKAGE.rglob("*.py")):
        if "generated" in path.parts:
            continue
        graph[_module_name(path)] |= _imports(path)
    return graph


GRAPH = _graph()


def test_every_part_has_a_layer() -> None:
    parts = {_part(m) for m in GRAPH} - {None}
    assert parts <= set(RANK), f"parts without a layer: {sorted(parts - set(RANK))}"


def test_no_import_runs_up_or_across_a_layer() -> None:
    bad = []
    for module, targets in GRAPH.items():
        source = _part(module)
        if source is None:  # the facade wbj/__init__.py re-exports the contract
            continue
        for target in targets:
            dest = _part(target)
            if dest is None or dest == source:
                continue
            if RANK[dest] >= RANK[source] and (module, target) not in DOORS:
                bad.append(f"{module} -> {target} ({source}: layer {RANK[source]}, "
                           f"{dest}: layer {RANK[dest]})")  # fmt: skip
    assert not bad, "imports up or across a layer:\n" + "\n".join(sorted(bad))


def _resolve(target: str) -> str | None:
    """The module of ``target`` (``wbj.a.b`` may name a function ``b`` of module ``wbj.a``)."""
    while target and target not in GRAPH:
        target = target.rpartition(".")[0]
    return target or None


def test_no_import_cycle_between_modules() -> None:
    edges = {m: {r for t in ts if (r := _resolve(t)) and r != m} for m, ts in GRAPH.items()}
    # A package's __init__ importing its own submodules is its facade, not a cycle.
    for module, targets in edges.items():
        edges[module] = {t for t in targets if not t.startswith(module + ".")}
    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                cycles.append([*path[path.index(nxt) :], nxt])
            elif nxt not in state:
                visit(nxt, [*path, nxt])
        state[node] = 2

    for module in sorted(edges):
        if module not in state:
            visit(module, [module])
    assert not cycles, "import cycles:\n" + "\n".join(" -> ".join(c) for c in cycles)


@pytest.mark.parametrize(
    ("source", "target"),
    [("wbj.sim.world", "wbj.simulation"), ("wbj.metrics.zmp", "wbj.sim"),
     ("wbj.controllers.tick", "wbj.sim"), ("wbj.locomotion.walk", "wbj.figures"),
     ("wbj.locomotion.walk", "wbj.experiments.walk"), ("wbj.model", "wbj.kinematics")],
)  # fmt: skip
def test_the_rule_catches_an_upward_import(source: str, target: str) -> None:
    """The check itself: each "never" of the design's layer picture is an upward import here."""
    assert RANK[_part(target)] >= RANK[_part(source)]


def test_locomotion_reaches_the_engine_only_through_wbj_sim() -> None:
    for path in sorted((PACKAGE / "locomotion").rglob("*.py")):
        tree = ast.parse(path.read_text())
        engines = {
            a.name.split(".")[0]
            for node in ast.walk(tree)
            if isinstance(node, ast.Import | ast.ImportFrom)
            for a in (
                node.names if isinstance(node, ast.Import) else [ast.alias(node.module or "")]
            )
        } & {"pybullet", "mujoco"}
        assert not engines, f"{path.name} imports {sorted(engines)} directly"
