"""The multi-objective search (nsga2): Deb's constrained domination and crowding, every
evaluation stored, resume by replay equal to one run, workers refused, end to end through
run / show / export --knee; Optuna's NSGA-II still runs as optuna-nsga2."""

import numpy as np
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from ehfls_tune.app.run import run_study
from ehfls_tune.cli import main
from ehfls_tune.tuning.search.nsga2_search import (
    constrained_fronts,
    crowding_distance,
    offspring,
    rank_and_crowding,
    select_survivors,
)
from ehfls_tune.tuning.search.runner import WorkerError, run_worker
from studies import TINY

TINY2 = {
    **TINY,  # the tiny rasmc study of test_tuning, on one short scenario and two objectives
    "name": "tiny2",
    "scenarios": [{"disturbance": "step"}],
    "duration_s": 0.3,
    "objectives": [
        {"metric": "rmse", "aggregate": "mean"},
        {"metric": "chattering_energy", "aggregate": "worst"},
    ],
    "constraints": [{"type": "saturation_fraction", "max": 0.05}, {"type": "peak_error", "max": 400}],
    "optimizer": {"sampler": "nsga2", "n_trials": 40, "batch_size": 8, "seed": 3},
}


def write(tmp_path, doc, name="study.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(doc))
    return p


# ----------------------------------------------------------------- ranking
def test_constrained_domination_on_a_hand_made_set():
    F = np.array(
        [
            [1.0, 5.0],  # 0 feasible, front 0
            [2.0, 2.0],  # 1 feasible, front 0
            [5.0, 1.0],  # 2 feasible, front 0
            [3.0, 3.0],  # 3 feasible, dominated by 1: front 1
            [0.1, 0.1],  # 4 dominates every point in objectives, but infeasible (v = 0.5)
            [6.0, 6.0],  # 5 feasible, dominated by all of 0..3 but not by 4: front 2
            [0.2, 0.2],  # 6 infeasible, v = 2: after 4
            [9.0, 9.0],  # 7 infeasible, v = 0.5 (as 4): same front as 4
            [np.nan, 1.0],  # 8 feasible, NaN objective counts as +inf: dominated by 2
            [1.0, 1.0],  # 9 infeasible through a NaN constraint: last
        ]
    )
    G = np.array(
        [
            [-1, 0],
            [0, -1],
            [-1, -1],
            [-1, -1],
            [0.5, -1],
            [-1, -1],
            [1.5, 0.5],
            [-1, 0.5],
            [-1, -1],
            [np.nan, -1],
        ]
    )
    fronts = [list(f) for f in constrained_fronts(F, G)]
    assert fronts == [[0, 1, 2], [3, 8], [5], [4, 7], [6], [9]]
    rank, crowd = rank_and_crowding(F, G)
    assert list(rank) == [0, 0, 0, 1, 3, 2, 4, 3, 1, 5]
    # within front 0 the two ends are infinitely crowded, the middle point in between
    assert np.isinf(crowd[0]) and np.isinf(crowd[2]) and np.isfinite(crowd[1])
    # survivors: fronts whole while they fit, the cut front by crowding
    assert sorted(select_survivors(F, G, 5)) == [0, 1, 2, 3, 8]
    assert sorted(select_survivors(F, G, 4)) == [0, 1, 2, 3]  # front 1 cut: two ends (inf), lower index
    assert 4 not in select_survivors(F, G, 6)  # the infeasible "best" point waits for the feasible ones


def test_feasible_always_outranks_infeasible():
    rng = np.random.default_rng(1)
    for _ in range(200):
        n = int(rng.integers(2, 30))
        F = rng.normal(size=(n, 2)) * 10.0 ** rng.integers(-3, 6, size=(n, 2))
        G = rng.normal(size=(n, 3))
        G[rng.random((n, 3)) < 0.4] *= -1
        feas = np.all(G <= 0, axis=1)
        rank, _ = rank_and_crowding(F, G)
        if feas.any() and (~feas).any():
            assert rank[feas].max() < rank[~feas].min()
        # no feasible point of a front is dominated by another feasible point of the same or a later front
        for i in np.flatnonzero(feas):
            for j in np.flatnonzero(feas):
                if np.all(F[j] <= F[i]) and np.any(F[j] < F[i]):
                    assert rank[j] < rank[i]


def test_crowding_distance_of_a_line():
    F = np.array([[0.0, 4.0], [1.0, 3.0], [3.0, 1.0], [4.0, 0.0]])
    d = crowding_distance(F)
    assert np.isinf(d[0]) and np.isinf(d[3])
    assert d[1] == pytest.approx(3 / 4 + 3 / 4) and d[2] == pytest.approx(3 / 4 + 3 / 4)


def test_offspring_stay_in_the_unit_box_and_never_copy_a_parent():
    rng = np.random.default_rng(0)
    U = rng.random((10, 4))
    U[0] = 0.0  # on the bounds
    U[1] = 1.0
    kids = offspring(U, np.zeros(10, int), np.ones(10), 10, np.random.default_rng(5))
    assert kids.shape == (10, 4) and np.all((kids >= 0) & (kids <= 1))
    assert not any(np.all(k == u) for k in kids for u in U)
    again = offspring(U, np.zeros(10, int), np.ones(10), 10, np.random.default_rng(5))
    assert np.array_equal(kids, again)  # a function of the parents and the generation's seed


# ----------------------------------------------------------------- the search in a study
def _count_evaluations(monkeypatch):
    """Rows of every simulator call the search makes."""
    import ehfls_tune.tuning.search.nsga2_search as search

    rows = []
    real = search.evaluate_unit_batch

    def counting(study, problem, U, origin, positions=None):
        rows.append(len(U))
        return real(study, problem, U, origin, positions)

    monkeypatch.setattr(search, "evaluate_unit_batch", counting)
    return rows


COLS = [
    "number",
    "origin",
    "h",
    "c1",
    "k1_bar",
    "rmse_mean",
    "chattering_energy_worst",
    "g_peak_error",
    "feasible",
]


def test_resume_replays_the_search_and_matches_one_run(tmp_path, monkeypatch):
    p = write(tmp_path, TINY2)
    one = run_study(p, results_root=tmp_path / "one", progress=False)
    rows = _count_evaluations(monkeypatch)
    run_study(p, n_trials=20, results_root=tmp_path / "two", progress=False)  # ends inside generation 2
    assert rows == [8, 8, 4]  # one simulator call per generation (the last one cut by the budget)
    rows.clear()
    two = run_study(p, results_root=tmp_path / "two", progress=False)
    assert two.n_new == 20 and rows == [4, 8, 8]  # the rest of generation 2, then 3 and 4
    a = pd.read_csv(one.results_dir / "trials.csv")
    b = pd.read_csv(two.results_dir / "trials.csv")
    pd.testing.assert_frame_equal(a[COLS], b[COLS])
    assert set(a.origin) == {"nsga2"} and len(a) == 40
    rows.clear()
    assert run_study(p, results_root=tmp_path / "two", progress=False).n_new == 0
    assert rows == []  # nothing re-evaluated
    other = run_study(p, results_root=tmp_path / "three", progress=False, study_name="other")
    assert pd.read_csv(other.results_dir / "trials.csv")[COLS[2:]].equals(a[COLS[2:]])  # same seed


def test_ctrl_c_stops_after_the_generation_and_the_rerun_continues(tmp_path, monkeypatch):
    import os
    import signal

    import ehfls_tune.tuning.search.nsga2_search as search

    p = write(tmp_path, TINY2)
    one = run_study(p, results_root=tmp_path / "one", progress=False)
    real, calls = search.evaluate_unit_batch, []

    def interrupted(study, problem, U, origin, positions=None):
        calls.append(len(U))
        if len(calls) == 2:  # Ctrl-C while generation 1 is simulated
            os.kill(os.getpid(), signal.SIGINT)
        return real(study, problem, U, origin, positions)

    monkeypatch.setattr(search, "evaluate_unit_batch", interrupted)
    r = run_study(p, results_root=tmp_path / "two", progress=False)
    assert r.interrupted and calls == [8, 8]  # generation 1 finished and stored, nothing more
    assert len(pd.read_csv(r.results_dir / "trials.csv")) == 16
    monkeypatch.setattr(search, "evaluate_unit_batch", real)
    two = run_study(p, results_root=tmp_path / "two", progress=False)
    assert not two.interrupted and two.n_new == 24
    a = pd.read_csv(one.results_dir / "trials.csv")
    pd.testing.assert_frame_equal(a[COLS], pd.read_csv(two.results_dir / "trials.csv")[COLS])


def test_every_evaluation_is_a_stored_trial(tmp_path, monkeypatch):
    import optuna

    rows = _count_evaluations(monkeypatch)
    r = run_study(
        write(tmp_path, dict(TINY2, optimizer=dict(TINY2["optimizer"], n_trials=28))),
        results_root=tmp_path,
        progress=False,
    )
    study = optuna.load_study(study_name="tiny2", storage=r.storage)
    trials = study.get_trials()
    assert len(trials) == sum(rows) == 28
    recs = [t.user_attrs["ehfls"] for t in trials]
    positions = [tuple(rec["search"]) for rec in recs]
    assert sorted(positions) == [(g, i) for g in range(4) for i in range(8) if (g, i) < (3, 4)]
    from ehfls_tune.tuning.problem.search_space import SearchSpace
    from ehfls_tune.tuning.spec.study_file import load_study_file

    spec, _ = load_study_file(tmp_path / "study.yaml")
    space = SearchSpace.from_spec(spec)
    for t, rec in zip(trials, recs):
        assert t.state == optuna.trial.TrialState.COMPLETE and rec["origin"] == "nsga2"
        assert t.values == rec["objectives"] and len(t.system_attrs["constraints"]) == 3
        x = space.from_unit(np.array([rec["u"]]))[0]
        assert [t.params[n] for n in space.names] == pytest.approx(list(x), rel=1e-12)
    assert study.user_attrs["ehfls_nsga2"] == {"population": 8}


def test_workers_are_refused_for_nsga2(tmp_path):
    p = write(tmp_path, TINY2)
    with pytest.raises(WorkerError, match=r"nsga2 .*one process.*optuna-nsga2"):
        run_worker(p, storage=f"sqlite:///{tmp_path / 'w.db'}")
    with pytest.raises(WorkerError, match=r"--workers: optimizer.sampler nsga2"):
        run_study(p, storage="postgresql://nobody@127.0.0.1:1/none", workers=2, progress=False)


def test_small_pareto_study_end_to_end(tmp_path):
    p = write(tmp_path, dict(TINY2, optimizer=dict(TINY2["optimizer"], n_trials=48, batch_size=16)))
    r = CliRunner().invoke(main, ["run", str(p), "--results-dir", str(tmp_path / "res"), "--quiet"])
    assert r.exit_code == 0, r.output
    folder = tmp_path / "res" / "tiny2"
    trials = pd.read_csv(folder / "trials.csv")
    front = pd.read_csv(folder / "pareto.csv")
    feas = trials[trials.feasible]
    assert len(front) >= 2 and set(front.number) <= set(feas.number)
    for _, row in front.iterrows():  # nothing feasible dominates a front point
        better = (feas.rmse_mean <= row.rmse_mean) & (
            feas.chattering_energy_worst <= row.chattering_energy_worst
        )
        strictly = (feas.rmse_mean < row.rmse_mean) | (
            feas.chattering_energy_worst < row.chattering_energy_worst
        )
        assert not (better & strictly).any()
    assert (
        "optimiser: nsga2 (NSGA-II, constrained domination, population 16)"
        in (folder / "summary.md").read_text()
    )
    show = CliRunner().invoke(main, ["show", str(folder)])
    assert show.exit_code == 0 and "knee" in show.output, show.output
    html = tmp_path / "report.html"
    rep = CliRunner().invoke(main, ["report", str(folder), "-o", str(html)])
    assert rep.exit_code == 0 and "Pareto front</h2>" in html.read_text(), rep.output
    out = tmp_path / "knee.yaml"
    exp = CliRunner().invoke(main, ["export", str(folder), "--knee", "-o", str(out)])
    assert exp.exit_code == 0, exp.output
    knee = yaml.safe_load(out.read_text())["provenance"]["trial"]
    assert knee in set(front.number)


def test_optuna_nsga2_still_runs(tmp_path):
    p = write(
        tmp_path,
        dict(TINY2, optimizer={"sampler": "optuna-nsga2", "n_trials": 12, "batch_size": 6, "seed": 1}),
    )
    r = run_study(p, results_root=tmp_path, progress=False)
    df = pd.read_csv(r.results_dir / "trials.csv")
    assert len(df) == 12 and set(df.origin) == {"optuna"}
