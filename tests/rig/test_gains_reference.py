"""`ehfls-tune gains`, the normalised RASMC adaptation rates and gain arrays without `phi`."""

import json
import math

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from ehfls_tune.cli import main
from ehfls_tune.control import CONTROLLERS, GainError, get_controller, rasmc_kappa_squared
from ehfls_tune.model.scenarios import Scenario
from ehfls_tune.sim.simulate import simulate

TUNED = dict(
    h=630.6, beta=4.81, c1=87.3, c2=10.2, k1_bar=1.33, k2_bar=662.8, eps1=1.7e-20, eps2=3.6e-20, eps3=2.2e-4
)


def test_gains_json_lists_every_gain_with_units():
    r = CliRunner().invoke(main, ["gains", "--json"])
    assert r.exit_code == 0, r.output
    recs = json.loads(r.output)
    for name, spec in CONTROLLERS.items():
        mine = {x["name"]: x for x in recs if x["controller"] == name}
        assert set(mine) == set(spec.gain_names) | {g.name for g in spec.normalised}
        for g in spec.gains + spec.normalised:
            x = mine[g.name]
            assert x["unit"].strip() and "gain" not in x["unit"], x
            assert x["meaning"].strip() and x["zero"].strip(), x
            assert (x["low"], x["high"], x["scale"]) == (g.low, g.high, "log" if g.log else "linear")
            assert 0 < x["low"] < x["high"]
        for k, v in spec.presets.get("paper", {}).items():
            assert mine[k]["paper"] == v
    one = CliRunner().invoke(main, ["gains", "--controller", "pi"])
    assert one.exit_code == 0 and "kp" in one.output and "V/N" in one.output and "eps1" not in one.output
    bad = CliRunner().invoke(main, ["gains", "--controller", "pid"])
    assert bad.exit_code == 2 and "allowed: pi, abc, rasmc" in bad.output


def test_normalised_rates_are_eps_times_kappa_squared():
    spec = get_controller("rasmc")
    k2 = rasmc_kappa_squared(TUNED)
    # κ3 = k_f θ1 = 1.9e7 N/m · 1.88e-3 m² / 530 kg
    assert math.isclose(k2["eps3"], (1.9e7 * 1.88e-3 / 530) ** 2, rel_tol=1e-12)
    # κ1 = a0 − k_f/m_p with a0 = k̄1 + k̄2 c1 + c1 c2
    a0 = 1.33 + 662.8 * 87.3 + 87.3 * 10.2
    assert math.isclose(k2["eps1"], (a0 - 1.9e7 / 530) ** 2, rel_tol=1e-12)
    norm = spec.normalised_values(spec.resolve(None, TUNED))
    assert 0.1 < norm["eps3_n"] < 10 and 1 < norm["eps2_n"] < 100  # ~1 rad/s adaptive loops
    over = {k: v for k, v in TUNED.items() if not k.startswith("eps")} | norm
    back = spec.resolve(None, over)
    for k in ("eps1", "eps2", "eps3"):
        assert math.isclose(back[k], TUNED[k], rel_tol=1e-12)
    a = simulate("rasmc", spec.resolve(None, TUNED), Scenario(disturbance="step", duration_s=0.3))
    b = simulate("rasmc", spec.resolve(None, over), Scenario(disturbance="step", duration_s=0.3))
    assert np.allclose(a.rmse_N, b.rmse_N, rtol=1e-9)
    assert spec.resolve(None, {**over, "eps1_n": 0.0})["eps1"] == 0.0
    with pytest.raises(GainError, match="given twice"):
        spec.resolve(None, {**TUNED, "eps1_n": 1.0})
    # an override in one form replaces the other form of the base (gain file + --gain)
    assert spec.resolve(None, spec.merge(TUNED, {"eps3_n": 2.0}))["eps3"] == 2.0 / k2["eps3"]


