"""Hostile input on the calibration side (issue 21), table-driven through the CLI.

Rig logs given to ``calibrate`` and plant files given to ``simulate --plant`` and to a
study (``plant:``, ``uncertainty: {from_plant: true}``): every case ends in exit status 2,
one line naming the offender, no traceback, and writes or changes no file.  Silently
wrong results the issue found (a plant period that is not the loop's, a "robust" study of
identical plants, a −1954 % fit written as a plant file, a second ``force_N`` column used
silently, NaN in JSON and plant files) are among the cases.
"""

from __future__ import annotations

import copy
import hashlib
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from ehfls_tune.calibration.fit import (
    DEFAULT_PARAMETERS,
    MAX_RESIDUAL_MEAN,
    MIN_FIT_PERCENT,
    SCALE_RANGE,
    CalibrationError,
    fit_problem,
)
from ehfls_tune.calibration.plantfile import LOOP_SAMPLE_PERIOD_S, load_plant_file
from ehfls_tune.calibration.replay import replay
from ehfls_tune.cli import main
from ehfls_tune.model.parameters import PAPER_PARAMETERS

ROOT = Path(__file__).resolve().parents[2]
TRUE_PLANT = ROOT / "studies" / "calibration" / "true_plant.yaml"  # hand-written: no intervals
CALIBRATED_PLANT = ROOT / "studies" / "calibration" / "calibrated_plant.yaml"  # with intervals
GAIN_FILE = ROOT / "results" / "calibration" / "gains_nominal.yaml"
SIMULATE = ["simulate", "--controller", "pi", "--gain", "kp=2e-5", "--gain", "ki=2e-6", "--duration", "0.05"]


