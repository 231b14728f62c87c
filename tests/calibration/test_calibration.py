"""Calibration from rig logs: interval coverage, accuracy, identifiability, plant-file
round trip, study integration, bad logs (issue 15)."""

import json
import math

import numpy as np
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from ehfls_tune.calibration.fit import DEFAULT_PARAMETERS, calibrate
from ehfls_tune.calibration.log import load_log, log_frame
from ehfls_tune.calibration.plantfile import SCHEMA_FILE, json_schema, load_plant_file
from ehfls_tune.calibration.replay import replay
from ehfls_tune.cli import main
from ehfls_tune.model.parameters import PAPER_PARAMETERS
from ehfls_tune.model.scenarios import Scenario, build_instances
from ehfls_tune.sim.simulate import simulate

#: a smooth, certified RASMC set (tests/conftest.py) — the log's controller
SMOOTH = dict(h=10.0, beta=1.0, c1=300.0, c2=300.0, k1_bar=9e4, k2_bar=300.0, eps1=0.0, eps2=0.0, eps3=0.0)
#: mismatched true plants (factors on docs/model.md §1); the first is issue 15's
MISMATCHED = [
    dict(viscous_damping_Ns_per_m=2.0, leakage_m3_per_s_Pa=5.0, bulk_modulus_Pa=0.7, moving_mass_kg=1.1),
    dict(viscous_damping_Ns_per_m=0.6, leakage_m3_per_s_Pa=0.5, bulk_modulus_Pa=1.25, moving_mass_kg=0.92),
    dict(viscous_damping_Ns_per_m=1.5, leakage_m3_per_s_Pa=2.0, bulk_modulus_Pa=0.85, moving_mass_kg=1.05),
]
LOG_COLUMNS = ["time_s", "valve_input_V", "force_N"]


def run(*args):
    return CliRunner().invoke(main, list(args))


def rig_log(path, true, seed, duration_s, columns=LOG_COLUMNS, gains=SMOOTH):
    """A closed-loop log on the true plant with rig sensors (noise, 16-bit force ADC, delay)."""
    sc = Scenario(reference="multisine", sensors="rig", duration_s=duration_s, seed=seed)
    res = simulate("rasmc", gains, build_instances([sc], true), traces=True)
    log_frame(res)[list(columns)].to_csv(path, index=False)
    return load_log(path)


@pytest.mark.slow
def test_intervals_cover_the_truth_in_9_of_10_seeds(tmp_path):
    hits = dict.fromkeys(DEFAULT_PARAMETERS, 0)
    for seed in range(10):
        true = PAPER_PARAMETERS.scaled(**MISMATCHED[seed % 3])
        r = calibrate(rig_log(tmp_path / f"{seed}.csv", true, seed, 2.0), n_starts=1)
        assert r.unidentifiable == []
        for name in DEFAULT_PARAMETERS:
            lo, hi = r.ci95[name]
            hits[name] += lo <= getattr(true, name) <= hi
    assert all(h >= 9 for h in hits.values()), hits


@pytest.mark.slow
def test_10s_multisine_log_estimates_within_5_percent(tmp_path):
    true = PAPER_PARAMETERS.scaled(**MISMATCHED[0])
    r = calibrate(
        rig_log(
            tmp_path / "log.csv", true, 7, 10.0, LOG_COLUMNS + ["load_pressure_Pa", "piston_velocity_m_s"]
        )
    )
    assert r.unidentifiable == []
    for name in DEFAULT_PARAMETERS:
        assert r.estimates[name] == pytest.approx(getattr(true, name), rel=0.05), name
    # nominal values are far off: the fit did move them
    assert r.estimates["leakage_m3_per_s_Pa"] > 4 * PAPER_PARAMETERS.leakage_m3_per_s_Pa
    assert r.fit_percent["force_N"] > 95


