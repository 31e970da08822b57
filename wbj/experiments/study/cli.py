"""``python -m wbj study SPEC --store DIR [--scheduler ADDRESS] [--workers N] [--limit K]
[--engine NAME]``.

Reads and checks the TOML spec (a bad one exits with status 2 and a message naming what was
wrong, before any run, writing nothing), runs it (:func:`~wbj.experiments.study.run_study`) and
ends with exactly ``runs=N computed=M cached=K failed=F seconds=S``. A spec with a ``[report]``
table then calls its function, which writes the study's tables and figures (each path printed).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections.abc import Sequence
from pathlib import Path

__all__ = ["add_cluster_options", "main"]


def add_cluster_options(parser: argparse.ArgumentParser) -> None:
    """``--scheduler`` and ``--workers``, as every driver takes them."""
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="an existing Dask scheduler (default: a LocalCluster on 127.0.0.1)",
    )
    parser.add_argument("--workers", type=int, default=None,
                        help="LocalCluster worker processes (default: one per core)")  # fmt: skip


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m wbj study", description=__doc__.split("\n")[0])
    p.add_argument("spec", type=Path, help="the study, a TOML file")
    p.add_argument("--store", type=Path, required=True, help="DIR: records and runs.parquet")
    add_cluster_options(p)
    p.add_argument("--limit", type=int, default=None, help="compute at most K runs, then stop")
    p.add_argument("--engine", default=None, metavar="NAME",
                   help="run every run on this engine (pybullet or mujoco), whatever the spec "
                        "says")  # fmt: skip
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status (2: a bad spec or option, nothing written)."""
    args = _parser().parse_args(argv)
    from wbj.experiments.study.runner import run_study
    from wbj.experiments.study.spec import load_study

    try:
        if args.workers is not None and args.workers < 1:
            raise ValueError(f"--workers must be >= 1, got {args.workers}")
        study = load_study(args.spec)
        if args.engine is not None:
            runs = tuple(dataclasses.replace(r, engine=args.engine) for r in study.runs)
            study = dataclasses.replace(study, runs=runs)
    except ValueError as exc:
        print(f"python -m wbj study: {args.spec}: {exc}", file=sys.stderr)
        return 2
    report = run_study(study, args.store, scheduler=args.scheduler, workers=args.workers,
                       progress=not args.no_progress, limit=args.limit)  # fmt: skip
    print(f"wrote {args.store / 'runs.parquet'} ({len(report.frame)} rows)")
    if study.report:
        from wbj.experiments.study.kinds import resolve

        options = dict(study.report)
        written = resolve(options.pop("function"))(
            study, report, args.store, scheduler=args.scheduler, workers=args.workers, **options
        )
        for path in written or ():
            print(f"wrote {path}")
    print(report.line())
    return 0
