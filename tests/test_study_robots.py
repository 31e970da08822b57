"""``robot`` as a study field (issue 28): a spec's ``robot``/``robots`` and ``[vary] robot``,
the robot in a run's key (by its description's hash; LittleDog's keys as before robots
existed), bad robots refused before any run, ``--robot`` on ``wbj study`` and ``wbj compare``,
and a tiny study varying the robot over littledog and solo12 on a LocalCluster (127.0.0.1).

Short mode: the shortened preparation of the runner's tests and 50 ms of case 3."""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
from pathlib import Path

import pytest

import wbj.experiments.study.paper_kind  # noqa: F401  (registers the "paper" kind)
from wbj.experiments import compare
from wbj.experiments.study import Run, Store, Study, cli, run_study, study_from_mapping
from wbj.experiments.study import runner as runner_module
from wbj.experiments.study.keys import run_key

SHORT = {"settle_time": 0.1, "shift_time": 0.2, "shift_hold": 0.02, "lift_time": 0.1,
         "lift_hold": 0.02, "max_case_time": 0.05}  # fmt: skip
"""[s] the runner tests' shortened preparation and 50 ms of the case."""

BEFORE_ROBOTS = {
    "a089b3c7648ad031": Run(target=3, controller="hybrid"),
    "28450110b9f5e172": Run(target=1, controller="partial-ik", engine="mujoco",
                            sim={"servo_bandwidth": 50.0}),
    "2df3f2dc0596f332": Run(kind="paper", target=2, controller="centering",
                            options={"gif": False}),
    "0b726926a180bb9c": Run(kind="walk", target="rough", seed=3, controller="hybrid"),
}  # fmt: skip
"""Runs' input hashes as main at f14cf5f (before ``Run.robot``) computed them."""


