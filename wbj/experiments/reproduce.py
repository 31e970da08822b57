"""``python -m wbj reproduce``: every paper case with every controller, then tables and figures.

The (case, controller) pairs are a study on the engine (:mod:`wbj.experiments.study`, kind
``"paper"``, :mod:`~wbj.experiments.study.paper_kind`), longest runs first, on a Dask
``LocalCluster`` (``--workers N``, default one per core) or an existing cluster
(``--scheduler ADDRESS``). Each run:

1. simulates the case (:func:`wbj.simulation.run`) with a snapshot at mid-trajectory;
2. if it fell before mid-trajectory, runs again up to its fall time only, with the snapshot at
   the fall (the simulation is deterministic: the re-run's samples are checked to be bitwise
   those of the first run);
3. keeps its result and snapshot in the study's store (``results/<key>/`` there).

Then, from the store: ``results/case{N}_{controller}.csv`` and its JSON sidecar
(:meth:`SimResult.to_csv`) and the snapshot (``results/snapshots/``), copied byte for byte;
``results/summary.csv`` and ``results/summary.md`` (every metric of every run, the fall time
and reason, the paper's claim), ``results/claims.*``, and the five paper figures
(``figures/*.png`` and ``.pdf``, their plotted data as ``results/fig*.csv``). Every file is
written whole (temporary name in the same folder, then ``os.replace``): an interrupted run
leaves the previous files as they were.

The store is a temporary directory unless ``--store DIR``: then a second invocation computes
only the runs missing there, and still rewrites every output whole from the store.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from wbj.cases import PAPER_CLAIMS, PAPER_FIG1_RMS, paper_case
from wbj.cli.invoke import invoke
from wbj.cli.options import (
    Parser,
    add_cases,
    add_out,
    add_progress,
    add_workers,
    html_directory,
    out_of,
    progress_of,
)
from wbj.controllers import ALL_CONTROLLERS, CONTROLLERS
from wbj.controllers.tick import controller_name
from wbj.experiments.ensemble import (
    DEFAULT_MEMBER,
    ROBOT_SPEC,
    default_margins,
    ensemble_labels,
    load_ensemble,
    robot_results,
)
from wbj.experiments.study import paper_kind
from wbj.experiments.study.driver import add_driver_options, run_complete
from wbj.experiments.study.spec import Run, Study, check_robot
from wbj.figures.io import write_bytes, write_frame, write_text
from wbj.figures.paper import load_view, paper_figures, result_path, snapshot_path
from wbj.figures.style import RunView
from wbj.protocol import Protocol
from wbj.report import claim_checks, claims_markdown, claims_table
from wbj.results import SimResult
from wbj.sim.config import CONFIGS
from wbj.sim.engines import ENGINES, check_engine

__all__ = ["QUICK_CASE_TIME", "main", "reproduce", "study", "summary_table"]

from wbj.experiments import REPO_ROOT

QUICK_CASE_TIME = 0.3  # [s] case time of the short test mode (--quick)
SNAPSHOT_SIZE = paper_kind.SNAPSHOT_SIZE  # [px] width, height of the rendered snapshots
CASES = (1, 2, 3, 4)
REPRODUCED: tuple[str, ...] = CONTROLLERS
"""The controllers ``reproduce`` runs by default: the paper's three (``partial-ik`` feeds back
the COB, as the paper defines it). The COM-feedback variant ``partial-ik-com`` and the
controllers beyond the paper run with ``--controller NAME`` and in ``python -m wbj compare``."""
QUICK_PROTOCOL = Protocol(
    settle_time=0.2, shift_time=0.4, shift_hold=0.05, lift_time=0.25, lift_hold=0.05
)
"""Preparation of the short test mode [s]: a quarter of the default's, same phases."""
_QUICK_FIELDS = ("settle_time", "shift_time", "shift_hold", "lift_time", "lift_hold")
ROBOT_TIME_LIMIT = 3600.0  # [s] per run of another robot
"""The study's 600 s per run is LittleDog's; a robot's cases last t = sqrt(l) times longer
(A1: 1.5x, case 4 22.5 s simulated) and, on a shared machine, its runs took 200-600 s of wall
time each (measured; case 4 passed 600 s and the whole reproduce failed)."""


