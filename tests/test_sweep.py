"""The amplitude sweep and the sensitivity study: their building blocks and a short sweep."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from wbj.cases import paper_case, scaled_case
from wbj.experiments import sensitivity, sweep


def test_scaled_case_scales_the_figure_eight():
    base, half = paper_case(3), scaled_case(3, 0.5)
    t = np.linspace(0.0, base.duration, 7)
    np.testing.assert_allclose(half.desired(t)[0], 0.5 * base.desired(t)[0], atol=1e-15)
    assert half.name == "case3_x0.5" and half.stance == base.stance
    with pytest.raises(ValueError, match="scale must be > 0"):
        scaled_case(3, 0.0)


def test_quick_sweep_writes_every_file(tmp_path):
    assert sweep.main(["--quick", "--case", "3", "--out", str(tmp_path), "--workers", "2"]) == 0
    table = pd.read_csv(tmp_path / "results" / "sweep.csv")
    assert len(table) == 2 * 3  # two scales x three controllers
    assert set(table.controller) == {"partial-ik", "centering", "hybrid"}
    for name in ("fig7_amplitude_sweep.png", "fig7_amplitude_sweep.pdf"):
        assert (tmp_path / "figures" / name).stat().st_size > 0
    assert "case" in (tmp_path / "results" / "sweep.md").read_text().splitlines()[0]


def test_the_sweep_runs_case_1_also_at_a_constant_rate():
    from wbj.experiments.study.case_kind import build_case

    runs = sweep.study(cases=(1, 3), scales=(0.5, 1.0), extra={}).runs
    constant = [r for r in runs if r.option("rate") == "constant"]
    assert len(runs) == 2 * 2 * 3 + 2 * 3 and {r.target for r in constant} == {1}
    quintic = build_case(next(r for r in runs if r.target == 1 and r.option("scale") == 0.5))
    steady = build_case(next(r for r in constant if r.option("scale") == 0.5))
    assert steady.name == "case1_x0.5_const" and steady.duration == quintic.duration
    t = np.array([0.0, quintic.duration / 4, quintic.duration])
    both = quintic.desired(t)[0], steady.desired(t)[0]
    np.testing.assert_allclose(both[0][[0, 2]], both[1][[0, 2]], atol=1e-12)  # the same path ends
    assert np.abs(both[0][1] - both[1][1]).max() > 1e-3  # another timing along it [m]


def test_sensitivity_variations_change_one_thing_each():
    variations = sensitivity.variations()
    assert variations[0].name == "defaults" and not variations[0].gains and not variations[0].sim
    names = [v.name for v in variations]
    assert len(set(names)) == len(names)
    for v in variations[1:]:
        changed = len(v.gains) > 0, len(v.sim) > 0, bool(v.protocol)
        assert sum(changed) == 1, v.name
