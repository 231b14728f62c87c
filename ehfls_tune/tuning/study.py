"""Batched Optuna search (ask/tell) with resumable storage and problem identity.

Each batch of ``optimizer.batch_size`` trials is asked from the sampler, evaluated by one
:meth:`TuningProblem.evaluate` call and told back.  Constraints go through Optuna's
constraint mechanism (``Trial.set_constraint``, one key per constraint; the list is also
kept in ``trial.user_attrs["constraints"]``); CMA-ES does
not take constraints, so it minimises objective + penalty × Σ max(g, 0) instead (the raw
objective is kept in the user attributes).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import optuna

from .problem import TuningProblem
from .spec import StudySpec

optuna.logging.set_verbosity(optuna.logging.WARNING)

HASH_ATTR = "ehfls_problem_hash"
SPEC_ATTR = "ehfls_spec"


class StudyMismatch(RuntimeError):
    """The stored study was made for another problem definition."""


def constraints_of(trial: optuna.trial.FrozenTrial) -> list[float]:
    """Constraint values (g ≤ 0 feasible) recorded on a trial."""
    return list(trial.user_attrs.get("constraints", [1.0]))


def make_sampler(spec: StudySpec) -> optuna.samplers.BaseSampler:
    o = spec.optimizer
    seed = o.seed
    startup = o.n_startup_trials if o.n_startup_trials is not None else max(10, o.batch_size)
    if o.sampler in ("tpe", "motpe"):
        return optuna.samplers.TPESampler(seed=seed, n_startup_trials=startup,
                                          multivariate=True, constant_liar=True)
    if o.sampler == "nsga2":
        return optuna.samplers.NSGAIISampler(seed=seed, population_size=max(o.batch_size, 4))
    if o.sampler == "cmaes":
        return optuna.samplers.CmaEsSampler(seed=seed, n_startup_trials=0, popsize=max(o.batch_size, 4))
    return optuna.samplers.RandomSampler(seed=seed)


def default_storage(results_dir: Path) -> str:
    return f"sqlite:///{results_dir / 'study.db'}"


def make_storage(url: str) -> optuna.storages.BaseStorage:
    """Optuna RDB storage for ``url``.  SQLite files run in WAL mode with
    ``synchronous=NORMAL``: durable across a killed process (not across power loss) and
    several times faster per trial than the default rollback journal."""
    storage = optuna.storages.RDBStorage(url, heartbeat_interval=None)
    if url.startswith("sqlite"):
        from sqlalchemy import event

        def _pragmas(dbapi_conn, _record):
            cur = dbapi_conn.cursor()
            cur.execute("PRAGMA journal_mode=WAL")
            cur.execute("PRAGMA synchronous=NORMAL")
            cur.close()

        event.listen(storage.engine, "connect", _pragmas)
        storage.engine.dispose()
    return storage


def open_study(spec: StudySpec, storage: str, study_name: str) -> optuna.Study:
    """Create or load the study; refuse one stored with another problem hash."""
    directions = ["minimize"] * len(spec.objectives)
    study = optuna.create_study(storage=make_storage(storage), study_name=study_name, directions=directions,
                                sampler=make_sampler(spec), load_if_exists=True)
    stored = study.user_attrs.get(HASH_ATTR)
    h = spec.problem_hash()
    if stored is None:
        study.set_user_attr(HASH_ATTR, h)
        study.set_user_attr(SPEC_ATTR, spec.model_dump(mode="json"))
    elif stored != h:
        raise StudyMismatch(
            f"study {study_name!r} in {storage} was created for another problem definition "
            f"(hash {stored}, this file {h}); its trials are not comparable — "
            f"use --study-name NEW_NAME for a new study")
    return study


@dataclass
class RunReport:
    study: optuna.Study
    n_new: int
    wall_s: float


def n_complete(study: optuna.Study) -> int:
    return len(study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)))


def suggest(trial: optuna.Trial, problem: TuningProblem) -> np.ndarray:
    return np.array([trial.suggest_float(n, lo, hi, log=log)
                     for n, (lo, hi, log) in zip(problem.names, problem.bounds)])


def run_batches(problem: TuningProblem, study: optuna.Study, n_trials: int, *, progress: bool = True,
                origin: str = "optuna") -> RunReport:
    """Ask/evaluate/tell batches until the study holds ``n_trials`` complete trials."""
    spec = problem.spec
    start = time.perf_counter()
    todo = max(0, n_trials - n_complete(study))
    bar = None
    if progress and todo:
        from tqdm import tqdm
        bar = tqdm(total=todo, unit="trial", desc=spec.name, dynamic_ncols=True)
    done = 0
    penalise = spec.optimizer.sampler == "cmaes"
    try:
        while done < todo:
            n = min(spec.optimizer.batch_size, todo - done)
            trials = [study.ask() for _ in range(n)]
            t0 = time.perf_counter()
            try:
                X = np.vstack([suggest(t, problem) for t in trials])
                ev = problem.evaluate(X)
            except Exception as exc:  # a failing batch never loses the study
                for t in trials:
                    t.set_user_attr("error", f"{type(exc).__name__}: {exc}")
                    study.tell(t, state=optuna.trial.TrialState.FAIL)
                raise
            dt = (time.perf_counter() - t0) / n
            for i, t in enumerate(trials):
                g = [float(v) for v in ev.G[i]]
                f = [float(v) for v in ev.F[i]]
                t.set_user_attr("constraints", g)
                if not penalise:   # CMA-ES ignores constraints: the penalty below stands in
                    for name, v in zip(problem.constraint_names, g):
                        t.set_constraint(name, v)
                t.set_user_attr("objectives", f)
                t.set_user_attr("per_scenario", ev.per_scenario(i))
                t.set_user_attr("origin", origin)
                t.set_user_attr("eval_s", dt)
                if penalise:
                    f = [f[0] + spec.optimizer.penalty * sum(max(v, 0.0) for v in g) * (1 + abs(f[0]))]
                study.tell(t, f if len(f) > 1 else f[0])
            done += n
            if bar is not None:
                bar.update(n)
                best = best_feasible_value(study)
                if best is not None:
                    bar.set_postfix_str(f"best {problem.objective_names[0]}={best:.4g}")
    finally:
        if bar is not None:
            bar.close()
    return RunReport(study, done, time.perf_counter() - start)


def best_feasible_value(study: optuna.Study) -> float | None:
    vals = [t.user_attrs["objectives"][0] for t in study.get_trials(deepcopy=False)
            if t.state == optuna.trial.TrialState.COMPLETE and "objectives" in t.user_attrs
            and all(g <= 0 for g in constraints_of(t))]
    return min(vals) if vals else None


def tell_external(study: optuna.Study, problem: TuningProblem, X: np.ndarray, origin: str,
                  extra: list[dict] | None = None) -> list[int]:
    """Record externally found candidates (e.g. local refinements) as trials of the study."""
    ev = problem.evaluate(X)
    numbers = []
    dists = {n: optuna.distributions.FloatDistribution(lo, hi, log=log)
             for n, (lo, hi, log) in zip(problem.names, problem.bounds)}
    for i in range(len(X)):
        params = {n: float(min(max(v, dists[n].low), dists[n].high)) for n, v in zip(problem.names, X[i])}
        attrs = {"constraints": [float(v) for v in ev.G[i]], "objectives": [float(v) for v in ev.F[i]],
                 "per_scenario": ev.per_scenario(i), "origin": origin, **((extra or [{}])[i] if extra else {})}
        vals = [float(v) for v in ev.F[i]]
        t = optuna.trial.create_trial(
            params=params, distributions=dists, values=vals,
            user_attrs=json.loads(json.dumps(attrs, default=float)),
            system_attrs={f"constraints:{n}": float(v) for n, v in zip(problem.constraint_names, ev.G[i])})
        study.add_trial(t)
        numbers.append(len(study.get_trials(deepcopy=False)) - 1)
    return numbers