def study(cases: Sequence[int] = CASES, controllers: Sequence[str] = REPRODUCED, *,
          quick: bool = False, gif: bool = False, model: str = "stiff",
          engine: str = "pybullet", robot: str = "") -> Study:  # fmt: skip
    """The paper runs of ``cases`` x ``controllers`` as a study (kind ``"paper"``, in (case,
    controller) order); ``quick``: the shortened preparation :data:`QUICK_PROTOCOL` and each
    case stopped after :data:`QUICK_CASE_TIME` [s]; ``robot``: a robot's name or URDF path
    (``Run.robot``; ``""``: LittleDog's committed model)."""
    protocol: dict[str, float] = {}
    if quick:
        protocol = {name: getattr(QUICK_PROTOCOL, name) for name in _QUICK_FIELDS}
        protocol["max_case_time"] = QUICK_CASE_TIME
    runs = [Run(kind="paper", target=n, controller=c, model=model, engine=engine,
                protocol=protocol, options={"gif": gif}, robot=robot)
            for n in cases for c in controllers]  # fmt: skip
    if runs[0].robot:  # a robot's case 4 is 15 t s of simulated time (wbj.robots.scales): no limit
        return Study(tuple(runs), name="reproduce", time_limit_s=ROBOT_TIME_LIMIT)
    return Study(tuple(runs), name="reproduce")


# ----------------------------------------------------------------------------- tables
_SUMMARY_UNITS = {
    "rms_m": "RMS error [m]",
    "fall_time_s": "fall time [s]",
    "body_rotation_rms_rad": "body rotation RMS [rad]",
    "max_stance_slip_m": "max stance slip [m]",
    "involvement_rad": "involvement [rad]",
    "max_zmp_com_distance_m": "max ZMP–COM [m]",
    "min_com_margin_m": "min COM margin [m]",
    "min_zmp_margin_m": "min ZMP margin [m]",
    "peak_torque_hip_roll": "peak |τ|/τ_max hip roll",
    "peak_torque_hip_pitch": "peak |τ|/τ_max hip pitch",
    "peak_torque_knee": "peak |τ|/τ_max knee",
    "contact_events": "contact events (leg, kind, start, duration, peak N_z)",
}


def summary_table(results: Sequence[SimResult]) -> pd.DataFrame:
    """One row per run: :meth:`SimResult.summary_row` and the paper's claim for that pair."""
    rows = []
    for r in results:
        row = r.summary_row()
        n = _case_number(r)
        row["paper_claim"] = PAPER_CLAIMS.get(n, {}).get(r.controller, "")
        rows.append(row)
    return pd.DataFrame(rows)


def _fmt(value: object) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    if isinstance(value, (bool, np.bool_)):
        return "**FELL**" if value else "no"
    if isinstance(value, (float, np.floating)):
        return f"{value:.4g}"
    return str(value).replace("|", "\\|")


def summary_markdown(table: pd.DataFrame, note: str) -> str:
    """The summary as a Markdown document: a note, the table, the paper's Fig. 1 numbers."""
    header = {
        "case": "case",
        "controller": "controller",
        "fell": "fell",
        "fall_reason": "fall reason",
        "paper_claim": "paper's claim",
        **_SUMMARY_UNITS,
    }
    cols = list(table.columns)
    lines = [
        "# Reproduction summary", "", note, "",
        "Every metric covers the whole run, or the samples before a fall only; a run that fell",
        "is marked **FELL** with its fall time and reason (**FELL in its preparation**: before the",
        "case started, so its metrics cover no sample). Contact events (a stance foot below",
        "0.5 N, a swing foot touching down, each for at least 5 ms) never end the metrics; they",
        "are listed in their own column. `partial-ik` feeds back the COB, as the paper defines",
        "it; `partial-ik-com` is the COM-feedback variant, a fourth controller.", "",
        "| " + " | ".join(header.get(c, c) for c in cols) + " |",
        "|" + "|".join("---" for _ in cols) + "|",
    ]  # fmt: skip
    for _, row in table.iterrows():
        cells = [_fmt(row[c]) for c in cols]
        if "fell" in cols and bool(row["fell"]) and row.get("fall_time_s") == 0.0:
            cells[cols.index("fell")] = "**FELL in its preparation**"  # the case never started
        lines.append("| " + " | ".join(cells) + " |")
    lines += [
        "",
        "Paper, Fig. 1 (case 1) RMS errors as the OCR reads them, left to right (partial IK, "
        f"centering, hybrid): {', '.join(f'{v:g}' for v in PAPER_FIG1_RMS)} m; 0.00311 is the "
        "hybrid's, the order of the other two is not certain.",
        "",
    ]
    return "\n".join(lines)