def test_simulate_cli_accepts_normalised_rates():
    args = ["simulate", "--controller", "rasmc", "--duration", "0.3", "--json"]
    args += [f"--gain={k}={v}" for k, v in TUNED.items() if not k.startswith("eps")]
    norm = get_controller("rasmc").normalised_values(get_controller("rasmc").resolve(None, TUNED))
    r1 = CliRunner().invoke(main, args + [f"--gain={k}={v!r}" for k, v in norm.items()])
    r2 = CliRunner().invoke(
        main, args + [f"--gain={k}={v!r}" for k, v in TUNED.items() if k.startswith("eps")]
    )
    assert r1.exit_code == 0 and r2.exit_code == 0, r1.output + r2.output
    d1, d2 = json.loads(r1.output), json.loads(r2.output)
    assert math.isclose(d1["rmse_N"], d2["rmse_N"], rel_tol=1e-9)
    assert math.isclose(d1["gains"]["eps3"], TUNED["eps3"], rel_tol=1e-12)  # the raw values are reported


def test_study_file_tunes_normalised_rates(tmp_path):
    from ehfls_tune.tuning.problem.tuning_problem import TuningProblem
    from ehfls_tune.tuning.spec.study_file import StudyError, load_study

    doc = {
        "name": "n",
        "controller": "rasmc",
        "tune": {"h": None, "eps3_n": {"low": 0.01, "high": 100}},
        "fixed": {k: v for k, v in TUNED.items() if k not in ("h", "eps3")},
        "scenarios": [{"disturbance": "step"}],
        "duration_s": 0.2,
        "objectives": [{"metric": "rmse"}],
        "optimizer": {"n_trials": 4, "batch_size": 4},
    }
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(doc))
    spec, base = load_study(p)
    assert spec.bounds("eps3_n") == (0.01, 100, True)
    prob = TuningProblem(spec, base)
    g = prob.gains_of({"h": 600.0, "eps3_n": 1.0})
    assert math.isclose(g["eps3"], 1.0 / rasmc_kappa_squared(g)["eps3"], rel_tol=1e-12)
    doc["fixed"]["eps3"] = 1e-4
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(StudyError, match="given twice"):
        load_study(p)


def test_gain_array_without_optional_phi_is_accepted_like_dicts():
    spec = get_controller("rasmc")
    full = spec.resolve(None, TUNED)
    arr9 = np.array([[TUNED[n] for n in spec.gain_names if n != "phi"]])
    sc = Scenario(disturbance="step", duration_s=0.2)
    a = simulate("rasmc", arr9, sc)
    b = simulate("rasmc", [TUNED], sc)
    c = simulate("rasmc", np.array([[full[n] for n in spec.gain_names]]), sc)
    assert a.rmse_N[0, 0] == b.rmse_N[0, 0] == c.rmse_N[0, 0]
    with pytest.raises(GainError, match=r"takes 9\.\.10"):
        simulate("rasmc", arr9[:, :5], sc)


def test_api_errors_do_not_mention_cli_flags():
    with pytest.raises(GainError) as exc:
        simulate("rasmc", {"h": 1.0}, Scenario(duration_s=0.1))
    assert "--" not in str(exc.value)


def test_gain_files_with_earlier_units_still_load():
    from ehfls_tune.rig.gainfile import load_gain_file

    g = load_gain_file("results/rasmc_step/best.yaml")
    assert g.controller == "rasmc" and g.gains["eps3"] > 0


def test_results_api_errors_name_api_arguments(tmp_path):
    from ehfls_tune.api import open_results
    from ehfls_tune.rig.export import ExportError

    r = open_results("tests/data/results/tiny_step")
    with pytest.raises(ExportError) as exc:
        r.knee()
    assert "--" not in str(exc.value) and "best()" in str(exc.value)
    infeasible = int(r.trials[~r.trials.feasible].number.iloc[0])
    with pytest.raises(ExportError) as exc:
        r.export(infeasible, tmp_path / "x.yaml")
    assert "--" not in str(exc.value) and "force=True" in str(exc.value)
    # the command line keeps its flags
    out = CliRunner().invoke(
        main, ["export", "tests/data/results/tiny_step", "--knee", "-o", str(tmp_path / "y.yaml")]
    )
    assert out.exit_code == 2 and "--best" in out.output


def test_gain_file_holds_raw_rates_only(tmp_path):
    from ehfls_tune.rig.gainfile import GainFileError, load_gain_file

    doc = yaml.safe_load(open("results/rasmc_step/best.yaml"))
    doc["gains"]["eps1_n"] = {"value": 1.0, "unit": "1/s^2"}
    del doc["gains"]["eps1"]
    p = tmp_path / "n.yaml"
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(GainFileError, match="raw gains; write eps1"):
        load_gain_file(p)
