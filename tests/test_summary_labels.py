"""A run that fell in its preparation is labelled so in the summary (issue 26)."""

from __future__ import annotations

import pandas as pd

from wbj.experiments.reproduce import summary_markdown


def test_a_fall_before_the_case_started_is_labelled_as_such():
    table = pd.DataFrame([
        {"case": "case2", "controller": "hybrid", "rms_m": 0.0, "fell": True, "fall_time_s": 0.0,
         "fall_reason": "body tilt"},
        {"case": "case2", "controller": "partial-ik", "rms_m": 1e-3, "fell": True,
         "fall_time_s": 1.2, "fall_reason": "body tilt"},
        {"case": "case2", "controller": "centering", "rms_m": 1e-3, "fell": False,
         "fall_time_s": float("nan"), "fall_reason": None},
    ])  # fmt: skip
    rows = [line for line in summary_markdown(table, "note").splitlines()
            if line.startswith("| case2")]  # fmt: skip
    assert "| **FELL in its preparation** |" in rows[0]
    assert "| **FELL** |" in rows[1] and "| no |" in rows[2]