def _print_table(table: pd.DataFrame) -> None:
    cols = [
        "case",
        "controller",
        "rms_m",
        "fell",
        "fall_time_s",
        "body_rotation_rms_rad",
        "max_stance_slip_m",
        "involvement_rad",
        "max_zmp_com_distance_m",
        "fall_reason",
    ]
    show = table[cols].copy()
    show["fall_reason"] = show["fall_reason"].fillna("").str.replace(r"\s*\(.*\)$", "", regex=True)
    with pd.option_context("display.width", 200, "display.max_colwidth", 40,
                           "display.float_format", "{:.4g}".format):  # fmt: skip
        print(show.to_string(index=False))


# ----------------------------------------------------------------------------- driver
def reproduce(
    cases: Sequence[int] = CASES,
    controllers: Sequence[str] = REPRODUCED,
    out: str | os.PathLike[str] = REPO_ROOT,
    workers: int | None = None,
    quick: bool = False,
    gif: bool = False,
    progress: bool = True,
    model: str = "stiff",
    engine: str = "pybullet",
    scheduler: str | None = None,
    store: str | os.PathLike[str] | None = None,
    robot: str | None = None,
) -> list[SimResult]:
    """Run every (case, controller) pair as a study, write results/ and figures/ under ``out``.

    Args:
        cases: paper case numbers (1..4).
        controllers: controller names (default :data:`REPRODUCED`).
        out: output folder; writes ``out/results/`` and ``out/figures/``.
        workers: LocalCluster worker processes (default: one per core, at most one per run);
            as many processes then draw the figures.
        quick: short test mode: shortened preparation, each case stopped after
            :data:`QUICK_CASE_TIME` [s]. Not the paper's results.
        gif: also write an animated GIF per run (``figures/case{N}_{controller}.gif``).
        progress: show the study's tqdm progress bar (on stderr).
        model: the simulated robot, a name in :data:`wbj.sim.config.CONFIGS` (``"stiff"``, the
            default; ``"stiff-ball"``; ``"soft"``, the earlier compliant servo).
        engine: the physics engine, a name in :data:`wbj.sim.ENGINES` (``"pybullet"``, the
            default, or ``"mujoco"``).
        scheduler: address of an existing Dask scheduler (``workers`` is then ignored).
        store: the study's store (default: a temporary one); with a store kept from an earlier
            invocation, only the missing runs are computed.
        robot: a robot's name (:data:`wbj.robots.KNOWN`) or URDF path: the paper's cases
            scaled to it (:func:`wbj.cases.paper_case`) on its model (``None``: LittleDog's).

    Returns:
        The results of the runs made, in (case, controller) order.

    Pairs not run this time whose results are already in ``out/results/`` (from an earlier run)
    are read back and kept in the summary and the figures, so that ``--case 2`` updates case 2
    without dropping the others; the summary says which rows were read back.

    Raises:
        RuntimeError: a run failed (the message names it and its error); nothing is written.
    """
    t0 = time.perf_counter()
    cases = tuple(dict.fromkeys(int(n) for n in cases))
    for n in cases:
        paper_case(n)  # validates
    controllers = tuple(dict.fromkeys(controller_name(c) for c in controllers))
    if model not in CONFIGS:
        raise ValueError(f"unknown model {model!r}; choose one of {tuple(CONFIGS)}")
    check_engine(engine)
    robot = check_robot(robot or "")  # ValueError naming what is wrong; "littledog" -> ""
    out = Path(out)
    results_dir, figures_dir = out / "results", out / "figures"
    for d in (results_dir, results_dir / "snapshots", figures_dir):
        d.mkdir(parents=True, exist_ok=True)
    case_time = QUICK_CASE_TIME if quick else None
    plan = study(cases, controllers, quick=quick, gif=gif, model=model, engine=engine,
                 robot=robot)  # fmt: skip
    pairs = [(r.target, r.controller) for r in plan.runs]
    if scheduler is None:
        workers = max(1, min(workers or os.cpu_count() or 1, len(pairs)))

    # pairs not run this time but on disk from an earlier run: kept in tables and figures
    views: dict[tuple[int, str], RunView] = {}
    earlier: list[SimResult] = []
    for n in CASES:
        for c in REPRODUCED:
            if (n, c) not in pairs:
                view = load_view(results_dir, n, c, robot or None)
                if view is not None:
                    views[(n, c)] = view
                    earlier.append(view.result)

    frame, report, kept = run_complete(plan, store=store, scheduler=scheduler, workers=workers,
                                       progress=progress)  # fmt: skip
    t_sim = time.perf_counter() - t0
    results: dict[tuple[int, str], SimResult] = {}
    for (n, c), key in zip(pairs, frame["key"], strict=True):
        folder = paper_kind.run_dir(kept.results, key)
        _copy_run(folder, results_dir, figures_dir, n, c)
        view = load_view(folder, n, c, robot or None)
        if view is None:
            raise RuntimeError(f"case{n} {c}: the store has no result for run {key}")
        views[(n, c)] = view
        results[(n, c)] = view.result
    table = _write_summary(pairs, results, earlier, results_dir, quick, model, engine, robot)
    # drawn in parallel here, in as many processes as the cluster had workers (its cores are
    # free now), or one per core with an existing scheduler
    drawing = workers if scheduler is None else (os.cpu_count() or 1)
    figures = paper_figures(views, figures_dir, results_dir, cases=cases, workers=drawing,
                            robot=robot or None)  # fmt: skip
    wall = time.perf_counter() - t0

    _print_table(table)
    for (n, c), identical in zip(pairs, frame["rerun_identical"], strict=True):
        if identical is not None and not pd.isna(identical) and not bool(identical):
            print(
                f"warning: case{n} {c}: the re-run for the fall snapshot differs from the first "
                "run (snapshot may not match the result)"
            )
    names = ", ".join(sorted(f.name for f in figures))
    print(f"figures: {names} -> {figures_dir}")
    where = scheduler if scheduler is not None else f"{report.workers} worker(s)"
    print(
        f"wall time: {wall:.1f} s ({len(pairs)} runs on {where}: {report.computed} computed, "
        f"{report.cached} from the store, {report.run_seconds:.1f} s of run time, all runs done "
        f"at {t_sim:.1f} s; case_time {case_time})"
    )
    return [results[pair] for pair in pairs]