@pytest.mark.slow
def test_parameter_the_log_cannot_excite_is_unidentifiable(tmp_path):
    """A slow open-loop valve input barely moves the piston (B·v of a few N, under the 20 N
    force noise): damping is not excited, leakage (the slow pole) is."""
    true = PAPER_PARAMETERS.scaled(viscous_damping_Ns_per_m=2.0, leakage_m3_per_s_Pa=5.0)
    n = 5000
    t = np.arange(n) * 1e-3
    rng = np.random.default_rng(0)
    u = sum(0.01 * np.sin(2 * np.pi * f * t + rng.uniform(0, 2 * np.pi)) for f in (0.1, 0.15, 0.25))
    y = replay(true.vector(), u, np.zeros(3), 1e-3)[0, 0]
    pd.DataFrame({"time_s": t, "valve_input_V": u, "force_N": y + 20 * rng.standard_normal(n)}).to_csv(
        tmp_path / "slow.csv", index=False
    )
    r = calibrate(
        load_log(tmp_path / "slow.csv"), ("viscous_damping_Ns_per_m", "leakage_m3_per_s_Pa"), n_starts=1
    )
    assert r.unidentifiable == ["viscous_damping_Ns_per_m"]
    assert r.ci95["viscous_damping_Ns_per_m"] is None  # no false precision
    assert r.estimates["viscous_damping_Ns_per_m"] == PAPER_PARAMETERS.viscous_damping_Ns_per_m
    lo, hi = r.ci95["leakage_m3_per_s_Pa"]
    assert lo <= true.leakage_m3_per_s_Pa <= hi


def test_replay_is_the_engine(tmp_path):
    """Replaying a simulated run's valve input gives the engine's states bit for bit."""
    true = PAPER_PARAMETERS.scaled(**MISMATCHED[1])
    res = simulate(
        "rasmc", SMOOTH, build_instances([Scenario(reference="multisine", duration_s=0.5)], true), traces=True
    )
    tr = res.trace_frame()
    x0 = [tr.force_N[0], tr.velocity_m_s[0], tr.pressure_Pa[0]]
    y = replay(true.vector(), tr.valve_V.to_numpy(), np.array(x0), 1e-3)[0]
    assert np.array_equal(y[0], tr.force_N.to_numpy())
    assert np.array_equal(y[1], tr.velocity_m_s.to_numpy())
    assert np.array_equal(y[2], tr.pressure_Pa.to_numpy())


def _calibrate_args(d, plant_name):
    """calibrate the fixture's fit.csv, validated on held.csv, into d / plant_name."""
    return [
        "calibrate",
        str(d / "fit.csv"),
        "--validate",
        str(d / "held.csv"),
        "--plant-out",
        str(d / plant_name),
    ]


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory):
    """CLI: simulate a log on the true plant file, calibrate it (JSON, plant file, plot)."""
    d = tmp_path_factory.mktemp("cal")
    true = PAPER_PARAMETERS.scaled(**MISMATCHED[0])
    gains = [f"--gain={k}={v}" for k, v in SMOOTH.items()]
    from pathlib import Path

    true_file = Path(__file__).resolve().parents[2] / "studies" / "calibration" / "true_plant.yaml"
    for name, seed, dist in (("fit.csv", 1, "none"), ("held.csv", 2, "random")):
        r = run(
            "simulate",
            "--controller",
            "rasmc",
            *gains,
            "--plant",
            str(true_file),
            "--reference",
            "multisine",
            "--sensors",
            "rig",
            "--duration",
            "3",
            "--seed",
            str(seed),
            "--disturbance",
            dist,
            "--trace",
            str(d / name),
        )
        assert r.exit_code == 0, r.output
    r = run(
        *_calibrate_args(d, "plant.yaml"),
        "--plot",
        str(d / "fit.png"),
        "--json",
    )
    assert r.exit_code == 0, r.output
    return d, json.loads(r.output), true


