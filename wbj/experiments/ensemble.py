"""``python -m wbj.experiments.ensemble [--robot NAME_OR_PATH]``: every claim's evidence over an
ensemble of plausible robots and their replicas (issues 18, 26 and 28), the one command that
regenerates it.

1. Runs ``studies/ensemble.toml`` (or ``studies/ensemble_mujoco.toml``, ``--engine mujoco``) on
   the study engine (:func:`wbj.experiments.study.run_study`, store ``results/ensemble/`` or
   ``results/mujoco/results/ensemble/``): the paper's four cases with its three controllers on
   every robot of :data:`wbj.sim.config.ENSEMBLE`, each robot once as it is (replica 0, bit for
   bit the run ``reproduce`` makes) and again from starts perturbed by ~1e-9 rad per joint
   (replicas 1, 2, ..., :attr:`wbj.protocol.Protocol.replica`): on a contact-rich run round-off
   alone moves the RMS by several per cent, so a verdict read from one run is a sample.
2. The runs are of the ``"ranked-case"`` kind (:mod:`wbj.experiments.study.ranked_kind`): the
   twelve runs of one robot and replica go to one task and are simulated fresh, exactly as
   ``reproduce`` simulates them (:func:`wbj.simulation.run`), and each row carries its case's
   common-window RMS (:func:`wbj.experiments.claim_map.shared.robot_rows`), so every margin is
   computed on the window ``results/claims.csv`` uses.
3. For each sample (robot and replica), every claim's evidence (:func:`wbj.report.claim_evidence`:
   the margin and the rule's event). Writes ``results/ensemble.csv`` (one row per margin key,
   one column per sample, and ``margin_low``, ``margin_high`` over them),
   ``results/ensemble_events.csv`` (the same layout: each sample's event, and ``condition``) and
   ``results/ensemble.md``.

Another robot (``--robot``, a name of :data:`wbj.robots.KNOWN` or a URDF path; issue 28): the
spec :data:`ROBOT_SPEC` with its robot and engine set (:func:`robot_study`): the robot's default
model (LittleDog's ``stiff`` scaled to it by :func:`wbj.sim.robot_model.robot_config`) as it is
and from 7 perturbed starts, on the robot's paper cases (``reproduce --robot``'s runs); with
``--variants`` also the model variants of :data:`ROBOT_MODELS` (each the same relative change
on the robot). Tables and store beside the robot's claims (:func:`robot_results`):
``results/robots/<name>/results/`` (MuJoCo: ``results/robots/<name>/mujoco/results/``), where
``python -m wbj reproduce --robot`` reads them.

``python -m wbj reproduce`` reads them (:func:`load_ensemble`) and never runs the ensemble.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from wbj.cases import PAPER_CONTROLLERS
from wbj.experiments import REPO_ROOT
from wbj.experiments.claim_map.claims import replica_column
from wbj.experiments.study.ranked_kind import KIND
from wbj.experiments.study.spec import Run, check_robot
from wbj.io import write_text
from wbj.report import CLAIM_IDS, Evidence, RunMetrics, claim_evidence, condition_of
from wbj.sim.config import ENSEMBLE
from wbj.sim.engines import check_engine

__all__ = [
    "DEFAULT_MEMBER",
    "KIND",
    "ROBOT_MODELS",
    "ROBOT_SPEC",
    "SPEC",
    "SPECS",
    "design",
    "ensemble_labels",
    "evidence_by_sample",
    "evidence_tables",
    "load_ensemble",
    "main",
    "robot_results",
    "robot_study",
    "sample_label",
]

SPEC = REPO_ROOT / "studies" / "ensemble.toml"
SPECS = {"pybullet": SPEC, "mujoco": REPO_ROOT / "studies" / "ensemble_mujoco.toml"}
ROBOT_SPEC = REPO_ROOT / "studies" / "ensemble_robot.toml"
"""Another robot's ensemble, either engine (:func:`robot_study` sets its robot and engine)."""
DEFAULT_MEMBER = "stiff"  # the default robot
CSV_NAME = "ensemble.csv"
EVENTS_NAME = "ensemble_events.csv"
_CASES = (1, 2, 3, 4)
_KEY_COLUMNS = ("key", "claim_id", "case")


