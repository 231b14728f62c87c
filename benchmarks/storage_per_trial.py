"""Storage cost per trial of the toolkit's own write paths, without any simulation.

Times, per trial, on a fresh SQLite (WAL) file: ``ask`` (one Optuna trial), ``suggest``
(one ``suggest_float`` per tuned gain), ``tell`` (what :func:`_evaluate_and_tell` writes
after the evaluation: record, constraints, values) and ``add`` (one finished trial written
by :func:`tell_external`, the path of the default search and of local refinements), for
the writes of 0.1 (record with constraints, one ``set_constraint`` per constraint,
``add_trial`` per trial) and today's (constraint list once, one transaction per batch),
interleaved in one run.  The evaluation is a stub returning a stored real evaluation,
so only storage is timed.

    python benchmarks/storage_per_trial.py [--study studies/rasmc_step.yaml] [--trials 300]
    [--storage sqlite|postgresql://postgres@127.0.0.1:5432/test] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
import uuid
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ehfls_tune.tuning.problem.tuning_problem import TuningProblem  # noqa: E402
from ehfls_tune.tuning.search import ask_tell  # noqa: E402
from ehfls_tune.tuning.search.study import open_study  # noqa: E402
from ehfls_tune.tuning.spec.study_file import load_study  # noqa: E402
from ehfls_tune.tuning.store.trial_store import RECORD_ATTR, tell_external  # noqa: E402


class _StubProblem:
    """The study's problem with ``evaluate`` replaced by a precomputed evaluation."""

    def __init__(self, problem: TuningProblem, batch: int):
        self._p = problem
        x = np.array([[np.sqrt(lo * hi) if log else 0.5 * (lo + hi) for lo, hi, log in problem.bounds]])
        self._ev = problem.evaluate(np.repeat(x, batch, axis=0))

    def __getattr__(self, name):
        return getattr(self._p, name)

    def evaluate(self, X):
        return self._ev


def _legacy_tell(stub, study, trials) -> None:
    """The writes of ``_evaluate_and_tell`` before 0.2: record attribute, one named
    constraint per entry, tell — each its own transaction."""
    ev = stub.evaluate(None)
    for i, t in enumerate(trials):
        g = [float(v) for v in ev.G[i]]
        t.set_user_attr(
            RECORD_ATTR,
            {
                "constraints": g,
                "objectives": [float(v) for v in ev.F[i]],
                "per_scenario": ev.per_scenario(i),
                "origin": "optuna",
                "eval_s": 0.0,
            },
        )
        for name, v in zip(stub.constraint_names, g):
            t.set_constraint(name, v)
        study.tell(t, float(ev.F[i, 0]))


def _legacy_add(stub, study, X) -> None:
    """``tell_external`` before 0.2: one ``add_trial`` per trial, named constraints."""
    import optuna

    ev = stub.evaluate(None)
    dists = {
        n: optuna.distributions.FloatDistribution(lo, hi, log=log)
        for n, (lo, hi, log) in zip(stub.names, stub.bounds)
    }
    for i in range(len(X)):
        params = {n: float(min(max(v, dists[n].low), dists[n].high)) for n, v in zip(stub.names, X[i])}
        study.add_trial(
            optuna.trial.create_trial(
                params=params,
                distributions=dists,
                values=[float(ev.F[i, 0])],
                user_attrs={
                    RECORD_ATTR: {
                        "constraints": [float(v) for v in ev.G[i]],
                        "objectives": [float(ev.F[i, 0])],
                        "per_scenario": ev.per_scenario(i),
                        "origin": "bench",
                    }
                },
                system_attrs={f"constraints:{n}": float(v) for n, v in zip(stub.constraint_names, ev.G[i])},
            )
        )


def measure(url: str, spec, problem, n_trials: int, batch: int, legacy: bool = False) -> dict:
    stub = _StubProblem(problem, batch)
    study = open_study(
        spec.model_copy(update={"optimizer": spec.optimizer.model_copy(update={"sampler": "random"})}),
        url,
        f"bench_{uuid.uuid4().hex[:8]}",
    )
    t_ask = t_sug = t_tell = 0.0
    done = 0
    while done < n_trials:
        t0 = time.perf_counter()
        trials = [study.ask() for _ in range(batch)]
        t1 = time.perf_counter()
        for t in trials:
            ask_tell.suggest(t, problem)
        t2 = time.perf_counter()
        if legacy:
            for t in trials:
                ask_tell.suggest(t, problem)
            _legacy_tell(stub, study, trials)
        else:
            ask_tell._evaluate_and_tell(stub, study, trials, "optuna", False)
        t3 = time.perf_counter()
        t_ask, t_sug, t_tell, done = t_ask + t1 - t0, t_sug + t2 - t1, t_tell + t3 - t2, done + batch
    X = np.array([[d[n] for n in problem.names] for d in stub._ev.gains])
    t0 = time.perf_counter()
    n_add = 0
    while n_add < n_trials:
        if legacy:
            _legacy_add(stub, study, X)
        else:
            tell_external(study, stub, X, origin="bench", evaluation=stub._ev)
        n_add += len(X)
    t_add = time.perf_counter() - t0
    ms = 1e3
    return {
        "ask_ms": ms * t_ask / done,
        "suggest_ms": ms * t_sug / done,
        "tell_ms": ms * t_tell / done,
        "ask_suggest_tell_ms": ms * (t_ask + t_sug + t_tell) / done,
        "add_trial_ms": ms * t_add / n_add,
        "n_trials": done,
        "n_params": len(problem.names),
        "n_constraints": len(problem.constraint_names),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", default=str(ROOT / "studies" / "rasmc_step.yaml"))
    ap.add_argument("--trials", type=int, default=300)
    ap.add_argument("--batch", type=int, default=50)
    ap.add_argument("--storage", default="sqlite")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    spec, base = load_study(a.study)
    problem = TuningProblem(spec, base)
    with tempfile.TemporaryDirectory() as tmp:
        url = f"sqlite:///{Path(tmp) / 'bench.db'}" if a.storage == "sqlite" else a.storage
        # interleaved, so that both see the same machine load
        old, new = {}, {}
        for _ in range(a.repeats):
            for legacy, acc in ((True, old), (False, new)):
                for k, v in measure(url, spec, problem, a.trials, a.batch, legacy).items():
                    acc.setdefault(k, []).append(v)
    med = {
        k: {"before": float(np.median(old[k])), "after": float(np.median(new[k]))}
        for k in old
        if k.endswith("_ms")
    }
    r = {
        "storage": "sqlite" if a.storage == "sqlite" else a.storage.split("@")[-1],
        "n_trials": a.trials,
        "n_params": len(problem.names),
        "n_constraints": len(problem.constraint_names),
        "repeats": a.repeats,
        **med,
    }
    if a.json:
        print(json.dumps(r))
        return
    print(
        f"storage {r['storage']}, {a.trials} trials x {a.repeats} repeats, {r['n_params']} gains, "
        f"{r['n_constraints']} constraints; median ms per trial, before (0.1 writes) -> after"
    )
    for k in med:
        print(
            f"  {k:22s} {med[k]['before']:8.2f} -> {med[k]['after']:8.2f}   ({med[k]['before'] / med[k]['after']:.1f}x)"
        )


if __name__ == "__main__":
    main()
