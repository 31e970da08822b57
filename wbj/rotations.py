"""Elementary rotations about the body axes (numeric twins of ``derivations.legs.rot_x/rot_y``)."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["rot_x", "rot_y"]


def rot_x(a: float) -> np.ndarray:
    """(3, 3) rotation by ``a`` [rad] about x (the hip-roll axis)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    """(3, 3) rotation by ``a`` [rad] about y (the hip-pitch and knee axes)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
