"""Animated GIFs a person would watch: 20 frames per second of robot time, 480×360, with the
commanded COM path and the support polygon drawn into each frame.

* :func:`gif_times` / :func:`write_gif`: frames rendered by ``run(..., snapshot_times=...)``
  (``python -m wbj reproduce --gif``), optionally annotated by an ``overlay``;
* :func:`case_overlay`: that overlay for a paper case (commanded path red, support polygon grey,
  measured COM blue), with the camera of :meth:`wbj.sim.World.render` recomputed from the logged
  body position;
* :class:`WalkGifRecorder`: the walk's animation (``python -m wbj walk --gif``), side view.

Frames play in real time: each lasts ``1 / fps`` s, one GIF delay unit of 10 ms divides it.
"""

from __future__ import annotations

import io
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import numpy as np

from wbj.figures.io import write_bytes

__all__ = [
    "GIF_FPS",
    "GIF_SIZE",
    "WalkGifRecorder",
    "case_overlay",
    "draw_overlay",
    "gif_times",
    "write_gif",
]

GIF_FPS = 20.0  # [frames per second of robot time]: real-time playback at 50 ms per frame
GIF_SIZE = (480, 360)  # [px] width, height
_COMMANDED = (214, 39, 40)  # red, as the figures' commanded paths
_ACTUAL = (31, 79, 214)  # blue, the measured COM
_POLYGON_FILL = (120, 120, 120, 70)  # translucent grey support polygon
_POLYGON_EDGE = (60, 60, 60, 255)
_PATH_EVERY = 10  # [control periods] the walk's commanded COM path is drawn from every 10th

Overlay = Callable[[float, np.ndarray], np.ndarray]
"""``overlay(t, image) -> image``: annotates the frame of time ``t`` [s]."""


def gif_times(case_time: float, fps: float = GIF_FPS) -> tuple[float, ...]:
    """Frame times [s] from 0 to ``case_time`` [s] at ``fps`` frames per second."""
    if not (np.isfinite(case_time) and case_time >= 0 and fps > 0):
        raise ValueError(f"need case_time >= 0 s and fps > 0, got {case_time}, {fps}")
    n = int(np.floor(case_time * fps + 1e-9)) + 1
    return tuple(round(k / fps, 9) for k in range(n))


def _palette(image: np.ndarray):
    from PIL import Image

    return Image.fromarray(np.asarray(image, dtype=np.uint8)).convert(
        "P", palette=Image.Palette.ADAPTIVE, colors=128
    )


def _encode(images: Sequence, fps: float) -> bytes:
    if not images:
        raise ValueError("no frames to write")
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=list(images[1:]),
                   duration=round(1000.0 / fps), loop=0, optimize=False)  # fmt: skip
    return buf.getvalue()


def write_gif(path: str | os.PathLike[str], frames: Mapping[float, np.ndarray],
              fps: float = GIF_FPS, overlay: Overlay | None = None) -> Path:  # fmt: skip
    """Write ``frames`` (time [s] -> (H, W, 3) uint8), in time order, as a looping GIF, whole;
    each frame first goes through ``overlay`` if given. Returns the path."""
    images = []
    for t in sorted(frames):
        image = np.asarray(frames[t], dtype=np.uint8)
        images.append(_palette(overlay(t, image) if overlay is not None else image))
    return write_bytes(path, _encode(images, fps))


