"""The paper's tracking figures (Figs. 1, 2, 4 and the case-4 figure): one column per controller.

Each column: a rendered snapshot of the robot (swing leg red) above the commanded (red) and actual
(blue) path of the tracked point in the figure-8's plane — the COM in the horizontal x–y plane,
the swing foot in the sagittal x–z plane — with the RMS error [m] in the panel title. Only the
samples before a fall form the tracking curve (the RMS window); the rest of the run is drawn faint
and dashed, and the fall is a black X labelled "fell at <t> s: <reason>". All trajectory panels
share one scale (equal axes, same limits) so the columns compare directly.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from wbj.figures.io import save_figure, write_frame
from wbj.figures.style import (
    ACTUAL,
    COMMANDED,
    CONTROLLER_TITLES,
    FALL_GID,
    PanelInfo,
    RunView,
    fall_index,
    fall_label,
    figure_style,
    padded_limits,
    rms_title,
)

__all__ = ["FigureInfo", "build_tracking_figure", "plane_axes", "tracking_data", "tracking_figure"]

_AXIS = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class FigureInfo:
    """A written figure: its files, the CSV of the data plotted, and what each panel shows."""

    name: str  # e.g. "fig1_case1"
    paths: tuple[Path, ...]  # the .png and .pdf
    data_path: Path | None  # results/<name>.csv
    panels: tuple[PanelInfo, ...]


def plane_axes(tracked: str) -> str:
    """The plane a case's figure-8 is drawn in: ``"xy"`` for the COM, ``"xz"`` for a foot."""
    return "xy" if tracked == "com" else "xz"


def tracking_data(views: Mapping[str, RunView]) -> pd.DataFrame:
    """The plotted series, long format: one row per sample per controller and series.

    Columns: controller, series (``commanded`` | ``actual``), t_s, x_m, y_m, z_m, pre_fall
    (1 for the tracking curve, 0 after a fall; always 1 for ``commanded``).
    """
    frames = []
    for name, view in views.items():
        r = view.result
        k = fall_index(r)
        n_cmd = len(view.commanded)
        dt = float(r.t[1] - r.t[0]) if len(r.t) > 1 else 0.0
        cmd = pd.DataFrame({
            "controller": name, "series": "commanded", "t_s": np.arange(n_cmd) * dt,
            "x_m": view.commanded[:, 0], "y_m": view.commanded[:, 1],
            "z_m": view.commanded[:, 2], "pre_fall": np.ones(n_cmd, dtype=np.int8),
        })  # fmt: skip
        act = pd.DataFrame({
            "controller": name, "series": "actual", "t_s": r.t,
            "x_m": r.actual[:, 0], "y_m": r.actual[:, 1], "z_m": r.actual[:, 2],
            "pre_fall": (np.arange(len(r.t)) < k).astype(np.int8),
        })  # fmt: skip
        frames += [cmd, act]
    return pd.concat(frames, ignore_index=True)


_LABEL_WIDTH = 46  # [characters] fall label line length (fits the 2.5-inch panel)
_LINE_PT = 10.0  # [pt] one line of the fall label


def _draw_path(ax, view: RunView, plane: str, title_pad: float) -> PanelInfo:
    r = view.result
    i, j = _AXIS[plane[0]], _AXIS[plane[1]]
    k = fall_index(r)
    ax.plot(view.commanded[:, i], view.commanded[:, j], color=COMMANDED, lw=1.2, zorder=2)
    ax.plot(r.actual[:k, i], r.actual[:k, j], color=ACTUAL, lw=1.3, zorder=3)
    label = fall_label(r, _LABEL_WIDTH)
    if r.fell:
        after = r.actual[max(k - 1, 0) :]
        if len(after) > 1:
            ax.plot(after[:, i], after[:, j], color=ACTUAL, lw=0.9, ls="--", alpha=0.35,
                    zorder=1)  # fmt: skip
        f = min(k, len(r.t) - 1)
        (mark,) = ax.plot(r.actual[f, i], r.actual[f, j], marker="X", ms=10, color="black",
                          mec="white", mew=0.8, ls="none", zorder=5)  # fmt: skip
        mark.set_gid(FALL_GID)
        text = ax.annotate(label, xy=(0.5, 1.0), xycoords="axes fraction", xytext=(0, 4),
                           textcoords="offset points", ha="center", va="bottom", fontsize=7.5,
                           bbox={"boxstyle": "round,pad=0.25", "fc": "white", "ec": "black",
                                 "lw": 0.6})  # fmt: skip
        text.set_gid(FALL_GID)
    ax.plot(r.actual[0, i], r.actual[0, j], marker="o", ms=3.5, color="black", ls="none",
            zorder=4)  # fmt: skip
    ax.set_title(rms_title(r), pad=title_pad)
    ax.set_xlabel(f"{plane[0]} [m]", labelpad=2)
    ax.set_ylabel(f"{plane[1]} [m]", labelpad=2)
    ax.grid(True, lw=0.4, alpha=0.4)
    return PanelInfo(r.controller, float(r.rms), bool(r.fell), r.fall_time, bool(r.fell), label)