def _inputs_hash(run: Run) -> str:
    text = json.dumps(run.inputs(), sort_keys=True, allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


# --------------------------------------------------------------------------- keys
def test_littledogs_runs_keep_their_inputs():
    """The default robot adds nothing to a run's inputs: their hashes are those from before
    the field existed, and ``robot="littledog"`` is that same run (same key)."""
    for expected, run in BEFORE_ROBOTS.items():
        assert _inputs_hash(run) == expected, run
    default = Run(target=3, controller="hybrid")
    named = Run(target=3, controller="hybrid", robot="littledog")
    assert named.robot == "" and named == default
    assert run_key(named, "code") == run_key(default, "code")
    assert "robot" not in default.columns()


def test_a_robots_key_holds_the_code_that_writes_its_generated_files(monkeypatch):
    """derivations/ writes another robot's ticks and models: its digest is in the robot's key,
    not in LittleDog's (whose generated code is committed, in the code digest)."""
    from wbj.experiments.study import keys

    solo, default = Run(target=3, robot="solo12"), Run(target=3)
    before = run_key(solo, "code"), run_key(default, "code")
    monkeypatch.setattr(keys, "robot_code_digest", lambda: "another derivations/")
    assert run_key(solo, "code") != before[0] and run_key(default, "code") == before[1]


def test_a_robot_is_part_of_the_runs_identity():
    """Another robot enters the key by its description's hash (and the code that writes its
    generated files): LittleDog, solo12 and a1 are three keys; the table names the robot."""
    from wbj.robots import load_cached

    default = Run(target=3, controller="hybrid")
    solo = Run(target=3, controller="hybrid", robot="solo12")
    a1 = Run(target=3, controller="hybrid", robot="a1")
    keys = {run_key(r, "code") for r in (default, solo, a1)}
    assert len(keys) == 3
    assert solo.inputs()["robot_sha256"] == load_cached("solo12").model_hash
    assert solo.columns()["robot"] == "solo12"
    assert solo.robot_model() is load_cached("solo12") and default.robot_model() is None


# --------------------------------------------------------------------------- the spec
def test_a_spec_varies_the_robot():
    """``robots = [...]`` and ``[vary] robot`` give one run per robot, LittleDog as ``""``."""
    study = study_from_mapping({"cases": [1, 3], "controllers": ["hybrid"],
                                "robots": ["littledog", "solo12"]})  # fmt: skip
    assert [(r.target, r.robot) for r in study.runs] == [
        (1, ""),
        (1, "solo12"),
        (3, ""),
        (3, "solo12"),
    ]
    varied = study_from_mapping({"cases": [3], "vary": {"robot": ["solo12", "a1"]}})
    assert [r.robot for r in varied.runs] == ["solo12", "a1"]
    one = study_from_mapping({"cases": [2], "robot": "a1"})
    assert [r.robot for r in one.runs] == ["a1"]


@pytest.mark.parametrize(
    ("spec", "words"),
    [
        ({"cases": [1], "robot": "nosuchdog"}, "robot 'nosuchdog': unknown robot"),
        ({"cases": [1], "robots": ["solo12", "solo12"]}, "robots lists 'solo12' twice"),
        ({"cases": [1], "robots": ["littledog", ""]}, "are the same run"),
        ({"cases": [1], "robot": 12}, "robot must be a robot's name or a URDF path, got 12"),
        ({"cases": ["com8_fast"], "robot": "solo12"}, "is sized for LittleDog"),
        ({"walks": ["flat"], "options": {"robot": "solo12"}}, "robot is not an option"),
    ],
)
def test_bad_robots_are_refused_with_what_was_wrong(spec, words):
    with pytest.raises(ValueError, match=words.replace("(", r"\(").replace(")", r"\)")):
        study_from_mapping(spec)


def test_a_walk_names_its_robot_as_a_case_does():
    """A spec's ``robots`` give walks one run per robot, as cases: LittleDog's with the inputs
    it always had (no robot hash, no robot option), solo12's keyed by its hash. The walk's
    former option ``robot`` is refused, saying where a robot goes."""
    from wbj.robots import load_cached

    study = study_from_mapping({"walks": ["flat"], "robots": ["littledog", "solo12"],
                                "options": {"steps": 1}})  # fmt: skip
    ld, solo = study.runs
    assert (ld.robot, solo.robot) == ("", "solo12") and ld.kind == solo.kind == "walk"
    assert "robot_sha256" not in ld.inputs() and set(ld.inputs()["options"]) == {"option", "steps"}
    assert solo.inputs()["robot_sha256"] == load_cached("solo12").model_hash
    assert run_key(ld, "code") != run_key(solo, "code")
    assert solo.columns()["robot"] == "solo12"
    with pytest.raises(ValueError, match=r"robot is not an option.*Run\(robot=\.\.\.\)"):
        Run(kind="walk", target="flat", options={"robot": "a1"})


def test_a_walk_run_walks_its_robot(monkeypatch):
    """The walk kind walks ``Run.robot``'s model (one step of solo12): the walk is solo12's and
    the row is that walk's."""
    from wbj.experiments.study import walk_kind
    from wbj.robots import load_cached

    walked, real = [], walk_kind.walk

    def spy(*args, **kwargs):
        walked.append(real(*args, **kwargs))
        return walked[-1]

    monkeypatch.setattr(walk_kind, "walk", spy)
    run = Run(kind="walk", target="flat", controller="hybrid", options={"steps": 1},
              robot="solo12")  # fmt: skip
    row = walk_kind.run_walk(run).row
    (result,) = walked
    assert result.robot == "solo12" and result.mass == pytest.approx(load_cached("solo12").mass)
    same = json.dumps(walk_kind.walk_row(result), allow_nan=True)  # NaN: no fall
    assert json.dumps(row, allow_nan=True) == same and row["steps_completed"] == 1


def test_a_urdf_that_is_no_quadruped_is_refused(tmp_path):
    missing = tmp_path / "none.urdf"
    with pytest.raises(ValueError, match="no URDF file at"):
        Run(target=1, robot=str(missing))
    bad = tmp_path / "arm.urdf"
    bad.write_text('<robot name="arm"><link name="base"/></robot>\n')
    with pytest.raises(ValueError, match=f"robot '{bad}'"):
        Run(target=1, robot=str(bad))


# --------------------------------------------------------------------------- the commands
def _cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = cli.main(argv)
        except SystemExit as exc:
            status = exc.code
    return status, out.getvalue(), err.getvalue()


def test_study_robot_flag_replaces_every_runs_robot(tmp_path, monkeypatch):
    spec = tmp_path / "s.toml"
    spec.write_text('cases = [1, 3]\ncontrollers = ["hybrid"]\n')
    seen: list[Study] = []

    def fake(study, store, **kwargs):
        seen.append(study)
        raise SystemExit(0)

    monkeypatch.setattr(runner_module, "run_study", fake)
    status, _, _ = _cli([str(spec), "--store", str(tmp_path / "st"), "--robot", "solo12",
                         "--no-progress"])  # fmt: skip
    assert status == 0 and [r.robot for r in seen[0].runs] == ["solo12", "solo12"]


def test_study_refuses_a_bad_robot_before_any_run(tmp_path, monkeypatch):
    spec = tmp_path / "s.toml"
    spec.write_text('cases = [3]\ncontrollers = ["hybrid"]\n')
    monkeypatch.setattr(runner_module, "run_study", lambda *a, **k: pytest.fail("ran"))
    store = tmp_path / "st"
    for robot, words in (("nosuchdog", "unknown robot"), (str(tmp_path / "x.urdf"), "no URDF")):
        status, _, err = _cli([str(spec), "--store", str(store), "--robot", robot])
        assert status == 2 and words in err and f"robot {robot!r}" in err, err
        assert len(err.strip().splitlines()) == 1
    assert not store.exists()


def test_compare_robot_flag(tmp_path, monkeypatch):
    """``compare --robot`` runs the paper cases scaled to the robot (every controller, no walks);
    a bad robot is refused before any run, nothing written."""
    calls: list[Study] = []

    def fake(spec, **kwargs):
        calls.append(spec)
        raise SystemExit(0)

    monkeypatch.setattr(compare, "run_complete", fake)
    with pytest.raises(SystemExit):
        compare.run(compare_args(tmp_path, "solo12"))
    runs = calls[0].runs
    assert {r.robot for r in runs} == {"solo12"} and {r.kind for r in runs} == {"case"}
    assert sorted({r.target for r in runs}) == [1, 2, 3, 4]
    assert {r.controller for r in runs} == set(compare.CONTROLLERS)
    status = compare.main(["--robot", "nosuchdog", "--out", str(tmp_path / "o"),
                           "--no-progress"])  # fmt: skip
    assert status == 2 and len(calls) == 1 and not (tmp_path / "o").exists()


def compare_args(tmp_path: Path, robot: str):
    from wbj.cli.options import Parser

    parser = Parser(prog="compare")
    compare.add_arguments(parser)
    return parser.parse_args(["--robot", robot, "--out", str(tmp_path / "o"), "--no-progress"])


# --------------------------------------------------------------------------- on a cluster
@pytest.fixture(scope="module")
def cluster():
    from wbj.experiments.study import cluster as runner_cluster

    with runner_cluster(None, 2) as client:
        yield client.cluster


def test_a_tiny_study_of_two_robots(cluster, tmp_path):
    """littledog and solo12, case 3 hybrid, short: both run, each as the direct call gives it,
    the table names the robot, and a second invocation computes nothing."""
    from wbj.experiments.study.case_kind import build_case
    from wbj.simulation import run as simulate_run

    study = study_from_mapping({"cases": [3], "controllers": ["hybrid"], "protocol": SHORT,
                                "robots": ["littledog", "solo12"], "name": "two"})  # fmt: skip
    report = run_study(study, tmp_path, scheduler=cluster.scheduler_address, progress=False)
    frame = report.frame
    assert (report.computed, report.failed) == (2, 0) and frame.error.isna().all()
    assert list(frame.robot) == ["littledog", "solo12"]
    for run, rms in zip(study.runs, frame.rms_m, strict=True):
        direct = simulate_run(build_case(run), "hybrid", protocol=run.run_protocol(),
                              robot=run.robot_model()).result  # fmt: skip
        assert rms == direct.rms
    assert frame.rms_m[0] != frame.rms_m[1]
    again = run_study(study, tmp_path, scheduler=cluster.scheduler_address, progress=False)
    assert (again.computed, again.cached) == (0, 2)
    assert Store(tmp_path).table().robot.tolist() == ["littledog", "solo12"]
