"""Figure 12: crawl success rate against commanded speed, one curve per controller, on flat
ground and on 5 cm blocks (``python -m wbj walk --speed-study``, :mod:`wbj.experiments.walk_speed`).

:func:`build_speed_figure` draws the table (pure, testable); :func:`speed_figure` saves
``<base>.png`` and ``<base>.pdf``.
"""

from __future__ import annotations

import os
from pathlib import Path

from matplotlib.figure import Figure

from wbj.figures.io import save_figure
from wbj.figures.style import CONTROLLER_TITLES, figure_style

__all__ = ["build_speed_figure", "speed_figure"]

_MARKERS = {"partial-ik": "o", "centering": "x", "hybrid": "s", "task-priority": "^", "hqp": "D"}
_PANELS = (("flat", "Flat ground"), ("rough", "5 cm blocks"))


def build_speed_figure(table, sustained: dict[tuple[str, str], float]) -> Figure:
    """Two panels (flat, blocks): success rate [%] against commanded speed [cm/s] per
    controller of ``table`` (:func:`wbj.experiments.walk_speed.success_table`); the legend
    gives each controller's sustained speed."""
    fig = Figure(figsize=(7.2, 3.0))
    axes = fig.subplots(1, 2, sharey=True)
    for ax, (terrain, title) in zip(axes, _PANELS, strict=True):
        part = table[table["terrain"] == terrain]
        for controller, g in part.groupby("controller", sort=False):
            g = g.sort_values("speed_cmd_m_s")
            v = sustained.get((terrain, controller), 0.0)
            label = f"{CONTROLLER_TITLES.get(controller, controller)} ({100 * v:.0f} cm/s)"
            ax.plot(100 * g["speed_cmd_m_s"], 100 * g["success_rate"],
                    marker=_MARKERS.get(controller, "."), markersize=4, label=label)  # fmt: skip
        ax.axhline(90.0, color="0.6", linewidth=0.8, linestyle=":")
        walks = int(part["walks"].max()) if len(part) else 0
        ax.set_title(f"{title} ({walks} walk{'s' if walks != 1 else ''} per point)")
        ax.set_xlabel("commanded speed [cm/s]")
        ax.set_ylim(-5, 105)
        ax.grid(True, linewidth=0.4, alpha=0.5)
        if len(part):
            ax.legend(loc="lower left", title="controller (sustained)", title_fontsize=7)
    axes[0].set_ylabel("success [%]")
    fig.tight_layout()
    return fig


def speed_figure(table, sustained, base: str | os.PathLike[str]) -> list[Path]:
    """Build figure 12 and save it as ``<base>.png`` and ``<base>.pdf``."""
    with figure_style():
        fig = build_speed_figure(table, sustained)
        return save_figure(fig, base)
