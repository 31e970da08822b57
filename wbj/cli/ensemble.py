"""``wbj ensemble``: what :func:`wbj.experiments.ensemble.main` does (that module is left as it
is), with the options every command spells the same way.

``--out`` defaults to the current directory (the module's own ``main`` writes into the checkout
it runs from), the study spec is found by :func:`~wbj.experiments.paths.study_spec` (the
checkout's ``studies/``, else the installed copy), and the study shows its progress bar.
"""

from __future__ import annotations

import argparse
import time

from wbj.cli.options import add_out, add_progress, add_workers, out_of, progress_of

__all__ = ["DESCRIPTION", "add_arguments", "run"]

DESCRIPTION = (
    "The ensemble of plausible robots behind every verdict's spread: the study "
    "ensemble.toml (ensemble_mujoco.toml with --engine mujoco) and its tables "
    "OUT/results/ensemble.csv, ensemble_events.csv and ensemble.md (mujoco: under "
    "OUT/results/mujoco/results/); 'wbj reproduce' reads them. With --robot NAME_OR_PATH, "
    "another robot's (ensemble_robot.toml): OUT/results/ (mujoco: OUT/mujoco/results/), OUT "
    "by default results/robots/NAME; 'wbj reproduce --robot' reads them."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``wbj ensemble``."""
    add_out(parser, "results/")
    parser.add_argument("--engine", choices=("mujoco", "pybullet"), default="pybullet",
                        help="the physics engine (default: pybullet)")  # fmt: skip
    parser.add_argument("--robot", default="", metavar="NAME_OR_PATH",
                        help="another robot's name (solo12, a1, ...) or URDF path (default: "
                        "LittleDog)")  # fmt: skip
    parser.add_argument(
        "--variants",
        action="store_true",
        help="with --robot: the model variants too, not only the replicas",
    )
    add_workers(parser, what="LocalCluster worker processes")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="an existing Dask scheduler")  # fmt: skip
    add_progress(parser)


def run(args: argparse.Namespace) -> int:
    """Run the ensemble's study (computing only what its store lacks), then write its tables;
    returns 0."""
    from wbj.experiments.ensemble import (
        ROBOT_SPEC,
        SPECS,
        robot_results,
        robot_study,
        write_tables,
    )
    from wbj.experiments.paths import study_spec
    from wbj.experiments.study.runner import run_study
    from wbj.experiments.study.spec import check_robot, load_study

    start = time.perf_counter()
    robot = check_robot(args.robot)  # ValueError naming a bad name or path
    if robot:
        spec = study_spec(ROBOT_SPEC.name)
        study = robot_study(robot, args.engine, variants=args.variants, spec=spec)
        given = getattr(args, "out", None)  # else OUT/results/robots/NAME of the current folder
        results = robot_results(robot, args.engine, given, root=out_of(args))
    else:
        if args.variants:
            raise ValueError("--variants goes with --robot (LittleDog's ensemble is its spec's)")
        results = out_of(args) / "results"
        if args.engine == "mujoco":
            results = results / "mujoco" / "results"
        study = load_study(study_spec(SPECS[args.engine].name))
    report = run_study(study, results / "ensemble", scheduler=args.scheduler,
                       workers=args.workers, progress=progress_of(args))  # fmt: skip
    print(report.line())
    paths = write_tables(report.frame, results, args.engine, time.perf_counter() - start, robot)
    print("wrote " + ", ".join(str(p) for p in paths))
    return 0