def draw_overlay(image: np.ndarray, commanded_px: np.ndarray | None = None,
                 polygon_px: np.ndarray | None = None, com_px: np.ndarray | None = None,
                 trail_px: np.ndarray | None = None, label: str = "") -> np.ndarray:  # fmt: skip
    """(H, W, 3) uint8 ``image`` with, in pixel coordinates: the support polygon (m, 2) filled
    grey, the commanded COM path (n, 2) red, the measured COM's trail (k, 2) and point (2,) blue,
    and ``label`` at the top left. NaN points are skipped."""
    from PIL import Image, ImageDraw

    base = Image.fromarray(np.asarray(image, dtype=np.uint8)).convert("RGBA")
    layer = Image.new("RGBA", base.size, (0, 0, 0, 0))
    pen = ImageDraw.Draw(layer)

    def pts(a):
        if a is None:
            return []
        a = np.atleast_2d(np.asarray(a, dtype=float))
        return [tuple(p) for p in a[np.all(np.isfinite(a), axis=1)].tolist()]

    poly = pts(polygon_px)
    if len(poly) >= 3:
        pen.polygon(poly, fill=_POLYGON_FILL, outline=_POLYGON_EDGE)
    elif len(poly) == 2:
        pen.line(poly, fill=_POLYGON_EDGE, width=2)
    path = pts(commanded_px)
    if len(path) >= 2:
        pen.line(path, fill=(*_COMMANDED, 255), width=2)
    trail = pts(trail_px)
    if len(trail) >= 2:
        pen.line(trail, fill=(*_ACTUAL, 200), width=2)
    for x, y in pts(com_px):
        pen.ellipse(
            [x - 4, y - 4, x + 4, y + 4], fill=(*_ACTUAL, 255), outline=(255, 255, 255, 255)
        )
    if label:
        pen.rectangle([0, 0, 7 * len(label) + 8, 16], fill=(255, 255, 255, 190))
        pen.text((4, 2), label, fill=(0, 0, 0, 255))
    return np.asarray(Image.alpha_composite(base, layer).convert("RGB"))


# ---------------------------------------------------------------------------- paper cases
def _render_camera(x_b: np.ndarray, highlight_leg: str | None, size: tuple[int, int]):
    """The view and projection of :meth:`wbj.sim.World.render` for a body at ``x_b`` (3,) [m]."""
    from wbj.sim._pybullet import pybullet as pb
    from wbj.sim.camera import CameraImage

    target = np.array(x_b, dtype=float)
    target[2] *= 0.6
    side = -1.0 if highlight_leg is not None and highlight_leg[1] == "R" else 1.0
    eye = target + np.array([0.38, 0.30 * side, 0.20])
    view = pb.computeViewMatrix(eye.tolist(), target.tolist(), [0, 0, 1])
    proj = pb.computeProjectionMatrixFOV(fov=45.0, aspect=size[0] / size[1], nearVal=0.02,
                                         farVal=5.0)  # fmt: skip
    w, h = size
    return CameraImage(
        np.zeros((h, w, 3), np.uint8),
        np.array(view, dtype=float).reshape(4, 4).T,
        np.array(proj, dtype=float).reshape(4, 4).T,
    )


def case_overlay(result, commanded: np.ndarray | None = None,
                 highlight_leg: str | None = None) -> Overlay:  # fmt: skip
    """The overlay of a paper-case GIF: the commanded path (M, 3) [m] of the tracked point (red;
    default ``result.desired``; a COM path is drawn on the ground), the support polygon of the
    stance feet's contact points (grey) and the measured COM's ground point (blue), at each
    frame's time.

    ``result`` is the run's :class:`~wbj.results.SimResult`; pass ``highlight_leg`` as given to
    the render (it sets the camera's side). In ``reproduce``: ``write_gif(path, run.snapshots,
    overlay=case_overlay(run.result, highlight_leg=case.swing_leg))``.
    """
    from wbj.metrics.support import support_polygon
    from wbj.model import LEGS
    from wbj.sim.camera import project

    idx = [LEGS.index(leg) for leg in result.stance]
    t_log = np.asarray(result.t, dtype=float)
    cmd = np.asarray(result.desired if commanded is None else commanded, dtype=float)

    def overlay(t: float, image: np.ndarray) -> np.ndarray:
        k = int(np.clip(np.searchsorted(t_log, t - 1e-9), 0, len(t_log) - 1))
        h, w = image.shape[:2]
        cam = _render_camera(np.asarray(result.x_b[k]), highlight_leg, (w, h))
        feet = np.asarray(result.contact_point[k])[idx]
        ground_z = float(feet[:, 2].mean())
        poly_xy = support_polygon(feet[:, :2])
        poly = np.c_[poly_xy, np.full(len(poly_xy), ground_z)]
        com = np.asarray(result.com[k], dtype=float)
        path = cmd.copy()
        if result.tracked == "com":
            path[:, 2] = ground_z
        return draw_overlay(
            image, project(path, cam), project(poly, cam),
            project([[com[0], com[1], ground_z]], cam), label=f"t = {t:.2f} s",
        )  # fmt: skip

    return overlay


