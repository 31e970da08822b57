"""Figure 6: feedforward replay vs feedback (hybrid) under lower friction and feedback latency.

Two columns (the friction sweep, the latency sweep), three rows: tracking RMS [mm], largest stance
foot slip [mm] (both over the samples before a fall) and the fraction of the case completed before
a fall. Colour = case; solid line = feedback, dashed = feedforward replay; a filled ``X`` marks a
run that fell, an open circle one that did not. :func:`render` returns the PNG and PDF bytes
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


def _metric(row: Any, name: str) -> float:
    if name == "rms":
        return row.rms_m * 1e3
    if name == "slip":
        return row.max_stance_slip_m * 1e3
    done = row.fall_time_s if row.fell else row.duration_s
    return done / row.duration_s


def _pick(rows: Sequence[Any], case: str, mode: str, friction: float, latency_ms: float) -> Any:
    for r in rows:
        if (r.case, r.mode, r.friction, r.latency_ms) == (case, mode, friction, latency_ms):
            return r
    return None


def _plot_series(ax, xs: Sequence[float], series: Sequence[Any], name: str, colour: str,
                 style: str) -> None:  # fmt: skip
    pts = [(x, r) for x, r in zip(xs, series, strict=True) if r is not None]
    if not pts:
        return
    x = [p[0] for p in pts]
    y = [_metric(p[1], name) for p in pts]
    ax.plot(x, y, style, color=colour, lw=1.6, alpha=0.9)
    for xi, yi, (_, r) in zip(x, y, pts, strict=True):
        if r.fell:
            ax.plot(xi, yi, "X", color=colour, ms=10, mec="black", mew=0.8, zorder=5)
        else:
            ax.plot(xi, yi, "o", color="white", ms=6, mec=colour, mew=1.6, zorder=5)


def render(rows: Sequence[Any], frictions: Sequence[float],
           latencies_ms: Sequence[float]) -> dict[str, bytes]:  # fmt: skip
    """The figure for ``rows`` (:class:`wbj.experiments.realrobot.RowResult`), friction values
    [-] and
    latencies [ms] of the grid; ``{"png": bytes, "pdf": bytes}``."""
    cases = sorted({r.case for r in rows})
    names = (("rms", "tracking RMS before a fall [mm]"),
             ("slip", "max stance-foot slip before a fall [mm]"),
             ("done", "fraction of the case done before a fall"))  # fmt: skip
    with mpl.rc_context({"font.size": 9, "pdf.fonttype": 42}):
        fig = Figure(figsize=(10, 9.5))  # no pyplot: no backend or global figure state
        axes = fig.subplots(3, 2, sharex="col")
        for i, case in enumerate(cases):
            colour = _COLOURS[i % len(_COLOURS)]
            for mode, style in _STYLE.items():
                fr = [_pick(rows, case, mode, mu, 0.0) for mu in frictions]
                if mode == "feedback":
                    lat = [_pick(rows, case, mode, 1.0, d) for d in latencies_ms]
                else:  # an open-loop replay has no feedback: the same run at every latency
                    lat = [_pick(rows, case, mode, 1.0, 0.0)] * len(latencies_ms)
                for row_i, (name, _) in enumerate(names):
                    _plot_series(axes[row_i, 0], range(len(frictions)), fr, name, colour, style)
                    _plot_series(axes[row_i, 1], latencies_ms, lat, name, colour, style)
        for row_i, (name, label) in enumerate(names):
            for col in range(2):
                ax = axes[row_i, col]
                ax.grid(True, alpha=0.3)
                if name in ("rms", "slip"):
                    ax.set_yscale("log")
                else:
                    ax.set_ylim(-0.05, 1.08)
                if col == 0:
                    ax.set_ylabel(label)
        axes[0, 0].set_title("lower friction during the case (latency 0)")
        axes[0, 1].set_title("feedback latency (μ = 1.0; replay has none)")
        axes[-1, 0].set_xlabel("foot-ground friction coefficient μ [-]")
        axes[-1, 1].set_xlabel("feedback latency [ms]")
        # friction values equally spaced, decreasing: worse conditions to the right in both columns
        axes[-1, 0].set_xticks(range(len(frictions)), [f"{mu:g}" for mu in frictions])
        axes[-1, 1].set_xticks(list(latencies_ms))
        handles = [Line2D([], [], color=_COLOURS[i % len(_COLOURS)], lw=2, label=c)
                   for i, c in enumerate(cases)]  # fmt: skip
        handles += [
            Line2D([], [], color="grey", ls="-", label="feedback (hybrid)"),
            Line2D([], [], color="grey", ls="--", label="feedforward replay"),
            Line2D([], [], color="grey", ls="", marker="X", ms=9, mec="black", label="fell"),
            Line2D([], [], color="grey", ls="", marker="o", mfc="white", ms=6, label="no fall"),
        ]
        fig.suptitle("Real-robot mismatches in simulation: feedforward replay vs feedback "
                     "(hybrid controller)", y=0.99, fontsize=11)  # fmt: skip
        fig.legend(handles=handles, loc="upper center", ncol=len(handles), frameon=False,
                   bbox_to_anchor=(0.5, 0.965))  # fmt: skip
        fig.tight_layout(rect=(0, 0, 1, 0.93))
        out: dict[str, bytes] = {}
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=130, metadata={"Software": None})
        out["png"] = buf.getvalue()
        buf = io.BytesIO()
        fig.savefig(buf, format="pdf",
                    metadata={"Creator": None, "Producer": None, "CreationDate": None})  # fmt: skip
        out["pdf"] = buf.getvalue()
    return out
