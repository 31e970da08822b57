"""The crawl on taller blocks: success over many seeds, per controller (issue 15, item 2;
``results/walk_blocks.*``), run as a study on the study engine (:mod:`wbj.experiments.study`).

``python -m wbj walk --blocks [--speed V] [--max-height H] [--seeds N] [--rough-steps S] [--quick]``

Every controller of :data:`CONTROLLERS` walks :data:`STEPS` steps (the plain option, the
default gait, or with ``--speed V`` [m/s] the gait of
:func:`wbj.locomotion.gait.gait_for_speed`) on the rough terrain of seeds ``0 .. N-1`` with
block tops uniform in ``0 .. H`` [m] (default :data:`MAX_HEIGHT`, twice the walk table's
2.5 cm). Success = every step asked and no fall (:attr:`wbj.locomotion.walk.WalkResult.success`).
The table gives the successes per controller and, for each failure, the step it stopped at and
why.

The walks are runs of the kind ``"walk-blocks"`` (registered here): a crawl with the options
``steps``, ``max_height`` [m] and ``option``; with a speed, of the speed study's kind
``"walk-speed"`` (:mod:`wbj.experiments.walk_speed`), and the outputs are
``results/walk_blocks_<V in cm/s>cm_s.*`` (``walk_blocks_2cm_s.*`` for 0.02 m/s).
``--quick`` (the CI test) runs two seeds of two steps with two controllers.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from wbj.experiments.study import Kind, Outcome, Run, Study, register_kind
from wbj.experiments.study.driver import run_complete
from wbj.experiments.study.walk_kind import walk_row

__all__ = [
    "CONTROLLERS",
    "KIND",
    "MAX_HEIGHT",
    "SEEDS",
    "STEPS",
    "blocks_study",
    "check_blocks_run",
    "main",
    "output_name",
    "run_blocks_walk",
    "success_table",
]

MAX_HEIGHT = 0.05  # [m] the blocks' highest top: 28 % of the 17.7 cm leg, twice the table's
SEEDS = 20  # [-] terrains per controller: the "18 of 20 seeds"
STEPS = 12  # [-] steps per walk, as the walk table's rough walks
CONTROLLERS: tuple[str, ...] = ("partial-ik", "hybrid", "task-priority")
"""The paper's partial IK and hybrid (centering falls on 2.5 cm blocks already: results/walk.md)
and the strongest controller beyond the paper."""


def check_blocks_run(run: Run) -> None:
    """Rough terrain, steps >= 1, a block height in [0, 0.1] m, a known walk option."""
    from wbj.locomotion.step import OPTIONS

    if run.target != "rough":
        raise ValueError(f"a blocks walk is on the rough terrain, got {run.target!r}")
    if run.option("steps") < 1:
        raise ValueError(f"steps must be >= 1, got {run.option('steps')}")
    if not (0.0 <= run.option("max_height") <= 0.1):
        raise ValueError(f"max_height must be in [0, 0.1] m, got {run.option('max_height')}")
    if run.option("option") not in OPTIONS:
        raise ValueError(f"unknown walk option {run.option('option')!r}; choose one of {OPTIONS}")


def blocks_cost(run: Run) -> float:
    """Relative wall time: the steps asked."""
    return float(run.option("steps"))


def run_blocks_walk(run: Run) -> Outcome:
    """One crawl on the run's blocks; the columns of ``results/walk.csv``."""
    from wbj.locomotion.walk import walk

    result = walk("rough", run.seed, run.option("steps"), run.controller, run.option("option"),
                  gains=run.controller_gains(), sim_config=run.sim_config(),
                  max_height=run.option("max_height"), engine=run.engine)  # fmt: skip
    return Outcome(walk_row(result))


KIND = register_kind(
    Kind(
        name="walk-blocks",
        run="wbj.experiments.walk_blocks:run_blocks_walk",
        options={"steps": STEPS, "max_height": MAX_HEIGHT, "option": "plain"},
        check="wbj.experiments.walk_blocks:check_blocks_run",
        cost="wbj.experiments.walk_blocks:blocks_cost",
    )
)


def blocks_study(
    controllers: Sequence[str] = CONTROLLERS,
    seeds: int = SEEDS,
    steps: int = STEPS,
    max_height: float = MAX_HEIGHT,
    speed: float | None = None,
) -> Study:
    """The runs: every controller on the blocks of seeds ``0 .. seeds-1``, at the default gait
    (kind ``walk-blocks``) or at ``speed`` [m/s] (kind ``walk-speed``)."""
    if seeds < 1:
        raise ValueError(f"seeds must be >= 1, got {seeds}")
    if speed is None:
        kind = "walk-blocks"
        opts = {"steps": int(steps), "max_height": float(max_height), "option": "plain"}
    else:
        import wbj.experiments.walk_speed  # noqa: F401  (registers the kind "walk-speed")

        kind = "walk-speed"
        opts = {"steps": int(steps), "max_height": float(max_height), "speed": float(speed)}
    runs = [
        Run(kind=kind, target="rough", controller=c, seed=s, options=opts)
        for c in controllers
        for s in range(seeds)
    ]
    return Study(tuple(runs), name="walk_blocks")


