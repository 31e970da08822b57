"""How much a robot's verdicts rest on the numbers no source gives: each such number at ×0.5 and
×2, the hybrid and partial IK on the paper's cases 1-3 (issue 28).

Which numbers. :data:`wbj.robots.NOT_PUBLISHED` lists, per robot, the URDF numbers no source
was found for; those that a robot's runs use, and the one servo number scaled from LittleDog's
(no robot here publishes its position servo's bandwidth):

* ``velocity``: the joint velocity limit [rad/s]. solo12's URDF gives 1000 rad/s, a placeholder,
  so its runs use LittleDog's 20 rad/s scaled by the rule (``/ t``, 14.8 rad/s); it bounds the
  drive's command window (``velocity_limit / servo_bandwidth`` ahead of the measured angle);
* ``range``: the joint range [rad], solo12's URDF ±10 rad, a placeholder kept as it is (the
  command's clip, the controllers' limit task); varied as its half-width about its centre;
* ``servo_bandwidth``: the position servo's bandwidth, LittleDog's 100 rad/s scaled ``/ t``
  (73.9 rad/s for solo12), a :class:`~wbj.sim.config.SimConfig` field (given LittleDog-relative,
  as every study's ``sim`` field: :func:`wbj.sim.robot_model.robot_config` scales it).

The runs (the ``"robot-variant"`` kind, :func:`run_variant`): the published robot (every factor
1) on cases 1-4 with the paper's three controllers, the reference; then each number at ×0.5 and
×2 with the hybrid and partial IK on cases 1-3. A variant's verdicts are the claims checked
(:func:`wbj.report.claim_checks`, one sample: the sign rule of the default robot) on the
reference's 12 runs with the variant's hybrid and partial-IK runs of cases 1-3 in their place;
centering and case 4 stay the reference's. Its 5 % check is issue 28's: the hybrid completes
cases 1-3 with RMS ≤ 5 % of the case's figure-8 half-extent ``a``.

``python -m wbj study studies/solo12_sensitivity.toml --store DIR`` runs it on the study engine
(:func:`design`) and writes ``results/robots/<name>/sensitivity.md`` and ``.csv`` (:func:`report`).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from wbj.cases import PAPER_CONTROLLERS, paper_case
from wbj.experiments.study.kinds import Kind, Outcome, register_kind
from wbj.experiments.study.spec import Run, Study
from wbj.io import write_text

__all__ = ["FACTORS", "NUMBERS", "Variant", "design", "report", "run_variant", "variant_limits",
           "variant_robot", "variants"]  # fmt: skip

FACTORS: tuple[float, ...] = (0.5, 2.0)  # [-] each number at half and twice its value
NUMBERS: tuple[str, ...] = ("velocity", "range", "servo_bandwidth")
"""The numbers varied (see the module docstring)."""
HYBRID_LIMIT = 0.05  # [-] issue 28: the hybrid's RMS within 5 % of the case's amplitude
VARIED_CASES = (1, 2, 3)
VARIED_CONTROLLERS = ("partial-ik", "hybrid")
_SERVO_BANDWIDTH = 100.0  # [rad/s] LittleDog's (wbj.sim.config), which robot_config scales
_PUBLISHED_RUNS_ONLY = ("c4-joint-limits",)
"""Claims read on the published robot's runs alone (case 4 is not varied): every variant's
verdict is the published robot's, against the published robot's joint limits."""


class Variant(NamedTuple):
    """One setting of the numbers: its label, the number varied and its factor."""

    label: str  # "published" or e.g. "velocity ×0.5"
    number: str  # a name of NUMBERS, or "" for the published robot
    factor: float  # [-]


def variants() -> tuple[Variant, ...]:
    """The published robot, then each number of :data:`NUMBERS` at each of :data:`FACTORS`."""
    return (Variant("published", "", 1.0),
            *(Variant(f"{n} ×{f:g}", n, f) for n in NUMBERS for f in FACTORS))  # fmt: skip


@functools.lru_cache(maxsize=16)
def variant_robot(name: str, velocity_factor: float = 1.0, range_factor: float = 1.0):
    """The robot ``name`` with its velocity limit [rad/s] (the one its runs use,
    :attr:`wbj.robots.scales.Scales.velocity_limit`) times ``velocity_factor`` and its joint
    ranges' half-widths [rad] about their centres times ``range_factor`` (overrides with their
    source: this sensitivity run); both 1: the robot itself (:func:`wbj.robots.load_cached`)."""
    from wbj.robots import load, load_cached
    from wbj.robots.scales import scales

    base = load_cached(name)
    if velocity_factor == 1.0 and range_factor == 1.0:
        return base
    why = "wbj.experiments.robot_sensitivity: no published value; varied"
    overrides: dict[str, tuple] = {}
    if velocity_factor != 1.0:
        v = scales(base).velocity_limit * velocity_factor
        overrides["velocity"] = (v, f"{why} x{velocity_factor:g} of the value the runs use")
    if range_factor != 1.0:
        centre, half = (base.upper + base.lower) / 2, (base.upper - base.lower) / 2
        source = f"{why}, the half-width about the centre x{range_factor:g}"
        overrides["lower"] = (centre - range_factor * half, source)
        overrides["upper"] = (centre + range_factor * half, source)
    return load(name, overrides=overrides)


def run_variant(run: Run) -> Outcome:
    """Simulate the paper case ``run.target`` scaled to the variant of ``run.robot``; the row
    (:meth:`SimResult.summary_row`, ``amplitude_m``, ``rms_pct``) and the result (kept)."""
    from wbj.simulation import run as simulate

    robot = variant_robot(run.robot, run.option("velocity_factor"), run.option("range_factor"))
    case = paper_case(run.target, robot=robot)
    result = simulate(case, run.controller, gains=run.controller_gains(),
                      sim_config=run.sim_config(), protocol=run.run_protocol(),
                      engine=run.engine, robot=robot).result  # fmt: skip
    row = result.summary_row()
    row["case_name"] = row.pop("case")
    row.pop("controller")
    a = float(case.trajectory.a)
    row.update({"amplitude_m": a, "rms_pct": 100.0 * result.rms / a})
    return Outcome(row, result)


def check(run: Run) -> None:
    """A paper case 1-4 on another robot than LittleDog; factors > 0."""
    if isinstance(run.target, bool) or run.target not in (1, 2, 3, 4):
        raise ValueError(f"a robot-variant run's target is a paper case 1-4, got {run.target!r}")
    if not run.robot:
        raise ValueError("a robot-variant run needs a robot (Run.robot): LittleDog's numbers "
                         "are its own")  # fmt: skip
    for name in ("velocity_factor", "range_factor"):
        if not run.option(name) > 0:
            raise ValueError(f"{name} must be > 0, got {run.option(name)}")


def cost(run: Run) -> float:
    """Relative wall time [s]: the scaled case's duration plus the preparation."""
    return paper_case(run.target, robot=run.robot_model()).duration + 4.0