def _copy_run(folder: Path, results_dir: Path, figures_dir: Path, case: int,
              controller: str) -> None:  # fmt: skip
    """Copy a paper run's files from its store ``folder`` to the outputs, byte for byte, each
    written whole: the result CSV and sidecar, the snapshot PNG (if the run took one) and its
    JSON, the GIF (if made)."""
    csv = result_path(folder, case, controller)
    snap = snapshot_path(folder, case, controller)
    gif = folder / f"case{case}_{controller}.gif"
    copies = [
        (csv, result_path(results_dir, case, controller)),
        (SimResult.sidecar_path(csv), SimResult.sidecar_path(result_path(results_dir, case,
                                                                         controller))),
        (snap, snapshot_path(results_dir, case, controller)),
        (snap.with_suffix(".json"), snapshot_path(results_dir, case, controller).with_suffix(
            ".json")),
        (gif, figures_dir / gif.name),
    ]  # fmt: skip
    for source, target in copies:
        if source.exists():
            write_bytes(target, source.read_bytes())


def _joint_limits(robot: str) -> tuple[np.ndarray, np.ndarray] | None:
    """The robot's (lower, upper) joint limits [rad] for the limit-zone claims; ``None`` (and
    LittleDog's) without a robot."""
    if not robot:
        return None
    from wbj.sim.robot_model import sim_robot

    scales = sim_robot(robot).scales
    return np.asarray(scales.joint_lower), np.asarray(scales.joint_upper)


