"""Figure 9: a crawl over rough terrain.

Top row: side-view snapshots at mid-swing of evenly spaced steps (the swing leg red). Bottom: the
walk seen from above: the blocks (shaded by height), each swing's support triangle (grey), the
footholds (black ``+``), the commanded COM path (red) and the COM's ground track (blue); a fall
is a black ``X``.

:func:`build_walk_figure` draws a finished walk (pure, testable); :func:`walk_figure` walks, takes
the snapshots and saves ``<base>.png`` and ``<base>.pdf``.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Polygon, Rectangle

from wbj.figures.io import save_figure
from wbj.figures.style import ACTUAL, COMMANDED, POLYGON, figure_style

__all__ = ["SNAPSHOT_SIZE", "SnapshotTaker", "build_walk_figure", "walk_figure"]

SNAPSHOT_SIZE = (400, 300)  # [px] side-view snapshot
SNAPSHOT_ELEVATION = 0.10  # [m] camera above the body's target point: nearly a side view
SNAPSHOT_DISTANCE = 0.42  # [m] camera to the robot's right


class SnapshotTaker:
    """``walk(..., on_sample=taker)``: a side-view snapshot at mid-swing of each of ``steps``.

    ``self.snapshots`` maps a step index to ``(walk time [s], (H, W, 3) uint8 image)``."""

    def __init__(self, steps, size: tuple[int, int] = SNAPSHOT_SIZE) -> None:
        self.steps = set(int(s) for s in steps)
        self.size = size
        self.snapshots: dict[int, tuple[float, np.ndarray]] = {}

    def __call__(self, walker, state) -> None:
        plan = walker.plan
        if plan is None or plan.index not in self.steps or plan.index in self.snapshots:
            return
        if walker.phase not in ("swing", "replay"):
            return
        gait = walker.gait
        mid = gait.lift_time + 0.5 * gait.move_time  # [s] into the swing
        if walker.phase == "replay":
            mid += gait.shift_time + gait.shift_hold
        if walker.phase_samples * walker.dt + 1e-9 >= mid:
            from wbj.sim.camera import side_view

            image = side_view(
                walker.world,
                *self.size,
                SNAPSHOT_ELEVATION,
                SNAPSHOT_DISTANCE,
                highlight_leg=plan.leg,
            ).image
            self.snapshots[plan.index] = (walker.t, image)


def _terrain_patches(ax, terrain, x_lim) -> None:
    top = max(terrain.max_height, 1e-6)
    for b in terrain.blocks():
        if b.x_max < x_lim[0] or b.x_min > x_lim[1]:
            continue
        shade = 0.93 - 0.45 * b.top / top
        ax.add_patch(Rectangle((b.x_min, b.y_min), b.x_max - b.x_min, b.y_max - b.y_min,
                               facecolor=(shade, shade * 0.97, shade * 0.9), edgecolor="white",
                               lw=0.4, zorder=0))  # fmt: skip


def build_walk_figure(result, snapshots: dict[int, tuple[float, np.ndarray]]) -> Figure:
    """Figure 9 for ``result`` (:class:`~wbj.locomotion.walk.WalkResult`) and its snapshots
    (step index -> (time [s], image))."""
    trace = result.trace
    n_snap = max(1, len(snapshots))
    with figure_style():
        fig = Figure(figsize=(7.2, 4.9))
        grid = fig.add_gridspec(2, n_snap, height_ratios=(1.0, 1.9), hspace=0.22, wspace=0.04,
                                left=0.09, right=0.98, top=0.93, bottom=0.2)  # fmt: skip
        for j, (index, (t, image)) in enumerate(sorted(snapshots.items())):
            ax = fig.add_subplot(grid[0, j])
            ax.imshow(image)
            ax.set_axis_off()
            leg = result.plans[index].leg
            ax.set_title(f"step {index + 1} ({leg} swing)\nt = {t:.1f} s", fontsize=7.5)
        ax = fig.add_subplot(grid[1, :])
        com = trace.com
        feet = np.array([p.foothold.ground[:2] for p in result.plans]) if result.plans else None
        pts = [com[:, :2]] + ([feet] if feet is not None else [])
        allp = np.vstack(pts)
        x_lim = (float(allp[:, 0].min()) - 0.08, float(allp[:, 0].max()) + 0.08)
        y_lim = (float(allp[:, 1].min()) - 0.04, float(allp[:, 1].max()) + 0.04)
        _terrain_patches(ax, result.terrain_map, x_lim)
        colours = mpl.colormaps["viridis"](np.linspace(0.0, 0.9, max(1, len(result.plans))))
        for k, plan in enumerate(result.plans):
            ax.add_patch(Polygon(plan.support_xy, closed=True, facecolor=POLYGON, alpha=0.10,
                                 edgecolor="none"))  # fmt: skip
            ax.add_patch(Polygon(plan.support_xy, closed=True, fill=False, edgecolor=colours[k],
                                 lw=0.9, label="support triangle of each swing (colour: step)"
                                 if k == 0 else None))  # fmt: skip
        if feet is not None:
            ax.plot(feet[:, 0], feet[:, 1], "+", color="black", ms=5, mew=1.0, label="footholds")
        ref = trace.com_ref
        ok = np.all(np.isfinite(ref), axis=1)
        if ok.any():
            ax.plot(np.where(ok, ref[:, 0], np.nan), np.where(ok, ref[:, 1], np.nan), "-",
                    color=COMMANDED, lw=1.2, label="commanded COM")  # fmt: skip
        else:
            goals = np.array([p.com_goal[:2] for p in result.plans])
            ax.plot(goals[:, 0], goals[:, 1], "-", color=COMMANDED, lw=1.2,
                    label="planned COM goals")  # fmt: skip
        ax.plot(com[:, 0], com[:, 1], "-", color=ACTUAL, lw=1.0, label="COM ground track")
        if result.fell:
            ax.plot(com[-1, 0], com[-1, 1], "X", color="black", ms=9,
                    label=f"fell: {result.cause}")  # fmt: skip
        ax.set_xlim(*x_lim)
        ax.set_ylim(*y_lim)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m] (walking direction)")
        ax.set_ylabel("y [m]")
        m = result.measures
        terrain = result.terrain + (f" (seed {result.seed})" if result.terrain == "rough" else "")
        ax.set_title(
            f"{result.controller}, {result.option}: {m.steps}/{result.steps_asked} steps on "
            f"{terrain} terrain, {m.distance_m:.2f} m, "
            f"min. static margin {m.min_margin_m * 100:.1f} cm",
            fontsize=8.5,
        )
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=6.5, ncol=3,
                  frameon=False)  # fmt: skip
    return fig


def walk_figure(base: str | os.PathLike[str], terrain: str = "rough", seed: int = 0,
                steps: int = 12, controller: str = "hybrid", option: str = "plain",
                n_snapshots: int = 4) -> list[Path]:  # fmt: skip
    """Walk, take ``n_snapshots`` snapshots on evenly spaced steps, save figure 9 at ``base``."""
    from wbj.locomotion.walk import walk

    chosen = np.unique(np.round(np.linspace(steps / n_snapshots - 1, steps - 1, n_snapshots)))
    taker = SnapshotTaker(chosen.astype(int))
    result = walk(terrain, seed, steps, controller, option, on_sample=taker)
    fig = build_walk_figure(result, taker.snapshots)
    return save_figure(fig, base)
