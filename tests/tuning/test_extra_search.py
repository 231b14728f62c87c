"""A search registered at runtime runs a study end to end: named in the study file, run by
``ehfls-tune run`` (trials stored, results folder written, resumed), refused by ``worker`` and
``run --workers`` with its own reason — the app layer never asks which search it has.

The search is defined here and nowhere else: adding a search is one ``Search`` and one
``register_search`` call (docs/design.md, "Searches").
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from ehfls_tune.cli import main
from ehfls_tune.tuning.search_registry import (
    SEARCHES,
    Search,
    SearchOutcome,
    register_search,
    unregister_search,
)
from ehfls_tune.tuning.store.budget import n_complete
from ehfls_tune.tuning.store.trial_store import evaluate_unit_batch

# ------------------------------------------------------------------ the search (a few lines)


def random_search(problem, study, n_trials, *, progress, warm_start, out) -> SearchOutcome:
    """Uniform points of the unit box, one batch per simulator call, until the budget is met
    (seeded by the study seed and the trials already stored: a resumed run draws new points)."""
    o = problem.spec.optimizer
    while (todo := n_trials - n_complete(study)) > 0:
        rng = np.random.default_rng([o.seed, n_complete(study)])
        U = rng.random((min(todo, o.batch_size), problem.space.d))
        evaluate_unit_batch(study, problem, U, origin="toy-random")
    return SearchOutcome()


TOY = Search(
    "toy-random",
    random_search,
    multi_objective=True,
    one_process="optimizer.sampler toy-random runs in one process (a test search)",
)

# ------------------------------------------------------------------------------- the tests


@pytest.fixture
def toy():
    register_search(TOY)
    yield TOY
    unregister_search(TOY.name)


def _study(tmp_path, sampler: str = "toy-random", n_trials: int = 6):
    doc = {
        "name": "toy_tiny",
        "margins": "none",  # tiny budget: no default margin requirements (tests/stability/test_margins.py)
        "controller": "pi",
        "tune": {"kp": {"low": 2e-6, "high": 2e-5}, "ki": {"low": 2e-6, "high": 2e-5}},  # stable PI
        "scenarios": [{"disturbance": "step"}],
        "duration_s": 0.3,
        "objectives": [{"metric": "rmse", "aggregate": "mean"}],
        "optimizer": {"sampler": sampler, "n_trials": n_trials, "batch_size": 4, "seed": 3},
    }
    p = tmp_path / "toy.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


def test_registered_search_runs_a_study_end_to_end_and_resumes(toy, tmp_path):
    study = _study(tmp_path)
    res = tmp_path / "res"
    r = CliRunner().invoke(main, ["run", str(study), "--results-dir", str(res), "--quiet", "--json"])
    assert r.exit_code == 0, r.output
    trials = pd.read_csv(res / "toy_tiny" / "trials.csv")
    assert len(trials) == 6 and set(trials.origin) == {"toy-random"} and set(trials.state) == {"COMPLETE"}
    assert trials.kp.between(2e-6, 2e-5).all() and trials.ki.between(2e-6, 2e-5).all()
    assert trials.rmse_mean.notna().all() and (trials.rmse_mean > 0).all()
    assert trials.feasible.any() and (res / "toy_tiny" / "best.yaml").is_file()
    summary = (res / "toy_tiny" / "summary.md").read_text()
    assert "* optimiser: toy-random, batch 4, seed 3\n" in summary  # Search.describe's default
    # a larger budget resumes the stored study: new points only, the first six unchanged
    r = CliRunner().invoke(main, ["run", str(study), "--results-dir", str(res), "--quiet", "--n-trials", "9"])
    assert r.exit_code == 0, r.output
    again = pd.read_csv(res / "toy_tiny" / "trials.csv")
    assert len(again) == 9
    pd.testing.assert_frame_equal(again.iloc[:6][["kp", "ki"]], trials[["kp", "ki"]])
    assert again.iloc[6:].merge(trials, on=["kp", "ki"]).empty  # no point drawn twice


def test_a_one_process_search_is_refused_by_workers_with_its_own_reason(toy, tmp_path):
    study = _study(tmp_path)
    db = f"sqlite:///{tmp_path / 'w.db'}"
    r = CliRunner().invoke(main, ["worker", str(study), "--storage", db, "--quiet"])
    assert r.exit_code == 2, r.output
    assert r.output.strip() == (
        f"ehfls-tune: error: {study}: optimizer.sampler toy-random runs in one process (a test search)"
    )
    r = CliRunner().invoke(
        main,
        [
            "run",
            str(study),
            "--results-dir",
            str(tmp_path / "r"),
            "--workers",
            "2",
            "--storage",
            "postgresql://u@h/db",
        ],
    )
    assert r.exit_code == 2, r.output
    assert "--workers: optimizer.sampler toy-random runs in one process (a test search)" in r.output


def test_an_unregistered_search_is_refused_naming_the_registered_ones(tmp_path):
    assert "toy-random" not in SEARCHES
    r = CliRunner().invoke(
        main, ["run", str(_study(tmp_path)), "--results-dir", str(tmp_path / "r"), "--quiet"]
    )
    assert r.exit_code == 2, r.output
    assert "optimizer.sampler: got 'toy-random'; allowed: 'ipop-cmaes', 'tpe'," in r.output


def test_a_single_objective_search_is_refused_for_several_objectives(tmp_path):
    single = Search("toy-single", random_search, one_process="one process (a test search)")
    register_search(single)
    try:
        p = _study(tmp_path, sampler="toy-single")
        doc = yaml.safe_load(p.read_text())
        doc["objectives"].append({"metric": "peak_error"})
        p.write_text(yaml.safe_dump(doc))
        r = CliRunner().invoke(main, ["run", str(p), "--results-dir", str(tmp_path / "r"), "--quiet"])
        assert r.exit_code == 2, r.output
        assert "optimizer.sampler toy-single is single-objective" in r.output
    finally:
        unregister_search("toy-single")


def test_the_built_in_searches_are_registered_with_what_they_can_do():
    from ehfls_tune.tuning.search.searches import BUILT_IN
    from ehfls_tune.tuning.spec.study_file import SAMPLERS

    assert [s.name for s in BUILT_IN] == [*SAMPLERS, "scipy-de"]
    one_process = {s.name for s in BUILT_IN if not s.multi_process}
    assert one_process == {"ipop-cmaes", "nsga2", "scipy-de"}
    # the study file's single-objective rule (tuning/spec/study_file.py) agrees with the declarations
    assert {s.name for s in BUILT_IN if not s.multi_objective} == {"ipop-cmaes", "cmaes", "scipy-de"}
    assert {s.name for s in BUILT_IN if not s.keeps_budget} == {"scipy-de"}
    with pytest.raises(ValueError, match="already registered"):
        register_search(Search("tpe", random_search, multi_process=True))
    with pytest.raises(ValueError, match="says why"):
        Search("toy-silent", random_search)