def test_calibrate_json_keys_and_values(calibrated):
    d, out, _true = calibrated
    assert {"estimates", "ci95", "correlation", "unidentifiable", "fit_percent"} <= set(out)
    assert set(out["estimates"]) == set(DEFAULT_PARAMETERS)
    for name in DEFAULT_PARAMETERS:
        lo, hi = out["ci95"][name]
        assert lo < out["estimates"][name] < hi
        assert out["correlation"][name][name] == pytest.approx(1.0)
    assert out["fit_percent"]["force_N"] > 95
    assert out["validation"]["fit_percent"]["force_N"] > 95  # held-out log, with a disturbance
    assert out["log_sha256"] == load_log(d / "fit.csv").sha256
    assert (d / "fit.png").stat().st_size > 10_000
    assert "Newey-West" in out["ci95_method"]
    assert set(out["residual_whiteness"]) == set(out["channels"])
    assert all(0.0 <= p <= 1.0 for p in out["residual_whiteness"].values())
    assert set(out["interval_widening"]) == set(DEFAULT_PARAMETERS)


def test_recalibrating_the_same_log_keeps_the_plant_file_hash(calibrated):
    """The same log calibrated again gives the same plant file, byte for byte (no write
    time in it), so its sha256 — what studies and gain files record — does not change."""
    d, _out, _true = calibrated
    r = run(*_calibrate_args(d, "again.yaml"))
    assert r.exit_code == 0, r.output
    assert (d / "again.yaml").read_bytes() == (d / "plant.yaml").read_bytes()
    assert load_plant_file(d / "again.yaml").sha256 == load_plant_file(d / "plant.yaml").sha256
    doc = load_plant_file(d / "again.yaml").doc
    assert doc.provenance.created_utc is None
    assert set(doc.fit["residual_whiteness"]) == set(doc.provenance.channels)


def test_plant_file_round_trip_through_simulate(calibrated, tmp_path):
    """plant file → `simulate --plant` → its trace replayed through the calibration's
    model with the loaded plant reproduces the simulated channels exactly."""
    d, out, _true = calibrated
    plant = load_plant_file(d / "plant.yaml")
    assert plant.doc.provenance.log_sha256 == out["log_sha256"]
    assert plant.doc.provenance.time_range_s == (0.0, 2.999)
    for name in DEFAULT_PARAMETERS:
        assert getattr(plant.plant, name) == out["estimates"][name]  # bit-exact values
        assert list(plant.intervals[name]) == out["ci95"][name]
    gains = [f"--gain={k}={v}" for k, v in SMOOTH.items()]
    r = run(
        "simulate",
        "--controller",
        "rasmc",
        *gains,
        "--plant",
        str(d / "plant.yaml"),
        "--reference",
        "multisine",
        "--duration",
        "1",
        "--trace",
        str(tmp_path / "t.csv"),
        "--json",
    )
    assert r.exit_code == 0, r.output
    tr = pd.read_csv(tmp_path / "t.csv", comment="#")
    x0 = [tr.true_force_N[0], tr.velocity_m_s[0], tr.pressure_Pa[0]]
    y = replay(plant.plant.vector(), tr.valve_input_V.to_numpy(), np.array(x0), 1e-3)[0]
    np.testing.assert_allclose(y[0], tr.force_N, rtol=1e-13, atol=1e-9)  # CSV round trip of floats
    # the controller's nominal model is the plant file's too (no --gains file)
    api = simulate("rasmc", SMOOTH, Scenario(reference="multisine", duration_s=1.0), nominal=plant.plant)
    assert json.loads(r.output)["rmse_N"] == api.run_summary()["rmse_N"]


def test_simulate_gain_file_keeps_its_nominal_model_on_another_plant(tmp_path):
    from pathlib import Path

    from ehfls_tune.rig.gainfile import build_document, write_yaml

    doc = build_document("rasmc", SMOOTH, {}, PAPER_PARAMETERS, {}, {})
    write_yaml(doc, tmp_path / "g.yaml")
    true_file = Path(__file__).resolve().parents[2] / "studies" / "calibration" / "true_plant.yaml"
    r = run(
        "simulate",
        "--gains",
        str(tmp_path / "g.yaml"),
        "--plant",
        str(true_file),
        "--duration",
        "0.5",
        "--json",
    )
    assert r.exit_code == 0, r.output
    true = load_plant_file(true_file).plant
    api = simulate(
        "rasmc", SMOOTH, build_instances([Scenario(duration_s=0.5)], true), nominal=PAPER_PARAMETERS
    )
    assert json.loads(r.output)["rmse_N"] == api.run_summary()["rmse_N"]


