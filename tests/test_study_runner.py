"""The study engine's runner on a real Dask LocalCluster (2 workers, 127.0.0.1): a small study
runs, a second run computes nothing, a raising run is a row with its error, a killed worker loses
no run and duplicates none, an interrupted study resumes. Tiny runs: paper case 3 under a
shortened preparation, cut to a few tens of ms of case time."""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest

from wbj.experiments.study import Run, Store, Study, register_case, run_study
from wbj.experiments.study import keys as keys_module
from wbj.experiments.study import runner as runner_module
from wbj.experiments.study.kinds import CASES, KINDS, Kind, register_kind
from wbj.experiments.study.runner import _merge_singles, _tasks, singles_per_task, study_keys

SHORT = {"settle_time": 0.1, "shift_time": 0.2, "shift_hold": 0.02, "lift_time": 0.1,
         "lift_hold": 0.02, "max_case_time": 0.05}  # fmt: skip
"""[s] a shortened preparation and 50 ms of the case: about 0.5 s of robot time per run."""


def tiny_study(n_gains: int = 3, name: str = "tiny", **extra) -> Study:
    runs = [Run(target=3, controller=c, protocol=SHORT, gains={"K_com": 1.0 + k}, **extra)
            for k in range(n_gains) for c in ("partial-ik", "hybrid")]  # fmt: skip
    return Study(tuple(runs), name=name)


@pytest.fixture(scope="module")
def cluster():
    """The runner's own LocalCluster of two workers (its address is what the tests pass)."""
    from wbj.experiments.study import cluster as runner_cluster

    with runner_cluster(None, 2) as client:
        yield client.cluster


def test_the_cluster_listens_on_loopback_only(cluster):
    """Scheduler, its HTTP server and every worker and nanny bind 127.0.0.1, and no dashboard
    takes port 8787."""
    import psutil

    me = psutil.Process()
    listening = [
        c.laddr
        for proc in (me, *me.children(recursive=True))
        for c in proc.net_connections(kind="inet")
        if c.status == psutil.CONN_LISTEN
    ]
    assert len(listening) >= 5  # scheduler, its HTTP server, 2 workers, 2 nannies
    assert {addr.ip for addr in listening} == {"127.0.0.1"}, listening
    assert 8787 not in {addr.port for addr in listening}


@pytest.fixture
def frozen_code(monkeypatch):
    """The code digest taken once for the test: the tree is shared with engineers editing it,
    and a key computed after their edit is (rightly) a new key."""
    digest = keys_module.code_digest
    fixed: dict = {}

    def once(targets=()):
        return fixed.setdefault(tuple(targets), digest(targets))

    monkeypatch.setattr(keys_module, "code_digest", once)


def _check_table(report, study):
    frame = report.frame
    assert len(frame) == len(study.runs)
    assert frame.key.is_unique
    assert list(frame.key) == study_keys(study)  # in the study's order, one row per run
    return frame


def test_a_small_study_runs_and_a_second_run_computes_nothing(cluster, tmp_path, frozen_code):
    study = tiny_study()
    first = run_study(study, tmp_path, scheduler=cluster.scheduler_address, progress=False)
    assert (first.runs, first.computed, first.cached, first.failed) == (6, 6, 0, 0)
    frame = _check_table(first, study)
    assert frame.error.isna().all() and (frame.rms_m > 0).all()
    assert set(frame.K_com) == {1.0, 2.0, 3.0} and set(frame.controller) == {"partial-ik", "hybrid"}
    assert first.line().startswith("runs=6 computed=6 cached=0 failed=0 seconds=")
    second = run_study(study, tmp_path, scheduler=cluster.scheduler_address, progress=False)
    assert (second.computed, second.cached, second.failed, second.workers) == (0, 6, 0, 0)
    assert second.frame.drop(columns="seconds").equals(frame.drop(columns="seconds"))
    assert Store(tmp_path).table().equals(second.frame)


def test_a_raising_run_is_a_row_with_its_error_and_the_others_complete(cluster, tmp_path,
                                                                      monkeypatch):  # fmt: skip
    monkeypatch.setitem(CASES, "not_a_case", "os:getcwd")
    register_case("not_a_case", "os:getcwd")  # a factory that gives a path, not a wbj.Case
    runs = (*tiny_study(1).runs, Run(target="not_a_case", controller="hybrid", protocol=SHORT))
    report = run_study(Study(runs), tmp_path, scheduler=cluster.scheduler_address, progress=False)
    assert (report.computed, report.failed) == (3, 1)
    frame = report.frame.set_index("case")
    assert "did not give a wbj.Case" in frame.loc["not_a_case", "error"]
    assert frame.loc["case3", "error"].isna().all()
    assert (frame.loc["case3", "rms_m"] > 0).all()


def test_a_run_past_its_time_limit_is_stopped_and_recorded(cluster, tmp_path):
    study = Study(tiny_study(1).runs[:1], time_limit_s=0.01)
    report = run_study(study, tmp_path, scheduler=cluster.scheduler_address, progress=False)
    assert report.failed == 1
    assert report.frame.error[0].startswith("TimeoutError: time limit 0.01 s passed")


