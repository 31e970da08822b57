"""Another robot's ensemble (issue 28): its design's runs carry the robot, its replica 0 is the
run ``reproduce --robot`` makes (one short case, simulated by both kinds), ``reproduce``'s
evidence note names the robot's ensemble (or says there is none), bad robots are refused, and
LittleDog's ensemble design is what it was.
"""

from __future__ import annotations

import math

import pandas as pd
import pytest

from wbj.cases import PAPER_CONTROLLERS
from wbj.experiments import REPO_ROOT, ensemble
from wbj.experiments import reproduce as rep
from wbj.experiments.study import paper_kind, ranked_kind
from wbj.experiments.study.spec import Run

MM = 1e-3
_SAME = ("target", "controller", "model", "engine", "sim", "gains", "protocol", "seed",
         "time_scale", "robot")  # fmt: skip


def test_a_robot_design_runs_carry_the_robot_and_reproduces_inputs():
    """Every run of solo12's ensemble is solo12's, on the engine asked; its replica 0 has the
    inputs of ``reproduce --robot solo12``'s runs (same case, controller, model, SimConfig,
    gains, protocol and robot), the replicas their own perturbed starts."""
    study = ensemble.robot_study("solo12", "mujoco")
    runs = study.runs
    assert {r.robot for r in runs} == {"solo12"} and {r.engine for r in runs} == {"mujoco"}
    assert {r.model for r in runs} == {"stiff"}  # the spec's: the default robot only
    assert {r.run_protocol().replica for r in runs} == set(range(8))
    assert all("robot_sha256" in r.inputs() for r in runs)
    assert study.time_limit_s == rep.ROBOT_TIME_LIMIT  # a robot's runs are long, as reproduce's
    zero = [r for r in runs if r.run_protocol().replica == 0]
    plan = rep.study(engine="mujoco", robot="solo12").runs
    assert [tuple(getattr(r, f) for f in _SAME) for r in zero] == [
        tuple(getattr(r, f) for f in _SAME) for r in plan
    ]
    variants = ensemble.robot_study("a1", variants=True, replicas=1).runs
    assert [r.model for r in variants[::12]] == list(ensemble.ROBOT_MODELS)
    assert "stiff-ball" not in ensemble.ROBOT_MODELS  # LittleDog's 11 mm balls are its own