# ------------------------------------------------------------------ the design
ROBOT_MODELS: tuple[str, ...] = tuple(m for m in ENSEMBLE if m != "stiff-ball")
"""The variants of :data:`ENSEMBLE` that another robot (``Run.robot``) takes: every one but
``stiff-ball``, LittleDog's 11 mm rubber balls (a robot's generated model has point feet only,
and LittleDog's ball is no part of another robot). Each is the same relative change on the
robot, since :func:`wbj.sim.robot_model.robot_config` scales the variant's ground spring,
damper and servo bandwidth by the robot's ratios (the default's ×0.5 is the robot's default
×0.5); friction is dimensionless and kept."""


def design(table: Mapping[str, Any]) -> list[Run]:
    """The ensemble's runs (the spec's ``[design]`` function): ``models`` (names of
    :data:`ENSEMBLE`, the default first), ``replicas`` (an int >= 1: replica 0 and that many
    minus one perturbed ones), ``variant_replicas`` (the same for every model but the default;
    default ``replicas``), ``engine``, ``robot`` (a robot's name or URDF path, ``Run.robot``;
    default ``""``, LittleDog's committed model, whose runs are those from before robots
    existed; another robot takes :data:`ROBOT_MODELS` only). Every paper case with every paper
    controller."""
    table = dict(table)
    models = table.pop("models", list(ENSEMBLE))
    replicas = table.pop("replicas", 1)
    variant_replicas = table.pop("variant_replicas", replicas)
    engine = table.pop("engine", "pybullet")
    robot = check_robot(table.pop("robot", ""))  # ValueError naming a bad name or file
    if table:
        raise ValueError(f"unknown ensemble design keys {sorted(table)}")
    if not isinstance(models, list) or not models or models[0] != DEFAULT_MEMBER:
        raise ValueError(f"models must be a list of robots starting with {DEFAULT_MEMBER!r}")
    unknown = [m for m in models if m not in ENSEMBLE]
    if unknown or len(set(models)) != len(models):
        raise ValueError(f"models must be distinct names of ENSEMBLE; bad: {unknown or models}")
    if robot and any(m not in ROBOT_MODELS for m in models):
        bad = [m for m in models if m not in ROBOT_MODELS]
        raise ValueError(f"robot {robot!r}: models {bad} are LittleDog's only (its 11 mm ball "
                         f"feet); another robot takes {list(ROBOT_MODELS)}")  # fmt: skip
    for name, count in (("replicas", replicas), ("variant_replicas", variant_replicas)):
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise ValueError(f"{name} must be an integer >= 1, got {count!r}")
    return [
        Run(kind="ranked-case", target=n, controller=c, model=m, engine=engine,
            protocol={"replica": k} if k else (), robot=robot)
        for m in models for k in range(replicas if m == DEFAULT_MEMBER else variant_replicas)
        for n in _CASES for c in PAPER_CONTROLLERS
    ]  # fmt: skip


# ------------------------------------------------------------------ the evidence
def sample_label(model: str, replica: int) -> str:
    """A sample's column name: the robot, and ``#k`` for its replica k > 0."""
    return model if replica == 0 else f"{model}#{replica}"