def snapshot(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def assert_one_line_refusal(r, needle: str) -> str:
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    assert r.exit_code == 2, r.output
    lines = [x for x in r.output.splitlines() if x.strip()]
    assert len(lines) == 1, r.output
    assert "Traceback" not in r.output and "np.float64" not in r.output
    assert needle in lines[0], lines[0]
    return lines[0]


# ----------------------------------------------------------------- rig logs


def replayed_log(n: int = 2000, seed: int = 0, channels=("force_N",)) -> pd.DataFrame:
    """An open-loop log of a mismatched plant (replay of a multisine valve input) with rig-like
    noise: a log every calibration check accepts."""
    t = np.arange(n) * 1e-3
    rng = np.random.default_rng(seed)
    u = sum(0.05 * np.sin(2 * np.pi * f * t + rng.uniform(0, 2 * np.pi)) for f in (1.0, 3.0, 7.0, 13.0))
    true = PAPER_PARAMETERS.scaled(viscous_damping_Ns_per_m=2.0, leakage_m3_per_s_Pa=5.0)
    y = replay(true.vector(), u, np.zeros(3), 1e-3)[0]
    noise = {"force_N": 20.0, "piston_velocity_m_s": 1e-4, "load_pressure_Pa": 2e4}
    cols = {"time_s": t, "valve_input_V": u}
    for i, c in enumerate(("force_N", "piston_velocity_m_s", "load_pressure_Pa")):
        if c in channels:
            cols[c] = y[i] + noise[c] * rng.standard_normal(n)
    return pd.DataFrame(cols)


def _csv_with_two_force_columns(df: pd.DataFrame) -> str:
    lines = ["time_s,valve_input_V,force_N,force_N"]
    lines += [
        f"{a!r},{b!r},{c!r},{0.5 * c + 10!r}" for a, b, c in zip(df.time_s, df.valve_input_V, df.force_N)
    ]
    return "\n".join(lines) + "\n"


def _log(kind: str):
    all3 = ("force_N", "piston_velocity_m_s", "load_pressure_Pa")
    if kind == "two-force-columns":
        return _csv_with_two_force_columns(replayed_log())
    if kind == "two-time-columns":
        text = replayed_log().to_csv(index=False).splitlines()
        return "\n".join([text[0] + ",time_s"] + [r + ",0" for r in text[1:]]) + "\n"
    df = replayed_log(channels=all3)
    if kind == "constant-velocity":
        df["piston_velocity_m_s"] = 0.0
    elif kind == "constant-pressure":
        df["load_pressure_Pa"] = 5e6
    elif kind == "nan-force":
        df.loc[10, "force_N"] = np.nan
    elif kind == "inf-force":
        df.loc[10, "force_N"] = np.inf
    elif kind == "time-backwards":
        df.loc[500, "time_s"] = 0.1
    elif kind == "time-duplicated":
        df.loc[500, "time_s"] = df.loc[499, "time_s"]
    elif kind == "no-excitation":
        df["valve_input_V"] = 0.0
    elif kind == "constant-valve":
        df["valve_input_V"] = 0.25
    return df.to_csv(index=False)


# (id, log kind, extra args, text the message must contain)
LOG_CASES = [
    ("two-force-columns", "two-force-columns", [], "column 'force_N' appears 2 times"),
    ("two-time-columns", "two-time-columns", [], "column 'time_s' appears 2 times"),
    ("constant-velocity", "constant-velocity", [], "piston_velocity_m_s is 0.0 on every row"),
    ("constant-pressure", "constant-pressure", [], "load_pressure_Pa is 5000000.0 on every row"),
    ("nan-force", "nan-force", [], "force_N row 12: nan is not finite"),
    ("inf-force", "inf-force", [], "force_N row 12: inf is not finite"),
    ("time-backwards", "time-backwards", [], "time_s row 502: 0.1 after 0.499"),
    ("time-duplicated", "time-duplicated", [], "duplicated time 0.499"),
    ("no-excitation", "no-excitation", [], "valve_input_V is 0.0 on every row: no excitation; allowed:"),
    ("constant-valve", "constant-valve", [], "valve_input_V is 0.25 on every row: no excitation"),
    (
        "no-excitation-held-out",
        "good",
        ["--validate", "VALIDATE:no-excitation"],
        "held.csv: valve_input_V is 0.0 on every row: no excitation",
    ),
    (
        "constant-velocity-held-out",
        "good",
        ["--validate", "VALIDATE:constant-velocity"],
        "is 0.0 on every row",
    ),
]


@pytest.mark.parametrize("case", LOG_CASES, ids=[c[0] for c in LOG_CASES])
def test_bad_log_is_one_line_exit_2_and_nothing_written(tmp_path, case):
    _name, kind, args, needle = case
    log = tmp_path / "log.csv"
    log.write_text(_log(kind) if kind != "good" else replayed_log().to_csv(index=False))
    args = list(args)
    for i, a in enumerate(args):
        if a.startswith("VALIDATE:"):
            (tmp_path / "held.csv").write_text(_log(a.split(":", 1)[1]))
            args[i] = str(tmp_path / "held.csv")
    before = snapshot(tmp_path)
    out = tmp_path / "plant.yaml"
    r = CliRunner().invoke(main, ["calibrate", str(log), *args, "--plant-out", str(out), "--json"])
    assert_one_line_refusal(r, needle)
    assert not out.exists()
    assert snapshot(tmp_path) == before


# (id, how the log is spoiled, text the message must contain) — each runs a whole fit
DEFAULT_PARAMS = ",".join(DEFAULT_PARAMETERS)
POOR_FITS = [
    ("load-cell-offset-50kN", lambda d: d.assign(force_N=d.force_N + 5e4), "force_N: mean residual"),
    ("force-scale-x3", lambda d: d.assign(force_N=d.force_N * 3), "force_N: measured is"),
]


@pytest.mark.slow
@pytest.mark.parametrize("case", POOR_FITS, ids=[c[0] for c in POOR_FITS])
@pytest.mark.parametrize("held_out", [False, True])
def test_poor_fit_is_refused_and_writes_no_plant_file(tmp_path, case, held_out):
    """Issue 21: a 50 kN load-cell offset fitted at −1954 %, reported mass "identifiable" at
    359 kg and wrote the plant file.  Now: exit 2, the figure and the threshold, no file."""
    _name, spoil, needle = case
    good = replayed_log()
    fit_log, held = (good, spoil(replayed_log(seed=1))) if held_out else (spoil(good), None)
    fit_log.to_csv(tmp_path / "log.csv", index=False)
    args = ["calibrate", str(tmp_path / "log.csv"), "--plant-out", str(tmp_path / "plant.yaml"), "--json"]
    if held is not None:
        held.to_csv(tmp_path / "held.csv", index=False)
        args[2:2] = ["--validate", str(tmp_path / "held.csv")]
    before = snapshot(tmp_path)
    line = assert_one_line_refusal(CliRunner().invoke(main, args), needle)
    assert ("held.csv: held-out log" in line) == held_out
    assert "identifiable" not in line and "allowed:" in line and "…," not in line
    if "mean residual" in needle:  # the advice is the list to paste, or (held out) the cause
        advice = f"estimate it with --params {DEFAULT_PARAMS},force_offset_N"
        assert (advice in line) != held_out and ("re-zeroed" in line) == held_out, line
    assert not (tmp_path / "plant.yaml").exists() and snapshot(tmp_path) == before


@pytest.mark.slow
@pytest.mark.parametrize("held_out", [False, True])
def test_a_refused_fit_still_writes_the_asked_figure(tmp_path, held_out):
    """--plot of a refused fit: the figure (to look at what went wrong) is written and the
    line says so; still no plant file, the logs untouched."""
    offset = replayed_log(seed=1).assign(force_N=lambda d: d.force_N + 5e4)
    (replayed_log() if held_out else offset).to_csv(tmp_path / "log.csv", index=False)
    args = ["calibrate", str(tmp_path / "log.csv"), "--plant-out", str(tmp_path / "p.yaml")]
    args += ["--plot", str(tmp_path / "fit.png")]
    if held_out:
        offset.to_csv(tmp_path / "held.csv", index=False)
        args += ["--validate", str(tmp_path / "held.csv")]
    before = snapshot(tmp_path)
    line = assert_one_line_refusal(CliRunner().invoke(main, args), "poor fit, refused")
    assert line.endswith(f"the refused fit's figure was written to {tmp_path / 'fit.png'}"), line
    assert ("held-out log" in line) == held_out
    assert (tmp_path / "fit.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (tmp_path / "p.yaml").exists()
    assert snapshot(tmp_path) == {**before, "fit.png": snapshot(tmp_path)["fit.png"]}
    # the figure is the toolkit's own: the next refused run may replace it only with --force
    again = assert_one_line_refusal(CliRunner().invoke(main, args), "--plot")
    assert "--force" in again


# (id, --params given, the force-offset advice in the refusal)
OFFSET_ADVICE = [
    ("default-set", None, f"estimate it with --params {DEFAULT_PARAMS},force_offset_N"),
    ("one-param", ("moving_mass_kg",), "estimate it with --params moving_mass_kg,force_offset_N"),
    (
        "two-params",
        ("leakage_m3_per_s_Pa", "bulk_modulus_Pa"),
        "estimate it with --params leakage_m3_per_s_Pa,bulk_modulus_Pa,force_offset_N",
    ),
    ("offset-already-fitted", ("moving_mass_kg", "force_offset_N"), "force_offset_N was estimated"),
]


@pytest.mark.parametrize("case", OFFSET_ADVICE, ids=[c[0] for c in OFFSET_ADVICE])
def test_offset_refusal_spells_out_the_params_to_paste(case):
    _name, names, advice = case
    sim = 1000 * np.sin(2 * np.pi * 3 * np.arange(2000) * 1e-3)
    msg = fit_problem({"force_N": sim + 5e4}, {"force_N": sim}, names)
    assert msg.endswith(advice) if "--params" in advice else advice in msg, msg
    assert "…," not in msg
    held = fit_problem({"force_N": sim + 5e4}, {"force_N": sim}, names, held_out=True)
    assert "--params" not in held and "held-out log only" in held, held


def test_no_excitation_is_refused_before_any_fit(tmp_path, monkeypatch):
    """A log whose valve input never moves is refused when it is read — not after minutes
    of fitting with an offset hint that does not apply."""
    from ehfls_tune.calibration import fit as fit_mod

    monkeypatch.setattr(fit_mod, "replay", lambda *a, **k: pytest.fail("replayed a log with no excitation"))
    (tmp_path / "log.csv").write_text(_log("no-excitation"))
    r = CliRunner().invoke(main, ["calibrate", str(tmp_path / "log.csv")])
    line = assert_one_line_refusal(r, "no excitation")
    assert "valve_input_V" in line and "force_offset_N" not in line


@pytest.mark.slow
def test_load_cell_offset_is_fitted_when_asked(tmp_path):
    """The refusal's advice works: with force_offset_N estimated the offset log fits."""
    replayed_log().assign(force_N=lambda d: d.force_N + 5e4).to_csv(tmp_path / "log.csv", index=False)
    params = "viscous_damping_Ns_per_m,leakage_m3_per_s_Pa,bulk_modulus_Pa,moving_mass_kg,force_offset_N"
    r = CliRunner().invoke(
        main,
        ["calibrate", str(tmp_path / "log.csv"), "--params", params, "--plant-out", str(tmp_path / "p.yaml")],
    )
    assert r.exit_code == 0, r.output
    plant = load_plant_file(tmp_path / "p.yaml")
    assert plant.force_offset_N == pytest.approx(5e4, abs=50)
    assert plant.doc.fit["fit_percent"]["force_N"] > 95


def test_fit_problem_thresholds():
    """The refusal figures: fit % of the force, mean residual, measured/simulated scale."""
    rng = np.random.default_rng(0)
    t = np.arange(2000) * 1e-3
    sim = 1000 * np.sin(2 * np.pi * 3 * t)
    noise = 20 * rng.standard_normal(t.size)
    assert fit_problem({"force_N": sim + noise}, {"force_N": sim}) is None
    assert "mean residual" in fit_problem({"force_N": sim + 5e4}, {"force_N": sim})
    assert f"<= {MAX_RESIDUAL_MEAN:g}" in fit_problem({"force_N": sim + 300}, {"force_N": sim})
    assert f"allowed: {SCALE_RANGE[0]:g} .. {SCALE_RANGE[1]:g}" in fit_problem(
        {"force_N": 3 * sim}, {"force_N": sim}
    )
    # noise as large as the signal: the force fit is below the threshold
    msg = fit_problem({"force_N": sim + 1000 * rng.standard_normal(t.size)}, {"force_N": sim})
    assert msg is not None and f">= {MIN_FIT_PERCENT:g} %" in msg
    # a noisy velocity sensor is not judged by its fit % (offset and scale still are)
    vel = 1e-3 * np.sin(2 * np.pi * 3 * t)
    noisy = {"force_N": sim + noise, "piston_velocity_m_s": vel + 3e-3 * rng.standard_normal(t.size)}
    assert fit_problem(noisy, {"force_N": sim, "piston_velocity_m_s": vel}) is None
    noisy["piston_velocity_m_s"] = noisy["piston_velocity_m_s"] + 5e-3
    assert "piston_velocity_m_s: mean residual" in fit_problem(
        noisy, {"force_N": sim, "piston_velocity_m_s": vel}
    )
    # a diverged simulation is a refusal, never a NaN fit %
    assert "not finite" in fit_problem({"force_N": sim}, {"force_N": np.full_like(sim, np.nan)})


def test_plant_document_never_holds_a_non_finite_number(tmp_path):
    from ehfls_tune.calibration.fit import calibrate
    from ehfls_tune.calibration.log import load_log
    from ehfls_tune.calibration.plantfile import plant_document

    replayed_log(n=1000).to_csv(tmp_path / "log.csv", index=False)
    log = load_log(tmp_path / "log.csv")
    result = calibrate(log, ("leakage_m3_per_s_Pa",), n_starts=1)
    plant_document(result, log)  # finite: fine
    result.fit_percent["force_N"] = math.nan
    with pytest.raises(CalibrationError, match=re.escape("fit.fit_percent.force_N is nan")):
        plant_document(result, log)


# ----------------------------------------------------------------- plant files


def _plant(source: Path = TRUE_PLANT, **changes) -> dict:
    d = copy.deepcopy(yaml.safe_load(source.read_text()))
    for key, value in changes.items():
        node = d
        *path, last = key.split(".")
        for k in path:
            node = node[int(k)] if isinstance(node, list) else node[k]
        node[last] = value
    return d


# (id, plant document or raw text, text the message must contain)
PLANT_CASES = [
    ("period-0.5", _plant(**{"parameters.sample_period_s.value": 0.5}), "parameters.sample_period_s 0.5 s"),
    ("period-0.002", _plant(**{"parameters.sample_period_s.value": 0.002}), "allowed: 0.001 s only"),
    ("period-1e-300", _plant(**{"parameters.sample_period_s.value": 1e-300}), "sample_period_s 1e-300"),
    ("period-1e300", _plant(**{"parameters.sample_period_s.value": 1e300}), "sample_period_s 1e+300"),
    ("period-inf", _plant(**{"parameters.sample_period_s.value": math.inf}), "sample_period_s.value: inf"),
    (
        "period-0",
        _plant(**{"parameters.sample_period_s.value": 0.0}),
        "sample_period_s 0 s; allowed: 0.001 s only",
    ),
    ("period-negative", _plant(**{"parameters.sample_period_s.value": -0.001}), "-0.001 s; allowed: 0.001 s"),
    (
        "ci95-inf",
        _plant(CALIBRATED_PLANT, **{"estimates.moving_mass_kg.ci95": [582.0, math.inf]}),
        "estimates.moving_mass_kg.ci95.1: inf is not finite",
    ),
    (
        "fit-nan",
        _plant(CALIBRATED_PLANT, **{"fit.fit_percent.force_N": math.nan}),
        "fit.fit_percent.force_N: nan is not finite",
    ),
    (
        "mass-1e-300",
        _plant(**{"parameters.moving_mass_kg.value": 1e-300}),
        "parameters.moving_mass_kg 1e-300; allowed: 0.1 .. 1e+06 kg",
    ),
    (
        "ci95-1e-300..1e300",
        _plant(CALIBRATED_PLANT, **{"estimates.moving_mass_kg.ci95": [1e-300, 1e300]}),
        "estimates.moving_mass_kg.ci95 [1e-300, 1e+300]; allowed: inside 0.1 .. 1e+06 kg",
    ),
    ("key-with-newline", {**_plant(), "a\nb": 1}, "'a\\nb': unknown key"),
    ("gain-file", GAIN_FILE.read_text(), "not a plant file (a gain file"),
    ("wrong-kind", _plant(kind="ehfls_study"), "not a plant file (kind 'ehfls_study'"),
    ("no-kind-newer-version", {"schema_version": 7}, "not a plant file"),
]


@pytest.mark.parametrize("case", PLANT_CASES, ids=[c[0] for c in PLANT_CASES])
def test_bad_plant_file_for_simulate(tmp_path, case):
    _name, content, needle = case
    p = tmp_path / "plant.yaml"
    p.write_text(content if isinstance(content, str) else yaml.safe_dump(content))
    before = snapshot(tmp_path)
    r = CliRunner().invoke(main, [*SIMULATE, "--plant", str(p), "--trace", str(tmp_path / "t.csv")])
    assert_one_line_refusal(r, needle)
    assert snapshot(tmp_path) == before


STUDY = {
    "name": "pf",
    "controller": "pi",
    "tune": ["kp", "ki"],
    "scenarios": [{"reference": "sine", "uncertainty": {"n_plants": 4, "seed": 1, "from_plant": True}}],
    "duration_s": 0.05,
    "plant": "plant.yaml",
    "objectives": [{"metric": "rmse"}],
    "optimizer": {"sampler": "random", "n_trials": 2, "batch_size": 2},
}


# (id, plant document, text the message must contain)
def _zero_width_intervals() -> dict:
    d = _plant(CALIBRATED_PLANT)
    for e in d["estimates"].values():
        e["ci95"] = [e["value"], e["value"]]
    return d


STUDY_PLANT_CASES = [
    ("from-plant-without-intervals", _plant(), "has no estimates with 95 % intervals"),
    ("from-plant-zero-width-intervals", _zero_width_intervals(), "intervals of non-zero width"),
    ("period-0.5", _plant(CALIBRATED_PLANT, **{"parameters.sample_period_s.value": 0.5}), "0.001 s only"),
    (
        "ci95-inf",
        _plant(CALIBRATED_PLANT, **{"estimates.moving_mass_kg.ci95": [582.0, math.inf]}),
        "ci95.1: inf is not finite",
    ),
]


@pytest.mark.parametrize("command", ["run", "worker"])
@pytest.mark.parametrize("case", STUDY_PLANT_CASES, ids=[c[0] for c in STUDY_PLANT_CASES])
def test_bad_study_plant_is_one_line_exit_2(tmp_path, case, command):
    _name, plant, needle = case
    folder = tmp_path / "s"
    folder.mkdir()
    (folder / "plant.yaml").write_text(yaml.safe_dump(plant))
    (folder / "study.yaml").write_text(yaml.safe_dump(STUDY))
    before = snapshot(tmp_path)
    args = [command, str(folder / "study.yaml"), "--quiet"]
    args += (
        ["--results-dir", str(tmp_path / "res")]
        if command == "run"
        else ["--storage", f"sqlite:///{tmp_path / 'w.db'}"]
    )
    line = assert_one_line_refusal(CliRunner().invoke(main, args), needle)
    assert line.count("study.yaml") == 1  # the study path once (issue 21 class 7)
    assert snapshot(tmp_path) == before


def test_from_plant_with_intervals_samples_distinct_plants(tmp_path):
    """The committed calibrated plant has intervals: from_plant draws distinct plants, each
    inside them (the refusal above is only for a plant file without any)."""
    from ehfls_tune.tuning.problem.tuning_problem import TuningProblem
    from ehfls_tune.tuning.spec.study_file import load_study

    (tmp_path / "plant.yaml").write_text(CALIBRATED_PLANT.read_text())
    (tmp_path / "study.yaml").write_text(yaml.safe_dump(STUDY))
    spec, base = load_study(tmp_path / "study.yaml")
    plants = TuningProblem(spec, base).instances.plants
    masses = {p.moving_mass_kg for p in plants}
    assert len(masses) == 4
    lo, hi = load_plant_file(tmp_path / "plant.yaml").intervals["moving_mass_kg"]
    assert all(lo <= m <= hi for m in masses)


def test_committed_plant_files_are_accepted():
    for p in (TRUE_PLANT, CALIBRATED_PLANT):
        assert load_plant_file(p).plant.sample_period_s == LOOP_SAMPLE_PERIOD_S