KIND = register_kind(
    Kind(
        "robot-variant",
        run="wbj.experiments.robot_sensitivity:run_variant",
        options={"velocity_factor": 1.0, "range_factor": 1.0},
        check="wbj.experiments.robot_sensitivity:check",
        cost="wbj.experiments.robot_sensitivity:cost",
        robots=True,
    )
)
"""The kind, registered on import."""


def _run(robot: str, variant: Variant, case: int, controller: str, engine: str,
         protocol: Mapping[str, Any]) -> Run:  # fmt: skip
    options: dict[str, float] = {}
    sim: dict[str, float] = {}
    if variant.number == "servo_bandwidth":
        sim["servo_bandwidth"] = _SERVO_BANDWIDTH * variant.factor
    elif variant.number:
        options[f"{variant.number}_factor"] = variant.factor
    return Run(kind="robot-variant", target=case, controller=controller, robot=robot,
               engine=engine, sim=sim, options=options, protocol=dict(protocol),
               labels={"variant": variant.label})  # fmt: skip


def design(table: Mapping[str, Any]) -> list[Run]:
    """The runs (``[design]`` of a study spec): ``robot`` (default ``"solo12"``), ``engine``
    (``"pybullet"``), ``protocol`` (Protocol fields, e.g. a short mode); the published robot on
    cases 1-4 with the paper's controllers, each variant on cases 1-3 with partial IK and the
    hybrid."""
    unknown = set(table) - {"robot", "engine", "protocol"}
    if unknown:
        raise ValueError(f"unknown key(s) in [design]: {sorted(unknown)}")
    robot = str(table.get("robot", "solo12"))
    engine = str(table.get("engine", "pybullet"))
    protocol = dict(table.get("protocol", {}))
    runs = []
    for variant in variants():
        cases = (1, 2, 3, 4) if not variant.number else VARIED_CASES
        controllers = PAPER_CONTROLLERS if not variant.number else VARIED_CONTROLLERS
        runs += [_run(robot, variant, n, c, engine, protocol) for n in cases for c in controllers]
    return runs


# ---------------------------------------------------------------------------- the tables
def variant_limits(robot: str, variant: Variant) -> tuple[np.ndarray, np.ndarray]:
    """The (lower, upper) joint limits [rad], (12,) each, that ``variant`` of ``robot`` runs
    with (:attr:`wbj.robots.scales.Scales.joint_lower` / ``joint_upper`` of
    :func:`variant_robot`): the limit-zone claims are read against them."""
    from wbj.robots.scales import scales

    factor = variant.factor if variant.number == "range" else 1.0
    s = scales(variant_robot(robot, 1.0, factor))
    return np.asarray(s.joint_lower), np.asarray(s.joint_upper)