def test_littledogs_design_is_unchanged_by_the_robot_key():
    """LittleDog's ensemble (``robot`` "" or "littledog", or none given) is one set of runs,
    with no robot among their inputs: the keys of the runs from before robots existed."""
    table = {"models": ["stiff", "stiff-ball"], "replicas": 2}
    plain = ensemble.design(table)
    for robot in ("", "littledog", "LittleDog"):
        assert [r.inputs() for r in ensemble.design({**table, "robot": robot})] == [
            r.inputs() for r in plain
        ]
    assert all(r.robot == "" and "robot_sha256" not in r.inputs() for r in plain)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: ensemble.design({"robot": "no-such-robot"}), "unknown robot 'no-such-robot'"),
        (lambda: ensemble.robot_study("no-such-robot"), "unknown robot 'no-such-robot'"),
        (lambda: ensemble.robot_study("/nowhere/robot.urdf"), "robot '/nowhere/robot.urdf'"),
        (lambda: ensemble.robot_study(""), "another robot than LittleDog"),
        (lambda: ensemble.robot_study("solo12", "bullet"), "unknown engine"),
        (lambda: ensemble.design({"models": ["stiff", "stiff-ball"], "robot": "solo12"}),
         "LittleDog's only"),
        (lambda: ensemble.main(["--robot", "no-such-robot"]), "unknown robot"),
        (lambda: ensemble.design({"replicas": 2, "variant_replicas": 0}), "variant_replicas"),
        (lambda: ensemble.robot_study("solo12", variant_replicas=1), "goes with variants"),
    ],
)  # fmt: skip
def test_a_bad_robot_is_refused(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_replica_zero_is_the_run_reproduce_makes_for_the_robot():
    """One short case of solo12 (the quick mode's preparation, 0.3 s of case) simulated by the
    ``"paper"`` kind (``reproduce --robot``'s, with its snapshots) and by the ensemble's
    ``"ranked-case"`` kind: every metric of the row is bitwise the same."""
    paper = rep.study(cases=(2,), controllers=("hybrid",), quick=True, robot="solo12").runs[0]
    ranked = Run(kind="ranked-case", **{f: getattr(paper, f) for f in _SAME})
    a = paper_kind.run_paper(paper).row
    b = ranked_kind.run_one(ranked).row
    shared = sorted(set(a) & set(b))
    assert {"rms_m", "fell", "max_stance_slip_m", "body_rotation_rms_rad", "involvement_rad",
            "max_zmp_com_distance_m"} <= set(shared)  # fmt: skip
    for name in shared:
        x, y = a[name], b[name]
        same = (x == y) or (isinstance(x, float) and math.isnan(x) and math.isnan(y))
        assert same, (name, x, y)


def _frame(replicas: int) -> pd.DataFrame:
    """A robot's study frame: the default robot and its replicas; the hybrid's case-1 RMS 1 mm
    below the others' on replica 0 and 0.5 mm above them on the last replica."""
    rows = []
    for k in range(replicas):
        for n in (1, 2, 3, 4):
            for c in PAPER_CONTROLLERS:
                rms = 2 * MM
                if (n, c) == (1, "hybrid"):
                    rms = 1 * MM if k < replicas - 1 else 2.5 * MM
                rows.append({"model": "stiff", "replica": k if k else None, "robot": "solo12",
                             "case": f"case{n}", "controller": c, "rms_m": rms,
                             "rms_common_m": rms, "common_window_s": 2.0, "fell": False,
                             "max_stance_slip_m": 1 * MM, "body_rotation_rms_rad": 0.01,
                             "involvement_rad": 0.1, "max_zmp_com_distance_m": 10 * MM,
                             "near_joint_limits": 0.0, "error": None})  # fmt: skip
    return pd.DataFrame(rows)


def test_reproduce_reads_the_robots_ensemble_and_names_it(tmp_path):
    """``reproduce --robot solo12`` reads the ensemble beside its claims (else the committed
    one in ``results/robots/solo12/``); its evidence note names the robot's ensemble and its
    samples, and the verdict follows the sign rule over them. Without one it says so."""
    assert rep._ensemble_dir(tmp_path, "mujoco", "solo12") == (
        REPO_ROOT / "results" / "robots" / "solo12" / "mujoco" / "results"
    )
    assert ensemble.robot_results("solo12", "pybullet") == (
        REPO_ROOT / "results" / "robots" / "solo12" / "results"
    )
    none = rep._evidence_note(None, [], tmp_path, "mujoco", "solo12")
    assert "No ensemble read for this robot" in none
    assert "python -m wbj.experiments.ensemble --robot solo12 --engine mujoco" in none
    ensemble.write_tables(_frame(3), tmp_path, "pybullet", robot="solo12")
    assert rep._ensemble_dir(tmp_path, "pybullet", "solo12") == tmp_path
    assert ensemble.ensemble_labels(tmp_path) == ["stiff", "stiff#1", "stiff#2"]
    loaded = ensemble.load_ensemble(tmp_path)
    note = rep._evidence_note(loaded, [], tmp_path, "pybullet", "solo12")
    assert "solo12's ensemble, 3 samples read from" in note and str(tmp_path) in note
    assert "over 4 samples" in note and "--variants" in note
    markdown = (tmp_path / "ensemble.md").read_text()
    assert markdown.startswith("# The ensemble of solo12")
    assert "python -m wbj.experiments.ensemble --robot solo12 --variants" in markdown
    # the sign rule over the robot's samples: replica 2 reverses the case-1 ranking
    row = pd.read_csv(tmp_path / "ensemble.csv").set_index("key").loc["c1-hybrid-lowest-rms"]
    assert row["margin_low"] == pytest.approx(-0.5) and row["margin_high"] == pytest.approx(1.0)
    assert loaded["c1-hybrid-lowest-rms"][2].margin == pytest.approx(-0.5)


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_littledogs_committed_tables_come_back_from_its_store(tmp_path, engine):
    """LittleDog's committed ``ensemble.csv``, ``ensemble_events.csv`` and ``ensemble.md`` are
    what the tables' code writes from its committed store's table (the wall time read back from
    the committed text): the robot's path through the code leaves LittleDog's bytes alone."""
    results = REPO_ROOT / "results" / ("mujoco/results" if engine == "mujoco" else "")
    text = (results / "ensemble.md").read_text()
    wall = float(text.rsplit("Wall time of this invocation: ", 1)[1].split(" s.")[0])
    frame = pd.read_parquet(results / "ensemble" / "runs.parquet")
    for path in ensemble.write_tables(frame, tmp_path, engine, wall):
        assert path.read_bytes() == (results / path.name).read_bytes(), path.name


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
@pytest.mark.parametrize("robot", ["solo12", "a1"])
def test_the_committed_robot_claims_are_read_over_the_robots_ensemble(robot, engine):
    """The committed claims of solo12 and A1 were read over their committed ensembles: every
    claim over this run and all of the ensemble's samples, the note naming them, and the
    ensemble's replica 0 giving the claims' own margins (it is the same run)."""
    results = ensemble.robot_results(robot, engine)
    labels = ensemble.ensemble_labels(results)
    assert labels[0] == "stiff" and len(labels) >= 8
    claims = pd.read_csv(results / "claims.csv").set_index("claim_id")
    assert set(claims["n_samples"]) == {1 + len(labels)}
    note = (results / "claims.md").read_text()
    where = results.relative_to(REPO_ROOT)
    assert f"{robot}'s ensemble, {len(labels)} samples read from `{where}/ensemble.csv`" in note
    margins = pd.read_csv(results / "ensemble.csv").set_index("key")
    for claim, row in claims.iterrows():
        if math.isfinite(row["margin"]):
            assert margins.loc[claim, "stiff"] == pytest.approx(row["margin"], rel=1e-5, abs=1e-6)


def test_the_variants_can_run_fewer_replicas_than_the_default():
    """``variant_replicas``: the default robot keeps its replicas, each variant runs its own
    count, every sample with all twelve runs; the tables' intro says both counts."""
    study = ensemble.robot_study("a1", variants=True, variant_replicas=2)
    samples = {}
    for r in study.runs:
        key = (r.model, dict(r.protocol).get("replica", 0))
        samples[key] = samples.get(key, 0) + 1
    assert set(samples.values()) == {12}
    models = {m for m, _ in samples}
    assert models == set(ensemble.ROBOT_MODELS)
    assert sorted(k for m, k in samples if m == ensemble.DEFAULT_MEMBER) == list(range(8))
    assert all(sorted(k for m, k in samples if m == v) == [0, 1]
               for v in models - {ensemble.DEFAULT_MEMBER})  # fmt: skip
    intro = ensemble._robot_intro("a1", "pybullet", list(ensemble.ROBOT_MODELS), 8, 20, 2)
    assert "the default run 8 times, each variant 2 times" in intro[2]
