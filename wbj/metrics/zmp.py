"""Zero-moment point as the centre of pressure of the ground contact forces (flat ground)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wbj.metrics._validate import as_array

MIN_TOTAL_NORMAL_FORCE = 1.0  # [N]
"""Below this total normal force the centre of pressure is flagged invalid [N].

≈ 4 % of the robot's weight (2.75 kg · 9.81 m/s² ≈ 27 N): the robot is then essentially airborne
(or bouncing), and a weighted mean of a few tenths of a newton of contact noise means nothing."""


@dataclass(frozen=True, eq=False)
class CenterOfPressure:
    """Centre of pressure per sample, with an explicit validity flag instead of NaN.

    Attributes:
        xy: (N, 2) [m]. Where ``valid``, the normal-force-weighted mean of the contact points;
            elsewhere a finite placeholder, the unweighted mean of the contact points of that
            sample — use it only for plotting, mask it with ``valid`` for any metric.
        valid: (N,) bool, total normal force >= ``min_total_normal_force``.
        normal_force: (N,) [N], the total (clamped, see :func:`center_of_pressure`) normal force.
    """

    xy: np.ndarray
    valid: np.ndarray
    normal_force: np.ndarray


def center_of_pressure(
    contact_force: np.ndarray,
    contact_point: np.ndarray,
    min_total_normal_force: float = MIN_TOTAL_NORMAL_FORCE,
) -> CenterOfPressure:
    """ZMP of the robot on flat, level ground = centre of pressure of the foot contact forces.

    On a flat ground plane (normal +z) with point contacts the ZMP is
    ``p = Σ_i f_z,i · c_i / Σ_i f_z,i`` over the contact points ``c_i`` (x, y). Negative normal
    forces are clamped to 0: the ground cannot pull, and a spring-damper contact's damping term
    briefly reports a pull as a foot lifts off. Tangential forces do not move the CoP on flat
    ground. Legs not in contact should log zero force (their contact point is then irrelevant).

    Args:
        contact_force: world-frame ground reaction force on each foot [N], shape (N, 4, 3),
            legs in LEGS order.
        contact_point: world-frame contact point of each foot [m], shape (N, 4, 3) (z unused).
        min_total_normal_force: samples whose total normal force is below this [N] are flagged
            invalid, see :data:`MIN_TOTAL_NORMAL_FORCE`.

    Returns:
        :class:`CenterOfPressure` with ``xy`` (N, 2), ``valid`` (N,), ``normal_force`` (N,).
    """
    f = as_array(contact_force, "contact_force", (None, 4, 3))
    c = as_array(contact_point, "contact_point", (None, 4, 3))
    if len(f) != len(c):
        raise ValueError(
            f"contact_force and contact_point must have the same N, got {len(f)} and {len(c)}"
        )
    if not (np.isfinite(min_total_normal_force) and min_total_normal_force > 0):
        raise ValueError(f"min_total_normal_force must be > 0 [N], got {min_total_normal_force}")
    fz = np.clip(f[:, :, 2], 0.0, None)  # (N, 4)
    total = fz.sum(axis=1)
    valid = total >= min_total_normal_force
    weighted = np.einsum("nl,nlk->nk", fz, c[:, :, :2]) / np.where(valid, total, 1.0)[:, None]
    xy = np.where(valid[:, None], weighted, c[:, :, :2].mean(axis=1))
    return CenterOfPressure(xy=xy, valid=valid, normal_force=total)