def verdicts(results: Mapping[tuple[str, int, str], Any], robot: str) -> pd.DataFrame:
    """Per variant, each claim's verdict and margin (:func:`wbj.report.claim_checks` on the
    published robot's runs with the variant's in their place); ``results[(variant label,
    case, controller)]`` the kept :class:`~wbj.results.SimResult`; ``robot`` the robot's name
    or path.

    The limit-zone claims are read against the joint limits each run had: a variant's
    (:func:`variant_limits`, which differ from the published robot's for ``range``) for the
    claims on its own runs (``c3-partial-ik-limits``, case 3's partial IK), the published
    robot's for ``c4-joint-limits``, whose case-4 runs stay the published robot's."""
    from wbj.report import claim_checks

    base = {(n, c): r for (v, n, c), r in results.items() if v == "published"}
    published = {
        c.claim_id: c for c in claim_checks(base, None, variant_limits(robot, variants()[0]))
    }
    rows = []
    for variant in variants():
        runs = dict(base)
        runs.update({(n, c): r for (v, n, c), r in results.items() if v == variant.label})
        checks = claim_checks(runs, None, variant_limits(robot, variant))
        for check in (published[c.claim_id] if c.claim_id in _PUBLISHED_RUNS_ONLY else c
                      for c in checks):  # fmt: skip
            rows.append({"variant": variant.label, "claim_id": check.claim_id,
                         "verdict": check.verdict, "margin": check.margin,
                         "unit": check.unit})  # fmt: skip
    return pd.DataFrame(rows)


def tracking(frame: pd.DataFrame) -> pd.DataFrame:
    """Per variant, case (1-3) and varied controller: RMS [mm], % of ``a``, fell; the hybrid's
    5 % check (``ok``); ``identical``: the RMS and the largest stance slip bitwise the published
    robot's (the number changed nothing the run measured)."""
    published = {(r.case_name, r.controller): (r.rms_m, r.max_stance_slip_m)
                 for r in frame.itertuples() if r.variant == "published"}  # fmt: skip
    rows = []
    for r in frame.itertuples():
        case = int(str(r.case_name).removeprefix("case"))
        if case not in VARIED_CASES or r.controller not in VARIED_CONTROLLERS:
            continue
        ok = bool(r.rms_pct <= 100 * HYBRID_LIMIT and not r.fell)
        rows.append({"variant": r.variant, "case": case, "controller": r.controller,
                     "rms_mm": 1e3 * r.rms_m, "rms_pct": r.rms_pct, "fell": bool(r.fell),
                     "hybrid_ok": ok if r.controller == "hybrid" else None,
                     "identical": published.get((r.case_name, r.controller))
                     == (r.rms_m, r.max_stance_slip_m)})  # fmt: skip
    return pd.DataFrame(rows)


def _number_rows(robot: str) -> list[str]:
    from wbj.robots import load_cached
    from wbj.robots.scales import scales
    from wbj.sim.config import DEFAULT_CONFIG
    from wbj.sim.robot_model import robot_config

    r = load_cached(robot)
    s = scales(r)
    servo = robot_config(DEFAULT_CONFIG, r).servo_bandwidth
    return [
        f"| velocity | {s.velocity_limit[0]:.3g} rad/s | the URDF's {r.velocity[0]:g} rad/s is a "
        "placeholder: LittleDog's 20 rad/s scaled / t (`wbj.robots.scales`) |",
        f"| range | {r.lower[0]:.3g}..{r.upper[0]:.3g} rad | the URDF's, a placeholder kept "
        "(`wbj.robots.NOT_PUBLISHED`) |",
        f"| servo_bandwidth | {servo:.3g} rad/s | LittleDog's 100 rad/s scaled / t "
        "(`wbj.sim.robot_model.robot_config`) |",
    ]


