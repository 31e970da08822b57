"""The one runner: a study's missing runs on a Dask cluster, each record written as it arrives.

:func:`run_study` keys every run (:mod:`~wbj.experiments.study.keys`), skips those the store
already holds, and sends the others to a ``dask.distributed`` cluster: by default a
``LocalCluster`` on 127.0.0.1 with one single-threaded worker process per core; with
``scheduler=ADDRESS`` an existing cluster, through the same code (only the client differs).

In a worker, each task (one run, several runs sharing a preparation, or several independent runs
of one kind sent together to save the per-task cost: :func:`singles_per_task`) runs in a child
process forked from the worker (:func:`_isolated`), after the worker has imported and warmed the
kind once: a run that raises, passes its time limit (the child is killed) or crashes the engine
becomes a record with its ``error``, and the worker goes on; when the child of independent runs
dies or passes the task's limit, each of its runs is run again alone, so that only the bad one
gets the error. A worker that dies (killed, out of memory) loses nothing: Dask gives its tasks
to another worker, and only the client writes records, once per key. The client writes each
record whole as it arrives and rewrites the study's table (``runs.parquet`` when the store is the
study's, :meth:`~wbj.experiments.study.store.Store.table_path`) every :data:`TABLE_EVERY` seconds
and at the end, so an interrupted study keeps every finished run and resumes from there.
"""

from __future__ import annotations

import logging
import math
import numbers
import os
import pickle
import select
import signal
import sys
import time
from collections import defaultdict
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, NamedTuple

import pandas as pd

from wbj.experiments.study import keys as keys_module
from wbj.experiments.study.kinds import CASES, KINDS, Outcome, Registry, install, resolve, snapshot
from wbj.experiments.study.spec import Run, Study
from wbj.experiments.study.store import Record, Store

__all__ = ["StudyReport", "check_options", "cluster", "run_study"]

TABLE_EVERY = 30.0  # [s] how often the study's table is rewritten while a study runs
TASKS_PER_WORKER = 4  # [-] independent runs are merged into tasks while each worker gets this many
QUIET_DASK = {
    "distributed.worker.profile.enabled": False,  # the 100 Hz stack sampler of every worker
    "distributed.admin.system-monitor.interval": "2s",  # 500 ms by default
    "distributed.worker.memory.monitor-interval": "1s",  # 100 ms by default
    "distributed.admin.tick.interval": "500ms",  # the event loop's watchdog, 20 ms by default
}
"""Dask settings of the runner's LocalCluster and client: each run is seconds long, and these
background loops otherwise cost ~0.13 s of CPU per case-1 run (measured by
:mod:`~wbj.experiments.study.bench`), more than the runner itself."""


class StudyReport(NamedTuple):
    """How a study went, and its table."""

    runs: int  # runs in the study
    computed: int  # runs computed by this invocation (failed ones included)
    cached: int  # runs found in the store
    failed: int  # runs of this invocation that ended with an error
    seconds: float  # [s] wall time of the invocation
    frame: pd.DataFrame  # the study's table: one row per finished run, in the study's order
    workers: int  # worker processes of the cluster (0: nothing to compute)
    run_seconds: float  # [s] sum over computed runs of the run's own wall time, in its child
    task_seconds: float  # [s] sum over tasks of their wall time in the worker (fork, pickling)
    loop_seconds: float = 0.0  # [s] first task sent to last record written (no cluster start)
    run_cpu_seconds: float = 0.0  # [s] sum over computed runs of the CPU time of the run itself

    def overhead_per_run(self) -> float:
        """[s] the runner's own wall time per computed run: the workers' time from the first
        task sent to the last record written, less the runs' own time, per run (starting and
        stopping the cluster excluded; the tail where a worker has nothing left included)."""
        if not self.computed:
            return float("nan")
        return (self.loop_seconds * max(self.workers, 1) - self.run_seconds) / self.computed

    def line(self) -> str:
        """``runs=N computed=M cached=K failed=F seconds=S``."""
        return (f"runs={self.runs} computed={self.computed} cached={self.cached} "
                f"failed={self.failed} seconds={self.seconds:.1f}")  # fmt: skip