def test_committed_plant_schema_is_current():
    assert json.loads(SCHEMA_FILE.read_text()) == json.loads(json.dumps(json_schema()))


def _study(tmp_path, plant_name="plant.yaml", **extra):
    study = {
        "name": "calst",
        "controller": "pi",
        "tune": {"kp": {"low": 1e-6, "high": 1e-5}},
        "fixed": {"ki": 1e-5},
        "plant": plant_name,
        "duration_s": 0.2,
        "scenarios": [{"reference": "sine", "uncertainty": {"n_plants": 8, "seed": 1, "from_plant": True}}],
        "objectives": [{"metric": "rmse"}],
        "optimizer": {"sampler": "random", "n_trials": 2, "batch_size": 2},
        **extra,
    }
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(study))
    return tmp_path / "s.yaml"


def test_study_plant_file_hash_sampling_and_export(calibrated, tmp_path):
    from ehfls_tune.app.run import run_study
    from ehfls_tune.rig.export import check_file, export
    from ehfls_tune.rig.gainfile import load_gain_file
    from ehfls_tune.tuning.problem.tuning_problem import TuningProblem
    from ehfls_tune.tuning.spec.study_file import load_study

    d, out, _true = calibrated
    text = (d / "plant.yaml").read_text()
    (tmp_path / "plant.yaml").write_text(text)
    spec, base = load_study(_study(tmp_path))
    plant = load_plant_file(tmp_path / "plant.yaml")
    problem = TuningProblem(spec, base)
    assert problem.nominal == plant.plant
    for p in problem.instances.plants:  # true plants drawn from the 95 % intervals
        for name, (lo, hi) in plant.intervals.items():
            assert lo * (1 - 1e-12) <= getattr(p, name) <= hi * (1 + 1e-12)
    h = spec.problem_hash()
    moved = tmp_path / "other"
    moved.mkdir()
    (moved / "p2.yaml").write_text(text)
    assert load_study(_study(moved, "p2.yaml"))[0].problem_hash() == h  # contents, not path
    (moved / "p2.yaml").write_text(text.replace("kind: ehfls_plant", "kind: ehfls_plant\n# edited"))
    assert load_study(_study(moved, "p2.yaml"))[0].problem_hash() != h
    r = run_study(tmp_path / "s.yaml", results_root=tmp_path / "res", progress=False)
    doc = export(r.results_dir, tmp_path / "g.yaml", trial=0, force=True)
    origin = doc["provenance"]["nominal_model_origin"]
    assert origin["plant_sha256"] == plant.sha256 and origin["log_sha256"] == out["log_sha256"]
    g = load_gain_file(tmp_path / "g.yaml")
    assert g.nominal == plant.plant
    assert check_file(tmp_path / "g.yaml")["reproduces"]


def test_study_refuses_from_plant_without_plant_and_bad_plant_file(tmp_path):
    r = run("run", str(_study(tmp_path, plant_name=None)), "--results-dir", str(tmp_path / "r"))
    assert r.exit_code == 2 and "from_plant needs a study-level plant" in r.output
    (tmp_path / "plant.yaml").write_text(
        "schema_version: 1\nkind: ehfls_plant\nparameters: {}\nprovenance: {method: x}\n"
    )
    r = run("run", str(_study(tmp_path)), "--results-dir", str(tmp_path / "r"))
    assert r.exit_code == 2 and "plant.yaml" in r.output and "parameters.bulk_modulus_Pa missing" in r.output
    assert len(r.output.strip().splitlines()) == 1


# ------------------------------------------------------------------- bad input


def _good_log(n=2000):
    t = np.arange(n) * 1e-3
    return pd.DataFrame(
        {
            "time_s": t,
            "valve_input_V": 0.01 * np.sin(2 * np.pi * t),
            "force_N": 5000 + 1000 * np.sin(2 * np.pi * t),
        }
    )


