"""Writing a results folder from the storage (app/results_writer.py): the committed tiny_step
results seeded into a storage and written again give back their trials table, their counts
and best trial, and a best.yaml with the same gains; study.json names the study file's folder
relative to the results folder."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import yaml

from ehfls_tune.app.results_writer import portable_base_dir, write_results
from ehfls_tune.tuning.problem.tuning_problem import TuningProblem
from ehfls_tune.tuning.results.folder import folder_summary, load_folder
from ehfls_tune.tuning.search.study import open_study
from ehfls_tune.tuning.store.seed import seed_storage_from_folder

RESULTS = Path(__file__).resolve().parents[1] / "data" / "results"


def test_seeded_storage_writes_the_committed_folder_again(tmp_path):
    src = tmp_path / "src"
    shutil.copytree(RESULTS / "tiny_step", src)
    meta = json.loads((src / "study.json").read_text())
    meta["base_dir"] = str((RESULTS / "tiny_step" / meta["base_dir"]).resolve())
    meta["spec"]["margins"] = "none"  # tuned before the default margin requirements
    (src / "study.json").write_text(json.dumps(meta))
    spec, base, _ = load_folder(src)
    problem = TuningProblem(spec, base)
    url = f"sqlite:///{tmp_path / 'study.db'}"
    study = open_study(spec, url, "tiny_step")
    seed_storage_from_folder(study, src, problem)

    out = tmp_path / "out" / "tiny_step"
    info = write_results(study, problem, out, "tiny_step", url)
    assert {k: info[k] for k in ("n_trials", "n_complete", "n_feasible", "best_trial")} == {
        "n_trials": 30,
        "n_complete": 30,
        "n_feasible": 16,
        "best_trial": 28,
    }
    assert {k: folder_summary(out, ["rmse_mean"])[k] for k in info if k != "at_bound"} == {
        k: v for k, v in info.items() if k != "at_bound"
    }
    pd.testing.assert_frame_equal(pd.read_csv(out / "trials.csv"), pd.read_csv(src / "trials.csv"))
    old, new = (yaml.safe_load((d / "best.yaml").read_text()) for d in (RESULTS / "tiny_step", out))
    assert new["gains"] == old["gains"] and new["provenance"]["trial"] == 28
    written = json.loads((out / "study.json").read_text())
    assert written["base_dir"] == portable_base_dir(base, out)
    assert (out / written["base_dir"]).resolve() == Path(base).resolve()
    assert written["problem_hash"] == spec.problem_hash(base)
    summary = (out / "summary.md").read_text()
    assert "* trials: 30 (30 complete, 16 feasible)" in summary and "## Best trial: 28" in summary
    assert {"convergence.png", "best_traces.png"} <= {p.name for p in out.iterdir()}


def test_portable_base_dir_is_relative_posix(tmp_path):
    (tmp_path / "studies").mkdir()
    (tmp_path / "results" / "s").mkdir(parents=True)
    assert portable_base_dir(tmp_path / "studies", tmp_path / "results" / "s") == "../../studies"
    assert portable_base_dir(tmp_path / "results" / "s", tmp_path / "results" / "s") == "."
