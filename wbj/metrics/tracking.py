"""Tracking error: the paper's RMS error of the tracked point (Figs. 1, 2, 4)."""

from __future__ import annotations

import numpy as np

from wbj.metrics._validate import as_array, same_length


def rms_error(desired: np.ndarray, actual: np.ndarray) -> float:
    """Root mean square of the Euclidean tracking error [m].

    ``sqrt(mean_i ‖desired_i − actual_i‖²)`` over the samples, equally weighted (the simulator
    logs at a fixed rate, so this is the time-RMS).

    Args:
        desired: desired positions [m], shape (N, 3), N >= 1.
        actual: actual positions [m], shape (N, 3).

    Raises:
        ValueError: wrong shape, N = 0, different N or non-finite values.
    """
    d = as_array(desired, "desired", (None, 3))
    a = as_array(actual, "actual", (None, 3))
    n = same_length(desired=d, actual=a)
    if n == 0:
        raise ValueError("rms_error needs at least one sample, got N = 0")
    return float(np.sqrt(np.mean(np.sum((d - a) ** 2, axis=1))))
