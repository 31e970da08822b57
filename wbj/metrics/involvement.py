"""Whole-body involvement: how much the legs that are *not* doing the task move."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from wbj.metrics._validate import as_array
from wbj.model import LEGS


def legs_not_in_task(stance: Sequence[str], tracked: str) -> tuple[str, ...]:
    """The legs whose motion counts as involvement, in LEGS order.

    * swing-foot task (``tracked`` is a leg): the stance legs — the paper's "whole-body
      involvement in a swing-leg task";
    * COM task with a raised foot: the raised leg, which has no job (it only has to stay up);
    * COM task with four feet: none — every leg carries the body, so ``()`` and the
      involvement is 0.0 by definition.
    """
    bad = [leg for leg in stance if leg not in LEGS]
    if bad:
        raise ValueError(f"unknown leg(s) {bad} in stance; legs are {LEGS}")
    if tracked == "com":
        return tuple(leg for leg in LEGS if leg not in stance)
    if tracked not in LEGS:
        raise ValueError(f"tracked must be 'com' or a leg name {LEGS}, got {tracked!r}")
    if tracked in stance:
        raise ValueError(f"tracked leg {tracked!r} is in the stance {tuple(stance)}")
    return tuple(leg for leg in LEGS if leg in stance)


def involvement(q_a: np.ndarray, legs: Sequence[str]) -> float:
    """Joint-space path length of ``legs`` [rad]: ``Σ_joints ∫ |q̇_j| dt``.

    Computed as the total variation ``Σ_j Σ_i |q_j(t_{i+1}) − q_j(t_i)|`` of the sampled joint
    angles (exact for piecewise-monotone motion between samples), summed over the 3 joints of each
    leg in ``legs``. Returns 0.0 for ``legs == ()`` (see :func:`legs_not_in_task`) or N = 1.

    Args:
        q_a: measured joint angles [rad], shape (N, 12), LEGS order, (hip_roll, hip_pitch, knee).
        legs: leg names.
    """
    q = as_array(q_a, "q_a", (None, 12))
    if len(q) == 0:
        raise ValueError("involvement needs at least one sample, got N = 0")
    bad = [leg for leg in legs if leg not in LEGS]
    if bad:
        raise ValueError(f"unknown leg(s) {bad}; legs are {LEGS}")
    cols = [3 * LEGS.index(leg) + j for leg in legs for j in range(3)]
    if not cols:
        return 0.0
    return float(np.abs(np.diff(q[:, cols], axis=0)).sum())
