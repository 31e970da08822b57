"""Internal horizontal squeeze of the stance feet: the part of their ground forces that cancels.

With the feet anchored by static friction and the legs position-servoed, a servo command whose
feet do not have the shape of the real feet makes the legs push against each other through the
ground. That force pair does nothing to the body; it only uses up friction. Per sample, each
loaded foot's horizontal force is split into its share of the net horizontal force (in
proportion to its normal force, the share a rigid body at rest would see) and the rest, the
internal squeeze.
"""

from __future__ import annotations

import numpy as np

from wbj.metrics._validate import as_array

SQUEEZE_END_WINDOW = 0.1  # [s] the end value averages the last 100 ms of the window


def internal_squeeze(contact_force: np.ndarray, stance_idx: list[int]) -> np.ndarray:
    """(N,) [N] the mean, over the stance feet that carry load, of
    ``|f_xy,i − (f_z,i / Σ f_z) Σ f_xy|``; 0 where no stance foot is loaded.

    Args:
        contact_force: (N, 4, 3) [N] ground force on each foot, world axes, LEGS order.
        stance_idx: the stance legs' indices in LEGS order.
    """
    f = as_array(contact_force, "contact_force", (None, 4, 3))[:, list(stance_idx)]
    fz = np.clip(f[:, :, 2], 0.0, None)  # (N, k)
    total = fz.sum(axis=1)  # (N,)
    loaded = fz > 0.0
    share = np.where(total[:, None] > 0, fz / np.where(total > 0, total, 1.0)[:, None], 0.0)
    net = f[:, :, :2].sum(axis=1)  # (N, 2)
    rest = np.linalg.norm(f[:, :, :2] - share[:, :, None] * net[:, None, :], axis=2)  # (N, k)
    count = loaded.sum(axis=1)
    return np.where(count > 0, (rest * loaded).sum(axis=1) / np.maximum(count, 1), 0.0)


def squeeze_summary(t: np.ndarray, squeeze: np.ndarray, k: int) -> tuple[float, float]:
    """``(mean, end)`` [N] of a squeeze series over the first ``k`` samples: the mean over them,
    and the mean over their last :data:`SQUEEZE_END_WINDOW` (at rest after a case)."""
    ts = as_array(t, "t", (None,))[:k]
    s = as_array(squeeze, "squeeze", (len(t),))[:k]
    if k < 1:
        raise ValueError(f"squeeze_summary needs k >= 1 samples, got {k}")
    tail = ts >= ts[-1] - SQUEEZE_END_WINDOW + 1e-12
    return float(s.mean()), float(s[tail].mean())
