"""The paper's Fig. 3: ZMP (red) vs the COM's ground projection (blue) for case 2, over the
support triangle (grey), hybrid on top and work centering below, as in the paper.

The ZMP is the centre of pressure of the measured contact forces (drawn where it is defined,
:attr:`~wbj.results.SimResult.zmp_valid`). As in the tracking figures, only the samples before a
fall are the solid curves; the rest is faint and dashed, and the fall is a black X (at the COM
projection) labelled "fell at <t> s: <reason>". Both panels share one scale (equal axes).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon
from matplotlib.ticker import MaxNLocator

from wbj.figures.io import save_figure, write_frame
from wbj.figures.style import (
    ACTUAL,
    COMMANDED,
    CONTROLLER_TITLES,
    FALL_GID,
    POLYGON,
    PanelInfo,
    RunView,
    fall_index,
    fall_label,
    figure_style,
    padded_limits,
)
from wbj.figures.tracking import FigureInfo

__all__ = ["ZMP_ORDER", "ZMP_SMOOTHING", "build_zmp_figure", "smoothed", "zmp_data", "zmp_figure"]

ZMP_ORDER = ("hybrid", "centering")
"""Rows of Fig. 3, top to bottom (the paper: hybrid top, work centering bottom)."""


def zmp_data(views: Mapping[str, RunView]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The plotted series and the support polygons.

    Returns ``(series, polygons)``: series has one row per sample per controller — controller,
    t_s, zmp_x_m, zmp_y_m, zmp_valid, zmp_mean_x_m, zmp_mean_y_m (the
    :data:`ZMP_SMOOTHING` mean drawn solid), com_ground_x_m, com_ground_y_m, pre_fall; polygons has
    controller, vertex, x_m, y_m (the support polygon of each run, counter-clockwise).
    """
    series, polys = [], []
    for name, view in views.items():
        r = view.result
        n = len(r.t)
        mean = smoothed(r.zmp, r.zmp_valid)
        series.append(pd.DataFrame({
            "controller": name, "t_s": r.t, "zmp_x_m": r.zmp[:, 0], "zmp_y_m": r.zmp[:, 1],
            "zmp_valid": r.zmp_valid.astype(np.int8),
            "zmp_mean_x_m": mean[:, 0], "zmp_mean_y_m": mean[:, 1],
            "com_ground_x_m": r.com_ground[:, 0], "com_ground_y_m": r.com_ground[:, 1],
            "pre_fall": (np.arange(n) < fall_index(r)).astype(np.int8),
        }))  # fmt: skip
        poly = r.support_polygon
        polys.append(pd.DataFrame({
            "controller": name, "vertex": np.arange(len(poly)),
            "x_m": poly[:, 0], "y_m": poly[:, 1],
        }))  # fmt: skip
    return pd.concat(series, ignore_index=True), pd.concat(polys, ignore_index=True)


ZMP_SMOOTHING = 25
"""Samples (25 ms at 1 kHz) of the centred moving mean drawn over the raw ZMP.

The centre of pressure of a spring-damper contact jumps from sample to sample as the feet chatter;
the raw 1 kHz ZMP is drawn faint and its 25 ms mean solid. The metrics in the panel titles
(and in ``results/summary.csv``) use the raw samples."""


def smoothed(xy: np.ndarray, valid: np.ndarray, window: int = ZMP_SMOOTHING) -> np.ndarray:
    """Centred moving mean of (N, 2) ``xy`` over the ``valid`` samples in ``window`` samples;
    NaN where fewer than half the window is valid."""
    v = np.asarray(valid, dtype=float)
    x = np.where(v[:, None] > 0, np.nan_to_num(np.asarray(xy, dtype=float)), 0.0)
    kernel = np.ones(int(window))
    den = np.convolve(v, kernel, mode="same")
    out = np.full(x.shape, np.nan)
    ok = den >= 0.5 * window
    for d in range(x.shape[1]):
        num = np.convolve(x[:, d], kernel, mode="same")
        out[ok, d] = num[ok] / den[ok]
    return out


def _masked(xy: np.ndarray, valid: np.ndarray) -> np.ndarray:
    out = np.array(xy, dtype=float)
    out[~np.asarray(valid, dtype=bool)] = np.nan  # break the line where the ZMP is undefined
    return out


_LINE_PT = 10.0  # [pt] one line of the fall label