def evidence_by_sample(frame: pd.DataFrame) -> dict[str, dict[str, Evidence]]:
    """``{sample label: claim_evidence}`` for every robot and replica of the study's
    ``runs.parquet`` frame (columns ``model``, ``replica`` (absent: 0), ``case``,
    ``controller`` and the kind's metrics), in the frame's order of samples. ``ValueError`` if
    a run failed, a sample lacks a run, or a case's runs were not ranked over one window."""
    if "error" in frame and frame["error"].notna().any():
        bad = frame[frame["error"].notna()][["model", "case", "controller", "error"]]
        raise ValueError(f"the ensemble has failed runs:\n{bad.to_string(index=False)}")
    frame = frame.assign(replica=replica_column(frame))
    out: dict[str, dict[str, Evidence]] = {}
    for (model, replica), rows in frame.groupby(["model", "replica"], sort=False):
        label = sample_label(str(model), int(replica))
        runs, windows = {}, {}
        for row in rows.to_dict("records"):
            n = int(str(row["case"]).removeprefix("case"))
            runs[(n, str(row["controller"]))] = RunMetrics.from_row(row)
            windows.setdefault(n, set()).add(float(row["common_window_s"]))
        missing = [(n, c) for n in _CASES for c in PAPER_CONTROLLERS if (n, c) not in runs]
        if missing:
            raise ValueError(f"ensemble sample {label!r} lacks runs {missing}")
        split = [n for n, w in windows.items() if len(w) != 1]
        if split:
            raise ValueError(f"ensemble sample {label!r}: case(s) {split} were not ranked over "
                             "one window (their runs were simulated apart)")  # fmt: skip
        out[label] = claim_evidence(runs)
    return out


def _key_order(keys: Sequence[str]) -> list[str]:
    order = {cid: i for i, cid in enumerate(CLAIM_IDS)}
    return sorted(keys, key=lambda k: (order[k.split(":")[0]], k.split(":")[1] if ":" in k else ""))


Tables = tuple[pd.DataFrame, pd.DataFrame]


def evidence_tables(samples: Mapping[str, Mapping[str, Evidence]]) -> Tables:
    """``(margins, events)``: one row per margin key (``key``, ``claim_id``, ``case``), one
    column per sample; ``margins`` adds ``margin_low`` and ``margin_high`` (NaN for a claim that
    ranks nothing), ``events`` adds ``condition`` (:func:`wbj.report.condition_of`; for
    ``c4-joint-limits`` the event is the robot's limit level, 0-2, and the condition is whether
    it is 2)."""
    labels = list(samples)
    keys = _key_order(list(next(iter(samples.values()))))
    margins = pd.DataFrame({"key": keys})
    margins["claim_id"] = [k.split(":")[0] for k in keys]
    margins["case"] = [k.split(":")[1] if ":" in k else "" for k in keys]
    events = margins.copy()
    for label in labels:
        margins[label] = [samples[label][k].margin for k in keys]
        events[label] = [samples[label][k].event for k in keys]
    values = margins[labels]
    margins["margin_low"] = values.min(axis=1, skipna=False)
    margins["margin_high"] = values.max(axis=1, skipna=False)
    conditions = []
    for key in keys:
        row = [samples[label][key].event for label in labels]
        if key == "c4-joint-limits":
            row = [level == 2 for level in row]
        conditions.append(condition_of(row))
    events["condition"] = conditions
    return margins, events


def _event_value(text: Any) -> bool | int | None:
    """An event cell of ``ensemble_events.csv`` read back: ``True``/``False``, a limit level
    (an int), or empty (the rule has no event)."""
    if not isinstance(text, str) or not text:
        return None
    if text in ("True", "False"):
        return text == "True"
    return int(text)


def load_ensemble(results_dir: Path) -> dict[str, list[Evidence]] | None:
    """``{margin key: [Evidence per sample]}`` from ``results_dir``'s ``ensemble.csv`` and
    ``ensemble_events.csv`` (:func:`wbj.report.claim_checks`' ``ensemble``), or ``None`` if
    they are not there. Margins in the claims' units (mm, rad)."""
    path, events_path = Path(results_dir) / CSV_NAME, Path(results_dir) / EVENTS_NAME
    if not path.exists() or not events_path.exists():
        return None
    margins = pd.read_csv(path, keep_default_na=False, na_values=[""])
    events = pd.read_csv(events_path, keep_default_na=False, na_values=[""], dtype=str)
    labels = [c for c in margins.columns
              if c not in (*_KEY_COLUMNS, "margin_low", "margin_high")]  # fmt: skip
    if list(events["key"]) != list(margins["key"]):
        raise ValueError(f"{events_path} and {path} list different keys: regenerate both")
    out = {}
    for (_, m), (_, e) in zip(margins.iterrows(), events.iterrows(), strict=True):
        out[str(m["key"])] = [
            Evidence(float(m[label]), _event_value(e[label])) for label in labels
        ]  # fmt: skip
    return out