def _write_summary(
    pairs: Sequence[tuple[int, str]],
    outputs: dict[tuple[int, str], SimResult],
    earlier: Sequence[SimResult],
    results_dir: Path,
    quick: bool,
    model: str = "stiff",
    engine: str = "pybullet",
    robot: str = "",
) -> pd.DataFrame:
    """Write results/summary.csv and summary.md; returns the table."""
    results = [outputs[pair] for pair in pairs]
    table = summary_table(sorted([*results, *earlier], key=_order_key))
    write_frame(results_dir / "summary.csv", table)
    if quick:
        mode = (
            f"**Quick test mode**: shortened preparation, each case stopped after "
            f"{QUICK_CASE_TIME} s. These are not the paper's results."
        )
    else:
        mode = "Full cases (the paper's durations: 2, 3, 1 and 15 s)."
    mode += f" Robot model: `{model}` (`wbj.sim.config.CONFIGS`)."
    if engine != "pybullet":
        mode += f" Engine: `{engine}` (`wbj.sim.ENGINES`; PyBullet is the default)."
    if robot:
        mode = mode.replace("the paper's durations: 2, 3, 1 and 15 s", "the paper's cases "
                            "scaled to the robot, `wbj.robots.scales`")  # fmt: skip
        mode += (f" Robot: `{robot}` (`wbj.robots.load`), the paper's cases and every "
                 "LittleDog number scaled to it (`wbj.robots.scales`).")  # fmt: skip
    if earlier:
        mode += (
            " Rows for pairs not run this time were read back from the existing results/ "
            f"files: {', '.join(f'{r.case_name} {r.controller}' for r in earlier)}."
        )
    write_text(results_dir / "summary.md", summary_markdown(table, mode))
    runs = {(_case_number(r), r.controller): r for r in [*results, *earlier]}
    if all((n, c) in runs for n in (1, 2, 3, 4) for c in CONTROLLERS):
        own = model == "stiff" and not quick  # the ensemble's default robot, any robot's
        ensemble_dir = _ensemble_dir(results_dir, engine, robot)
        ensemble = load_ensemble(ensemble_dir) if own else None
        checks = claim_checks(runs, ensemble, _joint_limits(robot))
        write_frame(results_dir / "claims.csv", claims_table(checks))
        header = (
            "# The paper's claims against this run\n\n"
            + mode
            + "\n\n"
            + _evidence_note(ensemble, checks, ensemble_dir, engine, robot)
        )
        write_text(results_dir / "claims.md", header + claims_markdown(checks))
    return table


def _ensemble_dir(results_dir: Path, engine: str, robot: str = "") -> Path:
    """Where the ensemble's evidence is read: ``results_dir`` if it holds an ``ensemble.csv``,
    else the checkout's committed one for ``engine`` and ``robot``: LittleDog's
    (``results/``, or ``results/mujoco/results/``: the ensemble is of the default robot,
    whatever ``--out`` a run writes to), another robot's
    (:func:`wbj.experiments.ensemble.robot_results`: ``results/robots/<name>/results/`` or
    ``.../mujoco/results/``, there or not)."""
    own = Path(results_dir)
    if (own / "ensemble.csv").exists():
        return own
    if robot:
        return robot_results(robot, engine)
    return REPO_ROOT / "results" / ("mujoco/results" if engine == "mujoco" else "")


def _shown(path: Path) -> str:
    """``path`` relative to the checkout where it is inside it."""
    path = Path(path)
    return str(path.relative_to(REPO_ROOT)) if path.is_relative_to(REPO_ROOT) else str(path)


