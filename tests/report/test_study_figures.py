"""The study figures (report/study_figures.py) draw what the results say: the Pareto front
line is the committed pareto.csv, the marked knee is best.yaml's trial, and the convergence
line is the running minimum of the feasible values.  The figures are captured before saving
(``save_figure`` replaced in the module) and their artists' data read back."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from ehfls_tune.report import study_figures
from ehfls_tune.report.study_figures import convergence_figure, pareto_figure
from ehfls_tune.safe_io import is_own_figure
from ehfls_tune.tuning.store.trials_csv import read_trials_csv

RESULTS = Path(__file__).resolve().parents[1] / "data" / "results"


@pytest.fixture
def captured(monkeypatch):
    figs = []
    monkeypatch.setattr(study_figures, "save_figure", lambda fig, path: figs.append(fig) or Path(path))
    return figs


def test_pareto_figure_draws_the_committed_front_and_knee(captured, tmp_path):
    df = read_trials_csv(RESULTS / "tiny_pareto/trials.csv")
    names = ["rmse_mean", "chattering_energy_worst"]
    pareto_figure(df, names, tmp_path / "p.png", paper=(1e4, 1e2))
    (ax,) = captured[0].axes
    front = next(line for line in ax.get_lines() if line.get_label() == "Pareto front")
    want = pd.read_csv(RESULTS / "tiny_pareto/pareto.csv").sort_values(names[0])
    assert np.array_equal(front.get_xdata(), want[names[0]].to_numpy())
    assert np.array_equal(front.get_ydata(), want[names[1]].to_numpy())
    best = yaml.safe_load((RESULTS / "tiny_pareto/best.yaml").read_text())
    trial = best["provenance"]["trial"]
    labels = [c.get_label() for c in ax.collections]
    assert f"knee (trial {trial}, best.yaml)" in labels and "paper gains" in labels
    knee = ax.collections[labels.index(f"knee (trial {trial}, best.yaml)")].get_offsets()
    row = df[df.number == trial].iloc[0]
    assert knee.tolist() == [[row[names[0]], row[names[1]]]]
    n_feasible = len(ax.collections[labels.index("feasible")].get_offsets())
    assert n_feasible == int((df.feasible & (df.state == "COMPLETE")).sum())


def test_convergence_line_is_the_running_best_feasible_value(captured, tmp_path):
    df = read_trials_csv(RESULTS / "tiny_step/trials.csv")
    convergence_figure(df, "rmse_mean", tmp_path / "c.png")
    (ax,) = captured[0].axes
    line = next(x for x in ax.get_lines() if x.get_label() == "best feasible so far")
    d = df.sort_values("number")
    running = d.rmse_mean.where(d.feasible).cummin().ffill().to_numpy()  # NaN until a feasible one
    assert np.array_equal(line.get_xdata(), d.number.to_numpy())
    assert np.allclose(line.get_ydata(), running, equal_nan=True)
    assert line.get_ydata()[-1] == df[df.feasible].rmse_mean.min()
    assert ax.get_yscale() == "log"


def test_figure_is_written_and_marked_as_the_toolkits(tmp_path):
    df = read_trials_csv(RESULTS / "tiny_step/trials.csv")
    out = convergence_figure(df, "rmse_mean", tmp_path / "c.png")
    assert out == tmp_path / "c.png" and is_own_figure(out)
