"""``python -m wbj reproduce``: every paper case with every controller, then tables and figures.

For each (case, controller) pair, in a process pool (longest runs first):

1. simulate the case (:func:`wbj.simulation.run`) with a snapshot at mid-trajectory;
2. if the run fell before mid-trajectory, run it again up to its fall time only, with the
   snapshot at the fall (the simulation is deterministic: the re-run's samples are checked to be
   bitwise those of the first run);
3. write ``results/case{N}_{controller}.csv`` and its JSON sidecar (:meth:`SimResult.to_csv`) and
   the snapshot (``results/snapshots/``).

Then ``results/summary.csv`` and ``results/summary.md`` (every metric of every run, the fall time
and reason, the paper's claim) and the five paper figures (``figures/*.png`` and ``.pdf``, their
plotted data as ``results/fig*.csv``). Every file is written whole (temporary name in the same
folder, then ``os.replace``): an interrupted run leaves the previous files as they were.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import multiprocessing
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from wbj.cases import PAPER_CLAIMS, PAPER_FIG1_RMS, paper_case
from wbj.controllers import ALL_CONTROLLERS, CONTROLLERS
from wbj.controllers.tick import controller_name
from wbj.experiments.ensemble import ensemble_defaults, load_spreads
from wbj.figures.io import write_frame, write_text
from wbj.figures.paper import (
    commanded_path,
    load_view,
    paper_figures,
    result_path,
    save_snapshot,
)
from wbj.figures.style import RunView
from wbj.figures.tracking import FigureInfo
from wbj.protocol import DEFAULT_PROTOCOL, Protocol
from wbj.report import claim_checks, claims_markdown, claims_table
from wbj.results import SimResult
from wbj.sim.config import CONFIGS
from wbj.sim.engines import ENGINES, check_engine

__all__ = ["QUICK_CASE_TIME", "RunOutput", "RunSpec", "main", "reproduce", "summary_table"]

from wbj.experiments import REPO_ROOT

QUICK_CASE_TIME = 0.3  # [s] case time of the short test mode (--quick)
SNAPSHOT_SIZE = (480, 360)  # [px] width, height of the rendered snapshots
CASES = (1, 2, 3, 4)
REPRODUCED: tuple[str, ...] = CONTROLLERS
"""The controllers ``reproduce`` runs by default: the paper's three (``partial-ik`` feeds back
the COB, as the paper defines it). The COM-feedback variant ``partial-ik-com`` and the
controllers beyond the paper run with ``--controller NAME`` and in ``python -m wbj compare``."""
QUICK_PROTOCOL = Protocol(
    settle_time=0.2, shift_time=0.4, shift_hold=0.05, lift_time=0.25, lift_hold=0.05
)
"""Preparation of the short test mode [s]: a quarter of the default's, same phases."""


@dataclass(frozen=True)
class RunSpec:
    """One job of the pool (picklable): a paper case, a controller, where to write."""

    case: int
    controller: str
    results_dir: str
    figures_dir: str
    case_time: float | None = None  # [s] stop the case early (quick mode); None: whole case
    gif: bool = False
    quick: bool = False  # shortened preparation (QUICK_PROTOCOL)
    model: str = "stiff"  # a name in wbj.sim.config.CONFIGS
    engine: str = "pybullet"  # a name in wbj.sim.ENGINES


@dataclass(frozen=True)
class RunOutput:
    """What a job sends back: the result, its snapshot, and how it went."""

    spec: RunSpec
    result: SimResult
    snapshot: np.ndarray | None  # (H, W, 3) uint8
    snapshot_time: float | None  # [s] case time of the snapshot
    rerun_identical: bool | None  # fall re-run bitwise equal to the first run (None: no re-run)
    wall_time: float  # [s] spent on this job in its worker


def _protocol(case_time: float | None, quick: bool = False) -> Protocol:
    """The experiment protocol; quick mode shortens the preparation (test mode only)."""
    base = QUICK_PROTOCOL if quick else DEFAULT_PROTOCOL
    return dataclasses.replace(base, max_case_time=case_time)


def _case_time(spec: RunSpec) -> float:
    T = paper_case(spec.case).duration
    return T if spec.case_time is None else min(T, spec.case_time)


def _same_prefix(short: SimResult, full: SimResult) -> bool:
    n = len(short.t)
    return n <= len(full.t) and all(
        np.array_equal(getattr(short, k), getattr(full, k)[:n]) for k in ("actual", "q_a", "com")
    )


