"""Storage cost per trial of the toolkit's own write paths, without any simulation.

Times, per trial, on a fresh SQLite (WAL) file: ``ask`` (one Optuna trial), ``suggest``
(one ``suggest_float`` per tuned gain), ``tell`` (what :func:`_evaluate_and_tell` writes
after the evaluation: record, constraints, values) and ``add`` (one finished trial written
by :func:`tell_external`, the path of the default search and of local refinements).
The evaluation is a stub returning a stored real evaluation, so only storage is timed.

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

from ehfls_tune.tuning import study as st  # noqa: E402
from ehfls_tune.tuning.problem import TuningProblem  # noqa: E402
from ehfls_tune.tuning.spec import load_study  # noqa: E402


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


def measure(url: str, spec, problem, n_trials: int, batch: int) -> dict:
    stub = _StubProblem(problem, batch)
    study = st.open_study(spec.model_copy(update={"optimizer": spec.optimizer.model_copy(
        update={"sampler": "random"})}), url, f"bench_{uuid.uuid4().hex[:8]}")
    t_ask = t_sug = t_tell = 0.0
    done = 0
    while done < n_trials:
        t0 = time.perf_counter()
        trials = [study.ask() for _ in range(batch)]
        t1 = time.perf_counter()
        for t in trials:
            st.suggest(t, problem)
        t2 = time.perf_counter()
        st._evaluate_and_tell(stub, study, trials, "optuna", False)
        t3 = time.perf_counter()
        t_ask, t_sug, t_tell, done = t_ask + t1 - t0, t_sug + t2 - t1, t_tell + t3 - t2, done + batch
    X = np.array([[d[n] for n in problem.names] for d in stub._ev.gains])
    t0 = time.perf_counter()
    n_add = 0
    while n_add < n_trials:
        st.tell_external(study, stub, X, origin="bench", evaluation=stub._ev)
        n_add += len(X)
    t_add = time.perf_counter() - t0
    ms = 1e3
    return {"ask_ms": ms * t_ask / done, "suggest_ms": ms * t_sug / done, "tell_ms": ms * t_tell / done,
            "ask_suggest_tell_ms": ms * (t_ask + t_sug + t_tell) / done, "add_trial_ms": ms * t_add / n_add,
            "n_trials": done, "n_params": len(problem.names), "n_constraints": len(problem.constraint_names)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", default=str(ROOT / "studies" / "rasmc_step.yaml"))
    ap.add_argument("--trials", type=int, default=300)
    ap.add_argument("--batch", type=int, default=50)
    ap.add_argument("--storage", default="sqlite")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    spec, base = load_study(a.study)
    problem = TuningProblem(spec, base)
    with tempfile.TemporaryDirectory() as tmp:
        url = f"sqlite:///{Path(tmp) / 'bench.db'}" if a.storage == "sqlite" else a.storage
        r = measure(url, spec, problem, a.trials, a.batch)
    r["storage"] = "sqlite" if a.storage == "sqlite" else a.storage.split("@")[-1]
    if a.json:
        print(json.dumps(r))
        return
    print(f"storage {r['storage']}, {r['n_trials']} trials, {r['n_params']} gains, {r['n_constraints']} constraints")
    for k in ("ask_ms", "suggest_ms", "tell_ms", "ask_suggest_tell_ms", "add_trial_ms"):
        print(f"  {k:22s} {r[k]:8.2f} ms per trial")


if __name__ == "__main__":
    main()