def markdown(robot: str, track: pd.DataFrame, claims: pd.DataFrame, engine: str,
             short: bool) -> str:  # fmt: skip
    """The report: the numbers, the tracking table, the verdicts that change."""
    out = [
        f"# {robot}: the verdicts against the numbers no source gives\n\n",
        "Written by `python -m wbj study studies/solo12_sensitivity.toml` "
        "(`wbj.experiments.robot_sensitivity`, its docstring says how). Each number at ×0.5 "
        "and ×2; the hybrid and partial IK on the paper's cases 1-3 scaled to the robot; a "
        "variant's verdicts are the claims checked on the published robot's 12 runs with "
        f"the variant's runs in their place (centering and case 4 stay the published "
        f"robot's). Engine: {engine}.",
        " **Short mode: not the full cases.**" if short else "",
        "\n\n",
        "| number | value the runs use | source |\n|---|---|---|\n",
        "\n".join(_number_rows(robot)),
        "\n\n",
        "## Tracking: RMS (mm, % of the case's half-extent a), the hybrid's 5 % check\n\n",
    ]
    labels = [v.label for v in variants()]
    head = (
        "| variant | "
        + " | ".join(f"case{n} {c}" for n in VARIED_CASES for c in VARIED_CONTROLLERS)
        + (" | hybrid ≤ 5 % | runs bitwise the published's |")
    )
    out += [head + "\n", "|---|" + "---|" * (len(VARIED_CASES) * 2 + 2) + "\n"]
    for label in labels:
        rows = track[track.variant == label]
        if rows.empty:
            continue
        cells = []
        for n in VARIED_CASES:
            for c in VARIED_CONTROLLERS:
                r = rows[(rows.case == n) & (rows.controller == c)]
                if r.empty:
                    cells.append("—")
                    continue
                r = r.iloc[0]
                fell = ", fell" if r.fell else ""
                cells.append(f"{r.rms_mm:.2f} ({r.rms_pct:.1f} %{fell})")
        hybrid = rows[rows.controller == "hybrid"]
        check = "ok" if bool(hybrid.hybrid_ok.all()) else "**no**"
        same = f"{int(rows.identical.sum())} of {len(rows)}" if label != "published" else "—"
        out.append(f"| {label} | " + " | ".join(cells) + f" | {check} | {same} |\n")
    same = [
        label
        for label in labels[1:]
        if len(track[track.variant == label]) and track[track.variant == label].identical.all()
    ]
    if same:
        out.append(f"\n{', '.join(same)}: every run bitwise the published robot's, so the number "
                   "did not act in these runs (the command window, velocity limit / servo "
                   "bandwidth ahead of the measured angle, never clipped; no joint came near "
                   "its range).\n")  # fmt: skip
    out += ["\n## Verdicts\n\n"]
    base = claims[claims.variant == "published"].set_index("claim_id")
    changed = []
    for label in labels[1:]:
        v = claims[claims.variant == label].set_index("claim_id")
        for claim in base.index:
            if claim in v.index and v.verdict[claim] != base.verdict[claim]:
                changed.append((label, claim, base.verdict[claim], v.verdict[claim],
                                v.margin[claim], v.unit[claim]))  # fmt: skip
    if not changed:
        out.append("No verdict changes: every claim's verdict at ×0.5 and ×2 of every number "
                   "is the published robot's.\n\n")  # fmt: skip
    else:
        out.append("| variant | claim | published | variant (margin) |\n|---|---|---|---|\n")
        for label, claim, was, now, margin, unit in changed:
            m = "" if pd.isna(margin) else f" ({margin:+.3g} {unit})"
            out.append(f"| {label} | {claim} | {was} | {now}{m} |\n")
        out.append("\nEvery other verdict is the published robot's.\n\n")
    out.append("Margins per variant and claim: `sensitivity.csv` beside this file.\n")
    return "".join(out)


def report(study: Study, study_report, store_dir: str | Path, scheduler=None, workers=None,
           out: str = "") -> list[Path]:  # fmt: skip
    """The ``[report]`` of the study (:func:`design`'s): writes ``OUT/sensitivity.md`` and
    ``.csv`` (``out`` default: ``results/robots/<robot>/`` under the current directory, as
    every command writes); returns them."""
    from wbj.experiments.study import Store

    frame = study_report.frame
    failed = frame[frame.error.notna()]
    if len(failed):
        raise RuntimeError(f"{len(failed)} runs failed: {list(failed.error)[:3]}")
    store = Store(store_dir)
    results = {(dict(run.labels)["variant"], run.target, run.controller): store.result(key)
               for run, key in zip(study.runs, frame.key, strict=True)}  # fmt: skip
    robot = study.runs[0].robot
    folder = Path(out) if out else Path("results") / "robots" / robot
    claims = verdicts(results, robot)
    track = tracking(frame)
    short = study.runs[0].run_protocol().max_case_time is not None
    folder.mkdir(parents=True, exist_ok=True)
    csv = folder / "sensitivity.csv"
    hybrid = track[track.controller == "hybrid"]
    ok = {v: bool(g.hybrid_ok.astype(bool).all()) for v, g in hybrid.groupby("variant")}
    claims.assign(hybrid_ok=claims.variant.map(ok)).to_csv(csv, index=False)
    md = write_text(folder / "sensitivity.md",
                    markdown(robot, track, claims, study.runs[0].engine, short))  # fmt: skip
    return [md, csv]
