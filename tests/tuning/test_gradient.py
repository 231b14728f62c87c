"""Gradient path: AD vs finite differences, smoothing → exact, IPOPT, hybrid, SciPy DE."""

import casadi as ca
import numpy as np
import pandas as pd
import pytest
import yaml

from ehfls_tune.app.run import run_study
from ehfls_tune.tuning.problem.tuning_problem import TuningProblem
from ehfls_tune.tuning.search.gradient import SmoothedRollout, refine_ipopt
from ehfls_tune.tuning.search.scipy_search import run_differential_evolution
from ehfls_tune.tuning.spec.study_file import StudySpec

BASE = {
    "name": "grad",
    "margins": "none",  # tiny budgets: no default margin requirements (tests/stability/test_margins.py)
    "controller": "rasmc",
    "tune": {
        "h": {"low": 0.1, "high": 1000},
        "c1": {"low": 10, "high": 3000},
        "k1_bar": {"low": 1, "high": 1e5},
    },
    "fixed": {"beta": 1.0, "c2": 300.0, "k2_bar": 300.0, "eps1": 1e-20, "eps2": 1e-26, "eps3": 1e-6},
    "scenarios": [{"disturbance": "step"}, {"reference": "multisine", "disturbance": "random"}],
    "duration_s": 0.5,
    "objectives": [{"metric": "rmse"}],
    "constraints": [{"type": "saturation_fraction", "max": 0.01}, {"type": "q_margin", "min": 0}],
}
START = {"h": 10.0, "c1": 300.0, "k1_bar": 300.0}


def problem(**over):
    return TuningProblem(StudySpec.model_validate({**BASE, **over}))


def test_ad_gradient_matches_central_differences():
    pr = problem()
    roll = SmoothedRollout(pr)
    names = pr.controller.gain_names
    full = pr.gains_of(START)
    z = ca.MX.sym("z", 3)
    g = ca.vertcat(*[10 ** z[["h", "c1", "k1_bar"].index(n)] if n in START else full[n] for n in names])
    rmse, _ = roll.metrics(g)
    f = ca.Function("f", [z], [rmse[0] + rmse[1]])
    grad = ca.Function("g", [z], [ca.gradient(rmse[0] + rmse[1], z)])
    z0 = np.log10([START["h"], START["c1"], START["k1_bar"]])
    ad = np.array(grad(z0)).ravel()
    fd = np.zeros(3)
    for i in range(3):
        d = np.zeros(3)
        d[i] = 1e-5
        fd[i] = (float(f(z0 + d)) - float(f(z0 - d))) / 2e-5
    np.testing.assert_allclose(ad, fd, rtol=1e-5, atol=1e-6 * np.abs(ad).max())


@pytest.mark.parametrize(
    "controller, gains",
    [
        (
            "rasmc",
            dict(
                h=10.0,
                beta=1.0,
                c1=300.0,
                c2=300.0,
                k1_bar=9e4,
                k2_bar=300.0,
                eps1=1e-20,
                eps2=1e-26,
                eps3=1e-6,
            ),
        ),
        (
            "abc",
            dict(
                k1=300.0, k2=300.0, k3=300.0, gamma2=1e-22, gamma4=1e-6, gamma5=1e-28, F1=0.0, F2=0.0, F3=1e3
            ),
        ),
        ("pi", dict(kp=1e-4, ki=1e-5)),
    ],
)
def test_smoothed_rollout_tends_to_the_exact_simulator(controller, gains):
    """Widths → 0: within 1e-4 relative on RMSE and chattering over the canonical scenarios."""
    doc = {
        **BASE,
        "controller": controller,
        "tune": {next(iter(gains)): None},
        "fixed": {k: v for k, v in gains.items() if k != next(iter(gains))},
        "constraints": [],
        "scenarios": [{"disturbance": d} for d in ("none", "step", "random")]
        + [{"reference": "multisine", "disturbance": "random", "sensors": "rig"}],
        "duration_s": 1.0,
    }
    pr = TuningProblem(StudySpec.model_validate(doc))
    exact = pr.evaluate_gains([gains]).result
    tiny = SmoothedRollout(pr, {k: 1e-9 * w for k, w in SmoothedRollout(pr).widths.items()}).evaluate(gains)
    rig = np.array(["rig" in lab for lab in exact.instances.labels])
    # rig sensors: the exact path quantises the force (±0.76 N), the smoothed one does not
    tol = np.where(rig, 5e-2, 1e-4)
    assert np.all(np.abs(tiny["rmse_N"] - exact.rmse_N[0]) <= tol * exact.rmse_N[0])
    assert np.all(
        np.abs(tiny["chattering_energy_V2"] - exact.chattering_energy_V2[0])
        <= np.where(rig, 0.2, 1e-4) * exact.chattering_energy_V2[0] + 1e-12
    )


