"""Where each controller gives out: crawl success against commanded speed (figure 12,
``results/walk_speed.*``), run as a study on the study engine (:mod:`wbj.experiments.study`).

``python -m wbj walk --speed-study [--quick] [--workers N] [--store DIR]``

For every controller of :data:`~wbj.locomotion.walk.WALK_CONTROLLERS`, every speed of
:data:`SPEEDS` (1-8 cm/s, the gait of :func:`wbj.locomotion.gait.gait_for_speed`) and two
terrains: flat ground (one walk: it has no seed, the walk is deterministic) and 5 cm blocks
(:data:`ROUGH_SEEDS` seeds, block tops uniform in 0-5 cm). Each walk asks :data:`STEPS` steps
(two gait cycles: on the blocks every foot has stepped onto them by then at >= 2 cm/s); success
= every step, no fall, and a measured speed of at least :data:`SPEED_SHARE` of the command (a
walk that steps in place is no success). The *sustained speed* of a controller on a terrain
is the fastest speed of the grid up to which every speed has at least :data:`SUSTAIN_RATE`
success.

The walks are runs of the kind ``"walk-speed"`` (registered here): a crawl with the options
``steps``, ``speed`` [m/s] and ``max_height`` [m]. ``--quick`` (the CI test) runs two speeds,
two steps, flat ground, two controllers.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from wbj.experiments.study import Kind, Outcome, Run, Study, register_kind
from wbj.experiments.study.driver import run_complete
from wbj.experiments.study.walk_kind import walk_row

__all__ = [
    "KIND",
    "ROUGH_HEIGHT",
    "ROUGH_SEEDS",
    "SPEEDS",
    "SPEED_SHARE",
    "STEPS",
    "SUSTAIN_RATE",
    "check_speed_run",
    "run_speed_walk",
    "speed_study",
    "success_table",
    "sustained_speeds",
]

SPEEDS: tuple[float, ...] = (0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.08)  # [m/s] 1-8 cm/s
# 1 cm/s apart up to 6 cm/s, where the crawls give out (between 3 and 5 cm/s: the first grid,
# without 3 and 5, made an 8-step walk's edge at 4 cm/s look like a 2 cm/s gap between
# controllers), then 8; the grid refines by adding speeds, the study engine computing only the
# runs it does not have
ROUGH_HEIGHT = 0.05  # [m] the blocks' highest top
ROUGH_SEEDS = 5  # [-] block terrains per (controller, speed): a success rate in steps of 20 %
STEPS = 8  # [-] steps per walk
SUSTAIN_RATE = 0.9  # [-] success rate a sustained speed needs (5 seeds: all 5)
SPEED_SHARE = 0.5  # [-] a successful walk makes at least this share of the commanded speed
TERRAIN_LABELS = {"flat": "flat ground", "rough": "5 cm blocks"}


def check_speed_run(run: Run) -> None:
    """A known terrain, steps >= 1, a speed of the gait's range (the run's robot's, scaled:
    :attr:`wbj.locomotion.scale.CrawlScale.speeds`), a block height for rough (LittleDog's
    10 cm at most; another robot's terrain checks its own limit)."""
    from wbj.locomotion.scale import crawl_scale

    if run.target not in ("flat", "rough"):
        raise ValueError(f"unknown terrain {run.target!r} of a speed walk; 'flat' or 'rough'")
    if run.option("steps") < 1:
        raise ValueError(f"steps must be >= 1, got {run.option('steps')}")
    speed = run.option("speed")
    max_speed = crawl_scale(run.robot_model()).speeds.max_speed  # [m/s]
    if not (math.isfinite(speed) and 0 < speed <= max_speed):
        raise ValueError(f"speed must be in (0, {max_speed:.4g}] m/s, got {speed}")
    if not run.robot and not (0 <= run.option("max_height") <= 0.1):
        raise ValueError(f"max_height must be in [0, 0.1] m, got {run.option('max_height')}")


def speed_cost(run: Run) -> float:
    """Relative wall time: robot time grows as 1 / speed."""
    return run.option("steps") / run.option("speed")


def run_speed_walk(run: Run) -> Outcome:
    """One crawl at the run's speed; the columns of ``results/walk.csv`` plus the gait's."""
    from wbj.locomotion.walk import walk

    height = run.option("max_height") if run.target == "rough" else None
    result = walk(run.target, run.seed, run.option("steps"), run.controller,
                  gains=run.controller_gains(), sim_config=run.sim_config(),
                  speed=run.option("speed"), max_height=height, engine=run.engine,
                  robot=run.robot_model(), replica=run.run_protocol().replica)  # fmt: skip
    row = walk_row(result)
    landed = result.landed_loads()
    row["min_landed_load_n"] = float(landed.min()) if len(landed) else float("nan")
    return Outcome(row)


KIND = register_kind(
    Kind(
        name="walk-speed",
        run="wbj.experiments.walk_speed:run_speed_walk",
        options={"steps": STEPS, "speed": 0.01, "max_height": ROUGH_HEIGHT},
        check="wbj.experiments.walk_speed:check_speed_run",
        cost="wbj.experiments.walk_speed:speed_cost",
        robots=True,  # another robot walks the crawl scaled to it, at its own speed
    )
)


def speed_study(
    controllers: Sequence[str],
    speeds: Sequence[float] = SPEEDS,
    seeds: int = ROUGH_SEEDS,
    steps: int = STEPS,
    terrains: Sequence[str] = ("flat", "rough"),
) -> Study:
    """The runs: one flat walk and ``seeds`` block walks per controller and speed."""
    runs = []
    for terrain in terrains:
        for seed in range(1 if terrain == "flat" else seeds):
            for controller in controllers:
                for v in speeds:
                    opts = {"steps": steps, "speed": float(v), "max_height": ROUGH_HEIGHT}
                    runs.append(Run(kind="walk-speed", target=terrain, controller=controller,
                                    seed=seed, options=opts))  # fmt: skip
    return Study(tuple(runs), name="walk_speed")


def success_table(frame):
    """Per terrain, controller and speed: walks, successes, rate, falls, median measured speed,
    median smallest load of a just-landed foot at a shift start."""
    import pandas as pd

    rows = []
    for (terrain, controller, speed), g in frame.groupby(["case", "controller", "speed"]):
        done = g["success"].astype(bool)
        ok = done & (g["speed_m_s"] >= SPEED_SHARE * float(speed))
        rows.append({
            "terrain": terrain, "controller": controller, "speed_cmd_m_s": float(speed),
            "walks": len(g), "completed": int(done.sum()), "successes": int(ok.sum()),
            "success_rate": float(ok.mean()),
            "falls": int(g["fell"].astype(bool).sum()),
            "median_speed_m_s": float(np.median(g["speed_m_s"])),
            "median_min_landed_load_n": float(np.nanmedian(g["min_landed_load_n"]))
            if g["min_landed_load_n"].notna().any() else float("nan"),
            "causes": "; ".join(sorted({c for c in g["cause"] if isinstance(c, str) and c})),
        })  # fmt: skip
    return pd.DataFrame(rows)


def sustained_speeds(table) -> dict[tuple[str, str], float]:
    """``{(terrain, controller): speed}`` [m/s]: the fastest speed of the grid up to which every
    speed has at least :data:`SUSTAIN_RATE` success (0 if the slowest fails)."""
    out = {}
    for (terrain, controller), g in table.groupby(["terrain", "controller"]):
        best = 0.0
        for _, row in g.sort_values("speed_cmd_m_s").iterrows():
            if row["success_rate"] < SUSTAIN_RATE - 1e-12:
                break
            best = float(row["speed_cmd_m_s"])
        out[(terrain, controller)] = best
    return out


def _markdown(
    table, sustained, wall_s: float, workers: int, seeds: int, steps: int, notes: str = ""
) -> str:
    lines = [
        "# Crawl success against commanded speed",
        "",
        "Generated by `python -m wbj walk --speed-study` (a study on the study engine, kind "
        "`walk-speed`). One gait rule for every controller (`wbj.locomotion.gait.gait_for_speed`:"
        " stride 8 cm up to 2 cm/s, 10 cm from 4 cm/s, every duration of the default gait scaled"
        " so that the walk's n steps from a stand, as the walk runs them (the swing ends at"
        " touchdown, the load transfer once the foot is loaded), take the planned COM travel on"
        " the planner's footholds over V); one set of gains.",
        "",
        f"- Walks of {steps} steps; success = every step, no fall, and a measured speed of at "
        f"least {SPEED_SHARE:.0%} of the command (`completed`: the first two alone). Flat ground: "
        f"one walk per "
        f"point (the flat walk has no seed: it is deterministic, its rate is 0 or 1). 5 cm blocks"
        f": {seeds} seeds per point (a rate in steps of {100 / seeds:.0f} %).",
        f"- Sustained speed: the fastest speed up to which every speed has >= "
        f"{SUSTAIN_RATE:.0%} success.",
        f"- Wall time: {wall_s:.0f} s on {workers} worker processes (2 cores, shared).",
        *([f"- {notes}"] if notes else []),
        "",
        "| terrain | controller | sustained speed [m/s] |",
        "|---|---|---|",
    ]
    for (terrain, controller), v in sorted(sustained.items()):
        lines.append(f"| {TERRAIN_LABELS.get(terrain, terrain)} | {controller} | {v:.2f} |")
    lines += [
        "",
        "| terrain | controller | speed cmd [m/s] | success | completed | falls | median speed "
        "[m/s] | median min load of the landed foot [N] | causes |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for _, r in table.sort_values(["terrain", "controller", "speed_cmd_m_s"]).iterrows():
        lines.append(
            f"| {TERRAIN_LABELS.get(r.terrain, r.terrain)} | {r.controller} | "
            f"{r.speed_cmd_m_s:.2f} | {r.successes}/{r.walks} | {r.completed}/{r.walks} | "
            f"{r.falls} | "
            f"{r.median_speed_m_s:.4f} | {r.median_min_landed_load_n:.2f} | {r.causes or '-'} |"
        )
    return "\n".join(lines) + "\n"


def main(
    out: Path,
    quick: bool = False,
    workers: int | None = None,
    store: Path | None = None,
    figure: bool = True,
    scheduler: str | None = None,
    progress: bool = False,
) -> int:
    """Run the speed study and write ``OUT/results/walk_speed.{csv,md}`` and
    ``OUT/figures/fig12_speed.{png,pdf}``; the last line printed is
    ``runs=N success=K wall_s=S``."""
    import time

    from wbj.figures.io import write_frame, write_text
    from wbj.locomotion.walk import WALK_CONTROLLERS

    if quick:
        study = speed_study(("hybrid", "partial-ik"), (0.02, 0.06), seeds=1, steps=2,
                            terrains=("flat",))  # fmt: skip
        seeds, steps = 1, 2
    else:
        study = speed_study(WALK_CONTROLLERS)
        seeds, steps = ROUGH_SEEDS, STEPS
    store = store or out / "results" / "walk_speed_store"  # kept: a re-run resumes
    start = time.perf_counter()
    frame, _, _ = run_complete(study, store=store, scheduler=scheduler, workers=workers,
                               progress=progress)  # fmt: skip
    wall = time.perf_counter() - start
    table = success_table(frame)
    sustained = sustained_speeds(table)
    results = out / "results"
    write_frame(results / "walk_speed.csv", table)
    n_workers = workers or 2
    write_text(
        results / "walk_speed.md", _markdown(table, sustained, wall, n_workers, seeds, steps)
    )
    print(f"wrote {results / 'walk_speed.csv'} and walk_speed.md")
    if figure:
        from wbj.figures.speed import speed_figure

        paths = speed_figure(table, sustained, out / "figures" / "fig12_speed")
        print("wrote " + ", ".join(str(p) for p in paths))
    print(f"runs={len(frame)} success={int(frame['success'].astype(bool).sum())} wall_s={wall:.0f}")
    return 0