def test_a_killed_worker_loses_no_run_and_duplicates_none(cluster, tmp_path, frozen_code):
    from dask.distributed import Client

    study = tiny_study(5, name="kill")
    with Client(cluster) as client:
        pids = client.run(os.getpid)  # worker address -> process id
    victim = sorted(pids.values())[0]
    records = Store(tmp_path).records
    out = {}

    def run():
        out["report"] = run_study(study, tmp_path, scheduler=cluster.scheduler_address,
                                  progress=False)  # fmt: skip

    thread = threading.Thread(target=run)
    thread.start()
    deadline = time.monotonic() + 60
    while not (records.exists() and any(records.iterdir())) and time.monotonic() < deadline:
        time.sleep(0.05)
    os.kill(victim, signal.SIGKILL)  # mid-study: one run recorded, the others pending
    thread.join(timeout=240)
    report = out["report"]
    assert (report.computed, report.failed) == (10, 0)
    frame = _check_table(report, study)
    assert frame.error.isna().all()
    assert len(list(records.iterdir())) == 10
    with Client(cluster) as client:  # the nanny restarted the worker
        client.wait_for_workers(2, timeout=60)
        assert victim not in client.run(os.getpid).values()


def test_an_interrupted_study_resumes_where_it_stopped(cluster, tmp_path, frozen_code):
    study = tiny_study(2)
    part = run_study(study, tmp_path, scheduler=cluster.scheduler_address, progress=False,
                     limit=1)  # fmt: skip
    assert (part.computed, part.cached) == (1, 0) and len(part.frame) == 1
    rest = run_study(study, tmp_path, scheduler=cluster.scheduler_address, progress=False)
    assert (rest.computed, rest.cached, rest.failed) == (3, 1, 0)
    _check_table(rest, study)


def test_runs_sharing_a_preparation_go_in_one_task_with_the_same_results(
    cluster, tmp_path, frozen_code, monkeypatch
):
    case = KINDS["case"]
    monkeypatch.setitem(KINDS, "case-shared", case)
    register_kind(Kind("case-shared", run=case.run, options=case.options, check=case.check,
                       share="wbj.experiments.study.case_kind:preparation",
                       run_many="wbj.experiments.study.case_kind:run_cases"))  # fmt: skip
    plain = tiny_study(1)
    shared = Study(tuple(Run(kind="case-shared", target=3, controller=r.controller,
                             protocol=SHORT, gains={"K_com": 1.0})
                         for r in plain.runs))  # fmt: skip
    tasks = _tasks(dict(zip(study_keys(shared), shared.runs, strict=True)), None)
    assert len(tasks) == 1 and len(tasks[0][0].runs) == 2
    a = run_study(plain, tmp_path / "a", scheduler=cluster.scheduler_address, progress=False)
    b = run_study(shared, tmp_path / "b", scheduler=cluster.scheduler_address, progress=False)
    assert list(a.frame.rms_m) == list(b.frame.rms_m)  # same code path: bitwise
    assert b.failed == 0


def test_a_run_on_the_engine_is_the_run_in_process(cluster, tmp_path):
    """The same code path: a case and a walk on a worker give bitwise the direct call's numbers."""
    from wbj.experiments.study.case_kind import build_case
    from wbj.locomotion.walk import walk
    from wbj.simulation import run as simulate_run

    case = Run(target=3, controller="hybrid", protocol=SHORT, time_scale=2.0)
    walk_run = Run(kind="walk", target="flat", controller="hybrid", options={"steps": 1})
    report = run_study(Study((case, walk_run)), tmp_path, scheduler=cluster.scheduler_address,
                       progress=False)  # fmt: skip
    frame = report.frame
    assert frame.error.isna().all()
    direct = simulate_run(build_case(case), "hybrid", protocol=case.run_protocol()).result
    assert frame.rms_m[0] == direct.rms and frame.case_name[0] == "case3_t2"
    assert frame.duration_s[0] == 0.5  # twice as fast: case 3's 1 s in 0.5 s
    w = walk("flat", 0, 1, "hybrid", "plain")
    assert frame.distance_m[1] == w.measures.distance_m
    assert frame.steps_completed[1] == 1 and bool(frame.success[1])
    assert report.overhead_per_run() == report.overhead_per_run()  # finite: runs were timed