# ---------------------------------------------------------------------------- worker side
class Task(NamedTuple):
    """What a worker gets: runs of one kind (several when they share a preparation, or when
    independent runs are sent together)."""

    runs: tuple[Run, ...]
    keys: tuple[str, ...]
    registry: Registry
    time_limit_s: float | None  # [s] per run
    independent: bool = False  # runs merged only to share a task: each stands alone on failure


class Done(NamedTuple):
    key: str
    row: dict[str, Any]
    error: str | None
    seconds: float  # [s] the run's own wall time
    result: Any  # kept SimResult or None
    cpu: float = math.nan  # [s] the run's own CPU time (its child process)


class TaskResult(NamedTuple):
    done: tuple[Done, ...]
    wall: float  # [s] the task in its worker, fork and pickling included
    pid: int  # the worker's process id


_WARMED: set[str] = set()


def _error_text(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def _compute(kind_name: str, runs: Sequence[Run]) -> list[tuple[Outcome | str, float, float]]:
    """Run ``runs`` here; each gives its outcome or its error text, its wall and CPU time [s]."""
    kind = KINDS[kind_name]
    if len(runs) > 1 and kind.run_many is not None:
        start, cpu = time.perf_counter(), time.process_time()
        try:
            outcomes = list(resolve(kind.run_many)(list(runs)))
            if len(outcomes) != len(runs):
                raise ValueError(f"run_many gave {len(outcomes)} outcomes for {len(runs)} runs")
        except Exception as exc:
            outcomes = [_error_text(exc)] * len(runs)
        each = (time.perf_counter() - start) / len(runs)
        each_cpu = (time.process_time() - cpu) / len(runs)
        return [(o if isinstance(o, Outcome | str) else _error_text(o), each, each_cpu)
                for o in outcomes]  # fmt: skip
    fn = resolve(kind.run)
    out: list[tuple[Outcome | str, float, float]] = []
    for run in runs:
        start, cpu = time.perf_counter(), time.process_time()
        try:
            outcome: Outcome | str = fn(run)
            if not isinstance(outcome, Outcome):
                raise TypeError(
                    f"kind {kind_name!r} returned {type(outcome).__name__}, not Outcome"
                )
        except Exception as exc:
            outcome = _error_text(exc)
        out.append((outcome, time.perf_counter() - start, time.process_time() - cpu))
    return out


def _die_with_parent() -> None:
    """Linux: the child gets SIGKILL when the worker that forked it dies."""
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass


def _isolated(compute: Callable[[], list], limit_s: float | None) -> list | str:
    """``compute()`` in a forked child, its pickled value read back; past ``limit_s`` the child
    is killed. A child that dies or is killed gives the error's text instead."""
    if not hasattr(os, "fork"):  # pragma: no cover - no fork: in the worker, no time limit
        return compute()
    read_fd, write_fd = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: compute, send, exit without running the worker's exit hooks
        status = 0
        try:
            os.close(read_fd)
            _die_with_parent()
            data = pickle.dumps(compute(), protocol=pickle.HIGHEST_PROTOCOL)
            with os.fdopen(write_fd, "wb") as pipe:
                pipe.write(data)
        except BaseException:
            status = 1
        finally:
            os._exit(status)
    os.close(write_fd)
    start, chunks, error = time.monotonic(), [], None
    try:
        while True:
            wait = None if limit_s is None else limit_s - (time.monotonic() - start)
            if wait is not None and wait <= 0:
                error = _timeout_text(limit_s)
                os.kill(pid, signal.SIGKILL)
                break
            ready, _, _ = select.select([read_fd], [], [], wait)
            if ready:
                chunk = os.read(read_fd, 1 << 20)
                if not chunk:
                    break
                chunks.append(chunk)
    finally:
        os.close(read_fd)
        _, status = os.waitpid(pid, 0)
    if error is None and status != 0:
        how = f"signal {os.WTERMSIG(status)}" if os.WIFSIGNALED(status) else f"status {status}"
        error = f"ChildProcessError: the run's process died ({how})"
    if error is not None:
        return error
    return pickle.loads(b"".join(chunks))


def _timeout_text(limit_s: float) -> str:
    return f"TimeoutError: time limit {limit_s:g} s passed; the run was stopped"


def _run_isolated(name: str, task: Task) -> list[tuple[Outcome | str, float, float]]:
    """The task's runs in a forked child (their outcomes or errors, wall and CPU times [s]),
    within the per-run limit times the number of runs. Independent runs: if that child dies or
    passes the limit, each run is run again alone, with its own limit; a run that finished past
    its own limit inside the task is recorded as its timeout, as it would be alone."""
    limit = task.time_limit_s
    start = time.monotonic()
    value = _isolated(lambda: _compute(name, task.runs),
                      None if limit is None else limit * len(task.runs))  # fmt: skip
    if not isinstance(value, str):
        if task.independent and limit is not None:
            value = [(_timeout_text(limit), s, c) if isinstance(o, Outcome) and s > limit
                     else (o, s, c) for o, s, c in value]  # fmt: skip
        return value
    if not task.independent or len(task.runs) == 1:
        return [(value, time.monotonic() - start, math.nan)] * len(task.runs)
    alone = []
    for run, key in zip(task.runs, task.keys, strict=True):
        alone += _run_isolated(name, task._replace(runs=(run,), keys=(key,), independent=False))
    return alone


def execute(task: Task) -> TaskResult:
    """A worker's task: warm the kind once per process, then run the task's runs isolated."""
    start = time.perf_counter()
    install(task.registry)
    name = task.runs[0].kind
    kind = KINDS[name]
    resolve(kind.run)  # imported here, so that every forked child inherits it
    if kind.warm is not None and kind.warm not in _WARMED:
        resolve(kind.warm)()
        _WARMED.add(kind.warm)
    values = _run_isolated(name, task)
    done = []
    for key, (value, seconds, cpu) in zip(task.keys, values, strict=True):
        if isinstance(value, Outcome):
            done.append(Done(key, value.row, None, seconds, value.result, cpu))
        else:
            done.append(Done(key, {}, value, seconds, None, cpu))
    return TaskResult(tuple(done), time.perf_counter() - start, os.getpid())


# ---------------------------------------------------------------------------- client side
def _targets(run: Run) -> tuple[str, ...]:
    kind = KINDS[run.kind]
    names = [t for t in (kind.run, kind.run_many, kind.check) if t]
    if run.kind == "case" and isinstance(run.target, str):
        names.append(CASES[run.target])
    return tuple(names)


def study_keys(study: Study) -> list[str]:
    """The key of every run of ``study`` with the code as it is now."""
    keys_module._digest.cache_clear()
    return [keys_module.run_key(r, keys_module.code_digest(_targets(r))) for r in study.runs]


def _tasks(runs: dict[str, Run], time_limit_s: float | None) -> list[tuple[Task, float]]:
    """Tasks with their cost (longest first): one per run, or shared-preparation batches."""
    registry = snapshot()
    groups: dict[Any, list[tuple[str, Run]]] = defaultdict(list)
    singles = []
    for key, run in runs.items():
        kind = KINDS[run.kind]
        if kind.share is not None:
            groups[(run.kind, resolve(kind.share)(run))].append((key, run))
        else:
            singles.append([(key, run)])
    batches = list(singles)
    for (kind_name, _), members in groups.items():
        size = KINDS[kind_name].batch
        batches += [members[i : i + size] for i in range(0, len(members), size)]
    out = []
    for batch in batches:
        kind = KINDS[batch[0][1].kind]
        cost_fn = resolve(kind.cost) if kind.cost else (lambda run: 1.0)
        cost = sum(float(cost_fn(run)) for _, run in batch)
        task = Task(tuple(r for _, r in batch), tuple(k for k, _ in batch), registry, time_limit_s)
        out.append((task, cost))
    return sorted(out, key=lambda tc: -tc[1])


def singles_per_task(singles: int, workers: int, most: int) -> int:
    """How many independent runs of a kind go in one task: as many as leave each of ``workers``
    at least :data:`TASKS_PER_WORKER` tasks of the kind's ``singles`` runs, at most ``most`` (the
    kind's ``merge``). A task costs its worker a fork and the runner a round trip through Dask
    (together ~35 ms of CPU, ~5 % of a case-1 run: ``python -m wbj.experiments.study.bench``);
    tasks of a few runs pay it once for all of them, and enough tasks per worker keep the
    workers' loads even."""
    return max(1, min(most, singles // (TASKS_PER_WORKER * max(workers, 1))))


def _mergeable(task: Task) -> bool:
    """A one-run task of a kind without shared preparation."""
    return len(task.runs) == 1 and KINDS[task.runs[0].kind].share is None


def _merge_singles(tasks: list[tuple[Task, float]], workers: int) -> list[tuple[Task, float]]:
    """``tasks`` (longest first) with the one-run tasks of each kind that allows it merged into
    independent tasks of :func:`singles_per_task` runs, neighbours in cost; longest first again."""
    counts: dict[str, int] = defaultdict(int)
    for task, _ in tasks:
        if _mergeable(task):
            counts[task.runs[0].kind] += 1
    per_task = {kind: singles_per_task(n, workers, KINDS[kind].merge)
                for kind, n in counts.items()}  # fmt: skip
    if all(k <= 1 for k in per_task.values()):
        return tasks
    out: list[tuple[Task, float]] = []
    open_: dict[str, list[tuple[Task, float]]] = {}

    def close(kind: str) -> None:
        group = open_.pop(kind)
        first = group[0][0]
        merged = first._replace(runs=tuple(t.runs[0] for t, _ in group),
                                keys=tuple(t.keys[0] for t, _ in group),
                                independent=len(group) > 1)  # fmt: skip
        out.append((merged, sum(c for _, c in group)))

    for task, cost in tasks:
        if not _mergeable(task):
            out.append((task, cost))
            continue
        kind = task.runs[0].kind
        open_.setdefault(kind, []).append((task, cost))
        if len(open_[kind]) == per_task[kind]:
            close(kind)
    for kind in list(open_):
        close(kind)
    return sorted(out, key=lambda tc: -tc[1])


@contextmanager
def cluster(
    scheduler: str | None = None, workers: int | None = None, runs: Sequence[Run] = ()
) -> Iterator[Any]:
    """A Dask client: of the existing cluster at ``scheduler``, or of a LocalCluster of
    ``workers`` single-threaded processes (default: one per core) on 127.0.0.1 without a
    dashboard. For a LocalCluster, the generated units that ``runs`` call are compiled here
    first, in parallel (:func:`_compile_generated`). Several studies can share one cluster by
    its address (``client.scheduler.address`` as their ``scheduler``)."""
    import dask
    from dask.distributed import Client, LocalCluster

    with dask.config.set(QUIET_DASK):
        if scheduler is not None:
            with Client(scheduler) as client:
                yield client
            return
        _compile_generated(runs)
        n = workers or os.cpu_count() or 1
        # no dashboard; the scheduler's small HTTP server (health, metrics) still starts, so it
        # gets a free loopback port rather than 8787 (two clusters would warn of a taken port)
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None, silence_logs=logging.ERROR,
                          scheduler_kwargs={"dashboard_address": "127.0.0.1:0"}) as local,\
                Client(local) as client:  # fmt: skip
            yield client


def _compile_generated(runs: Sequence[Run]) -> None:
    """Compile, in parallel here, the generated units that the ``runs`` call (their
    controllers' and their protocols' preparation controller's), so that a LocalCluster's
    workers load them instead of each compiling its first one (a fresh clone's cache). A
    failure is left to the workers: they fall back to the pure backend."""
    from wbj.codegen_runtime import CompileError, compile_units
    from wbj.controllers import generated_units

    controllers = {c for r in runs for c in (r.controller, r.run_protocol().prep_controller)}
    names = sorted({u for c in controllers for u in generated_units(c)})
    try:
        compile_units(names)
    except (CompileError, OSError):
        pass


def _progress(total: int, initial: int, name: str, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, desc=name, unit="run", disable=not enabled,
                file=sys.stderr, dynamic_ncols=True)  # fmt: skip


def _whole(value: Any) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def check_options(store: Store, workers: Any = None, limit: Any = None) -> None:
    """ValueError, naming the command's flag, unless ``workers`` is None or a whole number >= 1,
    ``limit`` None or a whole number >= 0, and ``store`` a directory that can be written
    (:meth:`Store.check_usable`). Nothing is written."""
    if workers is not None and not (_whole(workers) and workers >= 1):
        raise ValueError(f"--workers must be a whole number >= 1, got {workers!r}")
    if limit is not None and not (_whole(limit) and limit >= 0):
        raise ValueError(f"--limit must be a whole number >= 0, got {limit!r}")
    store.check_usable()


def run_study(
    study: Study,
    store: Store | str | Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
    limit: int | None = None,
) -> StudyReport:
    """Run every run of ``study`` not yet in ``store``; see the module docstring.

    Args:
        scheduler: address of an existing Dask scheduler (``tcp://host:port``); None: a
            LocalCluster on 127.0.0.1.
        workers: LocalCluster worker processes (default: one per core); ignored with
            ``scheduler``.
        progress: a tqdm bar on stderr (done of total, rate).
        limit: compute at most this many runs (longest first), then stop: the rest stay missing
            for the next invocation (a budgeted or interrupted study).

    Returns:
        The :class:`StudyReport`; ``report.frame`` is the study's table
        (:meth:`Store.table_path`: ``runs.parquet`` if the store is the study's).

    Raises:
        ValueError: ``workers``, ``limit`` or ``store`` unusable (:func:`check_options`), before
            anything is computed or written.
    """
    start = time.perf_counter()
    store = store if isinstance(store, Store) else Store(store)
    check_options(store, workers, limit)
    keys = study_keys(study)
    unique: dict[str, Run] = {}
    for key, run in zip(keys, study.runs, strict=True):
        unique.setdefault(key, run)
    todo = {k: r for k, r in unique.items() if not store.done(k)}
    cached = sum(1 for k in keys if k not in todo)
    tasks = _tasks(todo, study.time_limit_s)
    if limit is not None:
        kept, n = [], 0
        for task, cost in tasks:
            if n + len(task.runs) > limit:
                break
            kept.append((task, cost))
            n += len(task.runs)
        tasks = kept
    computed_keys: set[str] = set()
    failed_keys: set[str] = set()
    run_seconds = task_seconds = loop_seconds = run_cpu = 0.0
    n_workers = 0
    bar = _progress(len(study.runs), cached, study.name, progress)
    multiplicity = defaultdict(int)
    for key in keys:
        multiplicity[key] += 1
    try:
        if tasks:
            from dask.distributed import as_completed

            todo_runs = [r for task, _ in tasks for r in task.runs]
            with cluster(scheduler, workers, todo_runs) as client:
                n_workers = len(client.scheduler_info()["workers"])
                tasks = _merge_singles(tasks, n_workers)
                loop_start = time.perf_counter()
                futures = {}
                for i, (task, cost) in enumerate(tasks):
                    future = client.submit(execute, task, key=f"wbj-study-{task.keys[0]}-{i}",
                                           priority=cost, pure=False)  # fmt: skip
                    futures[future] = task
                last_table = time.monotonic()
                for future in as_completed(futures):
                    task = futures.pop(future)
                    try:
                        out: TaskResult = future.result()
                        done, task_seconds = out.done, task_seconds + out.wall
                    except Exception as exc:
                        done = tuple(
                            Done(k, {}, _error_text(exc), math.nan, None) for k in task.keys
                        )
                    for d in done:
                        if d.key in computed_keys:  # never twice, whatever the cluster does
                            continue
                        store.put(Record(d.key, d.row, d.error, d.seconds,
                                         unique[d.key].inputs()), d.result)  # fmt: skip
                        computed_keys.add(d.key)
                        if d.error is not None:
                            failed_keys.add(d.key)
                        if math.isfinite(d.seconds):
                            run_seconds += d.seconds
                        if math.isfinite(d.cpu):
                            run_cpu += d.cpu
                        bar.update(multiplicity[d.key])
                        bar.set_postfix_str(f"failed={len(failed_keys)}")
                    if time.monotonic() - last_table > TABLE_EVERY:
                        store.write_table(study.runs, keys, study.name)
                        last_table = time.monotonic()
                loop_seconds = time.perf_counter() - loop_start
    finally:
        bar.close()
        frame = store.write_table(study.runs, keys, study.name)
    computed = sum(multiplicity[k] for k in computed_keys)
    failed = sum(multiplicity[k] for k in failed_keys)
    return StudyReport(len(study.runs), computed, cached, failed, time.perf_counter() - start,
                       frame, n_workers, run_seconds, task_seconds, loop_seconds,
                       run_cpu)  # fmt: skip
