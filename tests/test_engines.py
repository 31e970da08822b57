"""The two engines' verdicts side by side (wbj.experiments.engines): the committed table is
what its two committed claims tables give, and the table's rules on tables made up here."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from wbj.experiments import REPO_ROOT, engines


def test_the_committed_table_is_recomputed_from_the_committed_claims():
    table = engines.engine_table(engines.read_claims(REPO_ROOT))
    committed = pd.read_csv(REPO_ROOT / "results" / "engines.csv", keep_default_na=False,
                            na_values=[""], dtype={"case": str})  # fmt: skip
    assert list(table.columns) == list(committed.columns)
    for column in table.columns:
        mine, theirs = table[column], committed[column]
        if pd.api.types.is_float_dtype(mine):  # the CSV keeps 6 significant digits
            assert np.allclose(mine, theirs, rtol=1e-5, atol=0.0, equal_nan=True), column
        else:
            assert mine.astype(str).tolist() == theirs.astype(str).tolist(), column
    md = (REPO_ROOT / "results" / "engines.md").read_text()
    assert md == engines.markdown_text(committed.assign(agree=committed["agree"].astype(bool)))


def _claims(verdicts: list[str]) -> pd.DataFrame:
    return pd.DataFrame({
        "claim_id": [f"c{i}" for i in range(len(verdicts))], "case": ["1"] * len(verdicts),
        "unit": ["mm"] * len(verdicts), "verdict": verdicts, "margin": 1.0, "margin_low": 0.5,
        "margin_high": 1.5, "condition": "holds", "n_samples": 33,
    })  # fmt: skip


def test_agreement_is_verdict_equality():
    table = engines.engine_table({"pybullet": _claims(["reproduced", "partly"]),
                                  "mujoco": _claims(["reproduced", "not reproduced"])})  # fmt: skip
    assert table["agree"].tolist() == [True, False]
    assert "The engines agree on 1 of 2 verdicts." in engines.markdown_text(table)
    with pytest.raises(ValueError, match="different claims"):
        engines.engine_table({"pybullet": _claims(["reproduced"]),
                              "mujoco": _claims(["reproduced", "partly"])})  # fmt: skip
