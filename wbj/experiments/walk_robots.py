"""The crawl on other robots: ``results/robots/<name>/walk.*`` (``python -m wbj walk --batch
--robot NAME [--engine mujoco]``).

Every controller of :data:`~wbj.locomotion.walk.WALK_CONTROLLERS`, option ``plain``, on flat
ground (:data:`FLAT_STEPS` steps) and over :data:`ROUGH_SEEDS` seeded rough terrains
(:data:`ROUGH_STEPS` steps each) whose block tops reach 25 % of the robot's leg, every number of
the crawl scaled to the robot (:mod:`wbj.locomotion.scale`). The walks are a study on the engine
(kind ``"walk"``, the robot the runs' ``Run.robot``, as a case study's), as ``walk --batch``;
``walk.csv`` holds one row per walk (success, cause of failure, distance, fall time),
``walk.md`` the success share per controller.
PyBullet's tables go to ``results/robots/<name>/``, MuJoCo's to ``results/robots/<name>/mujoco/``.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

__all__ = [
    "FLAT_STEPS",
    "ROUGH_SEEDS",
    "ROUGH_STEPS",
    "RobotWalk",
    "crawl_rows",
    "crawl_section",
    "robot_folder",
    "robot_specs",
    "run_robot_walks",
    "success_table",
    "write_robot_tables",
]

FLAT_STEPS = 12  # [-] steps of the flat walk (issue 28)
ROUGH_STEPS = 12  # [-] steps per rough walk: three gait cycles
ROUGH_SEEDS = 20  # [-] rough terrains per controller
OPTION = "plain"  # the walk option of the table
COLUMNS = ("steps_completed", "success", "fell", "cause", "distance_m", "duration_s",
           "fall_time_s", "speed_m_s", "max_stance_slip_m", "min_margin_m",
           "max_touchdown_error_m")  # fmt: skip


@dataclass(frozen=True)
class RobotWalk:
    """One walk of a robot's table."""

    terrain: str  # "flat" or "rough"
    seed: int
    steps: int
    controller: str


def robot_specs(rough_seeds: int = ROUGH_SEEDS, rough_steps: int = ROUGH_STEPS,
                flat_steps: int = FLAT_STEPS,
                controllers: Sequence[str] | None = None) -> list[RobotWalk]:  # fmt: skip
    """Every walk of a robot's table: per controller, flat once, rough over seeds
    ``0 .. rough_seeds - 1``."""
    from wbj.locomotion.walk import WALK_CONTROLLERS

    specs = []
    for c in controllers or WALK_CONTROLLERS:
        specs.append(RobotWalk("flat", 0, flat_steps, c))
        specs += [RobotWalk("rough", s, rough_steps, c) for s in range(rough_seeds)]
    return specs


def robot_folder(results: Path, robot_name: str, engine: str) -> Path:
    """``results/robots/<name>/`` (PyBullet) or ``results/robots/<name>/mujoco/``."""
    folder = Path(results) / "robots" / robot_name
    return folder if engine == "pybullet" else folder / engine


def _label(robot: str) -> str:
    """The runs' ``Run.robot`` for ``robot`` (a known name as is, a path absolute, so that a
    worker in another folder finds it)."""
    from wbj.robots import KNOWN

    return robot if robot in KNOWN else str(Path(robot).resolve())


def run_robot_walks(robot: str, specs: Sequence[RobotWalk], engine: str = "pybullet",
                    workers: int | None = None, progress: bool = True,
                    scheduler: str | None = None,
                    store: str | Path | None = None) -> tuple[pd.DataFrame, float]:  # fmt: skip
    """Walk ``specs`` with ``robot`` (a known name or a URDF path) on ``engine`` as a study on
    ``workers`` local processes (or ``scheduler``). Returns one row per walk (``specs`` order:
    robot, engine, terrain, seed, controller, option, steps_asked, then :data:`COLUMNS`, the
    walk's block height) and the wall time [s].

    Raises:
        ValueError: an unknown robot or engine, or no walks.
    """
    from wbj.experiments.study import Run, Study
    from wbj.experiments.study.driver import run_complete
    from wbj.locomotion.scale import crawl_scale
    from wbj.robots import load_cached
    from wbj.sim.engines import check_engine

    check_engine(engine)
    if not specs:
        raise ValueError("no walks to run")
    label = _label(robot)
    loaded = load_cached(label)
    height = crawl_scale(loaded).max_block_height
    runs = tuple(
        Run(kind="walk", target=s.terrain, seed=s.seed, controller=s.controller, engine=engine,
            options={"steps": s.steps, "option": OPTION}, robot=label)
        for s in specs
    )  # fmt: skip
    start = time.perf_counter()
    # no per-run wall-time limit: a walk ends by its own robot-time budget, and on a shared
    # machine a robot's 12 steps passed the engine's default 600 s (the runs were killed)
    study = Study(runs, name=f"walks-{loaded.name}-{engine}", time_limit_s=None)
    frame, _, _ = run_complete(study, store=store,
                               scheduler=scheduler, workers=workers,
                               progress=progress)  # fmt: skip
    rows = []
    for s, r in zip(specs, frame.itertuples(), strict=True):
        row = {"robot": loaded.name, "engine": engine, "terrain": s.terrain, "seed": s.seed,
               "controller": s.controller, "option": OPTION, "steps_asked": s.steps}  # fmt: skip
        row.update({n: getattr(r, n) for n in COLUMNS})
        row["steps"] = int(row.pop("steps_completed"))
        row["success"], row["fell"] = bool(row["success"]), bool(row["fell"])
        row["max_block_height_m"] = height if s.terrain == "rough" else 0.0
        rows.append(row)
    return pd.DataFrame(rows), time.perf_counter() - start


