"""How large a figure-8 can each controller track? ``python -m wbj sweep``.

The paper does not give the size of its trajectories: wbj reads case 1's off its figure and
chooses the others (:func:`wbj.cases.paper_case`). This sweep scales each paper case's figure-8
by a factor (``0.2 … 1.0`` of the paper-sized one; case 3, small for the leg, also ×2, ×3, ×4;
case 4, beyond the leg's reach at full size, shows where its joint limits take over), runs every
controller at every scale with the same gains and protocol, and reports which runs complete,
their RMS error, their fall times and how much of the run some joint spends near its limit: a
comparison of the controllers that does not depend on one chosen amplitude.

Writes ``results/sweep.csv``, ``results/sweep.md`` and ``figures/fig7_amplitude_sweep.{png,pdf}``.
The runs are a study on the engine (:mod:`wbj.experiments.study`): ``--scheduler``,
``--workers``, ``--store``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from wbj.cases import PAPER_CONTROLLERS
from wbj.cli.invoke import invoke
from wbj.cli.options import (
    Parser,
    add_cases,
    add_out,
    add_progress,
    add_workers,
    out_of,
    progress_of,
)
from wbj.experiments.study import Run, Study
from wbj.experiments.study.driver import add_driver_options, run_complete
from wbj.figures.io import save_figure, write_frame, write_text

SCALES = (0.2, 0.4, 0.6, 0.8, 1.0)
# Case 3's figure-8 read off the paper (4 x 2 cm) is small for the leg; it is also run larger, to
# the size at which its joints reach their limits (the paper's explanation for partial IK there).
EXTRA_SCALES = {3: (2.0, 3.0, 4.0)}
CASES = (1, 2, 3, 4)
# Case 1's quintic time scaling is a choice (the paper gives none): its peak acceleration is 3.3x a
# constant-rate figure-8's. The sweep also runs case 1 at a constant phase rate, every scale.
CONSTANT_RATE_CASES = (1,)
COLOURS = {"partial-ik": "tab:green", "centering": "tab:orange", "hybrid": "tab:blue"}


class SweepPoint(NamedTuple):
    """One run of the sweep."""

    case: int
    scale: float  # [-] fraction of the paper-sized figure-8
    rate: str  # the figure-8's phase rate: "quintic" (the paper cases) or "constant"
    controller: str
    rms: float  # [m] over the window before any fall
    fell: bool
    fall_time: float | None  # [s]
    duration: float  # [s] commanded
    near_limits: float  # [-] share of the samples with some joint within d_lim of a limit


def study(cases=CASES, scales=SCALES, controllers=PAPER_CONTROLLERS, protocol=None,
          extra=EXTRA_SCALES, constant_rate=CONSTANT_RATE_CASES) -> Study:  # fmt: skip
    """Every (case, scale, controller) as a study, and the cases of ``constant_rate`` also at a
    constant phase rate (the base scales); ``protocol``: Protocol fields replaced."""
    runs = [
        Run(target=n, controller=c, options={"scale": s}, protocol=protocol or {})
        for n in cases
        for s in (*scales, *extra.get(n, ()))
        for c in controllers
    ]
    runs += [
        Run(
            target=n,
            controller=c,
            options={"scale": s, "rate": "constant"},
            protocol=protocol or {},
        )
        for n in cases
        if n in constant_rate
        for s in scales
        for c in controllers
    ]
    return Study(tuple(runs), name="sweep")


def sweep(
    cases=CASES,
    scales=SCALES,
    controllers=PAPER_CONTROLLERS,
    protocol=None,
    workers=None,
    extra=EXTRA_SCALES,
    scheduler=None,
    store=None,
    constant_rate=CONSTANT_RATE_CASES,
    progress=True,
) -> list[SweepPoint]:
    """Run every (case, scale, controller) and return the points in (case, rate, scale,
    controller) order (``progress``: the study's bar)."""
    frame, _, _ = run_complete(study(cases, scales, controllers, protocol, extra, constant_rate),
                               store=store, scheduler=scheduler, workers=workers,
                               progress=progress)  # fmt: skip
    rates = frame["rate"] if "rate" in frame else pd.Series("quintic", index=frame.index)
    points = [
        SweepPoint(int(r.case.removeprefix("case")), float(r.scale),
                   "quintic" if pd.isna(rate) else str(rate), r.controller, float(r.rms_m),
                   bool(r.fell), None if pd.isna(r.fall_time_s) else float(r.fall_time_s),
                   float(r.duration_s), float(r.near_joint_limits))
        for r, rate in zip(frame.itertuples(), rates, strict=True)
    ]  # fmt: skip
    return sorted(points, key=lambda p: (p.case, p.rate != "quintic", p.scale,
                                         PAPER_CONTROLLERS.index(p.controller)))  # fmt: skip


def table(points: list[SweepPoint]) -> pd.DataFrame:
    """The sweep as a table, one row per run."""
    return pd.DataFrame(
        {
            "case": [p.case for p in points],
            "rate": [p.rate for p in points],
            "scale": [p.scale for p in points],
            "controller": [p.controller for p in points],
            "rms_m": [p.rms for p in points],
            "fell": [p.fell for p in points],
            "fall_time_s": [p.fall_time for p in points],
            "near_joint_limits": [p.near_limits for p in points],
        }
    )


def figure(points: list[SweepPoint]):
    """RMS error against scale per case and controller; a fall is an open marker at its time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = sorted({(p.case, p.rate) for p in points}, key=lambda k: (k[0], k[1] != "quintic"))
    fig, axes = plt.subplots(2, len(panels), figsize=(4 * len(panels), 6), squeeze=False)
    for col, (n, rate) in enumerate(panels):
        for controller in PAPER_CONTROLLERS:
            pts = [
                p for p in points if (p.case, p.rate) == (n, rate) and p.controller == controller
            ]
            s = np.array([p.scale for p in pts])
            rms = np.array([p.rms for p in pts]) * 1000
            fell = np.array([p.fell for p in pts])
            frac = np.array([(p.fall_time or p.duration) / p.duration for p in pts])
            colour = COLOURS[controller]
            ax = axes[0, col]
            ax.plot(s, rms, "-", color=colour, label=controller)
            ax.plot(s[~fell], rms[~fell], "o", color=colour)
            ax.plot(s[fell], rms[fell], "x", color=colour, markersize=8)
            ax = axes[1, col]
            ax.plot(s, frac, "-", color=colour, label=controller)
            ax.plot(s[~fell], frac[~fell], "o", color=colour)
            ax.plot(s[fell], frac[fell], "x", color=colour, markersize=8)
        axes[0, col].set_title(f"case {n}" + ("" if rate == "quintic" else f", {rate} rate"))
        axes[0, col].set_yscale("log")  # centering is 10-100x the others: log shows all three
        axes[0, col].set_ylabel("RMS error [mm]")
        axes[1, col].set_ylabel("fraction run before a fall")
        axes[1, col].set_ylim(0, 1.05)
        for row in range(2):
            axes[row, col].set_xlabel("figure-8 size / paper-sized figure-8")
            axes[row, col].grid(alpha=0.3)
    axes[0, 0].legend(title="o completed, x fell", fontsize=8)
    fig.suptitle(
        "Fig. 7 — every controller at every size: RMS over the whole run, or before a fall"
    )
    fig.tight_layout()
    return fig


def write(points: list[SweepPoint], out: Path) -> list[Path]:
    """Write the table and the figure under ``out`` (whole files only)."""
    df = table(points)
    results = out / "results"
    paths = [
        write_frame(results / "sweep.csv", df),
        write_text(results / "sweep.md", df.to_markdown(index=False, floatfmt=".4g") + "\n"),
    ]
    return paths + save_figure(figure(points), out / "figures" / "fig7_amplitude_sweep")


DESCRIPTION = (
    "Every controller on the paper's cases at 0.2-1.0 of their size (case 3 up to 4x, case 1 "
    "also at a constant rate): OUT/results/sweep.csv, sweep.md and figure 7."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``wbj sweep``."""
    add_cases(parser, CASES)
    add_out(parser)
    add_workers(parser, what="LocalCluster worker processes")
    parser.add_argument("--quick", action="store_true", help="short runs (test mode)")
    add_driver_options(parser)
    add_progress(parser)


def main(argv: list[str] | None = None) -> int:
    """``python -m wbj sweep [--case N] [--out DIR] [--workers N] [--quick] ...``."""
    parser = Parser(prog="python -m wbj sweep", description=DESCRIPTION)
    add_arguments(parser)
    return invoke(parser, run, argv)


def run(args: argparse.Namespace) -> int:
    """Run ``wbj sweep`` with the parsed ``args``; returns 0."""
    protocol = {"max_case_time": 0.3} if args.quick else {}
    scales = (0.5, 1.0) if args.quick else SCALES
    start = time.perf_counter()
    extra = {} if args.quick else EXTRA_SCALES
    points = sweep(tuple(args.cases or CASES), scales, protocol=protocol, workers=args.workers,
                   extra=extra, scheduler=args.scheduler, store=args.store,
                   progress=progress_of(args))  # fmt: skip
    for path in write(points, out_of(args)):
        print(f"wrote {path}")
    print(table(points).to_string(index=False))
    print(f"sweep took {time.perf_counter() - start:.1f} s")
    return 0
