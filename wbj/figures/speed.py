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
_ORDER = ("partial-ik", "centering", "hybrid", "task-priority", "hqp")
# curves that coincide stay visible: each controller is drawn this much to the side [cm/s]
_SHIFT = {c: 0.12 * (k - 2) for k, c in enumerate(_ORDER)}
_STYLES = {"partial-ik": "-", "centering": ":", "hybrid": "--", "task-priority": "-.", "hqp": ":"}
_PANELS = (("flat", "Flat ground"), ("rough", "5 cm blocks"))


def build_speed_figure(table, sustained: dict[tuple[str, str], float]) -> Figure:
    """Two panels (flat, blocks): success rate [%] against commanded speed [cm/s] per
    controller of ``table`` (:func:`wbj.experiments.walk_speed.success_table`), each curve
    drawn a little to the side so that equal curves stay visible; the legend gives each
    controller's sustained speed on both terrains."""
    fig = Figure(figsize=(7.2, 3.8))
    axes = fig.subplots(1, 2, sharey=True)
    handles = {}
    for ax, (terrain, title) in zip(axes, _PANELS, strict=True):
        part = table[table["terrain"] == terrain]
        present = [c for c in _ORDER if c in set(part["controller"])]
        present += [c for c in dict.fromkeys(part["controller"]) if c not in present]
        for controller in present:
            g = part[part["controller"] == controller].sort_values("speed_cmd_m_s")
            v = sustained.get((terrain, controller), 0.0)
            (line,) = ax.plot(
                100 * g["speed_cmd_m_s"] + _SHIFT.get(controller, 0.0),
                100 * g["success_rate"],
                marker=_MARKERS.get(controller, "."),
                linestyle=_STYLES.get(controller, "-"),
                markersize=4,
                label=f"{CONTROLLER_TITLES.get(controller, controller)}",
            )
            handles.setdefault(controller, line)
            line.set_gid(f"{terrain}:{controller}:{100 * v:.0f}")
        ax.axhline(90.0, color="0.6", linewidth=0.8, linestyle=":")
        walks = int(part["walks"].max()) if len(part) else 0
        ax.set_title(f"{title} ({walks} walk{'s' if walks != 1 else ''} per point)")
        ax.set_xlabel("commanded speed [cm/s] (curves drawn 0.12 apart)")
        ax.set_ylim(-5, 105)
        ax.grid(True, linewidth=0.4, alpha=0.5)
    axes[0].set_ylabel("success [%]")
    if handles:
        labels = []
        for controller, line in handles.items():
            v = [100 * sustained.get((t, controller), 0.0) for t, _ in _PANELS]
            labels.append(f"{line.get_label().split(' (')[0]}: {v[0]:.0f} / {v[1]:.0f}")
        fig.legend(list(handles.values()), labels, loc="lower center", ncol=3, frameon=False,
                   title="sustained speed [cm/s], flat / blocks", title_fontsize=7)  # fmt: skip
    fig.tight_layout(rect=(0, 0.17, 1, 1))
    return fig


def speed_figure(table, sustained, base: str | os.PathLike[str]) -> list[Path]:
    """Build figure 12 and save it as ``<base>.png`` and ``<base>.pdf``."""
    with figure_style():
        fig = build_speed_figure(table, sustained)
        return save_figure(fig, base)
