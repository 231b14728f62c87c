"""Scenarios: recorded CSV signals, seeded randomness, uncertainty sampling, bad files."""

import numpy as np
import pandas as pd
import pytest

from ehfls_tune.model.parameters import PAPER_PARAMETERS
from ehfls_tune.model.scenarios import (
    Scenario,
    ScenarioError,
    Uncertainty,
    build_instances,
    disturbance_command,
    reference_signal,
    sample_times,
)
from ehfls_tune.sim.simulate import simulate


def test_recorded_reference_and_disturbance_files_reproduce_the_analytic_scenario(tmp_path, stable_gains):
    t_fine = np.arange(0, 2.0005, 1e-4)
    sine = Scenario(reference="sine", disturbance="random")
    pd.DataFrame({"t": t_fine, "F_ref": reference_signal(sine, t_fine)[0]}).to_csv(
        tmp_path / "f.csv", index=False
    )
    pd.DataFrame({"t": t_fine, "x_d": disturbance_command(sine, t_fine)}).to_csv(
        tmp_path / "x.csv", index=False
    )
    rec = Scenario(
        reference="file",
        reference_file=str(tmp_path / "f.csv"),
        disturbance="file",
        disturbance_file=str(tmp_path / "x.csv"),
    )
    t = sample_times(2.0, 1e-3)
    a, b = reference_signal(sine, t), reference_signal(rec, t)
    inner = slice(20, -20)  # the differentiator's window edges
    for d in range(3):
        scale = np.abs(a[d]).max()
        assert np.abs(a[d, inner] - b[d, inner]).max() < 2e-3 * scale, d
    g = stable_gains["rasmc"]
    r_sine = simulate("rasmc", g, sine).rmse_N[0, 0]
    r_rec = simulate("rasmc", g, rec).rmse_N[0, 0]
    assert r_rec == pytest.approx(r_sine, rel=0.05)


def test_bad_recorded_files_are_one_line_errors(tmp_path):
    (tmp_path / "bad.csv").write_text("time,force\n0,1\n")
    with pytest.raises(ScenarioError, match="needs columns 't'"):
        reference_signal(
            Scenario(reference="file", reference_file=str(tmp_path / "bad.csv")), np.arange(5) * 1e-3
        )
    (tmp_path / "short.csv").write_text("t,F_ref\n0,1\n0.5,2\n")
    with pytest.raises(ScenarioError, match=r"covers t = 0\.\.0\.5 s"):
        reference_signal(
            Scenario(reference="file", reference_file=str(tmp_path / "short.csv")), sample_times(2, 1e-3)
        )
    with pytest.raises(ScenarioError, match="cannot read"):
        reference_signal(
            Scenario(reference="file", reference_file=str(tmp_path / "none.csv")), np.arange(5) * 1e-3
        )


def test_multisine_and_random_are_seeded_and_scaled_as_specified():
    t = sample_times(2.0, 1e-3)
    a = reference_signal(Scenario(reference="multisine", seed=3), t)[0]
    b = reference_signal(Scenario(reference="multisine", seed=3), t)[0]
    c = reference_signal(Scenario(reference="multisine", seed=4), t)[0]
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.abs(a - 5e3).max() == pytest.approx(5e3, rel=2e-3)
    x = disturbance_command(Scenario(disturbance="random", seed=1), t)
    assert np.abs(x).max() == pytest.approx(1e-3, rel=2e-3)
    s = disturbance_command(Scenario(disturbance="step"), t)
    assert set(np.unique(s)) <= {0.0, 0.25e-3, 0.5e-3}


def test_uncertainty_samples_stay_in_their_ranges_and_multiply_instances():
    unc = Uncertainty(n_plants=40, seed=2)
    plants = unc.sample(PAPER_PARAMETERS)
    assert len(plants) == 40
    for name, lo, hi in unc.ranges:
        f = np.array([getattr(p, name) for p in plants]) / getattr(PAPER_PARAMETERS, name)
        assert f.min() >= lo and f.max() <= hi and f.max() / f.min() > (hi / lo) ** 0.5
    inst = build_instances([Scenario(uncertainty=unc), Scenario(disturbance="step")])
    assert len(inst.labels) == 41 and inst.true_params.shape[0] == 41
