"""The study engine: every experiment as a table of runs on one Dask runner.

A **study** is data: a table of :class:`Run` rows, each naming every input of one simulation
(what to run: a paper case by number, a custom case by name, or a walk; the controller; the
robot, a model of :data:`wbj.sim.config.CONFIGS` with SimConfig fields replaced; ControllerGains
and Protocol fields; the seed; the time scale; the kind's options). Its results are one table,
``DIR/runs.parquet``, and every table or figure of a driver is a function of that frame.

From the shell, a TOML spec (format: :mod:`~wbj.experiments.study.spec`)::

    python -m wbj study SPEC --store DIR [--scheduler ADDRESS] [--workers N] [--limit K]

whose last line is ``runs=N computed=M cached=K failed=F seconds=S``. From Python::

    from wbj.experiments.study import Run, Study, run_study

    runs = [Run(target=n, controller=c, sim={"servo_bandwidth": 50.0}) for n in (1, 2)
            for c in ("partial-ik", "hybrid")]
    report = run_study(Study(tuple(runs), name="mine"), "out/mine", workers=2)
    report.frame            # runs.parquet: key, kind, case, controller, fields..., metrics, error
    print(report.line())

* :class:`Run`, :class:`Study`, :func:`load_study`, :func:`study_from_mapping` — the spec;
  a bad input raises ValueError naming it, before any run.
* :func:`run_study` ``(study, store, scheduler=None, workers=None, progress=True, limit=None)
  -> StudyReport`` — the runner (:mod:`~wbj.experiments.study.runner`): content-addressed
  (:mod:`~wbj.experiments.study.keys`), so a second invocation computes only what is missing;
  records written whole as they arrive (:mod:`~wbj.experiments.study.store`); a raising, timed-out
  or crashing run becomes a row with its ``error``; a killed worker's runs go to another worker.
* :class:`Store` — ``records/<key>.json`` (each with its SHA-256 checksum; a damaged or edited
  record is moved to ``quarantine/`` with a warning and computed again), ``results/<key>.csv``
  (kept SimResults, option ``keep``), ``runs.parquet`` (the table of the store's first study;
  another study's goes to ``tables/<name>.parquet``); ``Store(dir).result(key)`` reads a kept
  result back, ``Store(dir).table(name)`` a study's table.
* :func:`register_kind`, :class:`Kind`, :class:`Outcome`, :func:`register_case` — new kinds of run
  (``run(Run) -> Outcome(row, result)``, importable by ``"module:function"``) and named custom
  cases. A kind may batch runs that share a preparation (``share`` + ``run_many``) into one task,
  so that one prepared World is snapshot and restored for each (:mod:`~.kinds`).

Built-in kinds: ``"case"`` (:mod:`~wbj.experiments.study.case_kind`: the metrics of
``results/summary.csv`` and joint-limit activity) and ``"walk"``
(:mod:`~wbj.experiments.study.walk_kind`: the columns of ``results/walk.csv``).

A driver (``sweep``, ``sensitivity``, ``compare``, ``walk --batch``) builds its study in Python
and reduces the frame to its tables: :func:`~wbj.experiments.study.driver.run_complete` (a
temporary store unless ``--store DIR``; an incomplete table is an error naming the failed runs).
The runner's speed: ``python -m wbj.experiments.study.bench``. On a cluster beyond this machine
the workers must run the same wbj checkout as the client (the client computes the keys from its
own code), and only the client writes the store.
"""

from wbj.experiments.study.kinds import Kind, Outcome, register_case, register_kind
from wbj.experiments.study.runner import StudyReport, cluster, run_study
from wbj.experiments.study.spec import Run, Study, load_study, study_from_mapping
from wbj.experiments.study.store import Store

__all__ = [
    "Kind",
    "Outcome",
    "Run",
    "Store",
    "Study",
    "StudyReport",
    "cluster",
    "load_study",
    "register_case",
    "register_kind",
    "run_study",
    "study_from_mapping",
]
