"""Input checks of the public API: each bad input is a ``ValueError`` saying what is wrong."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from wbj.model import LEGS, STANCE_SETS


def as_array(value, shape: tuple[int, ...], name: str) -> np.ndarray:
    """``value`` as a finite float64 array of exactly ``shape``; ``ValueError`` otherwise."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a numeric array of shape {shape}") from None
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite, got {arr!r}")
    return arr


_EYE3 = np.eye(3)
_EYE3.setflags(write=False)


def rotation(value, name: str = "R_b", tol: float = 1e-6) -> np.ndarray:
    """A (3, 3) rotation matrix (orthonormal, det +1 within ``tol``).

    The determinant's sign is taken in plain floats (numpy's ``det`` costs ~2 µs on a 3×3): it
    is only looked at once every entry of ``RᵀR − I`` is within ``tol`` (≪ 1), where ``|det R|``
    is within a few ``tol`` of 1, far from any rounding of its sign."""
    R = as_array(value, (3, 3), name)
    if np.abs(R.T @ R - _EYE3).max() > tol or _det3(R.tolist()) < 0:
        raise ValueError(f"{name} must be a rotation matrix (orthonormal, det +1), got {R!r}")
    return R


def _det3(m: list[list[float]]) -> float:
    """The determinant of a 3×3 matrix given as three rows of floats (cofactors of row 0)."""
    (a, b, c), (d, e, f), (g, h, i) = m
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)


def leg(value) -> str:
    """A leg name of :data:`wbj.model.LEGS`."""
    if not isinstance(value, str) or value not in LEGS:
        raise ValueError(f"unknown leg {value!r}; legs are {LEGS}")
    return value


def stance(value: Sequence[str]) -> tuple[str, ...]:
    """A stance set normalised to ``LEGS`` order: three or four distinct known legs."""
    if isinstance(value, str):
        raise ValueError(f"stance must be a sequence of leg names, got the string {value!r}")
    try:
        legs = [leg(v) for v in value]
    except TypeError:
        raise ValueError(f"stance must be a sequence of leg names, got {value!r}") from None
    if len(set(legs)) != len(legs):
        raise ValueError(f"stance has a repeated leg: {tuple(legs)}")
    if len(legs) < 3:
        raise ValueError(
            f"the whole-body Jacobians need at least three stance feet, got {len(legs)}: "
            f"{tuple(legs)}"
        )
    normalised = tuple(sorted(legs, key=LEGS.index))
    assert normalised in STANCE_SETS
    return normalised
