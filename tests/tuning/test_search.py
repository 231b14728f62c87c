"""The default search (ipop-cmaes): feasibility ranking, resume by replay, workers refused;
constraints stored once in Optuna's list form; bulk trial writes equal Optuna's own."""

import numpy as np
import optuna
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from ehfls_tune.app.run import run_study
from ehfls_tune.cli import main
from ehfls_tune.tuning.search.cmaes_search import BIG, feasibility_order, ranks, scalar_key, violation
from ehfls_tune.tuning.search.runner import WorkerError, run_worker
from ehfls_tune.tuning.spec.study_file import StudySpec
from ehfls_tune.tuning.store.trial_store import add_finished_trials
from studies import study_doc

TINY = study_doc(
    "tiny",
    margins="none",  # tiny budgets: no default margin requirements (tests/stability/test_margins.py)
    objectives=[{"metric": "rmse", "aggregate": "mean"}],
    constraints=[{"type": "saturation_fraction", "max": 0.05}, {"type": "peak_error", "max": 400}],
    optimizer={"n_trials": 30, "batch_size": 4, "seed": 3},
)


def write(tmp_path, doc, name="study.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(doc))
    return p


def test_feasible_candidates_always_rank_above_infeasible():
    rng = np.random.default_rng(0)
    for _ in range(300):
        n, c = rng.integers(2, 40), rng.integers(1, 5)
        G = rng.normal(size=(n, c)) * 10.0 ** rng.integers(-14, 6, size=(n, c))
        G[rng.random((n, c)) < 0.5] *= -1
        G[rng.random((n, c)) < 0.05] = np.nan
        G[rng.random((n, c)) < 0.1] = 0.0  # on the boundary counts as feasible
        f = rng.normal(size=n) * 10.0 ** rng.integers(-3, 30, size=n)  # feasible f may be huge
        f[rng.random(n) < 0.3] = -1e300  # infeasible ones may look excellent
        feas = np.all(G <= 0, axis=1)  # NaN compares False: infeasible
        r = ranks(f, G)
        if feas.any() and (~feas).any():
            assert r[feas].max() < r[~feas].min()
        order = feasibility_order(f, G)
        assert sorted(order) == list(range(n))
        v = violation(G)[order]
        assert np.all(np.diff((v > 0).astype(int)) >= 0)  # feasible block first
        fo = f[order][v == 0]
        assert np.all(np.diff(fo) >= 0)  # then by objective
        # the polish' scalar keeps the same order wherever feasible objectives stay below BIG
        s = np.array([scalar_key(f[i], G[i]) for i in range(n)])
        ok = feas & (f < BIG)
        if ok.any() and (~feas).any():
            assert s[ok].max() < s[~feas].min()


def test_no_sampler_named_gets_the_default():
    single = StudySpec.model_validate(dict(TINY, optimizer={"n_trials": 5}))
    assert single.optimizer.sampler == "ipop-cmaes"
    multi = StudySpec.model_validate(
        dict(
            TINY,
            objectives=TINY["objectives"] + [{"metric": "chattering_energy", "aggregate": "worst"}],
            optimizer={"n_trials": 5},
        )
    )
    assert multi.optimizer.sampler == "nsga2"
    assert StudySpec.model_validate(dict(TINY, optimizer={"sampler": "tpe"})).optimizer.sampler == "tpe"
    with pytest.raises(ValueError, match="single-objective"):
        StudySpec.model_validate(dict(multi.model_dump(), optimizer={"sampler": "ipop-cmaes"}))


@pytest.mark.parametrize(
    "optimizer, what",
    [
        ({"type": "scipy-de", "n_trials": 5}, "type scipy-de"),
        ({"type": "hybrid", "global": "tpe", "local": "nelder-mead", "n_trials": 5}, "local nelder-mead"),
        ({"sampler": "nsga2", "local": "ipopt", "n_trials": 5}, "local ipopt"),
    ],
)
def test_searches_of_one_objective_refuse_several(optimizer, what):
    """SciPy's DE and the local phases minimise the first objective only: a study of two is
    refused, not run on the first one silently."""
    two = TINY["objectives"] + [{"metric": "chattering_energy", "aggregate": "worst"}]
    with pytest.raises(ValueError, match=f"optimizer.{what} minimises one objective; this study has 2"):
        StudySpec.model_validate(dict(TINY, objectives=two, optimizer=optimizer))
    StudySpec.model_validate(dict(TINY, optimizer=optimizer))  # one objective: accepted


def test_resume_replays_the_search_and_matches_one_run(tmp_path):
    p = write(tmp_path, dict(TINY, optimizer=dict(TINY["optimizer"], n_trials=60)))
    one = run_study(p, results_root=tmp_path / "one", progress=False)
    run_study(p, n_trials=30, results_root=tmp_path / "two", progress=False)
    two = run_study(p, results_root=tmp_path / "two", progress=False)
    assert two.n_new == 30
    a = pd.read_csv(one.results_dir / "trials.csv")
    b = pd.read_csv(two.results_dir / "trials.csv")
    cols = ["number", "origin", "h", "c1", "k1_bar", "rmse_mean", "g_saturation_fraction", "feasible"]
    pd.testing.assert_frame_equal(a[cols], b[cols])
    assert set(a.origin) == {"ipop-cmaes", "polish"}  # the polish ran on the last 30 %
    assert (a.origin == "polish").sum() == 18
    assert run_study(p, results_root=tmp_path / "two", progress=False).n_new == 0


def test_dashboard_view_shows_constraints_and_the_same_best_trial(tmp_path):
    p = write(tmp_path, TINY)
    r = run_study(p, results_root=tmp_path / "res", progress=False)
    # as optuna-dashboard opens it: a plain RDBStorage, trials' system attribute 'constraints'
    study = optuna.load_study(study_name="tiny", storage=optuna.storages.RDBStorage(r.storage))
    names = study.user_attrs["ehfls_constraint_names"]
    assert names == ["diverged", "saturation_fraction", "peak_error"]
    trials = study.get_trials(states=(optuna.trial.TrialState.COMPLETE,))
    assert len(trials) == 30
    for t in trials:
        g = t.system_attrs["constraints"]
        assert isinstance(g, list) and len(g) == len(names)
        assert not [k for k in t.system_attrs if k.startswith("constraints:")]  # stored once
        assert list(t.constraints.values()) == g  # Optuna reads it
    feasible = [t for t in trials if all(v <= 0 for v in t.system_attrs["constraints"])]
    assert feasible and len(feasible) < len(trials)  # the test needs both kinds
    best = min(feasible, key=lambda t: t.value)
    out = CliRunner().invoke(main, ["show", str(r.results_dir), "--top", "1"])
    assert out.exit_code == 0, out.output
    marked = [ln.split() for ln in out.output.splitlines() if ln.strip().startswith("* ") and "=" not in ln]
    assert len(marked) == 1 and int(marked[0][1]) == best.number == r.info["best_trial"]  # the chosen row
    df = pd.read_csv(r.results_dir / "trials.csv")
    assert df.feasible.sum() == len(feasible)
    row = df[df.number == best.number].iloc[0]
    assert [row[f"g_{n}"] for n in names] == pytest.approx(best.system_attrs["constraints"], rel=1e-12)


def test_workers_are_refused_for_the_default_search(tmp_path):
    p = write(tmp_path, TINY)
    with pytest.raises(WorkerError, match=r"ipop-cmaes.*one process"):
        run_worker(p, storage=f"sqlite:///{tmp_path / 'w.db'}")
    with pytest.raises(WorkerError, match="ipop-cmaes runs in one process"):
        run_study(p, storage="postgresql://nobody@127.0.0.1:1/none", workers=2, progress=False)


def test_bulk_written_trials_equal_optuna_add_trial(tmp_path):
    url = f"sqlite:///{tmp_path / 'b.db'}"
    dists = {
        "a": optuna.distributions.FloatDistribution(1e-3, 10, log=True),
        "b": optuna.distributions.FloatDistribution(-1, 1),
    }

    def trials():
        return [
            optuna.trial.create_trial(
                params={"a": 0.1 * (i + 1), "b": -0.5 + 0.1 * i},
                distributions=dists,
                values=[float(i), float("inf") if i == 2 else -float(i)],
                user_attrs={"rec": {"x": [i, 1.5]}},
                system_attrs={"constraints": [i - 1.0]},
            )
            for i in range(4)
        ]

    ref = optuna.create_study(storage=url, study_name="ref", directions=["minimize"] * 2)
    for t in trials():
        ref.add_trial(t)
    bulk = optuna.create_study(storage=url, study_name="bulk", directions=["minimize"] * 2)
    bulk.add_trial(trials()[0])
    add_finished_trials(bulk, trials())
    with pytest.raises(ValueError):  # incompatible distribution
        add_finished_trials(
            bulk,
            [
                optuna.trial.create_trial(
                    params={"a": 0.5, "b": 0.0},
                    values=[0.0, 0.0],
                    distributions={**dists, "a": optuna.distributions.IntDistribution(0, 3)},
                )
            ],
        )
    got = optuna.load_study(study_name="bulk", storage=url).get_trials()
    want = ref.get_trials()
    assert [t.number for t in got] == [0, 1, 2, 3, 4]
    for g, w in zip(got[1:], want):
        assert (g.state, g.values, g.params, g.distributions, g.user_attrs, g.system_attrs) == (
            w.state,
            w.values,
            w.params,
            w.distributions,
            w.user_attrs,
            w.system_attrs,
        )


def test_the_polish_fills_the_simulator_calls_and_resumes_after_an_interrupt(tmp_path, monkeypatch):
    from ehfls_tune.tuning.search import cmaes_search

    p = write(tmp_path, dict(TINY, optimizer=dict(TINY["optimizer"], n_trials=90)))
    calls: list[tuple[str, int]] = []
    evaluate = cmaes_search._Evaluations.evaluate

    def counted(self, U, origin, positions=None):
        calls.append((origin, len(U)))
        evaluate(self, U, origin, positions)

    monkeypatch.setattr(cmaes_search._Evaluations, "evaluate", counted)
    one = run_study(p, results_root=tmp_path / "one", progress=False)
    polish = [n for o, n in calls if o == "polish"]
    assert sum(polish) == 27  # the last 30 % of 90
    # the walk first (tuning/search/feasible_direction.py): its central-difference stencil (2d = 6
    # points) and the incumbent on each face of the box (6) in one call, then its steps
    # (≤ 8 lengths of the feasible direction + 5 linearised steps) in the next; only the
    # budget's last call may be smaller
    assert polish[0] == 12 and 6 <= polish[1] <= 13
    assert len(polish) == 3

    class StopInPolish(cmaes_search.StopFlag):  # Ctrl-C once 70 trials are stored
        requested = property(lambda self: sum(n for _, n in calls) >= 70, lambda self, v: None)

    calls.clear()
    monkeypatch.setattr(cmaes_search, "StopFlag", StopInPolish)
    first = run_study(p, results_root=tmp_path / "two", progress=False)
    assert first.interrupted and 70 <= first.n_new < 90
    monkeypatch.undo()
    calls.clear()
    rest = run_study(p, results_root=tmp_path / "two", progress=False)
    assert first.n_new + rest.n_new == 90  # nothing evaluated twice
    a = pd.read_csv(one.results_dir / "trials.csv")
    b = pd.read_csv(rest.results_dir / "trials.csv")
    cols = ["number", "origin", "h", "c1", "k1_bar", "rmse_mean", "g_saturation_fraction", "feasible"]
    pd.testing.assert_frame_equal(a[cols], b[cols])


def test_a_warm_start_is_the_first_candidate_and_bad_ones_name_the_file_and_key(tmp_path):
    import shutil

    from ehfls_tune.tuning.spec.study_file import StudyError

    root = __import__("pathlib").Path(__file__).resolve().parents[2]
    shutil.copy(root / "results" / "quickstart" / "best.yaml", tmp_path / "gains.yaml")
    warm = dict(TINY["optimizer"], warm_start="gains.yaml")
    r = run_study(write(tmp_path, dict(TINY, optimizer=warm)), results_root=tmp_path / "w", progress=False)
    df = pd.read_csv(r.results_dir / "trials.csv").sort_values("number")
    # trial 0 holds the file's gains, clipped to the study's box
    g = yaml.safe_load((tmp_path / "gains.yaml").read_text())["gains"]
    for name, spec in TINY["tune"].items():
        want = min(max(g[name]["value"], spec["low"]), spec["high"])
        assert df[name].iloc[0] == pytest.approx(want, rel=1e-9), name
    cold = run_study(write(tmp_path, TINY, "cold.yaml"), results_root=tmp_path / "c", progress=False)
    assert pd.read_csv(cold.results_dir / "trials.csv").h.iloc[0] != df.h.iloc[0]
    # a results folder stands for its best.yaml
    (tmp_path / "prev").mkdir()
    shutil.copy(tmp_path / "gains.yaml", tmp_path / "prev" / "best.yaml")
    again = dict(TINY, name="again", optimizer=dict(warm, warm_start="prev"))
    r2 = run_study(write(tmp_path, again, "again.yaml"), results_root=tmp_path / "w2", progress=False)
    assert pd.read_csv(r2.results_dir / "trials.csv").h.iloc[0] == pytest.approx(df.h.iloc[0], rel=1e-12)

    (tmp_path / "empty").mkdir()
    (tmp_path / "bad.yaml").write_text("controller: rasmc\n")
    for target, match in [
        ("nothing.yaml", r"optimizer\.warm_start: .*nothing\.yaml does not exist"),
        ("empty", r"optimizer\.warm_start: .*empty is a folder without best\.yaml"),
        ("bad.yaml", r"optimizer\.warm_start: .*bad\.yaml"),
    ]:
        p = write(tmp_path, dict(TINY, optimizer=dict(warm, warm_start=target)), "x.yaml")
        with pytest.raises(StudyError, match=match):
            run_study(p, results_root=tmp_path / "x", progress=False)
    from ehfls_tune.control import get_controller

    doc = dict(TINY, controller="abc", tune={g.name: None for g in get_controller("abc").gains}, fixed={})
    doc["optimizer"] = dict(warm)
    with pytest.raises(StudyError, match=r"optimizer\.warm_start: .*holds rasmc gains; the study tunes abc"):
        run_study(write(tmp_path, doc, "abc.yaml"), results_root=tmp_path / "x", progress=False)
    with pytest.raises(ValueError, match=r"optimizer\.warm_start: only the default search"):
        StudySpec.model_validate(dict(TINY, optimizer=dict(warm, sampler="tpe")))


def test_the_main_command_with_16_trials_ends_with_a_feasible_trial(tmp_path):
    root = __import__("pathlib").Path(__file__).resolve().parents[2]
    r = run_study(root / "studies" / "quickstart.yaml", n_trials=16, results_root=tmp_path, progress=False)
    df = pd.read_csv(r.results_dir / "trials.csv")
    assert len(df) == 16 and df.feasible.any()
    assert bool(df[df.number == r.info["best_trial"]].feasible.iloc[0])
