"""The internal squeeze metric (issue 18): what of the stance feet's horizontal forces cancels."""

from __future__ import annotations

import numpy as np
import pytest

from wbj import metrics


def _forces(fxy: np.ndarray, fz: np.ndarray) -> np.ndarray:
    f = np.zeros((1, 4, 3))
    f[0, :, :2] = fxy
    f[0, :, 2] = fz
    return f


def test_equal_and_opposite_pushes_are_all_squeeze():
    fxy = np.array([[3.0, 0.0], [-3.0, 0.0], [0.0, 2.0], [0.0, -2.0]])  # nets to zero
    s = metrics.internal_squeeze(_forces(fxy, np.full(4, 6.7)), [0, 1, 2, 3])
    assert s[0] == pytest.approx((3 + 3 + 2 + 2) / 4)


def test_a_net_force_shared_by_load_is_no_squeeze():
    fz = np.array([4.0, 8.0, 6.0, 9.0])
    net = np.array([1.5, -0.6])  # e.g. the body accelerating
    fxy = fz[:, None] / fz.sum() * net
    s = metrics.internal_squeeze(_forces(fxy, fz), [0, 1, 2, 3])
    assert s[0] == pytest.approx(0.0, abs=1e-15)


def test_only_loaded_stance_feet_count_and_the_summary_windows():
    fxy = np.array([[2.0, 0.0], [5.0, 5.0], [-2.0, 0.0], [0.0, 0.0]])
    fz = np.array([7.0, 0.0, 7.0, 0.0])  # FR unloaded (and not in the stance), BR unloaded
    s = metrics.internal_squeeze(_forces(fxy, fz), [0, 2, 3])
    assert s[0] == pytest.approx(2.0)  # FL and BL push 2 N on each other; BR carries nothing
    t = np.arange(0, 1.0005, 0.001)
    series = np.where(t > 0.9, 4.0, 1.0)
    mean, end = metrics.squeeze_summary(t, series, len(t))
    assert end == pytest.approx(4.0) and mean == pytest.approx(series.mean())
    with pytest.raises(ValueError, match="k >= 1"):
        metrics.squeeze_summary(t, series, 0)
