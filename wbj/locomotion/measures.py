"""Measures of a walk from its trace: distance, speed, stance slip, static stability margin."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from wbj.locomotion.log import WalkTrace
from wbj.metrics.slip import stance_slip
from wbj.metrics.support import SUPPORT_FORCE, stability_margin_series
from wbj.model import LEGS

__all__ = ["MARGIN_SAMPLE_PERIOD", "WalkMeasures", "measure"]

MARGIN_SAMPLE_PERIOD = 0.005  # [s] the static margin is evaluated every 5 ms of the trace


class WalkMeasures(NamedTuple):
    """The scalar measures of one walk (SI units, named in the fields)."""

    steps: int  # steps completed
    distance_m: float  # forward (x) COM travel from the start to the end of the last full step
    duration_s: float  # walk time of those steps
    speed_m_s: float  # distance_m / duration_s (0 if no step completed)
    max_stance_slip_m: float  # largest horizontal slide of a stance foot within any step
    min_margin_m: float  # smallest static stability margin of the COM, up to a fall


def static_margins(
    trace: WalkTrace, end: int | None = None, period: float = MARGIN_SAMPLE_PERIOD
) -> tuple[np.ndarray, np.ndarray]:
    """``(t, margin)`` [s, m]: the COM's ground point's signed distance to the support polygon of
    the feet the gait has down (their measured contact points), every ``period`` [s] of the first
    ``end`` samples.

    All samples at once by :func:`wbj.metrics.support.stability_margin_series`, each stance foot
    given a normal force of :data:`~wbj.metrics.support.SUPPORT_FORCE` and each foot in the air
    none, so that its "feet down" are the gait's stance. Per sample it evaluates every edge with
    the arithmetic of :func:`~wbj.metrics.support.stability_margin` on
    :func:`~wbj.metrics.support.support_polygon` (the per-row form this replaced): the same
    margins, bit for bit, on the walks checked (tests/test_walk_period_fast.py)."""
    n = len(trace.t) if end is None else end
    dt = float(trace.t[1] - trace.t[0]) if len(trace.t) > 1 else period
    every = max(1, round(period / dt))
    idx = np.arange(0, n, every)
    force = np.zeros((len(idx), 4, 3))  # [N] the gait's stance as the feet down
    force[:, :, 2] = np.where(trace.stance[idx], SUPPORT_FORCE, 0.0)
    margins = stability_margin_series(trace.com[idx, :2], force, trace.contact_point[idx])
    return trace.t[idx], margins


def measure(trace: WalkTrace, steps: int, fall_index: int | None) -> WalkMeasures:
    """The measures of a walk with ``steps`` completed steps; ``fall_index`` is the first sample
    of a fall (``None`` if it did not fall): the margin stops there."""
    end = len(trace.t) if fall_index is None else max(1, fall_index)
    if steps > 0:
        last = int(np.flatnonzero(trace.step == steps - 1)[-1])
        distance = float(trace.com[last, 0] - trace.com[0, 0])
        duration = float(trace.t[last] - trace.t[0])
    else:
        distance, duration = 0.0, 0.0
    slip = 0.0
    for s in range(steps):
        sel = np.flatnonzero(trace.step == s)
        down = np.flatnonzero(trace.stance[sel].all(axis=0))  # feet down through the whole step
        if len(sel) and len(down):
            slip = max(slip, stance_slip(trace.contact_point[sel], [LEGS[d] for d in down]))
    margins = static_margins(trace, min(end, len(trace.t)))[1]
    margin = float(margins.min()) if len(margins) else float("nan")
    speed = distance / duration if duration > 0 else 0.0
    return WalkMeasures(steps, distance, duration, speed, slip, margin)
