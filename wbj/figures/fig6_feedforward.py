"""Figure 6: feedforward replay vs feedback (hybrid) on robots that differ from the nominal one.

Three panels of tracking RMS [mm] (log axis; before any fall): (left) each robot of the grid, the
command recorded on the nominal robot and replayed open loop (FF) beside the hybrid with
feedback (FB) on the same robot; (middle) feedback latency of state and reference (the replay
has no feedback); (right) a delay inside the servo's position loop, with the oscillation it
causes (RMS of the joints' fast part, mrad, the lower row). Colour = case; solid = feedback,
dashed = replay; a filled ``X`` marks a run that fell. :func:`render` returns the PNG and PDF bytes
(deterministic: no software / date metadata).
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from typing import Any

import matplotlib as mpl
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:purple")
_STYLE = {"feedback": "-", "feedforward": "--"}


def find_row(rows: Sequence[Any], case: str, mode: str, robot: str = "nominal",
             latency_ms: float = 0.0, servo_delay_ms: float = 0.0) -> Any:  # fmt: skip
    """The row of ``rows`` (:class:`wbj.experiments.realrobot.RowResult`) of that run, or
    ``None``."""
    for r in rows:
        if (r.case, r.mode, r.robot, r.latency_ms, r.servo_delay_ms) == (
            case, mode, robot, latency_ms, servo_delay_ms,
        ):  # fmt: skip
            return r
    return None


def _plot(ax, xs: Sequence[float], series: Sequence[Any], value, colour: str, style: str) -> None:
    pts = [(x, r) for x, r in zip(xs, series, strict=True) if r is not None]
    if not pts:
        return
    x = [p[0] for p in pts]
    y = [max(value(p[1]), 1e-3) for p in pts]
    ax.plot(x, y, style, color=colour, lw=1.5, alpha=0.9)
    for xi, yi, (_, r) in zip(x, y, pts, strict=True):
        if r.fell:
            ax.plot(xi, yi, "X", color=colour, ms=9, mec="black", mew=0.8, zorder=5)
        else:
            ax.plot(xi, yi, "o", color="white", ms=5, mec=colour, mew=1.4, zorder=5)


def _rms(r: Any) -> float:
    return r.rms_m * 1e3


def _osc(r: Any) -> float:
    return r.oscillation_rms_rad * 1e3


def render(rows: Sequence[Any], robots: Sequence[str], latencies_ms: Sequence[float],
           servo_delays_ms: Sequence[float]) -> dict[str, bytes]:  # fmt: skip
    """The figure for ``rows`` (:class:`wbj.experiments.realrobot.RowResult`) and the grid's
    robots, latencies [ms] and servo delays [ms]; ``{"png": bytes, "pdf": bytes}``."""
    cases = sorted({r.case for r in rows})
    lat = [0.0, *latencies_ms]
    dly = [0.0, *servo_delays_ms]
    with mpl.rc_context({"font.size": 8, "pdf.fonttype": 42}):
        fig = Figure(figsize=(12, 7.5))  # no pyplot: no backend or global figure state
        grid = fig.add_gridspec(2, 3, width_ratios=(2.2, 1, 1))
        ax_robot = fig.add_subplot(grid[:, 0])
        ax_lat = fig.add_subplot(grid[0, 1])
        ax_dly = fig.add_subplot(grid[0, 2])
        ax_osc = fig.add_subplot(grid[1, 2], sharex=ax_dly)
        ax_lat_osc = fig.add_subplot(grid[1, 1], sharex=ax_lat)
        for i, case in enumerate(cases):
            colour = _COLOURS[i % len(_COLOURS)]
            for mode, style in _STYLE.items():
                by_robot = [find_row(rows, case, mode, robot) for robot in robots]
                _plot(ax_robot, range(len(robots)), by_robot, _rms, colour, style)
                if mode == "feedback":
                    by_lat = [find_row(rows, case, mode, latency_ms=d) for d in lat]
                else:  # an open-loop replay has no feedback: the same run at every latency
                    by_lat = [find_row(rows, case, mode)] * len(lat)
                _plot(ax_lat, lat, by_lat, _rms, colour, style)
                _plot(ax_lat_osc, lat, by_lat, _osc, colour, style)
                by_dly = [find_row(rows, case, mode, servo_delay_ms=d) for d in dly]
                _plot(ax_dly, dly, by_dly, _rms, colour, style)
                _plot(ax_osc, dly, by_dly, _osc, colour, style)
        for ax in (ax_robot, ax_lat, ax_dly, ax_osc, ax_lat_osc):
            ax.set_yscale("log")
            ax.grid(True, alpha=0.3)
        ax_robot.set_xticks(range(len(robots)), list(robots), rotation=35, ha="right")
        ax_robot.set_ylabel("tracking RMS before any fall [mm]")
        ax_robot.set_title("command recorded on the nominal robot, run on another")
        ax_lat.set_title("feedback latency (state and reference)")
        ax_dly.set_title("delay inside the servo loop")
        ax_lat.set_ylabel("RMS [mm]")
        ax_lat_osc.set_ylabel("joint oscillation RMS [mrad]")
        ax_lat_osc.set_xlabel("latency [ms]")
        ax_osc.set_xlabel("servo delay [ms]")
        handles = [Line2D([], [], color=_COLOURS[i % len(_COLOURS)], lw=2, label=c)
                   for i, c in enumerate(cases)]  # fmt: skip
        handles += [
            Line2D([], [], color="grey", ls="-", label="feedback (hybrid)"),
            Line2D([], [], color="grey", ls="--", label="feedforward replay"),
            Line2D([], [], color="grey", ls="", marker="X", ms=8, mec="black", label="fell"),
        ]
        fig.suptitle("The real-robot experiment in simulation: a replay recorded on the nominal "
                     "robot vs feedback on the robot it runs on", y=0.995, fontsize=10)  # fmt: skip
        fig.legend(handles=handles, loc="upper center", ncol=len(handles), frameon=False,
                   bbox_to_anchor=(0.5, 0.965))  # fmt: skip
        fig.tight_layout(rect=(0, 0, 1, 0.93))
        out: dict[str, bytes] = {}
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=120, metadata={"Software": None})
        out["png"] = buf.getvalue()
        buf = io.BytesIO()
        fig.savefig(buf, format="pdf",
                    metadata={"Creator": None, "Producer": None, "CreationDate": None})  # fmt: skip
        out["pdf"] = buf.getvalue()
    return out
