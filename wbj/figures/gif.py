"""An animated GIF of a run from its rendered frames (``run(..., snapshot_times=...)``)."""

from __future__ import annotations

import io
import os
from collections.abc import Mapping

import numpy as np

from wbj.figures.io import write_bytes

__all__ = ["GIF_FPS", "GIF_SIZE", "gif_times", "write_gif"]

GIF_FPS = 10.0  # [frames per second of case time]
GIF_SIZE = (240, 180)  # [px] width, height: small files


def gif_times(case_time: float, fps: float = GIF_FPS) -> tuple[float, ...]:
    """Frame times [s] from 0 to ``case_time`` [s] at ``fps`` frames per second."""
    n = int(np.floor(case_time * fps + 1e-9)) + 1
    return tuple(round(k / fps, 9) for k in range(n))


def write_gif(
    path: str | os.PathLike[str], frames: Mapping[float, np.ndarray], fps: float = GIF_FPS
) -> None:
    """Write ``frames`` (time [s] -> (H, W, 3) uint8), in time order, as a looping GIF, whole."""
    from PIL import Image

    images = [Image.fromarray(np.asarray(frames[t], dtype=np.uint8)) for t in sorted(frames)]
    if not images:
        raise ValueError("no frames to write")
    images = [im.convert("P", palette=Image.Palette.ADAPTIVE, colors=128) for im in images]
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:],
                   duration=round(1000.0 / fps), loop=0, optimize=False)  # fmt: skip
    write_bytes(path, buf.getvalue())