def test_ipopt_recovers_a_planted_optimum():
    """Fit the force trajectory of known gains g*: IPOPT from 2× off returns g*."""
    pr = problem(scenarios=[{"disturbance": "step"}])
    roll = SmoothedRollout(pr)
    names = pr.controller.gain_names
    star = pr.gains_of({"h": 20.0, "c1": 400.0, "k1_bar": 500.0})
    z = ca.MX.sym("z", 2)
    g = ca.vertcat(*[10 ** z[0] if n == "h" else 10 ** z[1] if n == "c1" else star[n] for n in names])
    X, _ = roll.trajectory(0, g)
    target = np.array(roll.trajectory(0, ca.DM([star[n] for n in names]))[0])[0]
    f = ca.sumsqr(X[0, :] - target.reshape(1, -1)) / 1e4
    solver = ca.nlpsol(
        "s", "ipopt", {"x": z, "f": f}, {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"}
    )
    sol = solver(x0=np.log10([40.0, 200.0]), lbx=[0, 1], ubx=[3, 3.5])
    np.testing.assert_allclose(10 ** np.array(sol["x"]).ravel(), [20.0, 400.0], rtol=1e-4)


def test_refine_ipopt_improves_on_the_exact_simulator():
    r = refine_ipopt(problem(), START, max_iter=15)
    assert r.exact_end < r.exact_start
    assert not r.worse_than_start
    assert r.smoothed_end == pytest.approx(r.exact_end, rel=1e-2)


def test_hybrid_pipeline_records_local_runs_and_never_hides_a_worse_result(tmp_path):
    doc = {
        **BASE,
        "optimizer": {
            "type": "hybrid",
            "global": "random",
            "local": "ipopt",
            "n_local": 2,
            "local_iterations": 10,
            "n_trials": 12,
            "batch_size": 12,
            "seed": 0,
        },
    }
    p = tmp_path / "h.yaml"
    p.write_text(yaml.safe_dump(doc))
    r = run_study(p, results_root=tmp_path / "res", progress=False)
    runs = pd.read_csv(r.results_dir / "local_runs.csv")
    trials = pd.read_csv(r.results_dir / "trials.csv")
    assert len(runs) == 2 and set(trials.origin) == {"optuna", "ipopt"}
    for run in runs.itertuples():
        local = trials[trials.number == run.trial].iloc[0]
        start = trials[trials.number == run.start_trial].iloc[0]
        assert local.rmse_mean == pytest.approx(run.exact_end, rel=1e-12)
        assert start.rmse_mean == pytest.approx(run.exact_start, rel=1e-12)
        assert (run.exact_end <= run.exact_start) or run.worse_than_start
    summary = (r.results_dir / "summary.md").read_text()
    assert "Local refinement" in summary
    best = trials[trials.number == r.info["best_trial"]].iloc[0]
    assert best.rmse_mean <= runs.exact_start.min()
    # a rerun does not refine the same starts again
    r2 = run_study(p, results_root=tmp_path / "res", progress=False)
    assert r2.n_new == 0 and len(pd.read_csv(r2.results_dir / "local_runs.csv")) == 2


def test_differential_evolution_evaluates_whole_generations_in_one_call():
    pr = problem()
    calls = []
    out = run_differential_evolution(
        pr, 60, popsize=15, seed=0, penalty=1e3, record=lambda X, ev: calls.append(len(X))
    )
    assert out["evaluations"] == sum(calls) and max(calls) >= 15
    assert len(calls) <= out["generations"] + 2


def test_infeasible_local_end_is_walked_back_to_a_feasible_point():
    from ehfls_tune.tuning.search.local import feasible_along_segment

    pr = problem()
    end = {"h": 1000.0, "c1": 3000.0, "k1_bar": 300.0}  # saturates the valve
    ev = pr.evaluate(np.array([[START[n] for n in pr.names], [end[n] for n in pr.names]]))
    assert ev.feasible[0] and not ev.feasible[1]
    gains, t, f = feasible_along_segment(pr, START, end)
    assert 0 < t < 1
    check = pr.evaluate(np.array([[gains[n] for n in pr.names]]))
    assert check.feasible[0] and check.F[0, 0] == pytest.approx(f, rel=1e-12)


def test_ipopt_is_the_final_phase_of_the_default_search_and_starts_from_its_best(tmp_path):
    """``optimizer: {local: ipopt}`` without a sampler: ipop-cmaes (with its polish, origin
    polish), then IPOPT from the best feasible trial of the whole search."""
    doc = {**BASE, "optimizer": {"local": "ipopt", "local_iterations": 8, "n_trials": 64, "seed": 0}}
    p = tmp_path / "final.yaml"
    p.write_text(yaml.safe_dump(doc))
    r = run_study(p, results_root=tmp_path / "res", progress=False)
    trials = pd.read_csv(r.results_dir / "trials.csv")
    runs = pd.read_csv(r.results_dir / "local_runs.csv")
    search = trials[trials.origin != "ipopt"]
    assert len(runs) == 1 and (trials.origin == "ipopt").sum() == 1
    assert "polish" in set(search.origin)  # the default search's polish ran
    best = search[search.feasible].sort_values("rmse_mean").iloc[0]
    run = runs.iloc[0]
    assert best.origin == "polish"  # (seed 0) the incumbent comes from the search's polish
    assert run.start_trial == best.number  # ... and is the start (measured: 10.55 -> 9.54 N)
    local = trials[trials.number == run.trial].iloc[0]
    assert bool(local.feasible) and local.rmse_mean <= best.rmse_mean