def _robot_samples(results_dir: Path, robot: str, engine: str) -> str:
    """Which samples another robot's ensemble holds, and the command that makes it, for the
    evidence note."""
    labels = ensemble_labels(results_dir)
    members = list(dict.fromkeys(label.split("#")[0] for label in labels))
    command = f"python -m wbj.experiments.ensemble --robot {robot}"
    command += " --engine mujoco" if engine == "mujoco" else ""
    n_rep = len(labels) // len(members)
    what = ", ".join(f"`{m}`" for m in members)
    text = (
        f"low / high: the least and greatest margin over {1 + len(labels)} samples: this run "
        f"and {robot}'s ensemble, {len(labels)} samples read from "
        f"`{_shown(results_dir)}/ensemble.csv` and `ensemble_events.csv` ({what}"
        f"{' (the default robot)' if members == [DEFAULT_MEMBER] else ''}, each run {n_rep} "
        "times: as it is, replica 0, this run's twin, and from starts perturbed by ~1e-9 rad, "
        "replicas 1+: round-off counted as uncertainty), all on the same window; condition: "
        f"the rule's event on every sample (holds, fails, mixed). `{command}` regenerates them "
        f"(`studies/{ROBOT_SPEC.name}` on the study engine; this command never runs it)"
    )
    if members == [DEFAULT_MEMBER]:
        text += (
            "; the model variants LittleDog's ensemble adds (ground spring ×0.5, ×3, ×10, servo "
            f"bandwidth ×0.5, ×2, friction 0.5) were not run for this robot (`{command} "
            "--variants` adds them)"
        )
    return text + ". "


def _evidence_note(ensemble, checks, results_dir: Path, engine: str, robot: str = "") -> str:
    """What the margin, low, high and condition columns are and where the evidence comes from
    (``robot``: another robot's name or path, ``""`` LittleDog)."""
    rule = (
        "Margin: the default robot's difference between the controllers the rule compares, in "
        "the claim's unit (mm; rad for rotation and involvement), positive where the paper's "
        "ranking holds. "
    )
    if ensemble is None and robot:
        command = f"python -m wbj.experiments.ensemble --robot {robot}"
        command += " --engine mujoco" if engine == "mujoco" else ""
        return rule + (
            "No ensemble read for this robot (one is read for the full cases of the default "
            f"model `stiff` only, from `{_shown(results_dir)}`, which `{command}` makes): the "
            "evidence is this run alone, low = high = margin, and each verdict is that one "
            "sample's (`wbj.report`, the sign rule).\n\n"
        )
    if ensemble is None:
        return rule + (
            "No ensemble for this robot (the ensemble is made for `stiff` only, full cases): the "
            "evidence is this run alone, low = high = margin, and each verdict is that one "
            "sample's (`wbj.report`, the sign rule).\n\n"
        )
    n = 1 + len(next(iter(ensemble.values())))
    spec = "ensemble_mujoco.toml" if engine == "mujoco" else "ensemble.toml"
    where = "results/mujoco/results" if engine == "mujoco" else "results"
    if robot:
        samples = _robot_samples(results_dir, robot, engine)
    else:
        samples = (
            f"low / high: the least and greatest margin over {n} samples: this run and the "
            "ensemble of plausible robots (ground spring ×0.5, ×3, ×10 with the damper ×√; servo "
            "bandwidth ×0.5, ×2; friction 0.5; 11 mm ball feet), each as it is and from starts "
            "perturbed by ~1e-9 rad (replicas: round-off counted as uncertainty), all on the "
            "same window; condition: the rule's event on every sample (holds, fails, mixed). "
            f"Read from `{where}/ensemble.csv` and `ensemble_events.csv`, which "
            f"`python -m wbj.experiments.ensemble --engine {engine}` "
            f"regenerates (`studies/{spec}` on the study engine; this command never runs it). "
        )
    note = (
        rule
        + samples
        + (
            "**reproduced**: the ranking holds on every sample (low > 0; >= 0 for a 'lowest' rule) "
            "and the condition holds or there is none; **partly**: the ranking holds on every "
            "sample but the condition fails on all; **not reproduced**: the ranking fails on every "
            "sample (high < 0), or the condition fails and the ranking does not hold on every "
            "sample; **indistinguishable**: otherwise. A claim over every case is decided case by "
            "case: a robust loss in any case is **not reproduced**."
        )
    )
    default = default_margins(results_dir)
    moved = [c.claim_id for c in checks
             if c.claim_id in default and abs(default[c.claim_id] - c.margin) > 0.01]  # fmt: skip
    if moved:
        note += (
            " The ensemble's own default-robot margin differs by more than 0.01 from this run's "
            f"for {', '.join(moved)}: the ensemble is stale, or was made on another CPU, whose "
            "round-off moves these runs (REPRODUCTION.md §4.6); the replicas measure that "
            "round-off."
        )
    return note + "\n\n"


