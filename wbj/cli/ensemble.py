"""``wbj ensemble``: :func:`wbj.experiments.ensemble.main` (whose module this command line leaves
as it is), with the options every command spells the same way.

``--out`` defaults to the current directory (the module's own ``main`` writes into the checkout
it runs from), and the study specs it reads are found by :func:`~wbj.experiments.paths.study_spec`
(the checkout's ``studies/``, else the installed copies) before it runs.
"""

from __future__ import annotations

import argparse

from wbj.cli.options import add_out, add_progress, add_workers, out_of

__all__ = ["DESCRIPTION", "add_arguments", "run"]

DESCRIPTION = (
    "The ensemble of plausible robots behind every verdict's spread: the study "
    "ensemble.toml (ensemble_mujoco.toml with --engine mujoco) and its tables "
    "OUT/results/ensemble.csv, ensemble_events.csv and ensemble.md (mujoco: under "
    "OUT/results/mujoco/results/); 'wbj reproduce' reads them."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``wbj ensemble``."""
    add_out(parser, "results/")
    parser.add_argument("--engine", choices=("mujoco", "pybullet"), default="pybullet",
                        help="the physics engine (default: pybullet)")  # fmt: skip
    add_workers(parser, what="LocalCluster worker processes")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="an existing Dask scheduler")  # fmt: skip
    add_progress(parser)


def run(args: argparse.Namespace) -> int:
    """Run :func:`wbj.experiments.ensemble.main` on ``args``; its exit status."""
    from wbj.experiments import ensemble
    from wbj.experiments.paths import study_spec

    spec = study_spec(ensemble.SPECS[args.engine].name)
    ensemble.SPECS[args.engine] = spec  # the installed copy when there is no checkout
    argv = ["--out", str(out_of(args)), "--engine", args.engine]
    if args.workers is not None:
        argv += ["--workers", str(args.workers)]
    if args.scheduler is not None:
        argv += ["--scheduler", args.scheduler]
    return ensemble.main(argv)
