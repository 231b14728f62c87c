"""The search space and the constraint objects every engine shares: round trips between
gain values, search coordinates and the unit box; the engines' forms (Optuna, SciPy,
CasADi) agree; constraints named and ordered as the study file says; one penalty."""

import casadi as ca
import numpy as np
import optuna

from ehfls_tune.sim.simulate import METRIC_NAMES
from ehfls_tune.tuning.problem.constraints import (
    Diverged,
    MetricBound,
    QMargin,
    SampledData,
    constraint_names,
    penalised,
    study_constraints,
    violation,
)
from ehfls_tune.tuning.problem.search_space import SearchSpace
from ehfls_tune.tuning.problem.tuning_problem import TuningProblem
from ehfls_tune.tuning.spec.labels import FIELDS, METRIC_FIELDS
from ehfls_tune.tuning.spec.study_file import CONSTRAINTS, FREQUENCY, METRICS, StudySpec
from studies import TUNE, study_doc

SPEC = study_doc(
    "space",
    tune=dict(TUNE, c1={"low": 30, "high": 1000, "log": False}),  # one linear axis
    duration_s=0.05,
    objectives=[{"metric": "rmse", "aggregate": "mean"}],
    constraints=[
        {"type": "saturation_fraction", "max": 0.05},
        {"type": "q_margin"},
        {"type": "peak_error", "max": 400},
    ],
)


def space() -> SearchSpace:
    return SearchSpace.from_spec(StudySpec.model_validate(SPEC))


def test_gain_values_search_coordinates_and_unit_box_round_trip():
    s = space()
    assert s.names == ["h", "c1", "k1_bar"] and list(s.log) == [True, False, True]
    assert s.fixed["beta"] == 1.0
    U = np.random.default_rng(0).random((50, s.d))
    X = s.from_unit(U)
    lo, hi = np.array([b[0] for b in s.bounds]), np.array([b[1] for b in s.bounds])
    assert np.all(X >= lo * (1 - 1e-12)) and np.all(X <= hi * (1 + 1e-12))
    np.testing.assert_allclose(s.to_unit(X), U, rtol=0, atol=1e-12)
    np.testing.assert_allclose(s.to_gains(s.to_search(X)), X, rtol=1e-12)
    np.testing.assert_allclose(s.from_unit([[0.0] * 3, [1.0] * 3]), [lo, hi], rtol=1e-12)
    assert s.scipy_bounds() == list(zip(s.lo, s.hi))
    np.testing.assert_allclose(s.lo, [0, 30, 3]) and np.testing.assert_allclose(
        s.hi, [np.log10(300), 1000, 6]
    )


def test_optuna_distributions_and_suggestions_follow_the_bounds():
    s = space()
    d = s.distributions()
    assert d["h"] == optuna.distributions.FloatDistribution(1, 300, log=True)
    assert d["c1"] == optuna.distributions.FloatDistribution(30, 1000, log=False)
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    x = s.suggest(study.ask())
    assert all(d[n].low <= v <= d[n].high for n, v in zip(s.names, x))
    assert s.clip_params([0.5, 2000.0, 1e4], d) == {"h": 1.0, "c1": 1000.0, "k1_bar": 1e4}


def test_casadi_gains_and_point_mapping_agree_with_the_batch_mapping():
    s = space()
    lo, hi, z0 = s.trust_box({"h": 10.0, "c1": 500.0, "k1_bar": 2e5}, 0.5)
    assert all(a <= z <= b for a, z, b in zip(lo, z0, hi))
    np.testing.assert_allclose(z0, [1.0, 500.0, np.log10(2e5)])
    np.testing.assert_allclose([hi[0] - lo[0], hi[1] - lo[1]], [1.0, (1000 - 30) * 0.5 / 2])
    z = ca.MX.sym("z", 3)
    f = ca.Function("g", [z], [ca.vertcat(*s.casadi_gains(z).values())])
    point = s.gains_of_point(np.array(z0))
    np.testing.assert_allclose(np.array(f(z0)).ravel(), list(point.values()), rtol=1e-14)
    np.testing.assert_allclose(list(point.values()), s.to_gains(np.array(z0))[0], rtol=1e-14)
    assert s.gains_of_point([3.0, 5000.0, 7.0]) == {"h": 300.0, "c1": 1000.0, "k1_bar": 1e6}  # clipped


def test_constraints_are_built_from_the_study_file_in_its_order():
    spec = StudySpec.model_validate(SPEC)
    cons = study_constraints(spec)
    defaults = ["gain_margin", "phase_margin", "delay_margin", "sampled_data"]  # not named: filled in
    assert [type(c) for c in cons[:4]] == [Diverged, MetricBound, QMargin, MetricBound]
    assert constraint_names(spec) == ["diverged", "saturation_fraction", "q_margin", "peak_error"] + defaults
    assert cons[1].field == "saturation_fraction" and cons[3].field == "peak_error_N"
    assert cons[2].minimum == 0.0 and "400" in cons[3].description
    sd = StudySpec.model_validate({**SPEC, "constraints": [{"type": "sampled_data"}], "margins": "none"})
    assert [type(c) for c in study_constraints(sd)] == [Diverged, SampledData]


def test_the_problem_evaluates_its_constraint_objects():
    problem = TuningProblem(StudySpec.model_validate(SPEC))
    assert problem.constraint_names == constraint_names(problem.spec)
    X = problem.space.from_unit(np.random.default_rng(1).random((5, 3)))
    ev = problem.evaluate(X)
    assert ev.G.shape == (5, 8)  # diverged, the file's three, the four default margin requirements
    sat = ev.scored["saturation_fraction"].max(axis=1) - 0.05
    np.testing.assert_array_equal(ev.G[:, 1], sat)
    np.testing.assert_array_equal(ev.G[:, 0], ev.result.diverged.any(axis=1) - 0.5)
    from ehfls_tune.stability.q_matrix import q_margin

    g = ev.gains
    qm = q_margin(*(np.array([d[k] for d in g]) for k in ("h", "c1", "c2", "k1_bar", "k2_bar")))
    np.testing.assert_array_equal(ev.G[:, 2], 0.0 - qm)


def test_one_penalty_equals_the_scalar_formula():
    rng = np.random.default_rng(2)
    for c in range(1, 8):
        G = rng.normal(size=(200, c)) * 10.0 ** rng.integers(-8, 4, size=(200, c))
        f = np.abs(rng.normal(size=200)) * 10.0 ** rng.integers(-2, 4, size=200)
        want = [f[i] + 1e3 * sum(max(v, 0.0) for v in G[i]) * (1 + abs(f[i])) for i in range(200)]
        np.testing.assert_array_equal(penalised(f, G, 1e3), want)  # bit for bit
    G = np.array([[np.nan, -1.0], [-1.0, -2.0]])
    assert np.isnan(penalised(np.array([1.0, 2.0]), G, 10.0)[0])
    assert penalised(np.array([1.0, 2.0]), G, 10.0)[1] == 2.0
    assert list(violation(G)) == [np.inf, 0.0]


def test_one_table_of_metrics():
    assert tuple(METRIC_FIELDS.values()) == METRIC_NAMES  # the simulator's metric fields, in order
    assert METRICS == tuple(METRIC_FIELDS) and {FIELDS[f] for f in METRIC_NAMES} == set(METRICS)
    assert set(CONSTRAINTS) == {
        "q_margin",
        "sampled_data",
        "gain_margin",
        "phase_margin",
        "delay_margin",
        *METRICS,
        *FREQUENCY,  # frequency: min bounds
    }