def success_table(frame: pd.DataFrame) -> pd.DataFrame:
    """Per controller: walks, successes, falls, the failed seeds with the step each stopped at
    and why, the median speed [m/s] and the largest stance slip [m] of the successes."""
    rows = []
    for controller, g in frame.groupby("controller", sort=True):
        ok = g["success"].astype(bool)
        failed = g[~ok].sort_values("seed")
        rows.append({
            "controller": controller, "walks": len(g), "successes": int(ok.sum()),
            "falls": int(g["fell"].astype(bool).sum()),
            "failures": "; ".join(
                f"seed {int(r.seed)}: step {int(r.steps_completed) + 1}, {r.cause or 'no fall'}"
                for r in failed.itertuples()
            ),
            "median_speed_m_s": float(g.loc[ok, "speed_m_s"].median()) if ok.any()
            else float("nan"),
            "max_stance_slip_m": float(g.loc[ok, "max_stance_slip_m"].max()) if ok.any()
            else float("nan"),
        })  # fmt: skip
    return pd.DataFrame(rows)


def output_name(speed: float | None) -> str:
    """The outputs' base name: ``walk_blocks``, or ``walk_blocks_<V>cm_s`` at ``speed`` [m/s]."""
    return "walk_blocks" if speed is None else f"walk_blocks_{100 * speed:g}cm_s"


def _markdown(table: pd.DataFrame, max_height: float, seeds: int, steps: int, wall: float,
              workers: int, speed: float | None = None) -> str:  # fmt: skip
    if speed is None:
        command, kind, gait = "--blocks", "walk-blocks", "the default gait (1.25 cm/s)"
    else:
        command, kind = f"--blocks --speed {speed:g}", "walk-speed"
        gait = f"the gait for {100 * speed:g} cm/s (`gait_for_speed`)"
    lines = [
        f"# The crawl on {100 * max_height:g} cm blocks"
        + ("" if speed is None else f" at {100 * speed:g} cm/s"),
        "",
        f"Generated by `python -m wbj walk {command}` (a study on the study engine, kind "
        f"`{kind}`). The rough terrain with block tops uniform in "
        f"0–{100 * max_height:g} cm, seeds 0–{seeds - 1}, {steps} steps each, the plain option, "
        f"{gait}; one set of gains and one simulator setting for every "
        "controller. Success = every step asked, no fall.",
        "",
        f"- Wall time: {wall:.0f} s on {workers} worker processes (2 cores).",
        "",
        "| controller | success | falls | median speed [m/s] | max stance slip of the successes "
        "[mm] | failures (seed: the step it stopped at, why) |",
        "|---|---|---|---|---|---|",
    ]
    for r in table.itertuples():
        lines.append(
            f"| {r.controller} | {r.successes}/{r.walks} | {r.falls} | "
            f"{r.median_speed_m_s:.4f} | {1000 * r.max_stance_slip_m:.1f} | {r.failures or '-'} |"
        )
    return "\n".join(lines) + "\n"


def main(
    out: Path,
    quick: bool = False,
    workers: int | None = None,
    store: Path | None = None,
    scheduler: str | None = None,
    seeds: int = SEEDS,
    steps: int = STEPS,
    max_height: float = MAX_HEIGHT,
    speed: float | None = None,
    progress: bool = False,
) -> int:
    """Run the blocks study and write ``OUT/results/walk_blocks.{csv,md}`` (at ``speed`` [m/s]:
    :func:`output_name`); the last line printed is ``walks=N success=K wall_s=S``. ``store``:
    keep the walks there (default: a temporary store, as every driver's); a failed walk raises
    ``RuntimeError`` naming it."""
    from wbj.figures.io import write_frame, write_text

    if quick:
        study = blocks_study(("hybrid", "task-priority"), seeds=2, steps=2,
                             max_height=max_height, speed=speed)  # fmt: skip
        seeds, steps = 2, 2
    else:
        study = blocks_study(seeds=seeds, steps=steps, max_height=max_height, speed=speed)
    start = time.perf_counter()
    frame, _, _ = run_complete(study, store=store, scheduler=scheduler, workers=workers,
                               progress=progress)  # fmt: skip
    wall = time.perf_counter() - start
    table = success_table(frame)
    results, name = out / "results", output_name(speed)
    write_frame(results / f"{name}.csv", frame)
    write_text(
        results / f"{name}.md",
        _markdown(table, max_height, seeds, steps, wall, workers or 2, speed),
    )
    print(f"wrote {results / f'{name}.csv'} and {name}.md")
    print(
        f"walks={len(frame)} success={int(frame['success'].astype(bool).sum())} wall_s={wall:.0f}"
    )
    return 0
