"""The stability requirements inside the IPOPT refinement (issue 24 item 4): the NLP's
constraint Jacobian (CasADi callback over the batched certificate and margins) against
central differences of the study's own constraints, and the refinement ending feasible on
the exact simulator and certificate, never worse than its start."""

from __future__ import annotations

import numpy as np
import pytest

from ehfls_tune.tuning.problem.constraints import Margin, QMargin, SampledData
from ehfls_tune.tuning.problem.tuning_problem import TuningProblem
from ehfls_tune.tuning.search.gradient import refine_ipopt
from ehfls_tune.tuning.search.stability_nlp import FLOOR, SCALES, StabilityBlock, jacobian_check
from ehfls_tune.tuning.spec.study_file import StudySpec

#: the committed rasmc_step best (results/rasmc_step/best.yaml, trial 1780): its delay
#: margin 1.0003 samples is within 0.03 % of the requirement (the constraint is active)
INCUMBENT = {"h": 242.97787316938326, "c1": 206.2216779725058, "c2": 91.63256280788013}
FIXED = {
    "beta": 1.0e6,
    "k1_bar": 20.10457557079231,
    "k2_bar": 138.45627617191823,
    "eps1": 1e-24,
    "eps2": 1e-30,
    "eps3": 1e-10,
}
DOC = {
    "name": "nlp",
    "controller": "rasmc",
    "tune": {
        "h": {"low": 0.1, "high": 1000},
        "c1": {"low": 10, "high": 3000},
        "c2": {"low": 10, "high": 3000},
    },
    "fixed": FIXED,
    "scenarios": [{"reference": "multisine", "disturbance": "step", "sensors": "ideal", "delay_samples": 0}],
    "duration_s": 0.3,
    "objectives": [{"metric": "rmse"}],
    "constraints": [
        {"type": "saturation_fraction", "max": 0.01},
        {"type": "q_margin", "min": 0},
        {"type": "sampled_data"},
    ],  # + the default margins (gain 6 dB, phase 30 deg, delay 1 sample)
}


@pytest.fixture(scope="module")
def problem():
    return TuningProblem(StudySpec.model_validate(DOC))


def _z(problem, gains):
    return np.array(
        [
            np.log10(gains[n]) if log else gains[n]
            for n, (_, _, log) in zip(problem.names, problem.space.bounds)
        ]
    )


def _study_g(problem, block, z):
    """The study's own simulation-free constraint values (aggregates over the points)."""
    b = block._batch(block.gains_at(z[None, :]))
    return {c.name: float(c.evaluate(b)[0]) for c in block.kinds}


def test_block_values_are_the_study_constraints_per_point(problem):
    block = StabilityBlock(problem)
    assert {type(c) for c in block.kinds} == {QMargin, SampledData, Margin}
    z = _z(problem, INCUMBENT)
    g = block.values(z[None, :])[0]
    study = _study_g(problem, block, z)
    assert len(g) == block.m == len(block.labels)
    for name, value in study.items():
        rows = [i for i, lab in enumerate(block.labels) if lab.split("@")[0].startswith(name)]
        # the study's g is the worst point's (sampled_data: rho - 1 + 1e-9 vs rho - (1 - 1e-9)),
        # clipped at FLOOR (scaled) where it is far from binding
        expected = max(value, FLOOR * SCALES[name])
        assert np.max(g[rows]) * SCALES[name] == pytest.approx(expected, abs=1e-9), name
    assert max(study.values()) < 0  # the incumbent meets every requirement
    assert study["delay_margin"] > -1e-3  # ... and its delay margin binds


@pytest.mark.parametrize("max_radius", [None, 0.92])
def test_nlp_jacobian_matches_central_differences_of_the_study_constraints(max_radius):
    """The derivative IPOPT sees (CasADi's Jacobian of the callback, in search coordinates)
    of each kind's worst point against central differences of the study's aggregate g,
    with a 10× larger step than the block's own (max_radius 0.92: the radius, 0.913 at the
    incumbent, is near its bound and not clipped)."""
    cons = [*DOC["constraints"][:2], {"type": "sampled_data", "max_radius": max_radius}]
    pr = TuningProblem(StudySpec.model_validate({**DOC, "constraints": cons}))
    check = jacobian_check(StabilityBlock(pr), _z(pr, INCUMBENT))
    expect = {"q_margin", "gain_margin", "phase_margin", "delay_margin"} | (
        {"sampled_data"} if max_radius else set()
    )
    assert set(check) == expect  # ρ = 0.913 against 1: clipped, no derivative to check
    for name, c in check.items():
        assert np.abs(c["fd"]).max() > 0, name
        assert c["rel_error"] < 1e-4, (name, c)  # measured: <= 1e-6


def test_refinement_with_the_certificate_ends_feasible_and_no_worse(problem):
    r = refine_ipopt(problem, INCUMBENT, max_iter=12)
    assert r.certificate_in_nlp and r.certificate_passes > 0
    assert r.feasible_start and r.feasible_end
    assert r.exact_end < r.exact_start  # measured: 65.03 -> 64.91 N (12 iterations)
    ev = problem.evaluate(np.array([[r.end_gains[n] for n in problem.names]]))
    assert bool(ev.feasible[0])  # the returned gains, re-scored from scratch
    assert float(ev.F[0, 0]) == pytest.approx(r.exact_end, rel=1e-12)
    assert r.smoothed_end == pytest.approx(r.exact_end, rel=1e-2)


def test_a_start_that_is_not_certifiable_is_returned_as_it_is(problem):
    start = {"h": 1000.0, "c1": 3000.0, "c2": 3000.0}  # a box corner the certificate gives no verdict for
    block = StabilityBlock(problem)
    assert np.isnan(block.values(_z(problem, start)[None, :])).all()
    r = refine_ipopt(problem, start, max_iter=5)
    assert r.status == "start_not_certifiable" and r.iterations == 0
    assert r.end_gains == pytest.approx(start) and not r.feasible_end
    assert r.exact_end == r.exact_start
