"""The claim map's uncertainty (issue 26): the sampling of robots and their round-off.

A robot of the map is run as its design says (replica 0) and, where the study asks for them,
again from starts perturbed by ~1e-9 rad (replicas 1, 2, ...:
:attr:`wbj.protocol.Protocol.replica`).
On a contact-rich run round-off alone moves the RMS by several per cent, so one robot's verdict
is a sample. Here, from ``verdicts`` indexed by ``(robot, replica)`` (one column per claim id;
``None``/NaN where undecided):

* :func:`holds_share`: per robot, the share of its decided replicas on which the claim holds;
* :func:`flip_rate`: the share of robots (with at least two decided replicas) whose replicas
  disagree: a robot whose verdict round-off decides;
* :func:`holds_interval`: a 95 % interval of the holds fraction that covers both the sampling of
  robots and the replicas (a two-level bootstrap: robots with replacement, then each robot's
  replicas with replacement), seeded;
* :func:`noise_floor`: the Morris ``mu_star`` that replicas of one robot give on their own
  (``|y(replica a) - y(replica b)| / delta``, averaged over robots): an elementary effect below
  twice it is not told apart from round-off (:func:`~.sensitivity.deciding`'s ``floor``).

With one replica per robot (the committed map) the interval covers the sampling of robots only,
the flip rate is NaN (not measured) and so is the noise floor.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pandas as pd

__all__ = ["HOLDS", "Interval", "flip_rate", "holds_interval", "holds_share", "noise_floor"]

HOLDS = "reproduced"
BOOTSTRAP = 2000  # [-] resamples of the two-level bootstrap
CONFIDENCE = 0.95  # [-]


class Interval(NamedTuple):
    """A holds fraction's interval [-]."""

    low: float
    high: float


def _by_robot(verdicts: pd.Series) -> dict[object, np.ndarray]:
    """Each robot's decided replicas as 0/1 (1: holds), robots without a decided one left out."""
    out = {}
    for robot, rows in verdicts.groupby(level=0, sort=True):
        v = rows.dropna()
        if len(v):
            out[robot] = (v.to_numpy() == HOLDS).astype(float)
    return out


def holds_share(verdicts: pd.Series) -> pd.Series:
    """Per robot, the share of its decided replicas on which the claim holds (``verdicts``: one
    claim's column, indexed by ``(robot, replica)``)."""
    return pd.Series({robot: float(v.mean()) for robot, v in _by_robot(verdicts).items()},
                     dtype=float)  # fmt: skip


def flip_rate(verdicts: pd.Series) -> float:
    """The share of robots with at least two decided replicas whose replicas disagree on
    whether the claim holds; NaN where no robot has two."""
    several = [v for v in _by_robot(verdicts).values() if len(v) >= 2]
    if not several:
        return math.nan
    return float(np.mean([0.0 < v.mean() < 1.0 for v in several]))


def holds_interval(verdicts: pd.Series, seed: int = 0, resamples: int = BOOTSTRAP) -> Interval:
    """The :data:`CONFIDENCE` interval of the holds fraction (the mean over robots of
    :func:`holds_share`) by a seeded two-level bootstrap; NaN where no robot decided it."""
    robots = list(_by_robot(verdicts).values())
    if not robots:
        return Interval(math.nan, math.nan)
    rng = np.random.default_rng(seed)
    stats = np.empty(resamples)
    for b in range(resamples):
        picked = rng.integers(len(robots), size=len(robots))
        stats[b] = np.mean([robots[i][rng.integers(len(robots[i]), size=len(robots[i]))].mean()
                            for i in picked])  # fmt: skip
    tail = 100 * (1 - CONFIDENCE) / 2
    low, high = np.percentile(stats, [tail, 100 - tail])
    return Interval(float(low), float(high))


def noise_floor(measure: pd.Series, delta: float) -> float:
    """The Morris ``mu_star`` of round-off alone for ``measure`` (indexed by ``(robot,
    replica)``): the mean over robots with two or more replicas of ``|y_a - y_b| / delta`` for
    their first two; NaN where no robot has two. ``delta``: the design's Morris step in the unit
    cube (``levels / (2 (levels - 1))``)."""
    if not delta > 0:
        raise ValueError(f"delta must be > 0, got {delta}")
    effects = []
    for _, rows in measure.groupby(level=0, sort=True):
        y = rows.dropna().to_numpy(float)
        if len(y) >= 2:
            effects.append(abs(y[0] - y[1]) / delta)
    return float(np.mean(effects)) if effects else math.nan
