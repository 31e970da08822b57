"""What the results are sensitive to: ``python -m wbj sensitivity``.

One parameter of the default model at a time, the same for every controller, on case 1 (four
feet) and case 2 (three feet) at the paper's size, plus the three-foot stance held still for the
feedback gain. Writes ``results/sensitivity.csv`` and ``results/sensitivity.md``.

Variations: the task feedback gain ``K`` (COM, swing, rotation); the servo torque limit (×0.5,
and the soft variant's 0.68/0.68/1.0 N m); the position servo's bandwidth (×0.5, ×2); the ground
spring (×0.5, ×2, the damper by √ to keep its damping ratio); foot friction; the 11 mm ball
feet; the whole soft-servo model; the servo command's anti-windup off.

The runs are a study on the engine (:mod:`wbj.experiments.study`): ``--scheduler``,
``--workers``, ``--store``.
"""

from __future__ import annotations

import argparse
import time
from typing import NamedTuple

import numpy as np
import pandas as pd

from wbj.cases import PAPER_CONTROLLERS, Case, paper_case
from wbj.cli.invoke import invoke
from wbj.cli.options import (
    Parser,
    add_out,
    add_progress,
    add_workers,
    out_of,
    progress_of,
)
from wbj.experiments.study import Run, Study
from wbj.experiments.study.driver import add_driver_options, run_complete
from wbj.figures.io import write_frame, write_text
from wbj.model import SOFT_TORQUE_LIMIT, TORQUE_LIMIT
from wbj.sim.config import DEFAULT_CONFIG, SOFT_SERVO_CONFIG


class Variation(NamedTuple):
    """One change from the defaults."""

    name: str
    gains: dict  # ControllerGains fields to replace
    sim: dict  # SimConfig fields to replace
    protocol: dict | None = None  # Protocol fields to replace


def variations() -> list[Variation]:
    """The one-at-a-time variations, the defaults first."""
    cfg = DEFAULT_CONFIG
    out = [Variation("defaults", {}, {})]
    for k in (1.0, 4.0, 8.0):
        out.append(Variation(f"K = {k:g} 1/s", {"K_com": k, "K_swing": k, "K_rot": k}, {}))
    out.append(Variation("torque limit ×0.5", {}, {"torque_limit": tuple(TORQUE_LIMIT * 0.5)}))
    out.append(
        Variation("torque limit 0.68/0.68/1.0 N m", {}, {"torque_limit": tuple(SOFT_TORQUE_LIMIT)})
    )
    for f in (0.5, 2.0):
        out.append(
            Variation(f"servo bandwidth ×{f:g}", {}, {"servo_bandwidth": cfg.servo_bandwidth * f})
        )
    for f in (0.5, 2.0):
        ground = {
            "contact_stiffness": cfg.contact_stiffness * f,
            "contact_damping": cfg.contact_damping * f**0.5,
        }
        out.append(Variation(f"ground spring ×{f:g}", {}, ground))
    out.append(Variation("friction 0.4", {}, {"ground_friction": 0.4}))
    out.append(Variation("11 mm ball feet", {}, {"foot": "ball"}))
    soft = {
        name: getattr(SOFT_SERVO_CONFIG, name)
        for name in ("servo", "servo_stiffness", "servo_damping", "torque_limit", "foot")
    }
    out.append(Variation("soft servo model", {}, soft))
    out.append(Variation("no anti-windup", {}, {}, {"anti_windup": False}))
    return out


def hold_case() -> Case:
    """Case 2's stance held still for 3 s after the lift (the study's custom case ``hold3``)."""
    base = paper_case(2)
    return Case("hold3", base.stance, "com", _Still(), 3.0)


class _Still:
    """A zero displacement ``f(t) = 0`` [m] (the COM held where it starts)."""

    def __call__(self, t: float) -> np.ndarray:
        return np.zeros(3)


RUNS: dict[str, int | str] = {"case1 x1": 1, "case2 x1": 2, "stand on 3 feet": "hold3"}
"""The three runs of every variation: the table's label -> the study's case."""


def study() -> Study:
    """Every variation × (case 1, case 2, standing on three feet) × the paper's controllers."""
    runs = [
        Run(target=target, controller=c, gains=v.gains, sim=v.sim, protocol=v.protocol or {},
            labels={"variation": v.name, "run": label})
        for v in variations() for label, target in RUNS.items() for c in PAPER_CONTROLLERS
    ]  # fmt: skip
    return Study(tuple(runs), name="sensitivity")


def run(workers: int | None = None, scheduler: str | None = None, store=None,
        progress: bool = True) -> pd.DataFrame:  # fmt: skip
    """The table of :func:`study`: one row per run (``progress``: the study's bar)."""
    frame, _, _ = run_complete(study(), store=store, scheduler=scheduler, workers=workers,
                               progress=progress)  # fmt: skip
    peak = frame[["peak_torque_hip_roll", "peak_torque_hip_pitch", "peak_torque_knee"]]
    return pd.DataFrame({
        "variation": frame.variation, "run": frame.run, "controller": frame.controller,
        "rms_m": frame.rms_m, "fell": frame.fell, "fall_time_s": frame.fall_time_s,
        "slip_m": frame.max_stance_slip_m, "peak_torque_ratio": peak.max(axis=1),
        "contact_events": frame.n_contact_events,
    })  # fmt: skip


def markdown(df: pd.DataFrame) -> str:
    """One row per variation and run: each controller's outcome."""
    names = PAPER_CONTROLLERS
    lines = ["| variation | run | " + " | ".join(names) + " |", "|---|---|" + "---|" * 3]
    for (var, label), group in df.groupby(["variation", "run"], sort=False):
        cells = []
        for c in names:
            row = group[group.controller == c].iloc[0]
            fell = f"fell {row.fall_time_s:.2f} s" if row.fell else "completed"
            cells.append(f"{1000 * row.rms_m:.1f} mm, {fell}, τ {row.peak_torque_ratio:.2f}")
        lines.append(f"| {var} | {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


DESCRIPTION = (
    "Cases 1 and 2 with one model parameter changed at a time (gains, servos, friction): "
    "OUT/results/sensitivity.csv and sensitivity.md."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``wbj sensitivity``."""
    add_out(parser, "results/")
    add_workers(parser, what="LocalCluster worker processes")
    add_driver_options(parser)
    add_progress(parser)


def main(argv: list[str] | None = None) -> int:
    """``python -m wbj sensitivity [--out DIR] [--workers N] ...``."""
    parser = Parser(prog="python -m wbj sensitivity", description=DESCRIPTION)
    add_arguments(parser)
    return invoke(parser, run_command, argv)


def run_command(args: argparse.Namespace) -> int:
    """Run ``wbj sensitivity`` with the parsed ``args``; returns 0."""
    start = time.perf_counter()
    df = run(args.workers, args.scheduler, args.store, progress_of(args))
    results = out_of(args) / "results"
    write_frame(results / "sensitivity.csv", df)
    header = (
        "# Sensitivity to one parameter at a time\n\n"
        "Generated by `python -m wbj sensitivity`. Each cell: RMS tracking error (over the "
        "whole run, or before a fall), whether the run fell, and the peak |τ|/τ_max over all "
        "joints. 'stand on 3 feet' holds the COM still over the support triangle for 3 s after "
        "the lift.\n\n"
    )
    write_text(results / "sensitivity.md", header + markdown(df))
    print(markdown(df))
    print(f"sensitivity took {time.perf_counter() - start:.1f} s")
    return 0