# ---------------------------------------------------------------------------- walking
class WalkGifRecorder:
    """Collects the frames of a walk: pass it as ``walk(..., on_sample=recorder)``, then
    :meth:`write`. Every ``1 / fps`` s of robot time it renders the side view
    (:func:`wbj.sim.camera.side_view`, the swing leg red) and draws the commanded COM path
    so far (red, on the ground), the support polygon of the feet down (grey) and the measured
    COM's ground point and trail (blue)."""

    def __init__(self, fps: float = GIF_FPS, size: tuple[int, int] = GIF_SIZE) -> None:
        if not fps > 0 or min(size) <= 0:
            raise ValueError(f"need fps > 0 and a positive size, got {fps}, {size}")
        self.fps = float(fps)
        self.size = (int(size[0]), int(size[1]))
        self.images: list = []
        self._next = 0.0  # [s] time of the next frame
        self._commanded: list[np.ndarray] = []
        self._trail: list[np.ndarray] = []
        self._samples = 0

    def __call__(self, walker, state) -> None:
        from wbj.sim.camera import project, side_view

        row = walker.log._rows[-1]  # (t, com, com_ref, x_b, ...) of this sample
        t, com, com_ref = row[0], row[1], row[2]
        ground_z = float(np.mean(state.contact_point[:, 2]))
        self._samples += 1
        if self._samples % _PATH_EVERY == 1:  # the commanded path, every 10 ms
            if np.all(np.isfinite(com_ref)):
                self._commanded.append(np.array([com_ref[0], com_ref[1]]))
            elif walker.plan is not None:  # an open-loop replay: the plan's goal
                self._commanded.append(walker.plan.com_goal[:2].copy())
        if t + 1e-9 < self._next:
            return
        self._next += 1.0 / self.fps
        self._trail.append(np.array([com[0], com[1]]))
        swinging = walker.plan is not None and walker.phase in ("swing", "replay")
        cam = side_view(walker.world, *self.size,
                        highlight_leg=walker.plan.leg if swinging else None)  # fmt: skip
        stance = np.array(row[8], dtype=bool)
        feet = np.asarray(state.contact_point)[stance]
        from wbj.metrics.support import support_polygon

        poly_xy = support_polygon(feet[:, :2])
        poly = np.c_[poly_xy, np.full(len(poly_xy), ground_z)]
        cmd = np.array(self._commanded) if self._commanded else None
        cmd3 = None if cmd is None else np.c_[cmd, np.full(len(cmd), ground_z)]
        trail = np.array(self._trail)
        trail3 = np.c_[trail, np.full(len(trail), ground_z)]
        plan = walker.plan
        label = f"t = {t:5.2f} s"
        if plan is not None:
            label += f"   step {plan.index + 1} ({plan.leg})   {walker.phase}"
        image = draw_overlay(cam.image, None if cmd3 is None else project(cmd3, cam),
                             project(poly, cam), project([[com[0], com[1], ground_z]], cam),
                             project(trail3, cam), label)  # fmt: skip
        self.images.append(_palette(image))

    def write(self, path: str | os.PathLike[str], result=None) -> Path:
        """Write the frames as a looping GIF (real time), whole; returns the path."""
        return write_bytes(path, _encode(self.images, self.fps))
