"""The cross-robot table, ``results/robots.md``: per robot, engine and controller, the paper's
claims' verdicts and each case's RMS, from the ``reproduce`` outputs already written.

Reads ``results/`` and ``results/mujoco/results/`` (LittleDog's committed runs) and
``results/robots/<name>/results/`` and ``results/robots/<name>/mujoco/results/`` (written by
``python -m wbj reproduce --robot NAME [--engine mujoco] --out results/robots/NAME[/mujoco]``);
a folder that is missing is listed as not run. Each robot's cases are the paper's scaled to it
(:func:`wbj.cases.paper_case`), so the RMS is also given as a percentage of the case's
figure-8 half-extent ``a`` (issue 28: the hybrid within 5 % on cases 1-3).

``python -m wbj.experiments.robots_table [--root DIR]`` writes the table; ``--hybrid-cases NAME``
first runs the hybrid's cases 1-3 of that robot on MuJoCo (:func:`hybrid_cases`).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from wbj.cases import paper_case
from wbj.controllers import CONTROLLERS
from wbj.experiments import REPO_ROOT
from wbj.io import write_text

ROBOTS: tuple[str, ...] = ("littledog", "solo12", "a1")
ENGINES: tuple[str, ...] = ("pybullet", "mujoco")
HYBRID_LIMIT = 0.05  # [-] issue 28: the hybrid's RMS within 5 % of the case's amplitude
HYBRID_CASES = "hybrid_cases.csv"
"""A robot's ``mujoco/hybrid_cases.csv``: the hybrid on the scaled cases 1-3 alone (columns as
``summary.csv``'s ``case, controller, rms_m, fell, fall_time_s``), where the whole MuJoCo
``reproduce`` was not run (``wbj.simulate(paper_case(n, robot=r), "hybrid", robot=r,
engine="mujoco")``, the full cases)."""


def results_dir(root: Path, robot: str, engine: str) -> Path:
    """Where ``reproduce`` wrote ``robot``'s runs on ``engine`` under the repository ``root``."""
    base = root / "results" if robot == "littledog" else root / "results" / "robots" / robot
    if robot == "littledog":
        return base / "mujoco" / "results" if engine == "mujoco" else base
    return base / "mujoco" / "results" if engine == "mujoco" else base / "results"


def _amplitudes(robot: str) -> dict[str, float]:
    """[m] each paper case's figure-8 half-extent ``a`` for ``robot``."""
    scaled = None if robot == "littledog" else robot
    return {f"case{n}": paper_case(n, robot=scaled).trajectory.a for n in (1, 2, 3, 4)}


def rms_rows(root: Path, robots: Sequence[str] = ROBOTS) -> pd.DataFrame:
    """One row per robot, engine, case and controller: RMS [m], % of ``a``, fell, fall time."""
    rows = []
    for robot in robots:
        amplitude = _amplitudes(robot)
        for engine in ENGINES:
            folder = results_dir(root, robot, engine)
            path = folder / "summary.csv"
            if not path.is_file():  # the hybrid's cases 1-3 alone (robots' MuJoCo runs)
                path = folder.parent / HYBRID_CASES if robot != "littledog" else path
            if not path.is_file():
                continue
            for r in pd.read_csv(path).itertuples():
                rows.append({
                    "robot": robot, "engine": engine, "case": r.case,
                    "controller": r.controller, "rms_m": r.rms_m,
                    "rms_pct": 100.0 * r.rms_m / amplitude[r.case], "fell": bool(r.fell),
                    "fall_time_s": r.fall_time_s,
                })  # fmt: skip
    return pd.DataFrame(rows)


def claim_rows(root: Path, robots: Sequence[str] = ROBOTS) -> pd.DataFrame:
    """One row per robot, engine and claim: the verdict, its margin (the claims' unit) and the
    number of samples it was read over (``n_samples``: the run and its ensemble's)."""
    rows = []
    for robot in robots:
        for engine in ENGINES:
            path = results_dir(root, robot, engine) / "claims.csv"
            if not path.is_file():
                continue
            for r in pd.read_csv(path).itertuples():
                rows.append({
                    "robot": robot, "engine": engine, "claim_id": r.claim_id,
                    "verdict": r.verdict, "margin": r.margin, "unit": r.unit,
                    "n_samples": getattr(r, "n_samples", 1),
                })  # fmt: skip
    return pd.DataFrame(rows)


