"""The claim map's uncertainty (wbj.experiments.claim_map.uncertainty) on verdicts whose
answers are known by construction."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from wbj.experiments.claim_map import uncertainty as u

R, N = "reproduced", "not reproduced"


def _verdicts(rows: dict[tuple[int, int], str | None]) -> pd.Series:
    index = pd.MultiIndex.from_tuples(list(rows), names=["robot", "replica"])
    return pd.Series(list(rows.values()), index=index, dtype=object)


def test_shares_and_flips_count_each_robots_replicas():
    v = _verdicts({(0, 0): R, (0, 1): R, (0, 2): R, (1, 0): R, (1, 1): N, (1, 2): None,
                   (2, 0): N, (2, 1): N, (3, 0): None})  # fmt: skip
    share = u.holds_share(v)
    assert share.to_dict() == {0: 1.0, 1: 0.5, 2: 0.0}  # robot 3 decided nothing
    assert u.flip_rate(v) == pytest.approx(1 / 3)  # robot 1's replicas disagree
    assert math.isnan(u.flip_rate(_verdicts({(0, 0): R, (1, 0): N})))  # one replica: unknown


def test_the_interval_covers_robots_and_replicas():
    rng = np.random.default_rng(3)
    fixed = {(r, k): (R if r < 30 else N) for r in range(100) for k in range(3)}
    low, high = u.holds_interval(_verdicts(fixed), seed=1)
    assert low < 0.3 < high and high - low < 0.25  # robots sampled, replicas agree
    noisy = {(r, k): (R if rng.random() < 0.3 else N) for r in range(100) for k in range(3)}
    n_low, n_high = u.holds_interval(_verdicts(noisy), seed=1)
    assert n_low < 0.3 < n_high
    assert u.holds_interval(_verdicts(fixed), seed=1) == (low, high)  # seeded
    assert all(math.isnan(x) for x in u.holds_interval(_verdicts({(0, 0): None})))


def test_the_noise_floor_is_the_replicas_own_elementary_effect():
    index = pd.MultiIndex.from_tuples([(0, 0), (0, 1), (1, 0), (1, 1), (2, 0)])
    y = pd.Series([1.0, 1.2, 3.0, 2.6, 9.0], index=index)
    assert u.noise_floor(y, 0.5) == pytest.approx((0.2 / 0.5 + 0.4 / 0.5) / 2)
    assert math.isnan(u.noise_floor(y.iloc[[0, 2, 4]], 0.5))
    with pytest.raises(ValueError, match="delta"):
        u.noise_floor(y, 0.0)
