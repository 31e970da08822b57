"""The robots' speed walks over replicas (issue 28): whether solo12 and A1 walk at LittleDog's
2 and 4 cm/s scaled to them, read over perturbed starts rather than from one walk.

``python -m wbj.experiments.walk_speed_robots [--quick] [--workers N] [--out DIR]``

For each robot of ``robots`` on each engine of ``engines`` (``studies/walk_speed_robots.toml``),
the hybrid's ``steps``-step crawl on flat ground, speed-timed (:func:`wbj.locomotion.walk.walk`'s
``speed``) at each of LittleDog's ``speeds`` scaled by the crawl's similarity rule (``V · l/t``:
:func:`wbj.robots.scales.ratios`), as it is (replica 0, the walk of ``python -m wbj walk --robot
NAME --speed V``) and from ``replicas - 1`` starts perturbed by ~1e-9 rad per joint
(``Protocol.replica``, :func:`wbj.protocol.replica_offset`). A chaotic walk near its edge can
fall or not under such a change, so one walk is a sample, and the replicas give the share.

Runs are the study engine's ``"walk-speed"`` kind (:mod:`wbj.experiments.walk_speed`), stored in
``OUT/results/robots/walk_speed_replicas/``; the table of successes, fall steps and times and
measured speeds goes to ``OUT/results/robots/walk_speed_replicas.{csv,md}``. ``--quick`` (the CI
test) runs one robot, one engine, one speed, two replicas, four steps into a temporary folder.
"""

from __future__ import annotations

import argparse
import time
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from wbj.experiments import REPO_ROOT
from wbj.experiments.study.spec import Run, check_robot, study_from_mapping
from wbj.experiments.walk_speed import KIND  # the "walk-speed" kind, registered on import
from wbj.io import write_text
from wbj.sim.engines import check_engine

__all__ = ["KIND", "QUICK", "SPEC", "design", "main", "markdown", "robot_speed", "study", "summary"]

SPEC = REPO_ROOT / "studies" / "walk_speed_robots.toml"
QUICK = {
    "robots": ["a1"],
    "engines": ["pybullet"],
    "speeds": [0.02],
    "replicas": 2,
    "speed_offsets": [0.001],
    "steps": 4,
}
"""``--quick``'s design (the CI test's)."""


def robot_speed(robot: str, littledog_speed: float) -> float:
    """[m/s] ``littledog_speed`` scaled to ``robot`` by the crawl's rule: ``V · l/t``."""
    from wbj.robots import load_cached
    from wbj.robots.scales import ratios

    r = ratios(load_cached(robot))
    return littledog_speed * r.length / r.time


def design(table: Mapping[str, Any]) -> list[Run]:
    """The runs (the spec's ``[design]`` function): ``robots`` (names or URDF paths, not
    LittleDog's), ``engines``, ``speeds`` (LittleDog's [m/s], each scaled to the robot),
    ``replicas`` (an int >= 1: replica 0 and that many minus one perturbed starts),
    ``speed_offsets`` (relative changes of the commanded speed, each walked once from the
    unperturbed start; default none), ``steps``, ``controller`` (default the hybrid). Every
    robot, engine and speed with each replica and each speed offset."""
    table = dict(table)
    robots = [check_robot(r) for r in table.pop("robots")]
    engines = [check_engine(e) for e in table.pop("engines", ["pybullet"])]
    speeds = [float(v) for v in table.pop("speeds")]
    replicas = table.pop("replicas", 1)
    offsets = [float(x) for x in table.pop("speed_offsets", [])]
    steps = table.pop("steps", 16)
    controller = table.pop("controller", "hybrid")
    if table:
        raise ValueError(f"unknown walk_speed_robots design keys {sorted(table)}")
    if not robots or "" in robots:
        raise ValueError("robots: give other robots than LittleDog (its speed walks are "
                         "python -m wbj walk --speed-study)")  # fmt: skip
    for name, count in (("replicas", replicas), ("steps", steps)):
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise ValueError(f"{name} must be an integer >= 1, got {count!r}")
    if any(not -0.1 < x < 0.1 or x == 0.0 for x in offsets) or len(set(offsets)) < len(offsets):
        raise ValueError("speed_offsets must be distinct, non-zero and within ±10 %, got "
                         f"{offsets}")  # fmt: skip

    def run(robot: str, engine: str, v: float, offset: float, replica: int) -> Run:
        speed = robot_speed(robot, v) * (1.0 + offset)  # [m/s]
        return Run(kind="walk-speed", target="flat", controller=controller, engine=engine,
                   robot=robot, options={"steps": steps, "speed": speed},
                   protocol={"replica": replica} if replica else (),
                   labels={"littledog_speed": v, "speed_offset": offset})  # fmt: skip

    return [
        r for robot in robots for engine in engines for v in speeds
        for r in ([run(robot, engine, v, 0.0, k) for k in range(replicas)]
                  + [run(robot, engine, v, x, 0) for x in offsets])
    ]  # fmt: skip


def study(quick: bool = False):
    """The study of :data:`SPEC` (``quick``: its design replaced by :data:`QUICK`)."""
    data = tomllib.loads(SPEC.read_text())
    if quick:
        data = {**data, "design": {**data["design"], **QUICK}}
    return study_from_mapping(data, name=SPEC.stem)