def _cell(r) -> str:
    fell = f", fell {r.fall_time_s:.2f} s" if r.fell else ""
    return f"{1e3 * r.rms_m:.2f} mm ({r.rms_pct:.1f} %{fell})"


def markdown(rms: pd.DataFrame, claims: pd.DataFrame) -> str:
    """The table as Markdown: the RMS per case and controller, the hybrid check, the claims."""
    out = [
        "# The paper's cases and claims on other robots\n\n",
        "Written by `python -m wbj.experiments.robots_table` from the `reproduce` outputs "
        "(`results/`, `results/mujoco/results/` for LittleDog; `results/robots/<name>/results/` "
        "and `.../mujoco/results/` for the others). Each robot runs the paper's cases scaled "
        "to it (`wbj.cases.paper_case(n, robot=...)`: sizes by the leg or the support's room, "
        "durations by √l) with every LittleDog number scaled by the rule of "
        "`wbj.robots.scales`. RMS in mm and as % of the case's figure-8 half-extent `a`.\n\n",
        "## RMS per case and controller\n\n",
        "| robot | engine | case | " + " | ".join(CONTROLLERS) + " |\n",
        "|---|---|---|" + "---|" * len(CONTROLLERS) + "\n",
    ]
    for (robot, engine, case), group in rms.groupby(["robot", "engine", "case"], sort=False):
        by = {r.controller: _cell(r) for r in group.itertuples()}
        cells = " | ".join(by.get(c, "—") for c in CONTROLLERS)
        out.append(f"| {robot} | {engine} | {case} | {cells} |\n")
    out += ["\n## The hybrid on cases 1-3: RMS within 5 % of the amplitude, no fall\n\n"]
    out += ["| robot | engine | case1 | case2 | case3 |\n", "|---|---|---|---|---|\n"]
    hybrid = rms[(rms.controller == "hybrid") & rms.case.isin(["case1", "case2", "case3"])]
    for (robot, engine), group in hybrid.groupby(["robot", "engine"], sort=False):
        by = {
            r.case: ("ok" if r.rms_pct <= 100 * HYBRID_LIMIT and not r.fell else "**no**")
            + f" {r.rms_pct:.1f} %"
            for r in group.itertuples()
        }
        cells = " | ".join(by.get(c, "—") for c in ("case1", "case2", "case3"))
        out.append(f"| {robot} | {engine} | {cells} |\n")
    out += [
        "\n## The paper's claims: verdict (margin)\n\n",
        "Each verdict is read by the sign rule (`wbj.report`) over its samples: the run and its "
        "ensemble's (`python -m wbj.experiments.ensemble [--robot NAME]`: LittleDog's plausible "
        "robots and their replicas, another robot's replicas), the margin the default run's. "
        "samples: how many (`n_samples` of `claims.csv`; 1: no ensemble).\n\n",
    ]
    columns = [(r, e) for r, e in claims[["robot", "engine"]].drop_duplicates().itertuples(False)]
    out.append("| claim | " + " | ".join(f"{r} {e}" for r, e in columns) + " |\n")
    out.append("|---|" + "---|" * len(columns) + "\n")
    samples = claims.groupby(["robot", "engine"], sort=False)["n_samples"].max()
    out.append("| samples | " + " | ".join(str(int(samples[key])) for key in columns) + " |\n")
    for claim, group in claims.groupby("claim_id", sort=False):
        by = {(r.robot, r.engine): r for r in group.itertuples()}
        cells = []
        for key in columns:
            r = by.get(key)
            if r is None:
                cells.append("—")
            else:
                margin = "" if pd.isna(r.margin) else f" ({r.margin:+.3g} {r.unit})"
                cells.append(f"{r.verdict}{margin}")
        out.append(f"| {claim} | " + " | ".join(cells) + " |\n")
    return "".join(out)