def ensemble_labels(results_dir: Path) -> list[str]:
    """The sample labels (:func:`sample_label`) of ``results_dir``'s ``ensemble.csv``, in its
    order (empty if no file)."""
    path = Path(results_dir) / CSV_NAME
    if not path.exists():
        return []
    columns = pd.read_csv(path, nrows=0).columns
    return [c for c in columns if c not in (*_KEY_COLUMNS, "margin_low", "margin_high")]


def default_margins(results_dir: Path) -> dict[str, float]:
    """``{margin key: the default robot's margin in the ensemble}`` (empty if no file)."""
    path = Path(results_dir) / CSV_NAME
    if not path.exists():
        return {}
    table = pd.read_csv(path)
    return {str(k): float(v) for k, v in zip(table["key"], table[DEFAULT_MEMBER], strict=True)}


# ------------------------------------------------------------------ the report
_RAD = {"c2-centering-flips", "all-least-rotation", "all-least-involvement"}


def _fmt(value: float, unit: str) -> str:
    if math.isnan(value):
        return "—"
    return f"{value:+.2f}" if unit == "mm" else f"{value:+.3f}"


def _robot_intro(robot: str, engine: str, members: Sequence[str], n_rep: int,
                 n_samples: int, n_variant_rep: int | None = None) -> list[str]:  # fmt: skip
    """The heading and the first paragraph of another robot's ``ensemble.md`` (``n_rep`` the
    default robot's runs, ``n_variant_rep`` each variant's, default ``n_rep``)."""
    command = f"python -m wbj.experiments.ensemble --robot {robot}"
    command += " --engine mujoco" if engine == "mujoco" else ""
    if len(members) == 1:
        what = (f"The default robot (`{members[0]}`, scaled to {robot} by `wbj.robots.scales`) "
                f"run {n_rep} times")  # fmt: skip
        variants = (" The model variants of `wbj.sim.config.ENSEMBLE` (ground spring ×0.5, ×3, "
                    "×10, servo bandwidth ×0.5, ×2, friction 0.5) were not run for this robot, "
                    f"for time: `{command} --variants` adds them.")  # fmt: skip
    else:
        what = (
            f"{len(members)} robots (`wbj.sim.config.ENSEMBLE` scaled to {robot}: "
            + ", ".join(f"`{m}`" for m in members)
            + (f"), each run {n_rep} times" if n_variant_rep in (None, n_rep) else
               f"), the default run {n_rep} times, each variant {n_variant_rep} "
               f"time{'s' if n_variant_rep > 1 else ''}")
        )  # fmt: skip
        variants = " LittleDog's 11 mm ball feet (`stiff-ball`) are not another robot's."
    return [
        f"# The ensemble of {robot}: every claim's evidence on its replicas",
        "",
        f"Generated by `{command}` (study `{ROBOT_SPEC.relative_to(REPO_ROOT)}`). {what}: as it "
        "is (replica 0, the run `python -m wbj reproduce --robot` makes) and from starts "
        f"perturbed by ~1e-9 rad per joint (replicas 1+, `Protocol.replica`), {n_samples} "
        f"samples in all.{variants} Margin: the difference between the controllers the claim's "
        "rule compares (mm, or rad for rotation and involvement), positive where the paper's "
        "ranking holds, on the window the robot's `claims.csv` uses. low / high: the least and "
        "greatest margin over every sample; condition: the rule's event on every sample "
        "(`wbj.report`, the sign rule; joint limits: the robot's own).",
    ]


