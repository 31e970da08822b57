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


def test_sensitivity_variations_change_one_thing_each():
    variations = sensitivity.variations()
    assert variations[0].name == "defaults" and not variations[0].gains and not variations[0].sim
    names = [v.name for v in variations]
    assert len(set(names)) == len(names)
    for v in variations[1:]:
        changed = len(v.gains) > 0, len(v.sim) > 0, bool(v.protocol)
        assert sum(changed) == 1, v.name