def test_a_study_stopped_by_ctrl_c_resumes_from_the_command_line(tmp_path):
    """``python -m wbj study`` interrupted (SIGINT) after its first record keeps every finished
    run; the second invocation computes only the rest and ends with the stated line."""
    import re
    import subprocess
    import sys

    spec = tmp_path / "s.toml"
    protocol = "\n".join(f"{k} = {v}" for k, v in SHORT.items())
    spec.write_text('cases = [3]\ncontrollers = ["partial-ik", "hybrid"]\n'
                    f"[protocol]\n{protocol}\n[vary]\nK_com = [1.0, 2.0, 3.0, 4.0]\n")  # fmt: skip
    store = tmp_path / "store"
    command = [sys.executable, "-m", "wbj", "study", str(spec), "--store", str(store),
               "--workers", "1", "--no-progress"]  # fmt: skip
    first = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    records = store / "records"
    # a finished record: <key>.json (a record being written is a hidden temporary file, which the
    # interrupted write removes; waiting on any file raced with it)
    while not (records.exists() and any(records.glob("*.json"))) and time.monotonic() < deadline:
        time.sleep(0.05)
    first.send_signal(signal.SIGINT)
    first.communicate(timeout=120)
    done = {p.stem for p in records.glob("*.json")}
    assert 1 <= len(done) <= 8
    again = subprocess.run(command, capture_output=True, text=True, timeout=300, check=True)
    last = again.stdout.strip().splitlines()[-1]
    match = re.fullmatch(r"runs=8 computed=(\d+) cached=(\d+) failed=0 seconds=\d+\.\d", last)
    assert match, last
    computed, cached = int(match[1]), int(match[2])
    table = Store(store).table()
    assert len(table) == 8 and table.key.is_unique and computed + cached == 8
    if done <= set(table.key):  # the code unchanged in between (a shared tree may change it)
        assert cached == len(done)


def test_independent_runs_are_merged_into_tasks_of_neighbours_in_cost():
    """One-run tasks of a kind go together, up to the size asked, longest first; a kind with a
    shared preparation keeps its own batches."""
    study = tiny_study(4)  # 8 runs
    tasks = _tasks(dict(zip(study_keys(study), study.runs, strict=True)), None)
    assert [len(t.runs) for t, _ in tasks] == [1] * 8
    merged = _merge_singles(tasks, 1)  # one worker: 8 runs, two per task leaves it four tasks
    assert [len(t.runs) for t, _ in merged] == [2, 2, 2, 2]
    assert all(t.independent for t, _ in merged)
    assert sorted(k for t, _ in merged for k in t.keys) == sorted(t.keys[0] for t, _ in tasks)
    costs = [c for _, c in merged]
    assert costs == sorted(costs, reverse=True)
    assert _merge_singles(tasks, 2) == tasks  # two workers: one run per task leaves them four
    assert singles_per_task(8, 2, 8) == 1 and singles_per_task(24, 2, 8) == 3
    assert singles_per_task(24, 1, 8) == 6 and singles_per_task(10_000, 2, 8) == 8
    assert singles_per_task(10_000, 2, 1) == 1  # a kind that runs alone (walks)
    walks = Study(tuple(Run(kind="walk", target="flat", controller="hybrid", seed=k,
                            options={"steps": 1}) for k in range(40)))  # fmt: skip
    walk_tasks = _tasks(dict(zip(study_keys(walks), walks.runs, strict=True)), None)
    assert _merge_singles(walk_tasks, 1) == walk_tasks


def test_merged_runs_give_the_results_of_runs_alone(cluster, tmp_path, frozen_code,
                                                     monkeypatch):  # fmt: skip
    """Runs sent three to a task (one child each task) give bitwise the numbers they give one
    to a task: the same code path, and nothing of one run reaches the next."""
    study = tiny_study(3)
    alone = run_study(study, tmp_path / "a", scheduler=cluster.scheduler_address,
                      progress=False)  # fmt: skip
    monkeypatch.setattr(runner_module, "singles_per_task", lambda singles, workers, most: 3)
    merged = run_study(study, tmp_path / "b", scheduler=cluster.scheduler_address,
                       progress=False)  # fmt: skip
    assert merged.failed == 0 and merged.computed == 6
    for name in ("rms_m", "max_stance_slip_m", "body_rotation_rms_rad", "min_com_margin_m"):
        assert list(alone.frame[name]) == list(merged.frame[name]), name


def test_a_hung_run_among_merged_runs_takes_only_itself_down(cluster, tmp_path, monkeypatch):
    """A task of three independent runs, one of which never returns: the task's child is
    killed at its limit, each run goes again alone, and only the hung one is a timeout."""
    monkeypatch.setitem(CASES, "hangs", "signal:pause")
    register_case("hangs", "signal:pause")  # a factory that blocks until a signal comes
    runs = (*tiny_study(1).runs, Run(target="hangs", controller="hybrid", protocol=SHORT))
    monkeypatch.setattr(runner_module, "singles_per_task", lambda singles, workers, most: 3)
    report = run_study(Study(runs, time_limit_s=4.0), tmp_path,
                       scheduler=cluster.scheduler_address, progress=False)  # fmt: skip
    assert (report.computed, report.failed) == (3, 1)
    frame = report.frame.set_index("case")
    assert frame.loc["hangs", "error"].startswith("TimeoutError: time limit 4 s passed")
    assert frame.loc["case3", "error"].isna().all()
    assert (frame.loc["case3", "rms_m"] > 0).all()