def markdown_text(margins: pd.DataFrame, events: pd.DataFrame, engine: str,
                  wall: float | None = None, robot: str = "") -> str:  # fmt: skip
    """The ensemble's tables: per margin key, the range over every sample and the condition,
    then each robot's least and greatest margin over its replicas (``robot``: the robot the
    ensemble ran, ``""`` LittleDog's)."""
    labels = [c for c in margins.columns if c not in (*_KEY_COLUMNS, "margin_low", "margin_high")]
    members = list(dict.fromkeys(label.split("#")[0] for label in labels))
    n_rep = len(labels) // len(members)
    if robot:
        runs = [sum(label.split("#")[0] == m for label in labels) for m in members]
        intro = _robot_intro(robot, engine, members, runs[0], len(labels),
                             runs[1] if len(runs) > 1 else None)  # fmt: skip
    else:
        intro = [
            "# The ensemble: every claim's evidence on plausible robots and their replicas",
            "",
            f"Generated by `python -m wbj.experiments.ensemble --engine {engine}` (study "
            f"`{SPECS[engine].relative_to(REPO_ROOT)}`). {len(members)} robots "
            f"(`wbj.sim.config.ENSEMBLE`: " + ", ".join(f"`{m}`" for m in members) + f"), each "
            f"run {n_rep} times: as it is (replica 0) and from starts perturbed by ~1e-9 rad per "
            f"joint (replicas 1+, `Protocol.replica`), {len(labels)} samples in all. Margin: the "
            "difference between the controllers the claim's rule compares (mm, or rad for rotation "
            "and involvement), positive where the paper's ranking holds, on the window "
            "`results/claims.csv` uses. low / high: the least and greatest margin over every "
            "sample; condition: the rule's event on every sample (`wbj.report`, the sign rule).",
        ]  # fmt: skip
    lines = [
        *intro,
        "",
        "| key | default | low | high | condition | " + " | ".join(members) + " |",
        "|---|---|---|---|---|" + "---|" * len(members),
    ]
    for (_, m), (_, e) in zip(margins.iterrows(), events.iterrows(), strict=True):
        unit = "rad" if m["claim_id"] in _RAD else "mm"
        cells = []
        for member in members:
            own = [m[label] for label in labels if label.split("#")[0] == member]
            lo, hi = min(own), max(own)
            cells.append(_fmt(lo, unit) if lo == hi or math.isnan(lo)
                         else f"{_fmt(lo, unit)}…{_fmt(hi, unit)}")  # fmt: skip
        lines.append(
            f"| {m['key']} | {_fmt(m[DEFAULT_MEMBER], unit)} | {_fmt(m['margin_low'], unit)} "
            f"| {_fmt(m['margin_high'], unit)} | {e['condition'] or '—'} | "
            + " | ".join(cells)
            + " |"
        )
    if wall is not None:
        lines += ["", f"Wall time of this invocation: {wall:.0f} s."]
    return "\n".join(lines) + "\n"


def write_tables(frame: pd.DataFrame, results: Path, engine: str, wall: float | None = None,
                 robot: str = "") -> tuple[Path, Path, Path]:  # fmt: skip
    """Write ``ensemble.csv``, ``ensemble_events.csv`` and ``ensemble.md`` under ``results``
    from the study's frame (``robot``: the robot it ran, ``""`` LittleDog); their paths."""
    margins, events = evidence_tables(evidence_by_sample(frame))
    paths = (results / CSV_NAME, results / EVENTS_NAME, results / "ensemble.md")
    write_text(paths[0], margins.to_csv(index=False, float_format="%.6g"))
    write_text(paths[1], events.to_csv(index=False))
    write_text(paths[2], markdown_text(margins, events, engine, wall, robot))
    return paths


def robot_study(robot: str, engine: str = "pybullet", *, variants: bool = False,
                replicas: int | None = None, spec: Path | None = None,
                variant_replicas: int | None = None):  # fmt: skip
    """The ensemble of another robot (:data:`ROBOT_SPEC` with the design's ``robot`` and
    ``engine`` set): the default robot and its replicas; ``variants``: the models of
    :data:`ROBOT_MODELS` too; ``replicas``: in place of the spec's; ``variant_replicas``: each
    variant's (default: as the default robot's); ``spec``: another copy of
    the spec (default :data:`ROBOT_SPEC`). ValueError for a bad robot name or path, engine or
    count."""
    import tomllib

    from wbj.experiments.study.spec import study_from_mapping

    check_engine(engine)
    robot = check_robot(robot)
    if not robot:
        raise ValueError("robot: give another robot than LittleDog (its ensemble is "
                         "studies/ensemble.toml, python -m wbj.experiments.ensemble)")  # fmt: skip
    spec = ROBOT_SPEC if spec is None else Path(spec)
    data = tomllib.loads(spec.read_text())
    table = {**data["design"], "robot": robot, "engine": engine}
    if variants:
        table["models"] = list(ROBOT_MODELS)
    if replicas is not None:
        table["replicas"] = replicas
    if variant_replicas is not None:
        if not variants:
            raise ValueError("variant_replicas goes with variants")
        table["variant_replicas"] = variant_replicas
    return study_from_mapping({**data, "design": table}, name=spec.stem)