def run_one(spec: RunSpec) -> RunOutput:
    """Simulate one (case, controller) pair, write its result files, return its output.

    A top-level function of picklable arguments, so it runs under any start method (spawn too).
    """
    from wbj.simulation import run  # imported in the worker: PyBullet lives there only

    start = time.perf_counter()
    case = paper_case(spec.case)
    protocol = _protocol(spec.case_time, spec.quick)
    mid = 0.5 * _case_time(spec)
    sim_config = CONFIGS[spec.model]
    first = run(case, spec.controller, protocol=protocol, sim_config=sim_config,
                snapshot_times=(mid,), snapshot_size=SNAPSHOT_SIZE,
                engine=spec.engine)  # fmt: skip
    result = first.result
    snapshot, when, identical = first.snapshots.get(mid), mid, None
    if result.fell and result.fall_time is not None and result.fall_time < mid:
        when = float(result.fall_time)
        again = run(case, spec.controller, protocol=_protocol(max(when, 1e-3), spec.quick),
                    sim_config=sim_config, snapshot_times=(when,),
                    snapshot_size=SNAPSHOT_SIZE, engine=spec.engine)  # fmt: skip
        snapshot = again.snapshots.get(when)
        identical = _same_prefix(again.result, result)
    if snapshot is None:  # the run stopped before the snapshot time
        when = None
    result.to_csv(result_path(spec.results_dir, spec.case, spec.controller))
    save_snapshot(spec.results_dir, spec.case, spec.controller, snapshot, when, spec.case_time)
    if spec.gif:
        from wbj.figures.gif import GIF_SIZE, case_overlay, gif_times, write_gif

        frames = run(
            case,
            spec.controller,
            protocol=protocol,
            sim_config=sim_config,
            snapshot_times=gif_times(float(result.t[-1])),
            snapshot_size=GIF_SIZE,
            engine=spec.engine,
        )
        overlay = case_overlay(frames.result, highlight_leg=case.swing_leg)
        write_gif(Path(spec.figures_dir) / f"case{spec.case}_{spec.controller}.gif",
                  frames.snapshots, overlay=overlay)  # fmt: skip
    return RunOutput(spec, result, snapshot, when, identical, time.perf_counter() - start)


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
        "is marked **FELL** with its fall time and reason. Contact events (a stance foot below",
        "0.5 N, a swing foot touching down, each for at least 5 ms) never end the metrics; they",
        "are listed in their own column. `partial-ik` feeds back the COB, as the paper defines",
        "it; `partial-ik-com` is the COM-feedback variant, a fourth controller.", "",
        "| " + " | ".join(header.get(c, c) for c in cols) + " |",
        "|" + "|".join("---" for _ in cols) + "|",
    ]  # fmt: skip
    for _, row in table.iterrows():
        lines.append("| " + " | ".join(_fmt(row[c]) for c in cols) + " |")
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
def _cost(spec: RunSpec) -> float:
    """Rough wall time of a job [s]: case time, plus a fixed preparation; case 4 first."""
    return _case_time(spec) + 2.0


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
) -> list[SimResult]:
    """Run every (case, controller) pair, write results/ and figures/ under ``out``.

    Args:
        cases: paper case numbers (1..4).
        controllers: controller names (default :data:`REPRODUCED`).
        out: output folder; writes ``out/results/`` and ``out/figures/``.
        workers: processes (default ``os.cpu_count()``); 1 runs everything in this process.
        quick: short test mode: shortened preparation, each case stopped after
            :data:`QUICK_CASE_TIME` [s]. Not the paper's results.
        gif: also write an animated GIF per run (``figures/case{N}_{controller}.gif``).
        progress: show a tqdm progress bar (on stderr).
        model: the simulated robot, a name in :data:`wbj.sim.config.CONFIGS` (``"stiff"``, the
            default; ``"stiff-ball"``; ``"soft"``, the earlier compliant servo).
        engine: the physics engine, a name in :data:`wbj.sim.ENGINES` (``"pybullet"``, the
            default, or ``"mujoco"``).

    Returns:
        The results of the runs made, in (case, controller) order.

    Pairs not run this time whose results are already in ``out/results/`` (from an earlier run)
    are read back and kept in the summary and the figures, so that ``--case 2`` updates case 2
    without dropping the others; the summary says which rows were read back.
    Figures are drawn in the pool too, each case's as soon as its runs are done.
    """
    t0 = time.perf_counter()
    cases = tuple(dict.fromkeys(int(n) for n in cases))
    for n in cases:
        paper_case(n)  # validates
    controllers = tuple(dict.fromkeys(controller_name(c) for c in controllers))
    if model not in CONFIGS:
        raise ValueError(f"unknown model {model!r}; choose one of {tuple(CONFIGS)}")
    check_engine(engine)
    out = Path(out)
    results_dir, figures_dir = out / "results", out / "figures"
    for d in (results_dir, results_dir / "snapshots", figures_dir):
        d.mkdir(parents=True, exist_ok=True)
    case_time = QUICK_CASE_TIME if quick else None
    specs = [RunSpec(n, c, str(results_dir), str(figures_dir), case_time, gif, quick, model,
                     engine) for n in cases for c in controllers]  # fmt: skip
    order = sorted(specs, key=_cost, reverse=True)  # longest first (case 4)
    workers = max(1, min(workers or os.cpu_count() or 1, len(specs)))

    # pairs not run this time but on disk from an earlier run: kept in tables and figures
    views: dict[tuple[int, str], RunView] = {}
    earlier: list[SimResult] = []
    for n in CASES:
        for c in REPRODUCED:
            if (n, c) not in {(s.case, s.controller) for s in specs}:
                view = load_view(results_dir, n, c)
                if view is not None:
                    views[(n, c)] = view
                    earlier.append(view.result)

    from tqdm import tqdm

    outputs: dict[tuple[int, str], RunOutput] = {}
    waiting = {n: set(controllers) for n in cases}
    figures: list[FigureInfo] = []
    bar = tqdm(total=len(specs) + len(cases), desc="runs, then figures", unit="job",
               disable=not progress, file=sys.stderr)  # fmt: skip

    def done(o: RunOutput) -> int | None:
        """Record a finished run; returns its case number when all of the case's runs are in."""
        key = (o.spec.case, o.spec.controller)
        outputs[key] = o
        views[key] = RunView(o.result, commanded_path(o.spec.case, o.result, case_time),
                             o.snapshot, o.snapshot_time)  # fmt: skip
        bar.set_postfix_str(f"case{key[0]} {key[1]}")
        bar.update()
        waiting[key[0]].discard(key[1])
        return key[0] if not waiting[key[0]] else None

    def case_views(n: int) -> dict[tuple[int, str], RunView]:
        return {k: v for k, v in views.items() if k[0] == n}

    try:
        if workers == 1:
            for spec in order:
                n = done(run_one(spec))
                if n is not None:
                    figures += draw_case(n, case_views(n), str(figures_dir), str(results_dir))
                    bar.update()
            t_sim = time.perf_counter() - t0
        else:
            ctx = multiprocessing.get_context("spawn")
            with ctx.Pool(workers) as pool:
                jobs = []
                for o in pool.imap_unordered(run_one, order, chunksize=1):
                    n = done(o)
                    if n is not None:
                        args = (n, case_views(n), str(figures_dir), str(results_dir))
                        jobs.append(pool.apply_async(draw_case, args))
                t_sim = time.perf_counter() - t0
                table = _write_summary(specs, outputs, earlier, results_dir, quick, model,
                                       engine)  # fmt: skip
                for job in jobs:
                    figures += job.get()
                    bar.update()
    finally:
        bar.close()
    if workers == 1:
        table = _write_summary(specs, outputs, earlier, results_dir, quick, model, engine)
    wall = time.perf_counter() - t0

    ordered = [outputs[(s.case, s.controller)] for s in specs]
    _print_table(table)
    for o in ordered:
        if o.rerun_identical is False:
            print(
                f"warning: case{o.spec.case} {o.spec.controller}: the re-run for the fall "
                "snapshot differs from the first run (snapshot may not match the result)"
            )
    job_time = sum(o.wall_time for o in ordered)
    names = ", ".join(sorted(f.name for f in figures))
    print(f"figures: {names} -> {figures_dir}")
    print(
        f"wall time: {wall:.1f} s ({len(specs)} runs on {workers} worker(s), {job_time:.1f} s "
        f"of run time, all runs done at {t_sim:.1f} s)"
    )
    return [o.result for o in ordered]


