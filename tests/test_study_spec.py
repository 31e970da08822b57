"""The study engine's spec and keys (no cluster): TOML to runs, every bad spec refused with its
name before any run, content addresses that change with an input and only then."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from wbj.cases import paper_case, time_scaled
from wbj.experiments.study import Run, Study, study_from_mapping
from wbj.experiments.study import keys as keys_module
from wbj.experiments.study.keys import code_digest, run_key
from wbj.experiments.study.spec import load_study

TINY = {"cases": [1, 3], "controllers": ["partial-ik", "hybrid"], "model": "stiff",
        "vary": {"servo_bandwidth": [50.0, 100.0], "K_com": [2.0, 4.0]}}  # fmt: skip


def test_vary_is_every_combination_of_every_case_and_controller():
    study = study_from_mapping(TINY)
    assert len(study.runs) == 2 * 2 * 2 * 2
    combos = {(r.target, r.controller, r.sim_config().servo_bandwidth, r.controller_gains().K_com)
              for r in study.runs}  # fmt: skip
    assert len(combos) == 16
    assert all(r.sim_config().foot == "point" for r in study.runs)  # the rest from the model


@pytest.mark.parametrize("method", ["sobol", "lhs"])
def test_sample_draws_n_robots_in_the_ranges_on_a_log_scale(method):
    spec = {"cases": [2], "controllers": ["hybrid"], "sample": {
        "n": 64, "method": method, "seed": 3,
        "ranges": {"servo_bandwidth": {"low": 5.0, "high": 400.0, "log": True},
                   "ground_friction": {"low": 0.3, "high": 1.2}}}}  # fmt: skip
    study = study_from_mapping(spec)
    bw = np.array([r.sim_config().servo_bandwidth for r in study.runs])
    mu = np.array([r.sim_config().ground_friction for r in study.runs])
    assert len(study.runs) == 64 and len(set(bw)) == 64
    assert bw.min() >= 5.0 and bw.max() <= 400.0 and mu.min() >= 0.3 and mu.max() <= 1.2
    # log: as many points below the geometric mid-range sqrt(5 * 400) as above it
    below = np.mean(bw < math.sqrt(5.0 * 400.0))
    assert 0.4 < below < 0.6
    again = study_from_mapping(spec)
    assert [r.sim for r in again.runs] == [r.sim for r in study.runs]  # seeded: the same points


@pytest.mark.parametrize(
    ("change", "message"),
    [({"vary": {"servo_bandwith": [1.0]}}, "servo_bandwith"),
     ({"gains": {"K_comm": 1.0}}, "K_comm"),
     ({"cases": [5]}, "case 5"), ({"cases": ["nope"]}, "'nope'"),
     ({"controllers": ["hqq"]}, "hqq"), ({"model": "rubber"}, "rubber"),
     ({"vary": {"servo_bandwidth": ["fast"]}}, "servo_bandwidth must be a finite number"),
     ({"vary": {"foot": [1]}}, "foot must be a string"), ({"sim": {"foot": "square"}}, "square"),
     ({"protocol": {"anti_windup": 1}}, "anti_windup must be true or false"),
     ({"sample": {"n": 4, "ranges": {"K_com": {"low": 2.0, "high": 2.0}}}}, "must be < high"),
     ({"sample": {"n": 4, "method": "grid", "ranges": {"K_com": {"low": 1, "high": 2}}}}, "grid"),
     ({"sample": {"n": 4, "ranges": {"K_com": {"low": 0.0, "high": 2.0, "log": True}}}}, "low > 0"),
     ({"vary": {"time_scale": [0.0]}}, "time_scale must be > 0"),
     ({"colour": "red"}, "colour"), ({"options": {"steps": 3}}, "steps"),
     ({"vary": {"K_com": 2.0}}, "vary.K_com must be a non-empty list"),
     ({"sample": {"n": 2, "ranges": {"K_com": {"low": 1.0, "high": 3.0}}}},
      "both varied and sampled"),
     ({"engine": "bullet"}, "unknown engine 'bullet'"), ({"vary": {"engine": [3]}}, "engine must")],
)  # fmt: skip
def test_a_bad_spec_is_refused_naming_what_is_wrong(change, message):
    with pytest.raises(ValueError, match=None) as info:
        study_from_mapping({**TINY, **change})
    assert message in str(info.value)


def test_the_command_refuses_a_bad_spec_before_writing_anything(tmp_path):
    spec = tmp_path / "bad.toml"
    spec.write_text('cases = [1]\ncontrollers = ["hybrid"]\n[sample]\nn = 4\n'
                    "ranges = { K_com = { low = 3.0, high = 1.0 } }\n")  # fmt: skip
    store = tmp_path / "store"
    out = subprocess.run([sys.executable, "-m", "wbj", "study", str(spec), "--store", str(store)],
                         capture_output=True, text=True, check=False)  # fmt: skip
    assert out.returncode == 2
    assert "sample.ranges.K_com: low (3.0) must be < high (1.0)" in out.stderr
    assert not store.exists()


def test_a_spec_file_reads_like_the_mapping(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('cases = [1, 3]\ncontrollers = ["partial-ik", "hybrid"]\nmodel = "stiff"\n'
                    "[vary]\nservo_bandwidth = [50.0, 100.0]\nK_com = [2.0, 4.0]\n")  # fmt: skip
    assert load_study(spec).runs == study_from_mapping(TINY).runs
    with pytest.raises(ValueError, match="not valid TOML"):
        (tmp_path / "t.toml").write_text("cases = [1")
        load_study(tmp_path / "t.toml")


# ---------------------------------------------------------------------------- keys
CODE = "code-digest"


def test_a_key_changes_when_an_input_changes_and_only_then():
    base = Run(target=2, controller="hybrid")
    key = run_key(base, CODE)
    assert run_key(Run(target=2, controller="hybrid", labels={"note": "x"}), CODE) == key
    assert run_key(Run(target=2, controller="hybrid", gains={"K_com": 2}), CODE) == key  # default
    changed = [Run(target=3), Run(target=2, controller="centering"),
               Run(target=2, gains={"K_com": 2.5}), Run(target=2, sim={"ground_friction": 0.9}),
               Run(target=2, protocol={"max_case_time": 1.0}), Run(target=2, time_scale=2.0),
               Run(target=2, options={"scale": 0.5}), Run(target=2, model="soft"),
               Run(target=2, seed=1), Run(target=2, engine="mujoco")]  # fmt: skip
    keys = {run_key(r, CODE) for r in changed}
    assert key not in keys and len(keys) == len(changed)
    assert run_key(base, CODE + "'") != key  # the code that computes it
    # one robot named two ways is one robot
    assert run_key(Run(target=2, model="stiff-ball"), CODE) == run_key(
        Run(target=2, sim={"foot": "ball"}), CODE
    )


def test_engines_cross_every_run_and_name_their_column():
    study = study_from_mapping({**TINY, "engines": ["pybullet", "mujoco"]})
    assert len(study.runs) == 2 * 16
    assert {r.engine for r in study.runs} == {"pybullet", "mujoco"}
    assert {r.columns()["engine"] for r in study.runs} == {"pybullet", "mujoco"}
    assert all(r.engine == "pybullet" for r in study_from_mapping(TINY).runs)  # the default


def test_the_code_digest_covers_the_kind_module():
    assert code_digest() == code_digest()
    assert code_digest(["wbj.experiments.compare:com8_fast"]) != code_digest()


def test_the_code_digest_covers_the_native_c():
    """The C of wbj.native runs in every simulation: its sources are in every run's digest."""
    from wbj.experiments.study import keys

    files = keys._data_files()
    native_c = {p.name for p in files if p.parent.name == "native"}
    assert native_c == {"drive.c", "pybullet_state.c", "mujoco_state.c", "mujoco_loop.c"}


