"""The paper's figures (Figs. 1–4 and the case-4 figure) from simulated runs, and the walk's.

* :mod:`wbj.figures.tracking` — three columns (partial IK, work centering, hybrid): snapshot above
  the commanded (red) and actual (blue) path, RMS error [m] in each title, falls marked;
* :mod:`wbj.figures.zmp` — Fig. 3, ZMP (red) vs COM ground projection (blue) over the support
  triangle, hybrid above work centering;
* :mod:`wbj.figures.paper` — which case goes in which file; redraw from ``results/``;
* :mod:`wbj.figures.gif` — an animated GIF of a run or a walk, with its commanded path and
  support polygon drawn in;
* :mod:`wbj.figures.walk` — Fig. 9, side-view snapshots of a walk and the COM's ground track in
  the sequence of support triangles;
* Figs. 6–8 are drawn by their experiments: :mod:`wbj.figures.fig6_feedforward`,
  :mod:`wbj.experiments.sweep` (Fig. 7), :mod:`wbj.experiments.compare` (Fig. 8);
* :mod:`wbj.figures.io` / :mod:`wbj.figures.style` — whole-file writes; shared look.
"""

from wbj.figures.io import save_figure, write_bytes, write_frame, write_text
from wbj.figures.paper import FIGURES, FigureSpec, commanded_path, load_view, paper_figures
from wbj.figures.style import PanelInfo, RunView
from wbj.figures.tracking import FigureInfo, build_tracking_figure, tracking_figure
from wbj.figures.zmp import build_zmp_figure, zmp_figure

__all__ = [
    "FIGURES",
    "FigureInfo",
    "FigureSpec",
    "PanelInfo",
    "RunView",
    "build_tracking_figure",
    "build_zmp_figure",
    "commanded_path",
    "load_view",
    "paper_figures",
    "save_figure",
    "tracking_figure",
    "write_bytes",
    "write_frame",
    "write_text",
    "zmp_figure",
]
