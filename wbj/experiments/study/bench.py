"""The runner's speed: ``python -m wbj.experiments.study.bench [--runs N] [--case C]``.

Runs N distinct runs of one paper case (default: case 1, hybrid; distinct seeds, so distinct
keys) on a fresh store with 1 worker, then with 2, and prints for each: runs per second, the
mean run time in its worker, and the runner's own overhead per run
(:meth:`StudyReport.overhead_per_run`, measured in the same invocation as the runs, so a loaded
machine slows both alike) as a share of the mean run.
"""

from __future__ import annotations

import argparse
import os
import tempfile

from wbj.experiments.study.runner import run_study
from wbj.experiments.study.spec import Run, Study

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m wbj.experiments.study.bench")
    p.add_argument("--runs", type=int, default=16)
    p.add_argument("--case", type=int, default=1)
    p.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = p.parse_args(argv)
    study = Study(tuple(Run(target=args.case, controller="hybrid", seed=k)
                        for k in range(args.runs)), name="bench")  # fmt: skip
    rates = {}
    for n in args.workers:
        with tempfile.TemporaryDirectory(prefix="wbj-bench-") as store:
            load = os.getloadavg()[0]
            r = run_study(study, store, workers=n, progress=False)
        mean = r.run_seconds / r.computed
        rates[n] = r.computed / r.loop_seconds
        print(f"workers={n} runs={r.computed} wall_s={r.seconds:.1f} loop_s={r.loop_seconds:.1f} "
              f"runs_per_s={rates[n]:.3f} mean_run_s={mean:.3f} "
              f"overhead_per_run_s={r.overhead_per_run():.4f} "
              f"overhead_share={r.overhead_per_run() / mean:.3%} "
              f"in_worker_dispatch_s={(r.task_seconds - r.run_seconds) / r.computed:.4f} "
              f"load_1min_before={load:.1f}")  # fmt: skip
    if len(rates) > 1:
        lo, hi = min(rates), max(rates)
        print(f"speed-up {lo}->{hi} workers: {rates[hi] / rates[lo]:.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
