"""What a driver (``sweep``, ``sensitivity``, ``compare``, ``walk --batch``...) does with the
engine: run its study and get back a complete frame, or an error naming the failed runs.

Without ``--store`` a driver's store is a temporary directory, removed when the process ends
(every invocation computes its runs, as the drivers always did); with ``--store DIR`` the runs
are kept there, and a second invocation computes only what is missing.
"""

from __future__ import annotations

import argparse
import atexit
import shutil
import tempfile
from pathlib import Path

import pandas as pd

from wbj.experiments.study.runner import StudyReport, run_study
from wbj.experiments.study.spec import Study
from wbj.experiments.study.store import Store

__all__ = ["add_driver_options", "run_complete"]


def add_driver_options(parser: argparse.ArgumentParser, workers_default: int | None = None) -> None:
    """``--scheduler``, ``--workers`` (unless the driver has it) and ``--store``."""
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="an existing Dask scheduler (default: a LocalCluster on 127.0.0.1)",
    )
    if not any("--workers" in a.option_strings for a in parser._actions):
        from wbj.cli.options import add_workers

        add_workers(parser, workers_default, what="LocalCluster worker processes")
    from wbj.cli.options import directory

    parser.add_argument("--store", type=directory, default=None, metavar="DIR",
                        help="keep the runs in DIR and compute only missing ones "
                             "(default: a temporary store)")  # fmt: skip


def _temporary_store() -> Path:
    path = Path(tempfile.mkdtemp(prefix="wbj-study-"))
    atexit.register(shutil.rmtree, path, ignore_errors=True)
    return path


def run_complete(study: Study, *, store: str | Path | None = None, scheduler: str | None = None,
                 workers: int | None = None, progress: bool = True
                 ) -> tuple[pd.DataFrame, StudyReport, Store]:  # fmt: skip
    """Run ``study`` and return its frame (every run, study order), the report and the store.

    Raises:
        RuntimeError: some run failed; the message lists each with its error (the records of
            the others are kept in the store).
    """
    target = Store(store if store is not None else _temporary_store())
    report = run_study(study, target, scheduler=scheduler, workers=workers, progress=progress)
    frame = report.frame
    failed = frame[frame["error"].notna()] if "error" in frame else frame.iloc[:0]
    if len(failed) or len(frame) != len(study.runs):
        lines = [f"  {r.case} {r.controller}: {r.error}" for r in failed.itertuples()]
        raise RuntimeError(f"{study.name}: {len(failed)} of {len(study.runs)} runs failed\n"
                           + "\n".join(lines))  # fmt: skip
    return frame, report, target