def success_table(frame: pd.DataFrame) -> pd.DataFrame:
    """Per controller: flat and rough successes, the success share over every walk, falls,
    mean distance and the failures' causes (numbers removed so that equal causes group)."""
    from collections import Counter

    from wbj.experiments.walk_batch import _short_cause

    out = []
    for controller, g in frame.groupby("controller", sort=False):
        flat, rough = g[g.terrain == "flat"], g[g.terrain == "rough"]
        causes = Counter(_short_cause(c) for c in g["cause"] if isinstance(c, str) and c)
        out.append({
            "controller": controller,
            "flat": f"{int(flat.success.sum())}/{len(flat)}",
            "rough": f"{int(rough.success.sum())}/{len(rough)}",
            "success_share": float(g.success.mean()),
            "falls": int(g.fell.sum()),
            "mean_distance_m": float(g.distance_m.mean()),
            "median_fall_time_s": float(g.fall_time_s.median()) if g.fell.any() else float("nan"),
            "failures": "; ".join(f"{n}x {c}" for c, n in causes.most_common()) or "none",
        })  # fmt: skip
    return pd.DataFrame(out)


def write_robot_tables(frame: pd.DataFrame, folder: Path, wall_s: float, workers: int) -> None:
    """``folder/walk.csv`` (every walk) and ``folder/walk.md`` (the success per controller, the
    scaled numbers, each walk), each written whole."""
    from wbj.io import write_text
    from wbj.locomotion.scale import crawl_scale
    from wbj.robots import load_cached

    robot_name, engine = str(frame.robot.iloc[0]), str(frame.engine.iloc[0])
    robot = load_cached(robot_name)
    scale = crawl_scale(robot)
    g = scale.gait
    folder = Path(folder)
    write_text(folder / "walk.csv", frame.to_csv(index=False, lineterminator="\n"))
    rough = frame[frame.terrain == "rough"]
    seeds = sorted(int(s) for s in rough.seed.unique())
    flat_steps = int(frame[frame.terrain == "flat"].steps_asked.max())
    rough_steps = int(rough.steps_asked.max()) if len(rough) else 0
    lines = [
        f"# The crawl on {robot_name} ({engine})",
        "",
        f"Generated by `python -m wbj walk --batch --robot {robot_name} --engine {engine}` "
        "(`wbj.experiments.walk_robots`). One gait, LittleDog's, and one set of controller gains "
        "for every controller, every number scaled to the robot by the similarity rule "
        "(`wbj.locomotion.scale`: lengths x l, durations x t = sqrt(l), forces x m); option "
        "`plain`.",
        "",
        f"- Ratios to LittleDog: mass m = {scale.ratios.mass:.3f}, leg l = "
        f"{scale.ratios.length:.3f}, time t = {scale.ratios.time:.3f}.",
        f"- Gait: crawl BR -> FR -> BL -> FL, stride {g.stride * 100:.1f} cm, COM "
        f"{g.margin * 100:.1f} cm inside the next support triangle, swing clearance "
        f"{g.clearance * 100:.1f} cm, step {g.step_time:.2f} s nominal, touchdown = normal force "
        f"> {g.touchdown_force:.2f} N for {g.touchdown_samples} ms.",
        f"- Flat: {flat_steps} steps. Rough: {scale.block_size * 100:.1f} cm blocks, tops "
        f"uniform in 0-{scale.max_block_height * 100:.1f} cm (25 % of the leg, "
        f"{robot.leg_length * 100:.1f} cm), from x = {scale.rough_start_x:.3f} m (the front feet "
        f"stand on the flat pad), seeds {seeds[0] if seeds else '-'}.."
        f"{seeds[-1] if seeds else '-'}, {rough_steps} steps each.",
        f"- Success: every step completed without a fall (tilt > 45 deg, a non-foot contact, or "
        f"the body below {robot_fall_height(robot) * 100:.1f} cm). Fall time: walk time of the "
        "first fallen sample.",
        f"- Wall time: {wall_s:.0f} s for {len(frame)} walks on {workers} worker process(es); "
        f"1-minute load average at the end {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores.",
        "",
        "| controller | flat | rough | success share | falls | mean distance [m] | "
        "median fall time [s] | failures (cause) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in success_table(frame).itertuples():
        t_fall = r.median_fall_time_s
        fall_t = "-" if t_fall != t_fall else f"{t_fall:.1f}"  # NaN: no fall
        lines.append(f"| {r.controller} | {r.flat} | {r.rough} | {r.success_share:.0%} | "
                     f"{r.falls} | {r.mean_distance_m:.3f} | {fall_t} | "
                     f"{r.failures} |")  # fmt: skip
    lines += ["", "Each walk:", "",
              "| terrain | seed | controller | steps | success | distance [m] | fall time [s] | "
              "cause |", "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in frame.itertuples():
        fall_t = "-" if not r.fell else f"{r.fall_time_s:.2f}"
        cause = r.cause if isinstance(r.cause, str) and r.cause else "-"
        lines.append(f"| {r.terrain} | {r.seed} | {r.controller} | {r.steps}/{r.steps_asked} | "
                     f"{'yes' if r.success else 'no'} | {r.distance_m:.3f} | {fall_t} | "
                     f"{cause} |")  # fmt: skip
    write_text(folder / "walk.md", "\n".join(lines) + "\n")


def robot_fall_height(robot) -> float:
    """[m] the robot's fall height (:attr:`wbj.robots.scales.Scales.fall_height`)."""
    from wbj.robots.scales import scales

    return scales(robot).fall_height


def crawl_rows(root: Path, robots: Sequence[str] = ("littledog", "solo12", "a1")) -> pd.DataFrame:
    """Every plain walk of the committed tables under ``root``: LittleDog's ``results/walk.csv``
    (its own flat 16 steps and 2.5 cm blocks) and each robot's ``results/robots/<name>/walk.csv``
    and ``.../mujoco/walk.csv``; columns robot, engine, terrain, controller, success (a table
    that is missing contributes nothing)."""
    frames = []
    for robot in robots:
        if robot == "littledog":
            paths = {"pybullet": Path(root) / "results" / "walk.csv"}
        else:
            paths = {e: robot_folder(Path(root) / "results", robot, e) / "walk.csv"
                     for e in ("pybullet", "mujoco")}  # fmt: skip
        for engine, path in paths.items():
            if not path.is_file():
                continue
            t = pd.read_csv(path)
            t = t[t.option == OPTION]
            frames.append(pd.DataFrame({"robot": robot, "engine": engine, "terrain": t.terrain,
                                        "controller": t.controller, "success": t.success,
                                        "steps_asked": t.steps_asked}))  # fmt: skip
    cols = ["robot", "engine", "terrain", "controller", "success", "steps_asked"]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=cols)


def crawl_section(root: Path) -> str:
    """The crawl-success section of ``results/robots.md`` (Markdown): per robot, engine and
    controller, the plain crawl's successes on flat ground and over the rough terrains."""
    from wbj.locomotion.walk import WALK_CONTROLLERS

    rows = crawl_rows(root)
    out = [
        "\n## The crawl: success per controller (option plain)\n\n",
        "From `results/walk.csv` (LittleDog: flat 16 steps, rough 12 steps over 2.5 cm blocks) "
        "and `results/robots/<name>/walk.csv`, `.../mujoco/walk.csv` (`python -m wbj walk "
        "--batch --robot NAME [--engine mujoco]`: flat 12 steps, rough 12 steps over blocks up "
        "to 25 % of the leg, every crawl number scaled by `wbj.locomotion.scale`). Cell: flat "
        "successes, rough successes; a robot or engine not run is not listed.\n\n",
        "| robot | engine | " + " | ".join(WALK_CONTROLLERS) + " |\n",
        "|---|---|" + "---|" * len(WALK_CONTROLLERS) + "\n",
    ]
    for (robot, engine), g in rows.groupby(["robot", "engine"], sort=False):
        cells = []
        for c in WALK_CONTROLLERS:
            w = g[g.controller == c]
            if not len(w):
                cells.append("—")
                continue
            flat, rough = w[w.terrain == "flat"], w[w.terrain == "rough"]
            cells.append(f"flat {int(flat.success.sum())}/{len(flat)}, "
                         f"rough {int(rough.success.sum())}/{len(rough)}")  # fmt: skip
        out.append(f"| {robot} | {engine} | " + " | ".join(cells) + " |\n")
    return "".join(out)
