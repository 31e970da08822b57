"""3D replays of runs and walks in the browser, each one self-contained HTML file.

It sits beside :mod:`wbj.figures`: it reads results (a paper case's
:class:`~wbj.results.SimResult`, a walk's :class:`~wbj.locomotion.walk.WalkResult`) and nothing
below it imports it. The pieces, one concept each:

* :mod:`wbj.replay.scene`: a run resampled at the replay's frame rate (:class:`ReplayRun`);
* :mod:`wbj.replay.meshcat_scene`: that run as meshcat objects and one animation;
* :mod:`wbj.replay.html`: the page (meshcat's viewer inlined), its writer and Jupyter iframe;
* :mod:`wbj.replay.browser`: headless Chromium over its DevTools pipe (tests, screenshots);
* :mod:`wbj.replay.view`: ``wbj view DIR_OR_FILE`` (``python -m wbj view``).

``docs/replay.md`` says why meshcat, and what the page shows.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from wbj.replay.html import iframe_html, page_html, write_page
from wbj.replay.scene import DEFAULT_FPS, ReplayRun, run_from_result, run_from_walk

__all__ = [
    "DEFAULT_FPS",
    "Replay",
    "ReplayRun",
    "compare_html",
    "replay",
    "replay_run",
    "to_html",
    "walk_to_html",
]


def replay_run(result, fps: float = DEFAULT_FPS, *, engine: str | None = None,
               robot: str | None = None, title: str | None = None) -> ReplayRun:  # fmt: skip
    """The :class:`ReplayRun` of a SimResult or a walk (anything with a ``trace``)."""
    if isinstance(result, ReplayRun):
        return result
    if hasattr(result, "trace") and hasattr(result, "terrain_map"):
        return run_from_walk(result, fps, engine=engine, title=title)
    if not hasattr(result, "t"):
        raise ValueError(f"cannot replay a {type(result).__name__}: not a SimResult or a walk")
    return run_from_result(result, fps, engine=engine, robot=robot, title=title)


def to_html(result, path: str | os.PathLike[str], fps: float = DEFAULT_FPS, *,
            engine: str | None = None, robot: str | None = None) -> Path:  # fmt: skip
    """Write the replay of one run (a :class:`~wbj.results.SimResult` or a walk) to ``path``.

    ``fps`` [frames per second of robot time]; ``engine`` and ``robot`` name them in the
    caption (a SimResult does not record them). Returns the path. ``ValueError`` (nothing
    written) for a run with no samples or a path that cannot be written."""
    return write_page(path, [replay_run(result, fps, engine=engine, robot=robot)], fps)


def walk_to_html(result, path: str | os.PathLike[str], fps: float = DEFAULT_FPS, *,
                 engine: str | None = None) -> Path:  # fmt: skip
    """Write the replay of a walk (:class:`~wbj.locomotion.walk.WalkResult`): terrain blocks
    and stairs, the commanded and measured COM, the feet down. See :func:`to_html`."""
    return write_page(path, [run_from_walk(result, fps, engine=engine)], fps)


def compare_html(
    results: Sequence,
    path: str | os.PathLike[str],
    fps: float = DEFAULT_FPS,
    *,
    engine: str | None = None,
    titles: Sequence[str] | None = None,
) -> Path:
    """Write several runs side by side in one file, on one clock (e.g. partial IK and hybrid on
    case 1): run ``k`` stands :data:`~wbj.replay.meshcat_scene.SPACING` [m] beside run 0."""
    results = list(results)
    if not results:
        raise ValueError("compare_html needs at least one result")
    if titles is not None and len(titles) != len(results):
        raise ValueError(f"{len(titles)} titles for {len(results)} results")
    runs = [
        replay_run(r, fps, engine=engine, title=None if titles is None else titles[k])
        for k, r in enumerate(results)
    ]
    return write_page(path, runs, fps)


class Replay:
    """A replay to show inline in Jupyter (``display(replay(result))``): an ``<iframe srcdoc>``
    holding the whole page. ``html`` is the page itself; :meth:`save` writes it."""

    def __init__(self, runs: Sequence[ReplayRun], fps: float = DEFAULT_FPS,
                 height: int = 520) -> None:  # fmt: skip
        self.runs = tuple(runs)
        self.fps = float(fps)
        self.height = int(height)
        self.html = page_html(self.runs, self.fps)

    def __repr__(self) -> str:
        titles = ", ".join(r.title for r in self.runs)
        return f"Replay({titles}: {len(self.runs[0].t)} frames at {self.fps:g} per second)"

    def _repr_html_(self) -> str:
        return iframe_html(self.html, self.height)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the page to ``path`` (see :func:`to_html`)."""
        return write_page(path, self.runs, self.fps)


def replay(*results, fps: float = DEFAULT_FPS, engine: str | None = None,
           height: int = 520) -> Replay:  # fmt: skip
    """A :class:`Replay` of one or more runs (side by side) for Jupyter."""
    if not results:
        raise ValueError("replay needs at least one result")
    return Replay([replay_run(r, fps, engine=engine) for r in results], fps, height)
