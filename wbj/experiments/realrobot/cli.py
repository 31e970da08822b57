"""``python -m wbj realrobot``: the command line of the real-robot experiment."""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

from wbj.experiments.realrobot.robots import FULL_GRID, QUICK_GRID
from wbj.experiments.realrobot.stages import experiment
from wbj.experiments.realrobot.tables import markdown_text, write_outputs
from wbj.experiments.study.driver import add_driver_options
from wbj.sim.engines import DEFAULT_ENGINE, ENGINES


def main(argv: list[str] | None = None) -> int:
    """``python -m wbj realrobot [--out DIR] [--quick] [--cases N ...] [--workers P]
    [--scheduler ADDRESS] [--store DIR] [--engine mujoco]`` (``--processes`` is ``--workers``)."""
    parser = argparse.ArgumentParser(
        prog="python -m wbj realrobot",
        description="Feedforward replay vs feedback on robots that differ from the nominal one.",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("."),
        help="directory that receives results/ and figures/ (default: .)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="small grid, cases cut at 0.3 s (a smoke test, not a result)",
    )
    parser.add_argument(
        "--cases",
        type=int,
        nargs="+",
        choices=(1, 2, 3, 4),
        help="paper cases to run (default 1 2 3)",
    )
    parser.add_argument("--engine", choices=ENGINES, default=DEFAULT_ENGINE,
                        help="physics engine of every run (default pybullet)")  # fmt: skip
    parser.add_argument("--workers", "--processes", dest="workers", type=int, default=2,
                        help="LocalCluster worker processes (default 2)")  # fmt: skip
    add_driver_options(parser)
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    grid = QUICK_GRID if args.quick else FULL_GRID
    if args.cases:
        grid = replace(grid, cases=tuple(sorted(set(args.cases))))
    grid = replace(grid, engine=args.engine)
    t0 = time.perf_counter()
    rows = experiment(grid, processes=args.workers, scheduler=args.scheduler, store=args.store,
                      progress=not args.no_progress)  # fmt: skip
    paths = write_outputs(rows, grid, args.out)
    wall = time.perf_counter() - t0
    print(markdown_text(rows, grid))
    for path in paths:
        print(f"wrote {path}")
    where = args.scheduler if args.scheduler is not None else f"{args.workers} process(es)"
    print(f"{len(rows)} runs, wall time {wall:.1f} s with {where}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
