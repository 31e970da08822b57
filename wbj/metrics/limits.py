"""How much a run leans on the joint limits: the share of time some joint is in its limit zone."""

from __future__ import annotations

import numpy as np

from wbj.metrics._validate import as_array
from wbj.model import JOINT_LOWER, JOINT_NAMES, JOINT_UPPER, N_JOINTS


def joint_limit_activity(q_a: np.ndarray, zone: float) -> tuple[float, str | None]:
    """Fraction of samples in which any joint is within ``zone`` [rad] of a limit, and the joint
    that is there most often (``None`` if none ever is).

    ``zone`` is the controllers' ``d_lim``: inside it the joint-limit task is active.
    ``q_a``: (N, 12) [rad].
    """
    q = as_array(q_a, "q_a", (None, N_JOINTS))
    if not zone > 0:
        raise ValueError(f"zone must be > 0 [rad], got {zone}")
    near = (q > JOINT_UPPER - zone) | (q < JOINT_LOWER + zone)  # (N, 12)
    if len(q) == 0:
        return 0.0, None
    per_joint = near.mean(axis=0)
    worst = int(np.argmax(per_joint))
    return float(near.any(axis=1).mean()), JOINT_NAMES[worst] if per_joint[worst] > 0 else None
