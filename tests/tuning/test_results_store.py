"""A results folder through the tuning rooms, module by module, on the committed test results
(tests/data/results): trials.csv → storage (store/seed.py) → trials table (results/trials.py)
is the identity; the folder's summary and best trial (results/folder.py) are those of
summary.md; the Pareto mask is the committed pareto.csv; who may write a folder
(store/ownership.py); a stored study refuses another problem (search/study.py)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import optuna
import pandas as pd
import pytest

from ehfls_tune.tuning.problem.tuning_problem import TuningProblem
from ehfls_tune.tuning.results.folder import folder_summary, load_folder
from ehfls_tune.tuning.results.trials import best_trial_number, knee_index, pareto_mask, trials_frame
from ehfls_tune.tuning.search.ask_tell import best_feasible_value, suggest
from ehfls_tune.tuning.search.study import HASH_ATTR, StudyMismatch, open_study
from ehfls_tune.tuning.spec.names import FolderError
from ehfls_tune.tuning.store.ownership import check_folder_owner, folder_state
from ehfls_tune.tuning.store.seed import seed_storage_from_folder
from ehfls_tune.tuning.store.trials_csv import read_trials_csv

DATA = Path(__file__).resolve().parents[1] / "data"
RESULTS = DATA / "results"


def folder_copy(tmp_path: Path, name: str, margins_none: bool = True) -> Path:
    """A copy of a committed results folder, its base_dir made absolute (it points at tests/data);
    ``margins_none``: the study continued without the default margin requirements (the
    committed results were tuned before them, as the seed's error message suggests)."""
    out = tmp_path / name
    shutil.copytree(RESULTS / name, out)
    meta = json.loads((out / "study.json").read_text())
    meta["base_dir"] = str((RESULTS / name / meta["base_dir"]).resolve())
    if margins_none:
        meta["spec"]["margins"] = "none"
    (out / "study.json").write_text(json.dumps(meta))
    return out


def test_trials_csv_to_storage_to_trials_is_the_identity(tmp_path):
    out = folder_copy(tmp_path, "tiny_step")
    spec, base, df = load_folder(out)
    problem = TuningProblem(spec, base)
    study = open_study(spec, f"sqlite:///{tmp_path / 'study.db'}", "tiny_step")
    assert study.user_attrs[HASH_ATTR] == spec.problem_hash()
    assert seed_storage_from_folder(study, out, problem) == len(df) == 30
    back = trials_frame(study, problem)
    assert list(back.columns) == list(df.columns)
    pd.testing.assert_frame_equal(back, df, check_dtype=False)
    # the best feasible value of the rebuilt storage is the table's, computed with pandas
    assert best_feasible_value(study) == df[df.feasible].rmse_mean.min()
    # a new trial's suggestion lies in the study's search box
    trial = study.ask()
    x = suggest(trial, problem)
    for name, v in zip(problem.names, x):
        lo, hi, _ = spec.bounds(name)
        assert lo <= v <= hi


def test_folder_summary_is_the_committed_summary():
    """summary.md of tiny_step: 30 trials, 30 complete, 16 feasible, best trial 28."""
    info = folder_summary(RESULTS / "tiny_step", ["rmse_mean"])
    assert {k: info[k] for k in ("n_trials", "n_complete", "n_feasible", "best_trial")} == {
        "n_trials": 30,
        "n_complete": 30,
        "n_feasible": 16,
        "best_trial": 28,
    }
    assert "* trials: 30 (30 complete, 16 feasible)" in (RESULTS / "tiny_step/summary.md").read_text()
    assert "## Best trial: 28" in (RESULTS / "tiny_step/summary.md").read_text()
    assert info["best"]["rmse_mean"] == pytest.approx(1719, abs=0.5)


def test_pareto_mask_of_the_feasible_trials_is_the_committed_front():
    df = read_trials_csv(RESULTS / "tiny_pareto/trials.csv")
    objectives = ["rmse_mean", "chattering_energy_worst"]
    feas = df[df.feasible]
    F = feas[objectives].to_numpy(float)
    front = set(feas.number[pareto_mask(F)])
    assert front == set(pd.read_csv(RESULTS / "tiny_pareto/pareto.csv").number)
    # brute force: a row is on the front iff no row dominates it
    brute = [not any(np.all(g <= f) and np.any(g < f) for g in F) for f in F]
    assert list(pareto_mask(F)) == brute
    assert best_trial_number(df, objectives) in front


def test_knee_is_the_point_nearest_utopia():
    F = np.array([[1.0, 100.0], [10.0, 10.0], [100.0, 1.0], [30.0, 3.0]])
    # log-normalised: (0,1), (.5,.5), (1,0), (.74,.24): nearest (0, 0) is row 1
    assert knee_index(F) == 1
    assert knee_index(np.array([[0.0, 1.0], [0.5, 0.6], [1.0, 0.0]])) == 1  # not all > 0: linear


def test_trials_csv_errors_name_the_file(tmp_path):
    p = tmp_path / "trials.csv"
    p.write_text("number,state\n0,COMPLETE\n")
    with pytest.raises(ValueError, match=rf"{p}: not a trials table \(missing columns feasible\)"):
        read_trials_csv(p)
    p.write_text("number,state,feasible\n0,COMPLETE,maybe\n")
    with pytest.raises(ValueError, match=rf"{p}: column feasible must hold True/False"):
        read_trials_csv(p)
    p.write_text("number,state,feasible\nx,COMPLETE,True\n")
    with pytest.raises(ValueError, match=rf"{p}: column number must hold trial numbers"):
        read_trials_csv(p)
    p.write_text("number,state,feasible\n3,COMPLETE,True\n")
    assert read_trials_csv(p).feasible.tolist() == [True]


def test_seed_refuses_a_folder_tuned_without_a_constraint(tmp_path):
    """The committed results predate the default margin requirements: seeding them into a
    study that has them names the first missing column and the two ways out."""
    out = folder_copy(tmp_path, "tiny_step", margins_none=False)
    spec, base, _ = load_folder(out)
    study = optuna.create_study(directions=["minimize"])
    with pytest.raises(
        FolderError, match=r"trials.csv: no column g_gain_margin: .*--overwrite.*margins: none"
    ):
        seed_storage_from_folder(study, out, TuningProblem(spec, base))


def test_folder_owner_refuses_another_study_and_a_shorter_storage(tmp_path):
    out = folder_copy(tmp_path, "tiny_step")
    state = folder_state(out)
    df = read_trials_csv(out / "trials.csv")
    assert (state.study_name, state.n_trials) == ("tiny_step", 30)
    assert state.first_params == {"kp": df.kp.iloc[0], "ki": df.ki.iloc[0]}
    h = state.problem_hash
    url = "sqlite:///x.db"
    with pytest.raises(FolderError, match=r"holds results of another study \('tiny_step'.*this run: 'other'"):
        check_folder_owner(out, "other", h, None, url)
    with pytest.raises(FolderError, match=r"made for another problem definition"):
        check_folder_owner(out, "tiny_step", "0000", None, url)
    assert check_folder_owner(out, "tiny_step", h, None, url) is not None  # committed: to be seeded
    short = [optuna.trial.create_trial(params={}, distributions={}, value=1.0)]
    with pytest.raises(FolderError, match=r"holds 30 trials that the storage sqlite:///x.db does not hold"):
        check_folder_owner(out, "tiny_step", h, short, url)
    assert check_folder_owner(out, "other", h, None, url, overwrite=True).study_name == "tiny_step"


def test_empty_folder_with_a_foreign_result_file_is_not_replaced(tmp_path):
    (tmp_path / "best.yaml").write_text("x: 1\n")
    assert folder_state(tmp_path).empty
    with pytest.raises(FolderError, match=r"holds best.yaml but no study results"):
        check_folder_owner(tmp_path, "s", "h", None, "sqlite:///x.db")


def test_stored_study_refuses_another_problem(tmp_path):
    out = folder_copy(tmp_path, "tiny_step")
    spec, _, _ = load_folder(out)
    url = f"sqlite:///{tmp_path / 'study.db'}"
    open_study(spec, url, "s")
    other = spec.model_copy(update={"duration_s": spec.duration_s * 2})
    other.with_base(Path(json.loads((out / "study.json").read_text())["base_dir"]))
    with pytest.raises(StudyMismatch, match=r"study 's' in .* was created for another problem definition"):
        open_study(other, url, "s")
