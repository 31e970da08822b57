"""``python -m wbj.experiments.mechanisms``: the measurements behind REPRODUCTION.md's explanations
(issue 18), each a small batch on the default robot with the same gains for every controller.

* **Feedback gain** (:func:`gain_sweep`): the task feedback ``K`` (``K_com = K_swing = K_rot``,
  one value for every controller) from 1 to 32 1/s on cases 1 and 3 (the COM and the swing-foot
  figure-8): where ``K = 2`` sits against the gain at which tracking stops improving or a run
  fails. Writes ``results/feedback_gain.{csv,md}``.
* **Body gain on the ground springs** (:func:`body_gain`): with every feedback gain zero, a
  sinusoidal COM command along x (1 cm, four feet, the case-1 stance) at 0.25–4 Hz; the measured
  COM's amplitude over the commanded one at that frequency (least-squares fit over the whole
  cycles after the first), for every controller. A kinematically exact controller on a rigid
  robot would give 1.000; the ground springs let the body rock, the dynamic ZMP shift moving the
  load between the feet's springs. Writes ``results/body_gain.{csv,md}``.
* **Case 1's time scaling** (:func:`time_scaling`): the quintic figure-8 against the same path
  at a constant phase rate, every controller. Writes ``results/time_scaling_case1.{csv,md}``.
* **Case 4's stall** (:func:`case4_limits`): case 4 with the joint-limit zone ``d_lim`` at its
  0.15 rad and narrowed to 0.02 rad, for the paper's controllers and ``hqp``: RMS, fall, and the
  share of the run each FR joint spends in its zone. Writes ``results/limits_case4.{csv,md}``.

Each run is :func:`wbj.simulation.run` in a process pool (the runs are independent; a lean pool,
not the study engine, because the measurement needs the time series, not only the scalars).
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from wbj.cases import Case, paper_case
from wbj.cli.invoke import invoke
from wbj.cli.options import (
    Parser,
    UsageError,
    add_out,
    add_progress,
    add_workers,
    out_of,
    progress_of,
)
from wbj.controllers import ALL_CONTROLLERS, DEFAULT_GAINS, ControllerGains
from wbj.io import write_text
from wbj.model import JOINT_LOWER, JOINT_NAMES, JOINT_UPPER, LEGS

__all__ = ["BodySine", "body_gain", "case4_limits", "gain_sweep", "main", "time_scaling"]

GAINS_K = (1.0, 2.0, 4.0, 8.0, 16.0, 32.0)  # [1/s]
FREQUENCIES = (0.25, 0.5, 1.0, 2.0, 4.0)  # [Hz]
AMPLITUDE = 0.01  # [m] of the sinusoidal COM command
CASE4_ZONES = (0.15, 0.02)  # [rad] d_lim


@dataclass(frozen=True)
class BodySine:
    """COM displacement ``a sin(2π f t)`` along x [m] (picklable; ``velocity`` analytic)."""

    a: float  # [m]
    f: float  # [Hz]

    def __call__(self, t: float) -> np.ndarray:
        return np.array([self.a * math.sin(2 * math.pi * self.f * t), 0.0, 0.0])

    def velocity(self, t: float) -> np.ndarray:
        w = 2 * math.pi * self.f
        return np.array([self.a * w * math.cos(w * t), 0.0, 0.0])


def sine_case(f: float, a: float = AMPLITUDE) -> Case:
    """Four feet, the COM along x at ``f`` [Hz]: two cycles or 2 s, whichever is longer, plus one
    cycle (the first, a transient, is left out of the fit)."""
    traj = BodySine(a, f)
    duration = max(3.0 / f, 2.0 + 1.0 / f)
    return Case(f"sine_{f:g}hz", LEGS, "com", traj, duration, trajectory_velocity=traj.velocity)


def _fit_amplitude(t: np.ndarray, x: np.ndarray, f: float) -> complex:
    """The complex amplitude of ``x`` (n,) at ``f`` [Hz] (least squares on sin, cos and a
    constant)."""
    w = 2 * math.pi * f
    basis = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    (s, c, _), *_ = np.linalg.lstsq(basis, x, rcond=None)
    return complex(s, c)


def _zero_feedback() -> ControllerGains:
    return replace(DEFAULT_GAINS, K_com=0.0, K_swing=0.0, K_rot=0.0)


def _body_gain_job(job: tuple[str, float]) -> dict:
    from wbj.simulation import run

    controller, f = job
    case = sine_case(f)
    r = run(case, controller, gains=_zero_feedback()).result
    k = r.end_index
    t = r.t[:k]
    keep = t >= 1.0 / f
    cmd = _fit_amplitude(t[keep], r.desired[:k][keep, 0] - r.desired[0, 0], f)
    act = _fit_amplitude(t[keep], r.actual[:k][keep, 0] - r.actual[0, 0], f)
    ratio = act / cmd
    return {"controller": controller, "frequency_hz": f, "gain": abs(ratio),
            "phase_deg": math.degrees(math.atan2(ratio.imag, ratio.real)),
            "rms_m": float(r.rms), "fell": bool(r.fell)}  # fmt: skip


def _gain_job(job: tuple[str, int, float]) -> dict:
    from wbj.simulation import run

    controller, n, K = job
    gains = replace(DEFAULT_GAINS, K_com=K, K_swing=K, K_rot=K)
    r = run(paper_case(n), controller, gains=gains).result
    return {"controller": controller, "case": n, "K": K, "rms_m": float(r.rms),
            "fell": bool(r.fell), "fall_time_s": r.fall_time, "slip_m": float(r.slip),
            "peak_torque_hip_pitch": float(r.peak_torque_hip_pitch)}  # fmt: skip


def _case4_job(job: tuple[str, float]) -> dict:
    from wbj.simulation import run

    controller, d_lim = job
    r = run(paper_case(4), controller, gains=replace(DEFAULT_GAINS, d_lim=d_lim)).result
    q = r.q_a[: r.end_index]
    fr = [JOINT_NAMES.index(f"FR_{j}") for j in ("hip_roll", "hip_pitch", "knee")]
    zone = {}
    for j in fr:
        near = np.minimum(JOINT_UPPER[j] - q[:, j], q[:, j] - JOINT_LOWER[j])
        zone[f"in_zone_{JOINT_NAMES[j]}"] = float(np.mean(near < 0.15))
    cmd = r.q_cmd[: r.end_index]
    clipped = (cmd >= JOINT_UPPER - 1e-9) | (cmd <= JOINT_LOWER + 1e-9)
    at_limit = float(np.mean(np.any(clipped, axis=1)))
    climb = float(r.actual[: r.end_index, 2].max() - r.actual[0, 2])
    return {"controller": controller, "d_lim": d_lim, "rms_m": float(r.rms), "fell": bool(r.fell),
            "fall_time_s": r.fall_time, "fall_reason": r.fall_reason or "",
            "climb_m": climb, "command_at_a_limit": at_limit, **zone,
            "body_pitch_max_rad": float(np.max(np.abs(np.arcsin(np.clip(
                r.R_b[: r.end_index, 0, 2], -1, 1)))))}  # fmt: skip


def _rate_job(job: tuple[str, str]) -> dict:
    from wbj.cases import paper_case_constant_rate
    from wbj.simulation import run

    controller, rate = job
    case = paper_case(1) if rate == "quintic" else paper_case_constant_rate(1)
    r = run(case, controller).result
    unload = [e for e in r.contact_events if e.kind == "unload"]
    return {"controller": controller, "rate": rate, "rms_m": float(r.rms), "fell": bool(r.fell),
            "slip_m": float(r.slip), "unloads": len(unload),
            "unloaded_s": float(sum(e.duration for e in unload)),
            "min_com_margin_m": float(r.min_stability_margin)}  # fmt: skip


def time_scaling(processes: int = 2) -> pd.DataFrame:
    """Case 1 with the quintic time scaling and at a constant phase rate, every controller."""
    jobs = [(c, rate) for rate in ("quintic", "constant") for c in ALL_CONTROLLERS]
    return pd.DataFrame(_pool(_rate_job, jobs, processes))


PROGRESS = {"enabled": False}
"""Whether :func:`_pool` shows a progress bar (the command line turns it on)."""


def _pool(func, jobs: Sequence, processes: int) -> list[dict]:
    from tqdm import tqdm

    with tqdm(total=len(jobs), disable=not PROGRESS["enabled"], unit="run") as bar:
        if processes <= 1:
            return [bar.update(1) or func(j) for j in jobs]
        with multiprocessing.get_context("fork").Pool(processes) as pool:
            results = []
            for row in pool.imap(func, jobs):
                results.append(row)
                bar.update(1)
            return results


def gain_sweep(processes: int = 2, gains: Sequence[float] = GAINS_K,
               cases: Sequence[int] = (1, 3)) -> pd.DataFrame:  # fmt: skip
    """Every controller on ``cases`` at each task feedback gain [1/s]."""
    jobs = [(c, n, K) for n in cases for K in gains for c in ALL_CONTROLLERS]
    return pd.DataFrame(_pool(_gain_job, jobs, processes))


def body_gain(processes: int = 2, frequencies: Sequence[float] = FREQUENCIES) -> pd.DataFrame:
    """Every controller's COM-to-command amplitude ratio at each frequency [Hz], K = 0."""
    controllers = [c for c in ALL_CONTROLLERS if c != "centering"]
    jobs = [(c, f) for f in frequencies for c in controllers]
    return pd.DataFrame(_pool(_body_gain_job, jobs, processes))


