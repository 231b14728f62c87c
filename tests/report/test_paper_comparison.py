"""Regression: the committed paper-gain table (results/paper_gains/) still reproduces."""

from pathlib import Path

import numpy as np
import pandas as pd

from ehfls_tune.report.paper import paper_comparison

COMMITTED = Path(__file__).resolve().parents[2] / "results" / "paper_gains" / "table.csv"


def test_paper_table_reproduces(tmp_path):
    fresh = paper_comparison(tmp_path)
    old = pd.read_csv(COMMITTED)
    assert list(fresh.controller) == list(old.controller)
    for col in ("peak_error_N", "rmse_N", "chattering_energy_V2", "saturation_fraction"):
        np.testing.assert_allclose(fresh[col], old[col], rtol=1e-9, err_msg=col)
    assert list(fresh.diverged) == list(old.diverged)
    # the honest verdict: no paper gain set is a usable controller in this model
    bad = fresh.diverged | (fresh.saturation_fraction > 0.5)
    assert bad.all()
    assert (tmp_path / "traces_step.png").stat().st_size > 10_000
