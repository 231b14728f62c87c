"""`ehfls-tune sensitivity`: ±10 % on each tuned gain around the chosen trial (one batch), its
centre the trial's own values, a gain that enters nothing changes nothing, the JSON keys,
points outside the box / diverged reported (never a crash), the tornado plot."""

import json
import math

import numpy as np
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from ehfls_tune.cli import main
from ehfls_tune.safe_io import is_own_figure
from studies import TINY

#: beta = 0 switches the reaching law off, so the boundary layer phi enters nothing
STUDY = {
    **TINY,
    "name": "tinysens",
    "tune": {**TINY["tune"], "phi": {"low": 1.0, "high": 1000.0}},
    "fixed": {**TINY["fixed"], "beta": 0.0},
}


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("sens")
    p = tmp / "study.yaml"
    p.write_text(yaml.safe_dump(STUDY))
    r = CliRunner().invoke(main, ["run", str(p), "--results-dir", str(tmp / "res"), "--quiet"])
    assert r.exit_code == 0, r.output
    return tmp / "res" / "tinysens"


def _json(*args):
    r = CliRunner().invoke(main, ["sensitivity", *map(str, args), "--json"])
    assert r.exit_code == 0, r.output
    lines = [ln for ln in r.stdout.splitlines() if ln.strip()]
    assert len(lines) == 1
    return json.loads(lines[0])


def test_centre_is_the_trial_and_a_gain_that_enters_nothing_changes_nothing(folder):
    out = _json(folder)
    trials = pd.read_csv(folder / "trials.csv")
    feas = trials[trials.feasible]
    best = feas.loc[feas.rmse_mean.idxmin()]
    assert out["trial"] == int(best.number) and out["trial_kind"] == "best feasible trial"
    assert set(out) >= {"trial", "step", "n_points", "gains", "objectives", "constraints", "feasible"}
    assert out["n_points"] == 1 + 2 * len(STUDY["tune"]) and out["step"] == 0.1
    assert math.isclose(out["objectives"]["rmse_mean"]["centre"], best.rmse_mean, rel_tol=1e-9)
    assert out["objectives"]["rmse_mean"]["unit"] == "N"
    assert set(out["constraints"]) == {"g_diverged", "g_saturation_fraction"}
    for c, v in out["constraints"].items():
        assert math.isclose(v["centre"], best[c], rel_tol=1e-9, abs_tol=1e-12)
    assert out["constraints"]["g_saturation_fraction"]["unit"] == "share of samples"
    assert set(out["gains"]) == set(STUDY["tune"])
    for name, e in out["gains"].items():
        assert set(e) >= {"value", "unit", "low", "high", "log", "effect", "minus_10", "plus_10"}
        assert e["value"] == float(best[name])
        for side, f in (("minus_10", 0.9), ("plus_10", 1.1)):
            s = e[side]
            assert set(s) >= {"value", "outside_box", "feasible", "diverged", "objectives", "constraints"}
            assert s["value"] == pytest.approx(f * e["value"], rel=1e-15)
    phi = out["gains"]["phi"]
    for side in ("minus_10", "plus_10"):
        assert all(v == 0.0 for v in phi[side]["delta_objectives"].values())
        assert all(v == 0.0 for v in phi[side]["delta_constraints"].values())
    assert phi["effect"] == 0.0
    assert out["gains"]["h"]["effect"] > 0  # h does enter the objective
    assert (
        out["gains"]["h"]["minus_10"]["objectives"]["rmse_mean"]
        == out["objectives"]["rmse_mean"]["centre"]
        + out["gains"]["h"]["minus_10"]["delta_objectives"]["rmse_mean"]
    )


