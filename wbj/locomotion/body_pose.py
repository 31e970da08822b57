"""A body pose for each support polygon: height and pitch that follow the footholds.

For a set of four ground points (the feet after a step), the body is put

* at the COM height ``com_height`` [m] above the mean height of the four feet (the height the
  robot settled at on flat ground, so on flat ground nothing changes), and
* pitched by the slope of the line from the mean hind foot to the mean front foot, clipped to
  :data:`MAX_PITCH` (or to a larger ``max_pitch``: a flight of stairs' incline): on a step up
  the front legs do not fold and the hind legs do not stretch
  (each keeps about its nominal length). Roll stays level (the feet of a side are at one height
  only on average, and the crawl's stance is wide: 0.148 m).

:func:`body_pose` is used both by the step planner (the COM goal's height and the rotation
reference of the controllers) and by the foothold planner (where the legs will be).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from wbj.model import LEGS

__all__ = ["MAX_PITCH", "BodyPose", "body_pose", "pitch_rotation"]

MAX_PITCH = 0.1  # [rad] the body's pitch reference is clipped to this (5.7 deg)


class BodyPose(NamedTuple):
    """The body pose chosen for one support polygon (world frame, SI units)."""

    com_z: float  # [m] COM height reference
    pitch: float  # [rad] nose-up pitch (about -y), positive nose up
    R_b: np.ndarray  # (3, 3) world-from-body rotation reference


def pitch_rotation(pitch: float) -> np.ndarray:
    """(3, 3) world-from-body rotation of a body pitched nose-up by ``pitch`` [rad]."""
    c, s = math.cos(pitch), math.sin(pitch)
    # nose up: body x tilts towards +z, a rotation about the world y axis by -pitch
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def body_pose(feet_ground: np.ndarray, com_height: float, max_pitch: float = MAX_PITCH) -> BodyPose:
    """The body pose for the four ground points ``feet_ground`` (4, 3) [m, LEGS order] and the
    COM height ``com_height`` [m] above their mean height, the pitch clipped to ``max_pitch``
    [rad] (default :data:`MAX_PITCH`)."""
    feet = np.asarray(feet_ground, dtype=float)
    if feet.shape != (4, 3) or not np.all(np.isfinite(feet)):
        raise ValueError(f"feet_ground must be a finite (4, 3) array [m], got {feet.shape}")
    if not (math.isfinite(com_height) and com_height > 0):
        raise ValueError(f"com_height must be finite and > 0 [m], got {com_height}")
    if not (math.isfinite(max_pitch) and 0 <= max_pitch < math.pi / 2):
        raise ValueError(f"max_pitch must be in [0, pi/2) [rad], got {max_pitch}")
    front = feet[[LEGS.index("FL"), LEGS.index("FR")]].mean(axis=0)
    hind = feet[[LEGS.index("BL"), LEGS.index("BR")]].mean(axis=0)
    run = float(front[0] - hind[0])
    pitch = math.atan2(float(front[2] - hind[2]), run) if run > 1e-6 else 0.0
    pitch = max(-max_pitch, min(max_pitch, pitch))
    return BodyPose(float(feet[:, 2].mean()) + com_height, pitch, pitch_rotation(pitch))
