"""Tuning studies: end-to-end outputs, re-simulation, resume, reproducibility, bad files."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from ehfls_tune.app.run import run_study
from ehfls_tune.cli import main
from ehfls_tune.tuning.problem.tuning_problem import TuningProblem, aggregate
from ehfls_tune.tuning.spec.study_file import StudyError, load_study, load_study_file
from studies import TINY


def write(tmp_path, doc, name="study.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(doc))
    return p


def test_end_to_end_outputs_and_resimulation(tmp_path):
    doc = dict(
        TINY,
        objectives=[
            {"metric": "rmse", "aggregate": "mean"},
            {"metric": "chattering_energy", "aggregate": "worst"},
        ],
        optimizer={"sampler": "nsga2", "n_trials": 12, "batch_size": 6, "seed": 1},
    )
    r = run_study(write(tmp_path, doc), results_root=tmp_path / "res", progress=False)
    out = r.results_dir
    for f in (
        "trials.csv",
        "pareto.csv",
        "best.yaml",
        "summary.md",
        "pareto.png",
        "convergence.png",
        "best_traces.png",
        "study.db",
    ):
        assert (out / f).is_file(), f
    df = pd.read_csv(out / "trials.csv")
    assert len(df) == 12 and set(df.state) == {"COMPLETE"}
    assert {"rmse_N@sine/step/ideal", "g_diverged", "g_saturation_fraction", "feasible"} <= set(df.columns)
    # the best trial re-simulated gives the recorded objective values
    spec, base = load_study(tmp_path / "study.yaml")
    problem = TuningProblem(spec, base)
    best = df[df.number == r.info["best_trial"]].iloc[0]
    ev = problem.evaluate(np.array([[best[n] for n in problem.names]]))
    assert ev.F[0, 0] == pytest.approx(best["rmse_mean"], rel=1e-12)
    assert ev.F[0, 1] == pytest.approx(best["chattering_energy_worst"], rel=1e-12)
    pareto = pd.read_csv(out / "pareto.csv")
    assert best.number in set(pareto.number)


def test_resume_continues_without_recomputing(tmp_path):
    p = write(tmp_path, TINY)
    run_study(p, n_trials=4, results_root=tmp_path / "res", progress=False)
    first = pd.read_csv(tmp_path / "res" / "tiny" / "trials.csv")
    run_study(p, n_trials=8, results_root=tmp_path / "res", progress=False)
    second = pd.read_csv(tmp_path / "res" / "tiny" / "trials.csv")
    assert (second.state == "COMPLETE").sum() == 8
    pd.testing.assert_frame_equal(
        first.drop(columns=["duration_s"]),
        second.iloc[:4].drop(columns=["duration_s"]).reset_index(drop=True),
        check_dtype=False,
    )
    # the same total again adds nothing
    r = run_study(p, n_trials=8, results_root=tmp_path / "res", progress=False)
    assert r.n_new == 0


def test_changed_problem_is_refused_unless_new_name(tmp_path):
    p = write(tmp_path, TINY)
    run_study(p, n_trials=4, results_root=tmp_path / "res", progress=False)
    write(tmp_path, dict(TINY, duration_s=0.4))
    res = CliRunner().invoke(main, ["run", str(p), "--results-dir", str(tmp_path / "res"), "--quiet"])
    assert res.exit_code == 2 and "another problem definition" in res.output and "--study-name" in res.output
    res = CliRunner().invoke(
        main,
        [
            "run",
            str(p),
            "--results-dir",
            str(tmp_path / "res"),
            "--quiet",
            "--study-name",
            "tiny2",
            "--n-trials",
            "4",
        ],
    )
    assert res.exit_code == 0, res.output
    # the budget and seed are not part of the problem: changing them resumes
    write(tmp_path, dict(TINY, optimizer=dict(TINY["optimizer"], n_trials=6, seed=9)))
    assert run_study(p, results_root=tmp_path / "res", progress=False).n_new == 2


def test_seeded_runs_are_reproducible(tmp_path):
    a = run_study(write(tmp_path, TINY), results_root=tmp_path / "a", progress=False)
    b = run_study(write(tmp_path, TINY), results_root=tmp_path / "b", progress=False)
    da = pd.read_csv(a.results_dir / "trials.csv")
    db = pd.read_csv(b.results_dir / "trials.csv")
    pd.testing.assert_frame_equal(
        da[["h", "c1", "k1_bar", "rmse_mean"]], db[["h", "c1", "k1_bar", "rmse_mean"]]
    )


@pytest.mark.parametrize("sampler", ["cmaes", "random", "tpe"])
def test_samplers_run_and_diverged_candidates_are_infeasible_not_errors(tmp_path, sampler):
    doc = dict(
        TINY,
        tune={
            "h": {"low": 1, "high": 1e4},
            "c1": {"low": 30, "high": 1e5},
            "k1_bar": {"low": 1e3, "high": 1e8},
        },
        fixed=dict(TINY["fixed"], eps3=1e3),
        optimizer={"sampler": sampler, "n_trials": 8, "batch_size": 8, "seed": 0},
    )
    r = run_study(write(tmp_path, doc), results_root=tmp_path / "res", progress=False)
    df = pd.read_csv(r.results_dir / "trials.csv")
    assert (df.state == "COMPLETE").all()
    assert not df.loc[df.diverged, "feasible"].any()


def test_aggregates():
    v = np.array([[1.0, 2.0, 3.0, 10.0]])
    assert aggregate(v, "mean")[0] == 4.0
    assert aggregate(v, "worst")[0] == 10.0
    assert aggregate(v, "cvar", 0.5)[0] == 6.5
    assert aggregate(v, "cvar", 0.9)[0] == 10.0


@pytest.mark.parametrize(
    "patch, needle",
    [
        ({"controler": "rasmc"}, "controler: unknown key"),
        ({"controller": "pid"}, "controller: got 'pid'; allowed"),
        ({"tune": {"hh": None}}, "unknown gain 'hh'"),
        ({"duration_s": -1}, "duration_s: got -1; allowed: 0.01 .. 3600"),
        ({"duration_s": 7200}, "duration_s: got 7200; allowed: 0.01 .. 3600"),
        ({"optimizer": {"sampler": "grid"}}, "optimizer.sampler: got 'grid'; allowed"),
        ({"optimizer": {"n_trials": 0}}, "optimizer.n_trials: got 0; allowed: 1 .. 1e+06"),
        (
            {"scenarios": [{"disturbance": "step", "uncertainty": {"n_plants": 0}}]},
            "scenarios.0.uncertainty.n_plants: got 0; allowed: 1 .. 4096",
        ),
        ({"objectives": [{"metric": "rmse", "aggregate": "median"}]}, "objectives.0.aggregate"),
        ({"scenarios": [{"disturbance": "quake"}]}, "scenarios.0.disturbance: got 'quake'"),
        (
            {"tune": {"h": {"low": 10, "high": 1}}, "fixed": dict(TINY["fixed"], c1=1.0, k1_bar=1.0)},
            "low=10 must be < high=1",
        ),
        ({"fixed": {"beta": 1.0}}, "gains neither tuned nor fixed"),
        ({"constraints": [{"type": "saturation_fraction"}]}, "needs 'max'"),
    ],
)
def test_bad_study_files_name_file_and_key(tmp_path, patch, needle):
    p = write(tmp_path, {**TINY, **patch})
    with pytest.raises(StudyError) as exc:
        load_study(p)
    assert str(p) in str(exc.value) and needle in str(exc.value)
    res = CliRunner().invoke(main, ["run", str(p), "--quiet", "--results-dir", str(tmp_path / "r")])
    assert res.exit_code == 2 and len(res.output.strip().splitlines()) == 1


def test_committed_studies_load():
    for f in sorted(Path(__file__).resolve().parents[2].joinpath("studies").glob("*.yaml")):
        spec, _ = load_study_file(f)
        assert spec.name == f.stem


def test_comparison_study_tunes_each_controller(tmp_path):
    doc = {
        "name": "cmp",
        "margins": "none",
        "controllers": {
            "pi": {"tune": ["kp", "ki"]},
            "rasmc": {
                "tune": {"h": {"low": 1, "high": 100}},
                "fixed": TINY["fixed"] | {"c1": 300.0, "k1_bar": 9e4},
            },
        },
        "scenarios": [{"disturbance": "step"}],
        "duration_s": 0.3,
        "objectives": [{"metric": "rmse"}],
        "optimizer": {"n_trials": 4, "batch_size": 4},
    }
    r = run_study(write(tmp_path, doc), results_root=tmp_path / "res", progress=False)
    table = pd.read_csv(tmp_path / "res" / "cmp" / "comparison.csv")
    assert set(table.controller) == {"pi", "rasmc"}
    assert {"tuned", "paper"} <= set(table.gains)
    for sub in r.info["runs"]:
        tuned = table[(table.controller == sub.spec.controller) & (table.gains == "tuned")]
        trials = pd.read_csv(sub.results_dir / "trials.csv")
        best = trials[trials.number == sub.info["best_trial"]].iloc[0]
        assert tuned.rmse_N.iloc[0] == pytest.approx(best["rmse_mean"], rel=1e-12)
