"""Stance-foot slip: how far the feet that should stay put moved on the ground."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from wbj.metrics._validate import as_array
from wbj.model import LEGS


def stance_indices(stance: Sequence[str] | Sequence[int] | np.ndarray) -> np.ndarray:
    """Leg indices (into LEGS) of ``stance``: leg names, integer indices or a (4,) bool mask."""
    arr = np.asarray(stance)
    if arr.dtype == bool:
        if arr.shape != (4,):
            raise ValueError(f"a stance mask must have shape (4,), got {arr.shape}")
        return np.flatnonzero(arr)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"stance must be a non-empty sequence of legs, got {stance!r}")
    if arr.dtype.kind in "US":
        bad = [s for s in arr.tolist() if s not in LEGS]
        if bad:
            raise ValueError(f"unknown leg(s) {bad} in stance; legs are {LEGS}")
        idx = np.array([LEGS.index(s) for s in arr.tolist()])
    elif arr.dtype.kind in "iu":
        idx = arr.astype(int)
        if np.any((idx < 0) | (idx > 3)):
            raise ValueError(f"stance indices must be in 0..3, got {idx.tolist()}")
    else:
        raise ValueError(f"stance must be leg names, indices or a bool mask, got {stance!r}")
    if len(set(idx.tolist())) != len(idx):
        raise ValueError(f"stance lists a leg twice: {stance!r}")
    return np.sort(idx)


def stance_slip_series(
    contact_point: np.ndarray, stance: Sequence[str] | Sequence[int] | np.ndarray
) -> np.ndarray:
    """Horizontal displacement [m] of each stance foot from its first sample, shape (N, k).

    ``‖c_xy(t_i) − c_xy(t_0)‖`` per stance leg (columns in LEGS order).

    Args:
        contact_point: world contact point of each foot [m], shape (N, 4, 3), N >= 1.
        stance: the stance legs, see :func:`stance_indices`.
    """
    c = as_array(contact_point, "contact_point", (None, 4, 3))
    if len(c) == 0:
        raise ValueError("stance slip needs at least one sample, got N = 0")
    idx = stance_indices(stance)
    xy = c[:, idx, :2]
    return np.linalg.norm(xy - xy[:1], axis=2)


def stance_slip(
    contact_point: np.ndarray, stance: Sequence[str] | Sequence[int] | np.ndarray
) -> float:
    """Largest horizontal displacement [m] of any stance foot from where it started.

    ``max_{i, leg} ‖c_xy,leg(t_i) − c_xy,leg(t_0)‖`` — the paper's "twisting of the stance legs"
    shows up as feet dragged or slipping on the ground. Shapes as in :func:`stance_slip_series`.
    """
    return float(stance_slip_series(contact_point, stance).max())


def stance_slip_rms(
    contact_point: np.ndarray, stance: Sequence[str] | Sequence[int] | np.ndarray
) -> float:
    """RMS over samples and stance feet of the horizontal displacement from the start [m]."""
    return float(np.sqrt(np.mean(stance_slip_series(contact_point, stance) ** 2)))