def _case_number(r: SimResult) -> int:
    return int(r.case_name.removeprefix("case"))


def _order_key(r: SimResult) -> tuple[str, int]:
    order = {c: i for i, c in enumerate(ALL_CONTROLLERS)}
    return (r.case_name, order.get(r.controller, len(order)))


DESCRIPTION = (
    "Run the paper's cases with the paper's three controllers (or those chosen); write figures "
    "1-5 under OUT/figures and the runs, the summary and the claims with their margins and "
    "spreads under OUT/results."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``wbj reproduce``."""
    add_cases(parser, CASES, default="all four")
    parser.add_argument("--controller", action="append", choices=ALL_CONTROLLERS,
                        metavar="NAME", help="controller, one of " + ", ".join(ALL_CONTROLLERS)
                        + " (repeatable; default: the paper's three)")  # fmt: skip
    parser.add_argument(
        "--model",
        default="stiff",
        choices=tuple(CONFIGS),
        metavar="NAME",
        help="robot model, one of " + ", ".join(CONFIGS) + " (default: stiff; soft: the "
        "earlier compliant servo)",
    )
    parser.add_argument("--engine", default="pybullet", choices=ENGINES,
                        help="physics engine (default: pybullet)")  # fmt: skip
    parser.add_argument("--robot", default=None, metavar="NAME_OR_PATH",
                        help="a robot's name (littledog, solo12, a1, ...) or a URDF path: the "
                        "paper's cases scaled to it (default: LittleDog)")  # fmt: skip
    add_out(parser)
    add_workers(parser, what="LocalCluster worker processes, at most one per run")
    add_driver_options(parser)
    parser.add_argument(
        "--quick",
        action="store_true",
        help=f"short test mode: each case stopped after {QUICK_CASE_TIME} s",
    )
    parser.add_argument("--gif", action="store_true", help="also write an animated GIF per run")
    parser.add_argument("--html", type=html_directory, default=None, metavar="DIR",
                        help="also write a 3D replay of each run: DIR/case{N}_{controller}.html "
                             "('wbj view DIR' opens them)")  # fmt: skip
    add_progress(parser)


def run(args: argparse.Namespace) -> int:
    """Run ``wbj reproduce`` with the parsed ``args``; returns 0."""
    html_dir = args.html  # checked writable when parsed; made once the runs are done
    results = reproduce(
        cases=tuple(args.cases or CASES),
        controllers=tuple(args.controller or REPRODUCED),
        model=args.model,
        engine=args.engine,
        out=out_of(args),
        workers=args.workers,
        quick=args.quick,
        gif=args.gif,
        progress=progress_of(args),
        scheduler=args.scheduler,
        store=args.store,
        robot=args.robot,
    )
    if html_dir is not None:
        from wbj.replay import to_html

        html_dir.mkdir(parents=True, exist_ok=True)
        for r in results:
            path = html_dir / f"{r.case_name}_{r.controller}.html"
            label = args.robot or "LittleDog"
            to_html(r, path, engine=args.engine, robot=f"{label} ({args.model} model)")
        print(f"replays: {len(results)} files -> {html_dir} (python -m wbj view {html_dir})")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m wbj reproduce [--case N] [--controller NAME] [--out DIR] [--workers N]
    [--scheduler ADDRESS] [--store DIR] ...``; returns the exit status."""
    parser = Parser(prog="python -m wbj reproduce", description=DESCRIPTION)
    add_arguments(parser)
    return invoke(parser, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