def robot_results(robot: str, engine: str, out: Path | None = None,
                  root: Path = REPO_ROOT) -> Path:  # fmt: skip
    """Where a robot's tables go (the folder ``reproduce --robot`` writes its claims to):
    ``OUT/results/`` (PyBullet) or ``OUT/mujoco/results/`` (MuJoCo), ``OUT`` by default
    ``root/results/robots/<the robot's name>``. Its store is ``ensemble/`` there."""
    if out is None:
        from wbj.robots import load_cached

        out = Path(root) / "results" / "robots" / load_cached(robot).name
    return Path(out) / ("mujoco/results" if engine == "mujoco" else "results")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the study (computing only what the store lacks), then write the tables."""
    parser = argparse.ArgumentParser(prog="python -m wbj.experiments.ensemble",
                                     description=__doc__.split("\n")[0])  # fmt: skip
    where = (
        "writes OUT/results/ (mujoco: OUT/results/mujoco/results/); with --robot "
        "OUT/results/ (mujoco: OUT/mujoco/results/), OUT by default results/robots/NAME"
    )
    parser.add_argument("--out", type=Path, default=None, help=where)
    parser.add_argument("--engine", choices=sorted(SPECS), default="pybullet")
    parser.add_argument("--robot", default="", metavar="NAME_OR_PATH",
                        help="another robot's name (solo12, a1, ...) or URDF path: its ensemble "
                        f"(studies/{ROBOT_SPEC.name}; default: LittleDog's)")  # fmt: skip
    parser.add_argument("--variants", action="store_true",
                        help="with --robot: the model variants of ENSEMBLE too (all but "
                        "stiff-ball), not only the default robot's replicas")  # fmt: skip
    parser.add_argument(
        "--replicas",
        type=int,
        default=None,
        help="with --robot: replicas per model (default: the spec's)",
    )
    parser.add_argument(
        "--variant-replicas",
        type=int,
        default=None,
        metavar="N",
        help="with --variants: each variant's replicas (default: as --replicas)",
    )
    parser.add_argument("--workers", type=int, default=None, help="LocalCluster workers")
    parser.add_argument("--scheduler", default=None, help="an existing Dask scheduler")
    args = parser.parse_args(argv)
    from wbj.experiments.study import load_study, run_study

    t0 = time.perf_counter()
    robot = check_robot(args.robot)
    if robot:
        if args.variant_replicas is not None and not args.variants:
            parser.error("--variant-replicas goes with --variants")
        study = robot_study(robot, args.engine, variants=args.variants, replicas=args.replicas,
                            variant_replicas=args.variant_replicas)  # fmt: skip
        results = robot_results(robot, args.engine, args.out)
    else:
        if args.variants or args.replicas is not None or args.variant_replicas is not None:
            parser.error("--variants and --replicas go with --robot (LittleDog's ensemble is "
                         "its spec's)")  # fmt: skip
        study = load_study(SPECS[args.engine])
        results = Path(args.out or REPO_ROOT) / "results"
        if args.engine == "mujoco":
            results = results / "mujoco" / "results"
    report = run_study(study, results / "ensemble", scheduler=args.scheduler,
                       workers=args.workers, progress=False)  # fmt: skip
    print(report.line())
    paths = write_tables(report.frame, results, args.engine, time.perf_counter() - t0, robot)
    print("wrote " + ", ".join(str(p) for p in paths))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