def engine_rows(claims: pd.DataFrame) -> pd.DataFrame:
    """Per robot with claims on both engines, each claim whose verdict differs between them:
    ``robot, claim_id, pybullet, mujoco`` (verdicts with their margins)."""
    rows = []
    for robot, group in claims.groupby("robot", sort=False):
        by = {(r.engine, r.claim_id): r for r in group.itertuples()}
        if set(group.engine) != set(ENGINES):
            continue
        for claim in dict.fromkeys(group.claim_id):
            cells = {e: by.get((e, claim)) for e in ENGINES}
            if any(c is None for c in cells.values()):
                continue
            if cells["pybullet"].verdict != cells["mujoco"].verdict:
                rows.append({"robot": robot, "claim_id": claim,
                             **{e: _verdict(c) for e, c in cells.items()}})  # fmt: skip
    return pd.DataFrame(rows, columns=["robot", "claim_id", *ENGINES])


def _verdict(r) -> str:
    margin = "" if pd.isna(r.margin) else f" ({r.margin:+.3g} {r.unit})"
    return f"{r.verdict}{margin}"


def engines_markdown(claims: pd.DataFrame) -> str:
    """The section on whether the two engines give a robot the same verdicts."""
    rows = engine_rows(claims)
    robots = [r for r in dict.fromkeys(claims.robot)
              if set(claims[claims.robot == r].engine) == set(ENGINES)]  # fmt: skip
    out = [
        "\n## PyBullet against MuJoCo: the verdicts that differ\n\n",
        f"Robots with the claims on both engines: {', '.join(robots) or 'none'}. "
        "Every claim not listed has the same verdict on both.\n\n",
    ]
    if rows.empty:
        return "".join(out)
    out += ["| robot | claim | pybullet | mujoco |\n", "|---|---|---|---|\n"]
    out += [f"| {r.robot} | {r.claim_id} | {r.pybullet} | {r.mujoco} |\n"
            for r in rows.itertuples()]  # fmt: skip
    for robot in robots:
        n = int((rows.robot == robot).sum())
        total = int(((claims.robot == robot) & (claims.engine == "pybullet")).sum())
        out.append(f"\n{robot}: {total - n} of {total} verdicts agree.")
    return "".join(out) + "\n"


def hybrid_cases(robot: str, engine: str = "mujoco", root: Path = REPO_ROOT) -> Path:
    """Run the hybrid on the paper's cases 1-3 scaled to ``robot`` (full cases) on ``engine``
    and write ``results/robots/<robot>/<engine>/hybrid_cases.csv`` (:data:`HYBRID_CASES`)."""
    from wbj.robots import load_cached
    from wbj.simulation import simulate

    r = load_cached(robot)
    rows = []
    for n in (1, 2, 3):
        case = paper_case(n, robot=r)
        result = simulate(case, "hybrid", robot=r, engine=engine)
        rows.append({
            "case": f"case{n}", "controller": "hybrid", "engine": engine,
            "amplitude_m": case.trajectory.a, "rms_m": result.rms,
            "rms_pct": 100.0 * result.rms / case.trajectory.a, "fell": result.fell,
            "fall_time_s": result.fall_time, "fall_reason": result.fall_reason,
        })  # fmt: skip
    path = root / "results" / "robots" / robot / engine / HYBRID_CASES
    path.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_csv(path, index=False)
    return path


def write(root: Path = REPO_ROOT) -> Path:
    """Write ``root/results/robots.md`` (and ``robots.csv``, the RMS rows); returns its path."""
    from wbj.experiments.walk_robots import crawl_section  # the crawl's section (issue 28)

    rms, claims = rms_rows(root), claim_rows(root)
    rms.to_csv(root / "results" / "robots.csv", index=False)
    text = markdown(rms, claims) + engines_markdown(claims) + crawl_section(root)
    return write_text(root / "results" / "robots.md", text)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m wbj.experiments.robots_table [--root DIR] [--hybrid-cases NAME]``."""
    parser = argparse.ArgumentParser(prog="python -m wbj.experiments.robots_table")
    parser.add_argument("--root", type=Path, default=REPO_ROOT, help="the repository's root")
    parser.add_argument("--hybrid-cases", metavar="NAME", default=None,
                        help="first run the hybrid on cases 1-3 of this robot on MuJoCo "
                        "(writes its mujoco/hybrid_cases.csv)")  # fmt: skip
    args = parser.parse_args(argv)
    if args.hybrid_cases:
        print(hybrid_cases(args.hybrid_cases, "mujoco", args.root))
    print(write(args.root))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