def _relative(files) -> set[str]:
    return {
        f.relative_to(keys_module.PACKAGE).as_posix()
        for f in files
        if f.is_relative_to(keys_module.PACKAGE)
    }


def test_the_code_closure_is_what_a_run_can_execute():
    case = _relative(keys_module.code_closure(["wbj.experiments.study.case_kind:run"]))
    walk = _relative(keys_module.code_closure(["wbj.experiments.study.walk_kind:run"]))
    # a case run executes the simulation, the engines, the controllers and the generated code's
    # loader, and the packages above each module; never the walk's planner, a figure, a driver
    for needed in (
        "simulation.py",
        "compiled_loop.py",
        "sim/world.py",
        "sim/mujoco_world.py",
        "controllers/hqp.py",
        "codegen_runtime.py",
        "experiments/study/case_kind.py",
        "__init__.py",
        "controllers/__init__.py",
        "experiments/__init__.py",
    ):
        assert needed in case, needed
    assert not {f for f in case if f.startswith(("locomotion/", "figures/"))}
    assert "experiments/reproduce.py" not in case
    assert {f for f in walk if f.startswith("locomotion/")}  # a walk runs the planner
    assert case < walk | case


def test_the_code_closure_follows_imports_inside_functions(tmp_path, monkeypatch):
    (tmp_path / "late_kind.py").write_text(
        "def run(run):\n    from wbj.locomotion import walk\n    return walk\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    files = keys_module.code_closure(["late_kind:run"])
    assert tmp_path / "late_kind.py" in files
    assert "locomotion/walk.py" in _relative(files)
    assert code_digest(["late_kind:run"]) != code_digest()


def test_a_study_needs_runs_and_a_sane_time_limit():
    with pytest.raises(ValueError, match="at least one run"):
        Study(())
    with pytest.raises(ValueError, match="time_limit_s"):
        Study((Run(),), time_limit_s=0)


# ---------------------------------------------------------------------------- time scale
def test_time_scaled_runs_the_same_path_factor_times_faster():
    case = paper_case(3)
    fast = time_scaled(case, 2.0)
    assert fast.duration == pytest.approx(case.duration / 2)
    t = np.linspace(0.0, fast.duration, 11)
    pos, vel = fast.desired(t)
    pos0, vel0 = case.desired(2.0 * t)
    np.testing.assert_allclose(pos, pos0, atol=1e-15)
    np.testing.assert_allclose(vel, 2.0 * vel0, atol=1e-12)
    assert time_scaled(case, 1.0) is case
    with pytest.raises(ValueError, match="time_scale"):
        time_scaled(case, 0.0)


def test_every_committed_study_spec_loads():
    """The specs under studies/ are accepted (a bad one would be refused before any run)."""
    root = Path(__file__).resolve().parents[1] / "studies"
    specs = sorted(root.glob("*.toml"))
    assert any(p.name == "period.toml" for p in specs)
    for path in specs:
        assert load_study(path).runs, path.name
    period = load_study(root / "period.toml")
    assert sorted({r.sim_config().dt for r in period.runs}) == [0.0005, 0.001, 0.002]
    assert len(period.runs) == 4 * 3 * 3


# ---------------------------------------------------------------------------- one run, once
@pytest.mark.parametrize(
    ("change", "message"),
    [({"vary": {"servo_bandwidth": [50.0, 100.0, 50.0], "K_com": [2.0, 4.0]}},
      "vary.servo_bandwidth lists 50.0 twice"),
     ({"vary": {"foot": ["point", "point"]}}, "vary.foot lists 'point' twice"),
     ({"controllers": ["hybrid", "partial-ik", "hybrid"]}, "controllers lists 'hybrid' twice"),
     ({"cases": [1, 3, 1]}, "cases lists 1 twice"), ({"seeds": [0, 0]}, "seeds lists 0 twice"),
     ({"walks": ["flat", "flat"], "cases": [1]}, "walks lists 'flat' twice"),
     ({"vary": {"K_com": [2, 2.0]}}, "runs 1 and 3 of the spec are the same run (case1, "
                                     "partial-ik)"),
     ({"walks": ["flat"], "vary": {"scale": [0.5, 1.0]}},  # the walks do not take scale
      "the same run (walk flat, partial-ik)")],
)  # fmt: skip
def test_a_spec_that_gives_one_run_twice_is_refused(change, message):
    """A repeated value (in a list, or equal once read) would be one run counted twice."""
    with pytest.raises(ValueError, match=None) as info:
        study_from_mapping({**TINY, **change})
    assert message in str(info.value)


def test_the_command_refuses_a_repeated_value_in_one_line_writing_nothing(tmp_path):
    spec = tmp_path / "twice.toml"
    spec.write_text("cases = [1]\n[vary]\nK_com = [2.0, 3.0, 2.0]\n")
    store = tmp_path / "store"
    out = subprocess.run([sys.executable, "-m", "wbj", "study", str(spec), "--store", str(store)],
                         capture_output=True, text=True, check=False)  # fmt: skip
    assert out.returncode == 2 and not store.exists()
    lines = [line for line in out.stderr.splitlines() if not line.startswith("pybullet build")]
    assert lines == [f"python -m wbj study: {spec}: vary.K_com lists 2.0 twice; give each "
                     "value once"]  # fmt: skip


def test_a_module_keeps_what_no_run_imports_out_of_the_closure():
    """``SimResult.to_html`` imports the replay viewer; no run calls it, and the results module
    says so (``_OUTSIDE_RUNS``): the case kind's closure holds no replay module."""
    from wbj.experiments.study.keys import PACKAGE, code_closure

    files = {p.relative_to(PACKAGE).as_posix() for p in
             code_closure(["wbj.experiments.study.case_kind:run_case"])}  # fmt: skip
    assert "results.py" in files
    assert not {f for f in files if f.startswith("replay/")}
