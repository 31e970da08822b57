"""``wbj <command> [options]`` (also ``python -m wbj``): every driver of the repository under one
parser with subcommands.

Each command's module defines its options once, in ``add_arguments(parser)``, and its work in
``run(args) -> int``; its own ``main(argv)`` (``python -m wbj.experiments.<name>``) parses the same
options with :class:`~wbj.cli.options.Parser`. Only the chosen command's module is imported, so
``wbj --help`` and ``wbj <command> --help`` stay quick and do not need a command's optional
dependencies.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from wbj.cli.invoke import invoke, missing_dependency
from wbj.cli.options import Parser

__all__ = ["COMMANDS", "Command", "build_parser", "main", "version"]


@dataclass(frozen=True)
class Command:
    """A subcommand: the module that defines ``add_arguments(parser)`` and the function
    ``run(args) -> int`` (its name), and one line of help."""

    module: str
    summary: str
    run: str = "run"


COMMANDS: dict[str, Command] = {
    "reproduce": Command("wbj.experiments.reproduce",
                         "the paper's cases with its controllers: figures 1-5, the summary and "
                         "the claims"),
    "ensemble": Command("wbj.cli.ensemble",
                        "the ensemble of plausible robots behind every verdict's spread"),
    "sweep": Command("wbj.experiments.sweep",
                     "every controller at 0.2-1.0 of each case's size (figure 7)"),
    "realrobot": Command("wbj.experiments.realrobot.cli",
                         "the paper's real-robot experiment: recorded commands replayed "
                         "(figure 6)"),
    "sensitivity": Command("wbj.experiments.sensitivity",
                           "cases 1 and 2 with one model parameter changed at a time",
                           "run_command"),
    "mechanisms": Command("wbj.experiments.mechanisms",
                          "the measurements behind REPRODUCTION.md section 4"),
    "compare": Command("wbj.experiments.compare",
                       "every controller on every case and custom ones (figure 8)"),
    "walk": Command("wbj.experiments.walk",
                    "a crawl on flat, rough or stair terrain; or the walk studies"),
    "view": Command("wbj.cli.view",
                    "open a 3D replay (walk --html, reproduce --html) in the browser"),
    "walk-cost": Command("wbj.experiments.walk_cost",
                         "where a walk's CPU time goes, and the walk table's floor"),
    "engines": Command("wbj.cli.engines",
                       "the two engines' verdicts side by side, from their claims tables"),
    "mujoco-creep": Command("wbj.experiments.mujoco_creep",
                            "MuJoCo's impratio chosen by the stand-still creep"),
    "study": Command("wbj.experiments.study.cli",
                     "a study of many runs from a TOML spec, on a Dask cluster"),
    "bench": Command("wbj.bench",
                     "time the controller tick against the reference and the peers"),
}  # fmt: skip
"""Every command, in the order ``wbj --help`` lists them."""


def version() -> str:
    """The installed distribution's version (``unknown`` when wbj runs from a source tree that
    is not installed)."""
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as dist_version

    try:
        return dist_version("wbj")
    except PackageNotFoundError:
        return "unknown (not installed)"


def _chosen(argv: Sequence[str]) -> str | None:
    """The command ``argv`` names: its first word that is not an option."""
    return next((word for word in argv if not word.startswith("-")), None)


def build_parser(prog: str = "wbj", command: str | None = None) -> Parser:
    """The parser of ``prog``: a subparser per command, with the options of ``command`` (only
    its module is imported)."""
    return _build(prog, command)[0]


def _build(prog: str, command: str | None) -> tuple[Parser, argparse.ArgumentParser | None]:
    """The parser and the subparser of ``command`` (None if no command is chosen)."""
    parser = Parser(
        prog=prog,
        description="Whole-body Jacobian control of a point-foot quadruped (Shkolnik and "
        "Tedrake, ICRA 2007), reproduced. Every command writes under --out (default: the "
        "current directory).",
        epilog=f"'{prog} COMMAND --help' describes a command's options.",
    )
    parser.add_argument("--version", action="version", version=f"wbj {version()}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    chosen = None
    for name, spec in COMMANDS.items():
        sub = commands.add_parser(name, help=spec.summary, prog=f"{prog} {name}",
                                  description=spec.summary)  # fmt: skip
        if name == command:
            module = importlib.import_module(spec.module)
            sub.description = getattr(module, "DESCRIPTION", spec.summary)
            module.add_arguments(sub)
            sub.set_defaults(run=getattr(module, spec.run))
            chosen = sub
    return parser, chosen


def _prog() -> str:
    """``python -m wbj`` when run as a module, else the script's name (``wbj``)."""
    script = Path(sys.argv[0]).name if sys.argv and sys.argv[0] else "wbj"
    return "python -m wbj" if script in ("__main__.py", "-m", "-c", "") else script


def main(argv: Sequence[str] | None = None, prog: str | None = None) -> int:
    """The ``wbj`` command; returns its exit status (2: a bad command line, one line on stderr,
    nothing done)."""
    try:
        return _main(list(sys.argv[1:] if argv is None else argv), prog or _prog())
    except SystemExit as exc:  # argparse's --help, --version and refusals
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)


def _main(words: list[str], prog: str) -> int:
    chosen = _chosen(words)
    if chosen is None:
        parser = build_parser(prog)
        if not words or words[0] in ("-h", "--help"):
            parser.print_help()
            return 0 if words else 2
        parser.parse_args(words)  # --version exits; anything else is refused
        return 2
    if chosen not in COMMANDS:
        build_parser(prog).error(f"unknown command {chosen!r}; choose from {', '.join(COMMANDS)}")
    if words.index(chosen):
        build_parser(prog).error(f"options go after the command: {prog} {chosen} [options]")
    try:
        _, sub = _build(prog, chosen)
    except ModuleNotFoundError as exc:  # the command's module needs what is not installed
        message = missing_dependency(exc)
        if message is None:
            raise
        print(f"{prog} {chosen}: {message}", file=sys.stderr)
        return 1
    assert sub is not None
    return invoke(sub, sub.get_default("run"), words[1:])