def _bad(kind):
    df = _good_log()
    if kind == "missing column":
        return df.drop(columns="force_N")
    if kind == "non-monotone time":
        df.loc[500, "time_s"] = 0.1
    elif kind == "duplicated time":
        df.loc[500, "time_s"] = df.loc[499, "time_s"]
    elif kind == "NaN":
        df.loc[10, "force_N"] = np.nan
    elif kind == "text":
        df["valve_input_V"] = df["valve_input_V"].astype(object)
        df.loc[7, "valve_input_V"] = "abc"
    elif kind == "valve in mV":
        df["valve_input_V"] *= 1e5
    elif kind == "force in kN":
        df["force_N"] /= 1000
    elif kind == "time in ms":
        df["time_s"] *= 1000
    elif kind == "pressure in bar":
        df["load_pressure_Pa"] = 50 + 0 * df["force_N"]
    elif kind == "too short":
        return df.iloc[:300]
    elif kind == "non-uniform":
        df.loc[1000:, "time_s"] += 0.0005
    return df


@pytest.mark.parametrize(
    "kind, needle",
    [
        ("missing column", "missing column(s) force_N"),
        ("non-monotone time", "strictly increasing"),
        ("duplicated time", "duplicated time"),
        ("NaN", "force_N row 12"),
        ("text", "'abc' is not a number"),
        ("valve in mV", "check the units"),
        ("force in kN", "kN"),
        ("time in ms", "time in seconds"),
        ("pressure in bar", "bar or MPa"),
        ("too short", "at least 1 s"),
        ("non-uniform", "uniform sampling"),
    ],
)
def test_bad_logs_one_line_exit_2(tmp_path, kind, needle):
    p = tmp_path / "bad.csv"
    _bad(kind).to_csv(p, index=False)
    r = run("calibrate", str(p))
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and "bad.csv" in lines[0] and needle in lines[0], r.output


@pytest.mark.parametrize(
    "content, needle",
    [
        (b"\x00\x01binary", "binary"),
        (b"", "not a CSV table"),
    ],
)
def test_unreadable_logs(tmp_path, content, needle):
    p = tmp_path / "x.csv"
    p.write_bytes(content)
    r = run("calibrate", str(p))
    assert r.exit_code == 2 and needle in r.output and len(r.output.strip().splitlines()) == 1, r.output


def test_bad_params_and_outputs(tmp_path):
    p = tmp_path / "ok.csv"
    _good_log().to_csv(p, index=False)
    r = run("calibrate", str(p), "--params", "moving_mass_kg,mass")
    assert r.exit_code == 2 and "unknown parameter 'mass'" in r.output
    r = run("calibrate", str(p), "--plant-out", str(tmp_path / "nope" / "p.yaml"))
    assert r.exit_code == 2 and "does not exist" in r.output
    r = run("calibrate", str(tmp_path / "missing.csv"))
    assert r.exit_code == 2 and "does not exist" in r.output


def test_bad_plant_file_for_simulate(tmp_path):
    p = tmp_path / "p.yaml"
    doc = yaml.safe_load(
        open(
            __import__("pathlib").Path(__file__).resolve().parents[2]
            / "studies"
            / "calibration"
            / "true_plant.yaml"
        )
    )
    doc["parameters"]["moving_mass_kg"]["unit"] = "g"
    p.write_text(yaml.safe_dump(doc))
    r = run("simulate", "--controller", "pi", "--gain", "kp=1e-5", "--gain", "ki=1e-5", "--plant", str(p))
    assert r.exit_code == 2 and "parameters.moving_mass_kg.unit 'g'" in r.output
    doc["parameters"]["moving_mass_kg"] = {"value": -1.0, "unit": "kg"}
    p.write_text(yaml.safe_dump(doc))
    r = run("simulate", "--controller", "pi", "--gain", "kp=1e-5", "--gain", "ki=1e-5", "--plant", str(p))
    assert r.exit_code == 2 and "moving_mass_kg" in r.output and len(r.output.strip().splitlines()) == 1


def test_math_helpers():
    from ehfls_tune.calibration.fit import fit_percent

    y = np.array([1.0, 2.0, 3.0])
    assert fit_percent(y, y) == 100.0
    assert fit_percent(y, np.full(3, 2.0)) == pytest.approx(0.0)
    assert math.isnan(fit_percent(np.ones(3), np.ones(3)))