def test_text_ranks_by_effect_and_the_tornado_plot(folder, tmp_path):
    png = tmp_path / "tornado.png"
    r = CliRunner().invoke(main, ["sensitivity", str(folder), "--plot", str(png)])
    assert r.exit_code == 0, r.output
    assert "rmse_mean: RMSE, mean over scenarios [N]" in r.output
    assert "g_saturation_fraction [share of samples]" in r.output
    block = r.output.split("rmse_mean: RMSE")[1].split("g_saturation_fraction")[0]
    rows = [ln.split()[0] for ln in block.splitlines()[2:] if ln.strip()]
    assert rows[-1] == "phi"  # no effect: last
    assert png.stat().st_size > 1000 and is_own_figure(png)
    again = CliRunner().invoke(main, ["sensitivity", str(folder), "--plot", str(png)])
    assert again.exit_code == 2 and "--force" in again.output and len(again.output.strip().splitlines()) == 1
    assert (
        CliRunner().invoke(main, ["sensitivity", str(folder), "--plot", str(png), "--force"]).exit_code == 0
    )


def test_bad_input_is_one_line(folder, tmp_path):
    for args, needle in (
        ([str(folder), "--trial", "99999"], "trial 99999 not found"),
        ([str(tmp_path)], "not a results folder"),
        ([str(folder), "--plot", str(tmp_path / "t.gif")], "--plot"),
    ):
        r = CliRunner().invoke(main, ["sensitivity", *args])
        assert r.exit_code == 2 and needle in r.output, r.output
        assert len(r.output.strip().splitlines()) == 1 and "Traceback" not in r.output


def test_points_outside_the_box_and_diverged_points_are_reported(folder):
    """A centre at the high bound of h: +10 % leaves the box; a centre with k1_bar far beyond
    its range diverges on one side (or both) — reported in the data and the text, not raised."""
    from ehfls_tune.rig.export import load_results, study_problem
    from ehfls_tune.tuning.results.sensitivity import sensitivity, sensitivity_text

    spec, base, df = load_results(folder)
    problem = study_problem(spec, base, folder)
    row = df.iloc[0].copy()
    row["h"] = STUDY["tune"]["h"]["high"]
    out = sensitivity(problem, row, folder, verify=False)
    assert out["gains"]["h"]["plus_10"]["outside_box"] and not out["gains"]["h"]["minus_10"]["outside_box"]
    assert "h +10 % = 330 1/s: outside box" in sensitivity_text(out, folder, "test")


def test_diverged_points_are_reported_never_raised(tmp_path):
    """ABC with the paper's gains and scaling diverges (tests/rig/test_bad_input_gain.py): every
    point is reported diverged, with finite worst-case scores."""
    from ehfls_tune.tuning.problem.tuning_problem import TuningProblem
    from ehfls_tune.tuning.results.sensitivity import sensitivity, sensitivity_text
    from ehfls_tune.tuning.spec.study_file import load_study

    paper = {"k1": 150.0, "k2": 2.5e8, "k3": 2.5e5, "gamma2": 2.5e-11, "gamma4": 4e4, "gamma5": 5e-12}
    doc = {
        "name": "abcdiv",
        "margins": "none",
        "controller": "abc",
        "options": {"scaling": "paper"},
        "tune": {"k1": {"low": 1.0, "high": 1000.0}},
        "fixed": {k: v for k, v in paper.items() if k != "k1"} | {"F1": 150.0, "F2": 350.0, "F3": 200.0},
        "scenarios": [{"disturbance": "none"}],
        "duration_s": 0.2,
        "objectives": [{"metric": "rmse", "aggregate": "mean"}],
        "optimizer": {"sampler": "tpe", "n_trials": 4, "batch_size": 4, "seed": 0},
    }
    p = tmp_path / "abc.yaml"
    p.write_text(yaml.safe_dump(doc))
    spec, base = load_study(p)
    out = sensitivity(
        TuningProblem(spec, base), pd.Series({"number": 0, "k1": 150.0}), tmp_path, verify=False
    )
    sides = [out["gains"]["k1"][s] for s in ("minus_10", "plus_10")]
    assert all(s["diverged"] and not s["feasible"] for s in sides) and not out["feasible"]
    assert all(np.isfinite(s["objectives"]["rmse_mean"]) for s in sides)  # worst-case scores
    text = sensitivity_text(out, tmp_path, "test")
    assert "k1 −10 % = 135 1/s: diverged" in text and "k1 +10 % = 165 1/s: diverged" in text
    assert "INFEASIBLE" in text


