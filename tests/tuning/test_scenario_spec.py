"""A study file's scenario entries (tuning/spec/scenario.py): the uncertainty ranges are
checked with the parameter and range named, and a scenario builds the model's Scenario with
its signal files resolved against the study file's folder."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from ehfls_tune.model.scenarios import DEFAULT_UNCERTAINTY
from ehfls_tune.tuning.spec.scenario import UNCERTAIN_PARAMETERS, ScenarioSpec, UncertaintySpec


def test_uncertainty_ranges_name_the_parameter_and_the_range():
    with pytest.raises(ValidationError, match=r"unknown parameter 'mass'; allowed: .*rated_flow_m3_per_s"):
        UncertaintySpec(ranges={"mass": (0.9, 1.1)})
    name = UNCERTAIN_PARAMETERS[0]
    with pytest.raises(
        ValidationError, match=rf"range of {name} must satisfy 0 < low <= high, got \[1.2, 1.1\]"
    ):
        UncertaintySpec(ranges={name: (1.2, 1.1)})
    with pytest.raises(ValidationError, match="n_plants"):
        UncertaintySpec(n_plants=0)
    assert set(UNCERTAIN_PARAMETERS) == set(DEFAULT_UNCERTAINTY) | {"rated_flow_m3_per_s"}


def test_scenario_builds_with_files_resolved_against_the_base(tmp_path):
    sc = ScenarioSpec(
        reference="file",
        disturbance="step",
        reference_file="signals/ref.csv",
        uncertainty=UncertaintySpec(n_plants=3, seed=5, ranges={"rated_flow_m3_per_s": (0.9, 1.1)}),
    ).build(0.25, tmp_path)
    assert sc.reference_file == str((tmp_path / "signals/ref.csv").resolve())
    assert sc.disturbance_file is None and sc.duration_s == 0.25
    assert sc.uncertainty.n_plants == 3 and sc.uncertainty.seed == 5
    assert sc.uncertainty.ranges == (("rated_flow_m3_per_s", 0.9, 1.1),)
    # no ranges given: the default uncertainty box
    default = ScenarioSpec(uncertainty=UncertaintySpec()).build(0.25, tmp_path).uncertainty
    assert {k: (a, b) for k, a, b in default.ranges} == dict(DEFAULT_UNCERTAINTY)


def test_from_plant_needs_a_plant_with_intervals(tmp_path):
    spec = ScenarioSpec(uncertainty=UncertaintySpec(from_plant=True))
    with pytest.raises(ValueError, match=r"uncertainty.from_plant needs the study's plant: PLANT.yaml"):
        spec.build(0.25, tmp_path)
    with pytest.raises(ValueError, match=r"the plant file has no estimates with 95 % intervals"):
        spec.build(0.25, tmp_path, plant_ranges=(("mass", 1.0, 1.0),))
    got = spec.build(0.25, tmp_path, plant_ranges=(("rated_flow_m3_per_s", 0.95, 1.05),)).uncertainty
    assert got.ranges == (("rated_flow_m3_per_s", 0.95, 1.05),)


def test_unknown_scenario_key_is_refused():
    with pytest.raises(ValidationError, match="disturbence"):
        ScenarioSpec.model_validate({"disturbence": "step"})
    with pytest.raises(ValidationError, match="delay_samples"):
        ScenarioSpec(delay_samples=-1)