def _draw_snapshot(ax, view: RunView, title: str) -> None:
    ax.set_title(title, fontweight="bold")
    ax.set_xticks([])
    ax.set_yticks([])
    if view.snapshot is None:
        ax.text(0.5, 0.5, "no snapshot", ha="center", va="center", transform=ax.transAxes)
        return
    ax.imshow(view.snapshot, interpolation="antialiased", aspect="auto")
    r = view.result
    when = view.snapshot_time
    if when is not None:
        fallen = r.fell and r.fall_time is not None and when >= r.fall_time - 1e-9
        note = f"t = {when:.2f} s" + (", at the fall" if fallen else "")
        ax.text(
            0.02,
            0.97,
            note,
            transform=ax.transAxes,
            ha="left",
            va="top",
            fontsize=7.5,
            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.85},
        )
    for side in ax.spines.values():
        side.set_linewidth(0.5)


# Layout [inches]: each column is _COL wide, its panels _PANEL wide from _LEFT.
_COL, _LEFT, _PANEL = 3.3, 0.66, 2.5
_TOP, _SNAP_TITLE, _BOTTOM = 0.42, 0.26, 0.78


def build_tracking_figure(
    views: Mapping[str, RunView],
    title: str,
    controllers: Sequence[str] | None = None,
) -> tuple[Figure, tuple[PanelInfo, ...]]:
    """The figure (not saved) and its panels' info; columns in ``controllers`` order (default:
    the order of ``views``). Build it inside :func:`~wbj.figures.style.figure_style`."""
    names = list(controllers) if controllers is not None else list(views)
    names = [c for c in names if c in views]
    if not names:
        raise ValueError("no run to draw")
    first = views[names[0]].result
    plane = plane_axes(first.tracked)
    i, j = _AXIS[plane[0]], _AXIS[plane[1]]
    pts = [views[c].commanded[:, [i, j]] for c in names]
    pts += [views[c].result.actual[: fall_index(views[c].result)][:, [i, j]] for c in names]
    xlim, ylim = padded_limits(np.concatenate(pts))

    snap_h = 0.75 * _PANEL  # 4:3 snapshots
    panel_h = _PANEL * (ylim[1] - ylim[0]) / (xlim[1] - xlim[0])
    labels = [fall_label(views[c].result, _LABEL_WIDTH) for c in names]
    lines = max((lab.count("\n") + 1 for lab in labels if lab), default=0)
    title_pad = 4.0 + (lines * _LINE_PT + 9.0 if lines else 0.0)  # [pt]
    gap = 0.12 + (title_pad + 16.0) / 72.0  # [in] RMS title and fall label
    width = _COL * len(names)
    height = _TOP + _SNAP_TITLE + snap_h + gap + panel_h + _BOTTOM
    fig = Figure(figsize=(width, height))

    def box(x0: float, y_top: float, w: float, h: float) -> list[float]:
        return [x0 / width, 1.0 - (y_top + h) / height, w / width, h / height]

    panels = []
    for col, name in enumerate(names):
        view = views[name]
        x0 = col * _COL + _LEFT
        snap = fig.add_axes(box(x0, _TOP + _SNAP_TITLE, _PANEL, snap_h))
        _draw_snapshot(snap, view, CONTROLLER_TITLES.get(name, name))
        ax = fig.add_axes(box(x0, _TOP + _SNAP_TITLE + snap_h + gap, _PANEL, panel_h))
        panels.append(_draw_path(ax, view, plane, title_pad))
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.set_aspect("equal", adjustable="box")
        ax.ticklabel_format(useOffset=False)
        ax.xaxis.set_major_locator(MaxNLocator(5))
        ax.yaxis.set_major_locator(MaxNLocator(6))
    handles = [Line2D([], [], color=COMMANDED, lw=1.2), Line2D([], [], color=ACTUAL, lw=1.3)]
    names_ = ["commanded", "actual"]
    if any(views[c].result.fell for c in names):  # fall entries only where a run fell
        handles += [Line2D([], [], color=ACTUAL, lw=0.9, ls="--", alpha=0.35),
                    Line2D([], [], marker="X", ms=8, color="black", ls="none")]  # fmt: skip
        names_ = ["commanded", "actual, to the fall", "actual after the fall", "fall"]
    handles.append(Line2D([], [], marker="o", ms=3.5, color="black", ls="none"))
    names_.append("start")
    fig.legend(handles, names_, loc="lower center", ncol=len(handles), frameon=False,
               bbox_to_anchor=(0.5, 0.0))  # fmt: skip
    fig.suptitle(title, fontsize=10, y=1.0 - 0.12 / height, va="top")
    return fig, tuple(panels)


def tracking_figure(
    name: str,
    views: Mapping[str, RunView],
    title: str,
    figures_dir: str | os.PathLike[str],
    results_dir: str | os.PathLike[str] | None = None,
    controllers: Sequence[str] | None = None,
) -> FigureInfo:
    """Build and save ``<figures_dir>/<name>.png`` and ``.pdf`` (and the plotted data as
    ``<results_dir>/<name>.csv`` if ``results_dir`` is given); see :func:`build_tracking_figure`."""
    data_path = None
    if results_dir is not None:
        data_path = write_frame(Path(results_dir) / f"{name}.csv", tracking_data(views))
    with figure_style():
        fig, panels = build_tracking_figure(views, title, controllers)
        paths = save_figure(fig, Path(figures_dir) / name)
    return FigureInfo(name, tuple(paths), data_path, panels)