def _draw(ax, r, title_pad: float) -> PanelInfo:
    k = fall_index(r)
    ax.add_patch(Polygon(r.support_polygon, closed=True, fc=POLYGON, ec="0.45", lw=0.8,
                         alpha=0.55, zorder=0))  # fmt: skip
    raw = _masked(r.zmp, r.zmp_valid)
    mean = smoothed(r.zmp, r.zmp_valid)
    ax.plot(raw[:k, 0], raw[:k, 1], color=COMMANDED, lw=0.5, alpha=0.3, zorder=2)
    ax.plot(mean[:k, 0], mean[:k, 1], color=COMMANDED, lw=1.3, zorder=3)
    ax.plot(r.com_ground[:k, 0], r.com_ground[:k, 1], color=ACTUAL, lw=1.5, zorder=4)
    label = fall_label(r, width=60)
    if r.fell:
        s = max(k - 1, 0)
        ax.plot(mean[s:, 0], mean[s:, 1], color=COMMANDED, lw=0.8, ls="--", alpha=0.35, zorder=1)
        ax.plot(r.com_ground[s:, 0], r.com_ground[s:, 1], color=ACTUAL, lw=0.8, ls="--",
                alpha=0.35, zorder=1)  # fmt: skip
        f = min(k, len(r.t) - 1)
        (mark,) = ax.plot(*r.com_ground[f], marker="X", ms=10, color="black", mec="white",
                          mew=0.8, ls="none", zorder=6)  # fmt: skip
        mark.set_gid(FALL_GID)
        text = ax.annotate(label, xy=(0.5, 1.0), xycoords="axes fraction", xytext=(0, 4),
                           textcoords="offset points", ha="center", va="bottom", fontsize=7.5,
                           bbox={"boxstyle": "round,pad=0.25", "fc": "white", "ec": "black",
                                 "lw": 0.6})  # fmt: skip
        text.set_gid(FALL_GID)
    ax.plot(*r.com_ground[0], marker="o", ms=3.5, color="black", ls="none", zorder=5)
    name = CONTROLLER_TITLES.get(r.controller, r.controller)
    when = "before the fall: " if r.fell else ""
    ax.set_title(
        f"{name}\n{when}max |ZMP − COM| {r.max_zmp_com_distance:.3g} m, "
        f"min ZMP margin {r.min_zmp_margin:.3g} m",
        pad=title_pad,
    )
    ax.set_xlabel("x [m]", labelpad=2)
    ax.set_ylabel("y [m]", labelpad=2)
    ax.grid(True, lw=0.4, alpha=0.4)
    return PanelInfo(r.controller, float(r.rms), bool(r.fell), r.fall_time, bool(r.fell), label)


# Layout [inches]
_WIDTH, _LEFT, _PANEL = 5.4, 0.75, 4.4
_TOP, _BOTTOM = 0.45, 0.95


def build_zmp_figure(
    views: Mapping[str, RunView], title: str, order: Sequence[str] = ZMP_ORDER
) -> tuple[Figure, tuple[PanelInfo, ...]]:
    """The figure (not saved), one row per controller of ``order`` present in ``views``."""
    names = [c for c in order if c in views]
    if not names:
        raise ValueError(f"Fig. 3 needs a run of one of {tuple(order)}")
    pts = []
    for c in names:
        r = views[c].result
        k = fall_index(r)
        pts += [r.support_polygon, r.com_ground[:k], smoothed(r.zmp, r.zmp_valid)[:k]]
    xlim, ylim = padded_limits(np.concatenate(pts), pad=0.05)
    panel_h = _PANEL * (ylim[1] - ylim[0]) / (xlim[1] - xlim[0])
    fell = any(views[c].result.fell for c in names)
    title_pad = 4.0 + (2 * _LINE_PT + 9.0 if fell else 0.0)  # [pt]
    gap = 0.78 + (title_pad + 4.0) / 72.0  # [in] x label, x ticks, two-line title, fall label
    height = _TOP + len(names) * (gap + panel_h) + _BOTTOM - 0.45
    fig = Figure(figsize=(_WIDTH, height))
    panels = []
    y = _TOP - 0.45
    for name in names:
        y += gap
        ax = fig.add_axes([_LEFT / _WIDTH, 1.0 - (y + panel_h) / height, _PANEL / _WIDTH,
                           panel_h / height])  # fmt: skip
        y += panel_h
        panels.append(_draw(ax, views[name].result, title_pad))
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.set_aspect("equal", adjustable="box")
        ax.xaxis.set_major_locator(MaxNLocator(6))
    handles = [
        Line2D([], [], color=COMMANDED, lw=1.3),
        Line2D([], [], color=COMMANDED, lw=0.5, alpha=0.4),
        Line2D([], [], color=ACTUAL, lw=1.5),
        Patch(fc=POLYGON, ec="0.45", alpha=0.55),
    ]
    labels = ["ZMP, 25 ms mean", "ZMP, raw 1 kHz", "COM ground projection", "support triangle"]
    if fell:  # fall entries only where a run fell
        handles += [Line2D([], [], color="0.4", lw=0.8, ls="--", alpha=0.5),
                    Line2D([], [], marker="X", ms=8, color="black", ls="none")]  # fmt: skip
        labels += ["after the fall", "fall"]
    fig.legend(handles, labels, loc="lower center", ncol=3, frameon=False,
               bbox_to_anchor=(0.5, 0.0))  # fmt: skip
    fig.suptitle(title, fontsize=10, y=1.0 - 0.1 / height, va="top")
    return fig, tuple(panels)


def zmp_figure(
    name: str,
    views: Mapping[str, RunView],
    title: str,
    figures_dir: str | os.PathLike[str],
    results_dir: str | os.PathLike[str] | None = None,
    order: Sequence[str] = ZMP_ORDER,
) -> FigureInfo:
    """Build and save ``<figures_dir>/<name>.png`` and ``.pdf``; the plotted data go to
    ``<results_dir>/<name>.csv`` and the support polygons to ``<name>_support.csv``."""
    chosen = {c: views[c] for c in order if c in views}
    data_path = None
    if results_dir is not None:
        series, polys = zmp_data(chosen)
        data_path = write_frame(Path(results_dir) / f"{name}.csv", series)
        write_frame(Path(results_dir) / f"{name}_support.csv", polys)
    with figure_style():
        fig, panels = build_zmp_figure(chosen, title, order)
        paths = save_figure(fig, Path(figures_dir) / name)
    return FigureInfo(name, tuple(paths), data_path, panels)
