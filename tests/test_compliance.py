"""The open-loop body gain: exact in kinematics, larger in the simulator, growing with gravity."""

from __future__ import annotations

import pytest

from wbj.compliance import open_loop_body_gain


def test_open_loop_gain_grows_with_gravity():
    full, quarter = open_loop_body_gain(gravity=9.81), open_loop_body_gain(gravity=2.45)
    assert full.kinematic == pytest.approx(full.commanded, rel=1e-4)  # the law itself is exact
    assert quarter.ratio > 1.0  # compliance: the body overshoots even at a quarter of g
    assert full.ratio > quarter.ratio + 0.2  # and more so under full load (measured 1.58 vs 1.19)