def _walks(group: pd.DataFrame) -> dict[str, Any]:
    """Successes, falls (``step@time``, each with its speed offset where it has one) and the
    measured speed's range of one set of walks."""
    ok = group[group["success"].astype(bool)]
    falls = group[group["fell"].astype(bool)]
    marks = []
    for s, t, x in zip(falls["steps_completed"], falls["fall_time_s"], falls["speed_offset"],
                       strict=True):  # fmt: skip
        marks.append(f"{int(s)}@{t:.2f}s" + (f" ({100 * x:+.2f} %)" if x else ""))
    return {
        "walks": len(group), "successes": len(ok), "falls": len(falls),
        "fall_steps_times": " ".join(marks),
        "measured_min_m_s": float(ok["speed_m_s"].min()) if len(ok) else float("nan"),
        "measured_max_m_s": float(ok["speed_m_s"].max()) if len(ok) else float("nan"),
    }  # fmt: skip


def summary(frame: pd.DataFrame) -> pd.DataFrame:
    """Two rows per robot, engine and speed (``sample``): the start replicas (``starts``:
    replica 0 and the perturbed starts at the exact speed) and the speed offsets (``speeds``,
    where the design has them): walks, successes, each fall's step and robot time, the
    measured speed's range over the successful walks.

    Raises:
        ValueError: a walk of ``frame`` failed to run (its error is named).
    """
    failed = frame[frame["error"].notna() & (frame["error"] != "")]
    if len(failed):
        first = failed.iloc[0]
        raise ValueError(f"{len(failed)} walk(s) failed to run, e.g. {first['robot']} on "
                         f"{first['engine']}: {first['error']}")  # fmt: skip
    rows = []
    keys = ["robot", "engine", "littledog_speed"]
    for (robot, engine, v), group in frame.groupby(keys, sort=False):
        group = group.assign(replica=group["replica"].fillna(0)).sort_values(
            ["speed_offset", "replica"]
        )
        starts = group[group["speed_offset"] == 0.0]
        base = {"robot": robot, "engine": engine, "littledog_speed_m_s": float(v),
                "speed_m_s": float(starts["speed"].iloc[0])}  # fmt: skip
        rows.append({**base, "sample": "starts", **_walks(starts)})
        offsets = group[group["speed_offset"] != 0.0]
        if len(offsets):
            rows.append({**base, "sample": "speeds", **_walks(offsets)})
    return pd.DataFrame(rows)


def markdown(table: pd.DataFrame, design: Mapping[str, Any], wall: float) -> str:
    """The summary as Markdown, with what it ran (``design``: the spec's) and how long it
    took."""
    offsets = ", ".join(f"{100 * x:+.2f} %" for x in design.get("speed_offsets", []))
    lines = [
        "# The robots' speed walks over replicas",
        "",
        "Written by `python -m wbj.experiments.walk_speed_robots` (`studies/walk_speed_robots"
        f".toml`): the hybrid's {design['steps']}-step crawl on flat ground at LittleDog's speeds "
        "scaled to each robot (`V · l/t`). *starts*: "
        f"{design['replicas']} walks at that speed, as it is (replica 0) and from starts "
        "perturbed by ~1e-9 rad per joint (`Protocol.replica`)"
        + (f"; *speeds*: one walk at each commanded speed changed by {offsets}" if offsets
           else "")
        + ". A success walks every step without a fall; a fall is given as `step@time` (steps "
        "completed, robot time) and, among the *speeds*, its speed change.",
        "",
        "| robot | engine | LittleDog's speed | the robot's | sample | successes | falls "
        "(step@time) | measured speed of the successes |",
        "|---|---|---:|---:|---|---:|---|---|",
    ]  # fmt: skip
    for r in table.itertuples():
        low, high = 100 * r.measured_min_m_s, 100 * r.measured_max_m_s  # [cm/s]
        measured = "—" if r.successes == 0 else f"{low:.2f}–{high:.2f} cm/s"
        lines.append(
            f"| {r.robot} | {r.engine} | {100 * r.littledog_speed_m_s:.0f} cm/s | "
            f"{100 * r.speed_m_s:.2f} cm/s | {r.sample} | {r.successes} of {r.walks} | "
            f"{r.fall_steps_times or '—'} | {measured} |"
        )
    lines += ["", f"Wall time of this invocation: {wall:.0f} s.", ""]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the study (computing only what the store lacks), then write the tables."""
    parser = argparse.ArgumentParser(prog="python -m wbj.experiments.walk_speed_robots",
                                     description=__doc__.split("\n")[0])  # fmt: skip
    parser.add_argument(
        "--out",
        type=Path,
        default=REPO_ROOT,
        help="writes OUT/results/robots/walk_speed_replicas.{csv,md} and its store",
    )
    parser.add_argument("--quick", action="store_true", help="the CI test's short design")
    parser.add_argument("--workers", type=int, default=None, help="LocalCluster workers")
    parser.add_argument("--scheduler", default=None, help="an existing Dask scheduler")
    args = parser.parse_args(argv)
    from wbj.experiments.study import run_study

    t0 = time.perf_counter()
    the_study = study(args.quick)
    folder = Path(args.out) / "results" / "robots"
    report = run_study(the_study, folder / "walk_speed_replicas", scheduler=args.scheduler,
                       workers=args.workers, progress=False)  # fmt: skip
    print(report.line())
    design_table = {**tomllib.loads(SPEC.read_text())["design"], **(QUICK if args.quick else {})}
    table = summary(report.frame)
    csv_path = folder / "walk_speed_replicas.csv"
    md_path = folder / "walk_speed_replicas.md"
    write_text(csv_path, table.to_csv(index=False))
    write_text(md_path, markdown(table, design_table, time.perf_counter() - t0))
    print(f"wrote {csv_path}, {md_path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
