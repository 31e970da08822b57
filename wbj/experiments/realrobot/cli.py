"""``python -m wbj realrobot``: the command line of the real-robot experiment."""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from dataclasses import replace

from wbj.cli.invoke import invoke
from wbj.cli.options import (
    Parser,
    add_cases,
    add_out,
    add_progress,
    add_workers,
    out_of,
    progress_of,
)
from wbj.experiments.realrobot.robots import FULL_GRID, QUICK_GRID
from wbj.experiments.realrobot.stages import experiment
from wbj.experiments.realrobot.tables import markdown_text, write_outputs
from wbj.experiments.study.driver import add_driver_options
from wbj.sim.engines import DEFAULT_ENGINE, ENGINES

__all__ = ["DESCRIPTION", "add_arguments", "main", "run"]

DESCRIPTION = (
    "The paper's real-robot experiment in simulation: the hybrid's commands recorded on the "
    "nominal robot, replayed feedforward on robots that differ from it, against feedback on the "
    "same robot (figure 6)."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``wbj realrobot``."""
    add_out(parser)
    parser.add_argument(
        "--quick",
        action="store_true",
        help="small grid, cases cut at 0.3 s (a smoke test, not a result)",
    )
    add_cases(parser, (1, 2, 3, 4), default="1 2 3")
    parser.add_argument("--engine", choices=ENGINES, default=DEFAULT_ENGINE,
                        help="physics engine of every run (default: pybullet)")  # fmt: skip
    add_workers(parser, 2, aliases=("--processes",), what="LocalCluster worker processes")
    add_driver_options(parser)
    add_progress(parser)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m wbj realrobot [--out DIR] [--quick] [--cases N ...] [--workers P]
    [--scheduler ADDRESS] [--store DIR] [--engine mujoco]`` (``--processes`` is
    ``--workers``)."""
    parser = Parser(prog="python -m wbj realrobot", description=DESCRIPTION)
    add_arguments(parser)
    return invoke(parser, run, argv)


def run(args: argparse.Namespace) -> int:
    """Run the experiment with the parsed ``args``; returns 0."""
    grid = QUICK_GRID if args.quick else FULL_GRID
    if args.cases:
        grid = replace(grid, cases=tuple(sorted(set(args.cases))))
    grid = replace(grid, engine=args.engine)
    t0 = time.perf_counter()
    rows = experiment(grid, processes=args.workers, scheduler=args.scheduler, store=args.store,
                      progress=progress_of(args))  # fmt: skip
    paths = write_outputs(rows, grid, out_of(args))
    wall = time.perf_counter() - t0
    print(markdown_text(rows, grid))
    for path in paths:
        print(f"wrote {path}")
    where = args.scheduler if args.scheduler is not None else f"{args.workers} process(es)"
    print(f"{len(rows)} runs, wall time {wall:.1f} s with {where}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