def draw_case(
    case: int, views: dict[tuple[int, str], RunView], figures_dir: str, results_dir: str
) -> list[FigureInfo]:
    """Draw the paper figures of ``case`` from ``views`` (a pool job: picklable arguments)."""
    return paper_figures(views, figures_dir, results_dir, cases=(case,))


def _write_summary(
    specs: Sequence[RunSpec],
    outputs: dict[tuple[int, str], RunOutput],
    earlier: Sequence[SimResult],
    results_dir: Path,
    quick: bool,
    model: str = "stiff",
    engine: str = "pybullet",
) -> pd.DataFrame:
    """Write results/summary.csv and summary.md; returns the table."""
    results = [outputs[(s.case, s.controller)].result for s in specs]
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
    if earlier:
        mode += (
            " Rows for pairs not run this time were read back from the existing results/ "
            f"files: {', '.join(f'{r.case_name} {r.controller}' for r in earlier)}."
        )
    write_text(results_dir / "summary.md", summary_markdown(table, mode))
    runs = {(_case_number(r), r.controller): r for r in [*results, *earlier]}
    if all((n, c) in runs for n in (1, 2, 3, 4) for c in CONTROLLERS):
        own = model == "stiff" and engine == "pybullet" and not quick  # the ensemble's robot
        ensemble_dir = _ensemble_dir(results_dir)
        spreads = load_spreads(ensemble_dir) if own else None
        checks = claim_checks(runs, spreads)
        write_frame(results_dir / "claims.csv", claims_table(checks))
        header = (
            "# The paper's claims against this run\n\n"
            + mode
            + "\n\n"
            + _spread_note(spreads, checks, ensemble_dir)
        )
        write_text(results_dir / "claims.md", header + claims_markdown(checks))
    return table


