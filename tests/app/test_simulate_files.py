"""``simulate --gains A --gains B`` as functions (app/simulate_files.py): the recorded scenarios'
union, the loop timing's source, and a run of the committed best.yaml files whose RMSE is the
one their trials.csv recorded for that trial."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ehfls_tune.app.cli_support import UserError
from ehfls_tune.app.simulate_files import load_files, simulate_files, simulate_timing
from ehfls_tune.tuning.store.trials_csv import read_trials_csv

RESULTS = Path(__file__).resolve().parents[1] / "data" / "results"
STEP, PI = RESULTS / "tiny_step/best.yaml", RESULTS / "tiny_compare/pi/best.yaml"
NO_FLAGS = dict.fromkeys(
    [
        "--reference",
        "--disturbance",
        "--sensors",
        "--duration",
        "--seed",
        "--reference-file",
        "--disturbance-file",
    ]
)


def test_recorded_scenarios_are_the_union_of_the_files():
    files, recorded = load_files([STEP, PI], NO_FLAGS)
    assert [g.controller for g in files] == ["pi", "pi"]
    scenarios, duration, n_sub = recorded
    assert [(s.reference, s.disturbance, s.sensors) for s in scenarios] == [
        ("multisine", "step", "ideal"),
        ("multisine", "random", "ideal"),
    ]
    assert (duration, n_sub) == (0.5, 4)
    assert load_files([STEP], {**NO_FLAGS, "--reference": "sine"})[1] is None  # a flag: no recorded


def test_timing_source():
    assert simulate_timing("ideal", None, None) == (0, "no delay: ideal loop")
    assert simulate_timing("rig", None, None) == (1, "sensors rig")
    assert simulate_timing("rig", "3", None) == (3, "--delay-samples")
    with pytest.raises(UserError, match=r"--delay-samples '-1' is out of range; allowed: integers 0\.\."):
        simulate_timing("ideal", "-1", None)


def run_files(capsys, paths, **kw):
    files, recorded = load_files(paths, NO_FLAGS)
    args = dict(
        controller=None,
        preset=None,
        gain_items=(),
        option_items=(),
        delay_samples=None,
        extra_gain_db=None,
        n_sub=None,
        as_json=True,
        plot=None,
        trace=None,
        plant_file=None,
    )
    args.update(kw)
    with pytest.raises(SystemExit) as exit_:
        simulate_files(files, recorded, NO_FLAGS, **args)
    return exit_.value.code, json.loads(capsys.readouterr().out)


def test_best_yaml_reproduces_its_recorded_trial(capsys):
    code, out = run_files(capsys, [STEP, PI])
    assert code == 0 and out["scenario_source"] == "recorded" and out["n_sub"] == 4
    assert [e["gains_file"] for e in out["files"]] == [str(STEP), str(PI)]
    df = read_trials_csv(RESULTS / "tiny_step/trials.csv")
    row = df[df.number == 28].iloc[0]  # best.yaml's trial (summary.md)
    got = out["files"][0]["scenarios"]["multisine/step/ideal"]
    assert got["rmse_N"] == pytest.approx(row["rmse_N@multisine/step/ideal"], rel=1e-9)
    assert got["peak_error_N"] == pytest.approx(row["peak_error_N@multisine/step/ideal"], rel=1e-9)
    assert set(out["files"][1]["scenarios"]) == {"multisine/step/ideal", "multisine/random/ideal"}


def test_refusals(capsys):
    with pytest.raises(UserError, match=r"best\.yaml: holds gains for 'pi', not --controller 'rasmc'"):
        run_files(capsys, [STEP], controller="rasmc")
    with pytest.raises(UserError, match=r"--trace writes the run of one gain file on one scenario"):
        run_files(capsys, [STEP], trace="t.csv")
