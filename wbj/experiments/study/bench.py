"""The runner's speed: ``python -m wbj.experiments.study.bench [--runs N] [--case C]``.

Runs N distinct runs of one paper case (default: case 1, hybrid; distinct seeds, so distinct
keys) on a fresh store and a fresh LocalCluster of 1, then of 2 workers (127.0.0.1, one thread
each, passed to :func:`run_study` as its scheduler: the code path of ``--scheduler``), and
prints for each:

* wall: runs per second over the loop (first task sent to last record written), and how many
  workers were running a run on average (the runs' wall time over the loop's: on free cores the
  rate scales by this, on a loaded machine the runs themselves slow down);
* wall overhead per run (:meth:`StudyReport.overhead_per_run`), as a share of the mean run;
* CPU, which a loaded machine does not inflate: the runs' own CPU time (in their forked
  children) against every other CPU second the runner spends: the client and scheduler process,
  the worker processes (their own threads and, beyond the runs, their children: fork, pickling).

Last, the speed-up from the fewest to the most workers, and the same at equal CPU per run (the
rates scaled by each measurement's CPU per run), since the machine's own speed can change
between the two measurements.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

from wbj.experiments.study.runner import run_study
from wbj.experiments.study.spec import Run, Study

__all__ = ["main"]


def _worker_cpu() -> tuple[float, float]:
    """(own, children) CPU seconds of this worker process (children: those reaped)."""
    import psutil

    t = psutil.Process().cpu_times()
    return t.user + t.system, t.children_user + t.children_system


IDLE_S = 10.0  # [s] the cluster left idle to measure its background CPU


def _warm() -> None:
    from wbj.experiments.study.case_kind import warm

    warm()


def _measure(study: Study, workers: int) -> str:
    import dask
    from dask.distributed import Client, LocalCluster

    from wbj.experiments.study.runner import QUIET_DASK

    with dask.config.set(QUIET_DASK), LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
        dashboard_address=None,
    ) as cluster, Client(cluster) as client:  # fmt: skip
        client.run(_warm)  # imports and ticks, as a worker's first task does
        idle0, idle_cpu0, wall0 = client.run(_worker_cpu), time.process_time(), time.perf_counter()
        time.sleep(IDLE_S)  # the cluster's background CPU (heartbeats, monitors) per wall second
        idle1 = client.run(_worker_cpu)
        background = (
            time.process_time() - idle_cpu0 + sum(idle1[w][0] - idle0[w][0] for w in idle1)
        ) / (time.perf_counter() - wall0)
        before = client.run(_worker_cpu)
        cpu0, load = time.process_time(), os.getloadavg()[0]
        with tempfile.TemporaryDirectory(prefix="wbj-bench-") as store:
            r = run_study(study, store, scheduler=cluster.scheduler_address, progress=False)
        client_cpu = time.process_time() - cpu0
        after = client.run(_worker_cpu)
    own = sum(after[w][0] - before[w][0] for w in after)
    children = sum(after[w][1] - before[w][1] for w in after)
    n = r.computed
    mean, mean_cpu = r.run_seconds / n, r.run_cpu_seconds / n
    overhead_cpu = (client_cpu + own + children - r.run_cpu_seconds) / n
    per_run = overhead_cpu - background * r.loop_seconds / n  # beyond the background
    idle_estimate = per_run + background * mean_cpu  # on an idle core a run lasts its CPU time
    return (f"workers={workers} runs={n} loop_s={r.loop_seconds:.1f} "
            f"runs_per_s={n / r.loop_seconds:.3f} "
            f"busy_workers={r.run_seconds / r.loop_seconds:.2f} mean_run_wall_s={mean:.3f} "
            f"wall_overhead_per_run={r.overhead_per_run() / mean:.2%} "
            f"mean_run_cpu_s={mean_cpu:.3f} runner_cpu_per_run_s={overhead_cpu:.4f} "
            f"runner_cpu_share={overhead_cpu / mean_cpu:.2%} (per run: client+scheduler "
            f"{client_cpu / n:.4f} s, worker processes {own / n:.4f} s, their children beyond "
            f"the runs {(children - r.run_cpu_seconds) / n:.4f} s) "
            f"background_cpu_per_wall_s={background:.4f} runner_cpu_per_run_beyond_it_s="
            f"{per_run:.4f} idle_machine_estimate={idle_estimate / mean_cpu:.2%} "
            f"load_1min_before={load:.1f}")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m wbj.experiments.study.bench")
    p.add_argument("--runs", type=int, default=16)
    p.add_argument("--case", type=int, default=1)
    p.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = p.parse_args(argv)
    study = Study(tuple(Run(target=args.case, controller="hybrid", seed=k)
                        for k in range(args.runs)), name="bench")  # fmt: skip
    rates, cpu = {}, {}
    for n in args.workers:
        line = _measure(study, n)
        rates[n] = float(line.split("runs_per_s=")[1].split()[0])
        cpu[n] = float(line.split("mean_run_cpu_s=")[1].split()[0])
        print(line, flush=True)
    if len(rates) > 1:
        lo, hi = min(rates), max(rates)
        # this machine's speed drifts by up to 2.5x within minutes: the rate the runs would have
        # had at the first measurement's CPU per run separates the runner's scaling from it
        same = rates[hi] * cpu[hi] / (rates[lo] * cpu[lo])
        print(f"speed-up {lo}->{hi} workers: {rates[hi] / rates[lo]:.2f}x "
              f"({same:.2f}x at equal CPU per run)")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