def test_an_edited_trial_is_refused(folder, tmp_path):
    import shutil

    copy = tmp_path / "tinysens"
    shutil.copytree(folder, copy)
    (copy / "study.db").unlink()  # without the storage the chosen trial is re-simulated
    from ehfls_tune.rig.export import load_results, study_problem
    from ehfls_tune.tuning.results.evidence import EvidenceError
    from ehfls_tune.tuning.results.sensitivity import sensitivity

    spec, base, df = load_results(copy)
    problem = study_problem(spec, base, copy)
    row = df[df.feasible].sort_values("rmse_mean").iloc[0].copy()
    row["rmse_mean"] *= 1.01
    with pytest.raises(EvidenceError, match="does not reproduce"):
        sensitivity(problem, row, copy)


# ------------------------------------------------------------------ simulate --gains A --gains B


def test_simulate_runs_the_recorded_scenarios_of_several_gain_files(folder, tmp_path):
    """Without scenario flags every file runs on the scenarios the files record (its
    per-scenario values reproduce what the study recorded); --plot overlays them with the
    file names; --json has one entry per file; with flags the one scenario of the flags."""
    from PIL import Image

    from ehfls_tune.rig.gainfile import load_gain_file

    a, b = tmp_path / "a.yaml", folder / "best.yaml"
    trials = pd.read_csv(folder / "trials.csv")
    other = int(trials.number[trials.number != load_gain_file(b).doc.provenance.trial].iloc[0])
    assert (
        CliRunner()
        .invoke(main, ["export", str(folder), "--trial", str(other), "-o", str(a), "--force"])
        .exit_code
        == 0
    )
    png = tmp_path / "ab.png"
    r = CliRunner().invoke(
        main, ["simulate", "--gains", str(a), "--gains", str(b), "--json", "--plot", str(png)]
    )
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["scenario_source"] == "recorded" and out["scenarios"] == [
        "sine/step/ideal",
        "multisine/random/ideal",
    ]
    assert [e["gains_file"] for e in out["files"]] == [str(a), str(b)]
    for e in out["files"]:
        rec = load_gain_file(e["gains_file"]).doc.provenance.per_scenario
        for lab, v in e["scenarios"].items():
            assert v["rmse_N"] == pytest.approx(rec[f"rmse_N@{lab}"], rel=1e-12)
    assert out["files"][0]["scenarios"] != out["files"][1]["scenarios"]
    assert is_own_figure(png) and Image.open(png).size[1] > 500
    text = CliRunner().invoke(main, ["simulate", "--gains", str(a), "--gains", str(b)])
    assert text.exit_code == 0 and "on the scenarios the files record" in text.output
    assert sum(str(a) in ln for ln in text.output.splitlines()) == 3  # its header and two runs
    flags = CliRunner().invoke(
        main,
        [
            "simulate",
            "--gains",
            str(a),
            "--gains",
            str(b),
            "--disturbance",
            "step",
            "--duration",
            "0.3",
            "--json",
        ],
    )
    fo = json.loads(flags.stdout)
    assert (
        fo["scenario_source"] == "flags"
        and fo["scenarios"] == ["sine/step/ideal"]
        and fo["duration_s"] == 0.3
    )
    # one file with the flags: the one flat object it always printed
    one = CliRunner().invoke(
        main, ["simulate", "--gains", str(a), "--disturbance", "step", "--duration", "0.3", "--json"]
    )
    flat = json.loads(one.stdout)
    assert "files" not in flat and flat["rmse_N"] == fo["files"][0]["scenarios"]["sine/step/ideal"]["rmse_N"]
    # one file without flags: its recorded scenarios
    rec = json.loads(CliRunner().invoke(main, ["simulate", "--gains", str(b), "--json"]).stdout)
    assert rec["scenario_source"] == "recorded" and len(rec["files"]) == 1
    bad = CliRunner().invoke(
        main, ["simulate", "--gains", str(a), "--gains", str(b), "--trace", str(tmp_path / "t.csv")]
    )
    assert bad.exit_code == 2 and "--trace" in bad.output and len(bad.output.strip().splitlines()) == 1