def case4_limits(processes: int = 2, zones: Sequence[float] = CASE4_ZONES) -> pd.DataFrame:
    """Case 4 at each joint-limit zone width [rad], paper's controllers and hqp."""
    jobs = [(c, d) for d in zones for c in ("partial-ik", "hybrid", "centering", "hqp")]
    return pd.DataFrame(_pool(_case4_job, jobs, processes))


def _table(frame: pd.DataFrame, index: str, columns: str, value: str, fmt: str) -> list[str]:
    pivot = frame.pivot(index=index, columns=columns, values=value)
    cols = list(pivot.columns)
    lines = [f"| {index} | " + " | ".join(str(c) for c in cols) + " |",
             "|---|" + "---|" * len(cols)]  # fmt: skip
    for key, row in pivot.iterrows():
        lines.append(f"| {key} | " + " | ".join(format(v, fmt) for v in row) + " |")
    return lines


MEASUREMENTS = ("gain", "body", "case4", "rate")
"""The measurements of this driver, in the order they run without arguments."""


DESCRIPTION = (
    "The measurements behind REPRODUCTION.md section 4: the feedback gain's margin (gain), the "
    "body's gain on the ground springs (body), case 4's stall (case4) and case 1's time scaling "
    "(rate); OUT/results/<name>.csv and .md."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``wbj mechanisms``."""
    parser.add_argument("which", nargs="*", metavar="MEASUREMENT",
                        help=f"{', '.join(MEASUREMENTS)} (default: all)")  # fmt: skip
    add_out(parser, "results/")
    add_workers(parser, 2, aliases=("--processes",), what="worker processes")
    add_progress(parser)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m wbj.experiments.mechanisms [gain] [body] [case4] [rate] [--out DIR]
    [--workers N]``."""
    parser = Parser(prog="python -m wbj.experiments.mechanisms", description=DESCRIPTION)
    add_arguments(parser)
    return invoke(parser, run, argv)


def run(args: argparse.Namespace) -> int:
    """Run the measurements ``args.which`` (default: all); returns 0."""
    unknown = [w for w in args.which if w not in MEASUREMENTS]
    if unknown:  # argparse's choices refuse an empty nargs="*" list, so checked here
        raise UsageError(f"unknown measurement(s) {', '.join(unknown)}; choose from "
                         f"{', '.join(MEASUREMENTS)}")  # fmt: skip
    PROGRESS["enabled"] = progress_of(args)
    args.processes = args.workers
    results = out_of(args) / "results"
    for which in args.which or MEASUREMENTS:
        t0 = time.perf_counter()
        if which == "gain":
            frame = gain_sweep(args.processes)
            frame["rms_mm"] = 1e3 * frame["rms_m"]
            md = [
                "# Task feedback gain K (every controller alike), default robot",
                "",
                "`python -m wbj.experiments.mechanisms gain`. RMS [mm] (before any fall; a "
                "fall is marked in the CSV), K_com = K_swing = K_rot = K [1/s].",
                "",
            ]
            for n in sorted(frame["case"].unique()):
                sub = frame[frame["case"] == n]
                md += [f"## Case {n}", "", *_table(sub, "K", "controller", "rms_mm", ".3f")]
                fell = sub[sub["fell"]]
                md += [
                    "",
                    "Falls: "
                    + (
                        ", ".join(
                            f"{r.controller} at K = {r.K:g} ({r.fall_time_s:.2f} s)"
                            for r in fell.itertuples()
                        )
                        or "none"
                    ),
                    "",
                ]
            name = "feedback_gain"
        elif which == "body":
            frame = body_gain(args.processes)
            md = [
                "# Body gain on the ground springs, every feedback gain zero",
                "",
                "`python -m wbj.experiments.mechanisms body`. A 1 cm COM sine along x on "
                "four feet; the measured COM's amplitude at the command's frequency over the "
                "command's (a kinematically exact controller on a rigid robot: 1.000), and "
                "its phase [deg] (negative: the COM lags).",
                "",
                "## Amplitude ratio",
                "",
            ]
            md += _table(frame, "frequency_hz", "controller", "gain", ".3f")
            md += ["", "## Phase [deg]", ""]
            md += _table(frame, "frequency_hz", "controller", "phase_deg", ".1f")
            name = "body_gain"
        elif which == "rate":
            frame = time_scaling(args.processes)
            frame["rms_mm"] = 1e3 * frame["rms_m"]
            md = [
                "# Case 1: quintic time scaling against a constant phase rate",
                "",
                "`python -m wbj.experiments.mechanisms rate`. The same figure-8 in 2 s "
                "(`wbj.cases.paper_case_constant_rate`); unloads: stance-foot unloading events "
                "(< 0.5 N for >= 5 ms), unloaded_s their total time.",
                "",
                frame.drop(columns=["rms_m"]).to_markdown(index=False, floatfmt=".3g"),
            ]
            name = "time_scaling_case1"
        else:
            frame = case4_limits(args.processes)
            md = ["# Case 4 with the joint-limit zone at 0.15 and 0.02 rad", "",
                  "`python -m wbj.experiments.mechanisms case4`. in_zone: share of the run "
                  "(before any fall) the FR joint spends within 0.15 rad of a limit; "
                  "command_at_a_limit: share of periods where the drive clipped some joint's "
                  "command to its limit; climb: the swing foot's highest point above its start "
                  "(the 8 is 0.30 m tall).", "",
                  frame.drop(columns=["rms_m"]).assign(rms_mm=1e3 * frame["rms_m"]).to_markdown(
                      index=False, floatfmt=".3g")]  # fmt: skip
            name = "limits_case4"
        write_text(results / f"{name}.csv", frame.to_csv(index=False, float_format="%.6g"))
        md += ["", f"Wall time {time.perf_counter() - t0:.0f} s, {args.processes} processes."]
        write_text(results / f"{name}.md", "\n".join(md) + "\n")
        print(f"wrote results/{name}.csv and .md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
