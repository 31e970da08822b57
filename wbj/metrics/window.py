"""The samples a metric may use: the commanded duration, and nothing after a fall."""

from __future__ import annotations

import numpy as np

from wbj.metrics._validate import as_array

_T_TOL = 1e-9  # [s] samples within this of the end time are kept (float round-off of t = k·dt)


def end_index(t: np.ndarray, fall_time: float | None = None, duration: float | None = None) -> int:
    """Number of leading samples a metric may use: ``t < fall_time`` and ``t <= duration``.

    Every metric of a run is computed on ``[:end_index(...)]`` so that no fallen segment (and no
    settling after the commanded trajectory) is averaged into it. The sample at the fall time is
    excluded: the fall criterion already holds there (:class:`~wbj.metrics.Fall`). If the run
    was fallen from its first sample, that one sample is kept so metrics stay defined (and the
    result says ``fell``).

    Args:
        t: sample times [s], shape (N,), increasing; ``t = 0`` is the start of the trajectory.
        fall_time: time of the fall [s] (``Fall.time``) or ``None``.
        duration: commanded duration [s] or ``None``.

    Raises:
        ValueError: bad ``t``, or no sample at or before ``duration``.
    """
    ts = as_array(t, "t", (None,))
    if len(ts) == 0:
        raise ValueError("t has no samples")
    k = len(ts)
    if duration is not None:
        k = int(np.searchsorted(ts, float(duration) + _T_TOL, side="right"))
        if k == 0:
            raise ValueError(f"no sample at or before t = {duration} s (t starts at {ts[0]})")
    if fall_time is not None:
        k = min(k, max(1, int(np.searchsorted(ts, float(fall_time), side="left"))))
    return k


def truncate_at_fall(
    t: np.ndarray,
    fall_time: float | None,
    *arrays: np.ndarray,
    duration: float | None = None,
) -> tuple[np.ndarray, ...]:
    """``(t[:k], a[:k] for a in arrays)`` with ``k = end_index(t, fall_time, duration)``."""
    k = end_index(t, fall_time, duration)
    out = [np.asarray(t)[:k]]
    for a in arrays:
        arr = np.asarray(a)
        if len(arr) != len(t):
            raise ValueError(f"array of length {len(arr)} does not match t of length {len(t)}")
        out.append(arr[:k])
    return tuple(out)
