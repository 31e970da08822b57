"""``python -m wbj.experiments.ensemble``: the spread of every ranking claim's margin over an
ensemble of plausible robots (issue 18), the one command that regenerates it.

1. Runs ``studies/ensemble.toml`` on the study engine (:func:`wbj.experiments.study.run_study`,
   store ``results/ensemble/``): the paper's four cases with its three controllers on every robot
   of :data:`wbj.sim.config.ENSEMBLE` (96 runs; a second invocation computes only what is
   missing).
2. For each robot, every claim's margin (:func:`wbj.report.claim_margins`, in the claim's unit)
   from the study's rows; each run's RMS is its own window's (the rows keep no time series), so
   the margins can differ from ``results/claims.csv``'s where a run fell early.
3. The spread of each margin: its largest change from the default robot's (``stiff``, in the same
   study) over the other robots. Writes ``results/ensemble.csv`` (one row per margin key: the
   default's margin, each robot's, the spread and the robot that sets it) and
   ``results/ensemble.md``.

``python -m wbj reproduce`` reads ``results/ensemble.csv`` (:func:`load_spreads`) and never runs
the ensemble itself.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path

import pandas as pd

from wbj.cases import PAPER_CONTROLLERS
from wbj.experiments import REPO_ROOT
from wbj.io import write_text
from wbj.report import CLAIM_IDS, RunMetrics, claim_margins
from wbj.sim.config import ENSEMBLE

__all__ = [
    "DEFAULT_MEMBER",
    "SPEC",
    "ensemble_defaults",
    "load_spreads",
    "main",
    "margins_by_member",
    "spread_table",
]

SPEC = REPO_ROOT / "studies" / "ensemble.toml"
DEFAULT_MEMBER = "stiff"  # the default robot, against which each member's change is measured
CSV_NAME = "ensemble.csv"


def _metrics(row: Mapping) -> RunMetrics:
    return RunMetrics(
        rms=float(row["rms_m"]),
        fell=bool(row["fell"]),
        slip=float(row["max_stance_slip_m"]),
        body_rotation=float(row["body_rotation_rms_rad"]),
        involvement=float(row["involvement_rad"]),
        max_zmp_com_distance=float(row["max_zmp_com_distance_m"]),
    )


def margins_by_member(frame: pd.DataFrame) -> pd.DataFrame:
    """Every margin key (rows) for every robot (columns, the ensemble's order), in the claims'
    units, from the study's ``runs.parquet`` frame (columns ``model``, ``case``, ``controller``
    and the case kind's metrics). ``ValueError`` if a robot lacks a run or a run failed."""
    if "error" in frame and frame["error"].notna().any():
        bad = frame[frame["error"].notna()][["model", "case", "controller", "error"]]
        raise ValueError(f"the ensemble has failed runs:\n{bad.to_string(index=False)}")
    columns = {}
    for member in ENSEMBLE:
        rows = frame[frame["model"] == member]
        runs = {}
        for _, row in rows.iterrows():
            case = int(str(row["case"]).removeprefix("case"))
            runs[(case, str(row["controller"]))] = _metrics(row)
        missing = [(n, c) for n in (1, 2, 3, 4) for c in PAPER_CONTROLLERS if (n, c) not in runs]
        if missing:
            raise ValueError(f"ensemble robot {member!r} lacks runs {missing}")
        columns[member] = claim_margins(runs)
    return pd.DataFrame(columns)


def spread_table(margins: pd.DataFrame) -> pd.DataFrame:
    """One row per margin key: ``key``, ``claim_id``, ``case`` (of a claim over every case, else
    empty), ``default`` (the default robot's margin), each robot's margin, ``spread`` (the largest
    ``|margin - default|`` over the robots) and ``spread_member`` (the robot that sets it)."""
    default = margins[DEFAULT_MEMBER]
    change = margins.drop(columns=DEFAULT_MEMBER).sub(default, axis=0).abs()
    out = pd.DataFrame({"key": margins.index})
    out["claim_id"] = [k.split(":")[0] for k in margins.index]
    out["case"] = [k.split(":")[1] if ":" in k else "" for k in margins.index]
    out["default"] = default.to_numpy()
    for member in margins.columns:
        if member != DEFAULT_MEMBER:
            out[member] = margins[member].to_numpy()
    out["spread"] = change.max(axis=1).to_numpy()
    out["spread_member"] = change.idxmax(axis=1).to_numpy()
    order = {cid: i for i, cid in enumerate(CLAIM_IDS)}
    return out.sort_values(["claim_id", "case"], key=lambda s: s.map(order) if s.name ==
                           "claim_id" else s).reset_index(drop=True)  # fmt: skip


def load_spreads(results_dir: Path) -> dict[str, float] | None:
    """``{margin key: spread}`` from ``results_dir/ensemble.csv``, or ``None`` if it is not
    there. The spreads are in the claims' units (mm, rad)."""
    path = Path(results_dir) / CSV_NAME
    if not path.exists():
        return None
    table = pd.read_csv(path)
    return {str(k): float(v) for k, v in zip(table["key"], table["spread"], strict=True)}


def ensemble_defaults(results_dir: Path) -> dict[str, float]:
    """``{margin key: the default robot's margin in the ensemble}`` (empty if no file)."""
    path = Path(results_dir) / CSV_NAME
    if not path.exists():
        return {}
    table = pd.read_csv(path)
    return {str(k): float(v) for k, v in zip(table["key"], table["default"], strict=True)}


def _fmt(value: float, unit: str) -> str:
    if math.isnan(value):
        return "—"
    return f"{value:+.2f}" if unit == "mm" else f"{value:+.3f}"


def markdown_text(table: pd.DataFrame, wall: float | None = None) -> str:
    """The ensemble's tables: the robots, then every margin with its spread."""
    members = [m for m in ENSEMBLE if m != DEFAULT_MEMBER]
    units = {"c2-centering-flips": "rad", "all-least-rotation": "rad",
             "all-least-involvement": "rad"}  # fmt: skip
    lines = [
        "# The ensemble: each ranking claim's margin on plausible robots around the default",
        "",
        "Generated by `python -m wbj.experiments.ensemble` (the study `studies/ensemble.toml`, "
        "store `results/ensemble/`). Margin: the default robot's difference between the "
        "controllers the claim's rule compares (mm, or rad for rotation and involvement), "
        "positive where the paper's ranking holds; each run's RMS over its own window. Spread: "
        "the largest change of the margin from the default's over the other robots. A verdict "
        "that the ranking decides is `indistinguishable` where |margin| <= spread "
        "(`wbj.report`).",
        "",
        "Robots (`wbj.sim.config.ENSEMBLE`): " + ", ".join(f"`{m}`" for m in ENSEMBLE) + ".",
        "",
        "| key | default | " + " | ".join(members) + " | spread | set by |",
        "|---|---|" + "---|" * len(members) + "---|---|",
    ]
    for _, row in table.iterrows():
        unit = units.get(row["claim_id"], "mm")
        cells = " | ".join(_fmt(row[m], unit) for m in members)
        spread = _fmt(row["spread"], unit).lstrip("+")
        lines.append(f"| {row['key']} | {_fmt(row['default'], unit)} | {cells} | {spread} | "
                     f"{row['spread_member']} |")  # fmt: skip
    if wall is not None:
        lines += ["", f"Wall time of this invocation: {wall:.0f} s."]
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    """Run the study (computing only what the store lacks), then write the tables."""
    parser = argparse.ArgumentParser(prog="python -m wbj.experiments.ensemble",
                                     description=__doc__.split("\n")[0])  # fmt: skip
    parser.add_argument("--out", type=Path, default=REPO_ROOT, help="writes OUT/results/")
    parser.add_argument("--workers", type=int, default=None, help="LocalCluster workers")
    parser.add_argument("--scheduler", default=None, help="an existing Dask scheduler")
    args = parser.parse_args(argv)
    from wbj.experiments.study import load_study, run_study

    t0 = time.perf_counter()
    results = Path(args.out) / "results"
    report = run_study(load_study(SPEC), results / "ensemble", scheduler=args.scheduler,
                       workers=args.workers, progress=False)  # fmt: skip
    print(report.line())
    table = spread_table(margins_by_member(report.frame))
    write_text(results / CSV_NAME, table.to_csv(index=False, float_format="%.6g"))
    write_text(results / "ensemble.md", markdown_text(table, time.perf_counter() - t0))
    print(f"wrote {results / CSV_NAME} and {results / 'ensemble.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
