"""Body rotation: the paper's first qualitative measure ("minimises body rotation")."""

from __future__ import annotations

import numpy as np

from wbj.metrics._validate import as_array

ROTATION_TOL = 1e-6
"""Largest ``‖RᵀR − I‖`` (max abs entry) and ``|det R − 1|`` accepted for a rotation matrix."""


def _check_rotations(R: np.ndarray, name: str) -> None:
    err = np.abs(np.einsum("nji,njk->nik", R, R) - np.eye(3)).max(axis=(1, 2))
    det = np.linalg.det(R)
    bad = np.flatnonzero((err > ROTATION_TOL) | (np.abs(det - 1.0) > ROTATION_TOL))
    if bad.size:
        raise ValueError(
            f"{name} is not a rotation matrix at sample {int(bad[0])} "
            f"(|RᵀR − I| = {err[bad[0]]:.2g}, det = {det[bad[0]]:.6g})"
        )


def rotation_angle(R_b: np.ndarray, R_0: np.ndarray) -> np.ndarray:
    """Angle [rad] of the rotation from ``R_0`` to each ``R_b``: ``angle(R_0ᵀ R_b,i)``, shape (N,).

    Computed as ``atan2(‖vee(E − Eᵀ)‖/2, (tr E − 1)/2)``, accurate near 0 and π (unlike arccos).

    Args:
        R_b: world-from-body rotations, shape (N, 3, 3).
        R_0: the reference (start) orientation, shape (3, 3).
    """
    R = as_array(R_b, "R_b", (None, 3, 3))
    R0 = as_array(R_0, "R_0", (3, 3))
    _check_rotations(R, "R_b")
    _check_rotations(R0[None], "R_0")
    E = np.einsum("ji,njk->nik", R0, R)
    s = 0.5 * np.linalg.norm(
        np.stack([E[:, 2, 1] - E[:, 1, 2], E[:, 0, 2] - E[:, 2, 0], E[:, 1, 0] - E[:, 0, 1]], 1),
        axis=1,
    )
    c = 0.5 * (np.trace(E, axis1=1, axis2=2) - 1.0)
    return np.arctan2(s, c)


def body_rotation_rms(R_b: np.ndarray, R_0: np.ndarray) -> float:
    """RMS over the samples of the body's rotation angle from ``R_0`` [rad].

    ``sqrt(mean_i angle(R_0ᵀ R_b,i)²)``; see :func:`rotation_angle` for shapes. N >= 1.
    """
    ang = rotation_angle(R_b, R_0)
    if ang.size == 0:
        raise ValueError("body_rotation_rms needs at least one sample, got N = 0")
    return float(np.sqrt(np.mean(ang**2)))