def _ensemble_dir(results_dir: Path) -> Path:
    """Where the ensemble's spreads are read: ``results_dir`` if it holds an ``ensemble.csv``,
    else the checkout's committed ``results/`` (the ensemble is of the default robot, whatever
    ``--out`` a run writes to)."""
    own = Path(results_dir)
    return own if (own / "ensemble.csv").exists() else REPO_ROOT / "results"


def _spread_note(spreads, checks, results_dir: Path) -> str:
    """What the margin and spread columns are and where the spreads come from."""
    if spreads is None:
        return (
            "Margin: the default robot's difference between the controllers the rule compares, "
            "in the claim's unit. No ensemble spreads for this model (`results/ensemble.csv` is "
            "made for `stiff` only): the verdicts are the rules' alone.\n\n"
        )
    default = ensemble_defaults(results_dir)
    moved = [c.claim_id for c in checks
             if c.claim_id in default and abs(default[c.claim_id] - c.margin) > 0.01]  # fmt: skip
    note = (
        "Margin: the default robot's difference between the controllers the rule compares, in "
        "the claim's unit (mm; rad for rotation and involvement), positive where the paper's "
        "ranking holds. Spread: the largest change of that margin over the ensemble of "
        "plausible robots (ground spring ×0.5, ×3, ×10 with the damper ×√; servo bandwidth "
        "×0.5, ×2; friction 0.5; 11 mm ball feet), read from `results/ensemble.csv`, which "
        "`python -m wbj.experiments.ensemble` regenerates (`studies/ensemble.toml` on the study "
        "engine; this command never runs it). Where the ranking decides the verdict and "
        "|margin| <= spread, the verdict is **indistinguishable**: some plausible robot ranks "
        "the controllers the other way, or too close to call. A claim over every case is "
        "decided case by case."
    )
    if moved:
        note += (
            " The ensemble's own default-robot margin differs by more than 0.01 from this run's "
            f"for {', '.join(moved)} (the ensemble's rows give each run's own-window RMS, not "
            "the common window's; a larger gap means the ensemble is stale: regenerate it)."
        )
    return note + "\n\n"


def _case_number(r: SimResult) -> int:
    return int(r.case_name.removeprefix("case"))


def _order_key(r: SimResult) -> tuple[str, int]:
    order = {c: i for i, c in enumerate(ALL_CONTROLLERS)}
    return (r.case_name, order.get(r.controller, len(order)))


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m wbj reproduce [--case N] [--controller NAME] [--out DIR] ...``; returns 0."""
    parser = argparse.ArgumentParser(
        prog="python -m wbj reproduce",
        description="Run the paper's cases with every controller; write figures/ and results/.",
    )
    parser.add_argument("--case", type=int, action="append", choices=CASES,
                        help="paper case (repeatable; default all four)")  # fmt: skip
    parser.add_argument("--controller", action="append", choices=ALL_CONTROLLERS,
                        help="controller (repeatable; default the paper's three)")  # fmt: skip
    parser.add_argument(
        "--model",
        default="stiff",
        choices=tuple(CONFIGS),
        help="robot model (default: stiff; soft: the earlier compliant servo)",
    )
    parser.add_argument("--engine", default="pybullet", choices=ENGINES,
                        help="physics engine (default: pybullet)")  # fmt: skip
    parser.add_argument(
        "--out",
        default=str(REPO_ROOT),
        help="output folder for figures/ and results/ (default: the repo root)",
    )
    parser.add_argument(
        "--workers",
        type=int,
        default=os.cpu_count(),
        help="worker processes (default: the number of CPUs)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help=f"short test mode: each case stopped after {QUICK_CASE_TIME} s",
    )
    parser.add_argument("--gif", action="store_true", help="also write an animated GIF per run")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    reproduce(
        cases=tuple(args.case or CASES),
        controllers=tuple(args.controller or REPRODUCED),
        model=args.model,
        engine=args.engine,
        out=args.out,
        workers=args.workers,
        quick=args.quick,
        gif=args.gif,
        progress=not args.no_progress,
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
