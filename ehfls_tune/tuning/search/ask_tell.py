"""The batched Optuna search loop: ask a batch, evaluate it in one simulator call, tell it.

Each batch of ``optimizer.batch_size`` trials is asked from the sampler for slots first
claimed against the budget (:mod:`.budget`: never more than the budget's free slots),
evaluated by one :meth:`TuningProblem.evaluate` call under a heartbeat (:mod:`.storage`)
and told back; its records and constraints go to the storage
in one transaction (:mod:`.trial_store`).  Optuna's CMA-ES does not take constraints, so
it minimises the penalised objective instead (:func:`.constraints.penalised`; the raw
objective is kept in the trial's record).  Ctrl-C: :mod:`.interrupt`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import optuna
from optuna.trial import TrialState

from ..problem.constraints import penalised
from ..problem.tuning_problem import TuningProblem
from ..store import optuna_backend
from ..store.budget import claim_trials, n_complete
from ..store.quiet import quiet_optuna
from ..store.storage import Heartbeat, with_retries
from ..store.trial_store import CONSTRAINTS_KEY, RECORD_ATTR, constraints_of, set_trial_attrs, trial_record
from ..store.writer_lock import check_claim
from .interrupt import StopFlag, evaluate_abandonable
from .progress import SearchProgress

__all__ = ["RunReport", "suggest", "run_batches", "best_feasible_value"]


@dataclass
class RunReport:
    """What :func:`run_batches` did: trials this process completed, wall time [s], SIGINT."""

    study: optuna.Study
    n_new: int
    wall_s: float
    interrupted: bool = False


def suggest(trial: optuna.Trial, problem: TuningProblem) -> np.ndarray:
    """The tuned gain values the trial suggests (:meth:`.search_space.SearchSpace.suggest`)."""
    return problem.space.suggest(trial)


@quiet_optuna()
def run_batches(
    problem: TuningProblem,
    study: optuna.Study,
    n_trials: int,
    *,
    progress: bool = True,
    origin: str = "optuna",
    poll_s: float = 1.0,
) -> RunReport:
    """Ask/evaluate/tell batches until the study holds ``n_trials`` complete trials.

    Safe with several workers on one storage (see :func:`.budget.claim_trials`); trials of
    dead workers are failed through Optuna's heartbeat (``fail_stale_trials``) and replaced.  SIGINT
    finishes the current batch and returns (``interrupted``); a second SIGINT abandons
    the batch (its trials are told FAIL) and re-raises.
    """
    spec = problem.spec
    start = time.perf_counter()
    todo = max(0, n_trials - with_retries(lambda: n_complete(study), "read the trials"))
    bar = SearchProgress.compiled_for(problem, todo, enabled=progress)
    done = 0
    penalise = spec.optimizer.sampler == "cmaes"
    interrupted = False
    with StopFlag() as stop:
        try:
            while True:
                check_claim(study)  # this process still holds the study (tuning/store/writer_lock.py)
                with_retries(lambda: optuna.storages.fail_stale_trials(study), "check heartbeats")
                asked: list = []

                def ask():  # a second Ctrl-C raises before a trial is asked: none left RUNNING
                    stop.check()
                    return with_retries(study.ask, "ask for a trial")

                try:  # slots claimed before trials are asked (tuning/store/budget.py)
                    complete = claim_trials(
                        study, n_trials, spec.optimizer.batch_size, asked, ask, lambda: stop.requested
                    )
                    if asked:
                        done += _evaluate_and_tell(problem, study, asked, origin, penalise, stop)
                except BaseException as exc:  # never leave RUNNING trials behind
                    _fail_unfinished(study, asked, exc)
                    raise
                if complete >= n_trials:
                    break
                if not asked:
                    if stop.requested:
                        interrupted = True
                        break
                    time.sleep(poll_s)  # other workers hold the remaining slots
                    continue
                if bar.bar is not None:
                    best = best_feasible_value(study)
                    bar.update(
                        len(asked), None if best is None else f"best {problem.objective_names[0]}={best:.4g}"
                    )
        finally:
            bar.close()
    return RunReport(study, done, time.perf_counter() - start, interrupted)


def _fail_unfinished(study: optuna.Study, trials: list, exc: BaseException) -> None:
    """Tell FAIL every trial of ``trials`` still RUNNING (best effort: the original error wins)."""
    reason = f"{type(exc).__name__}: {exc}".strip().splitlines()[0][:500] if str(exc) else type(exc).__name__
    storage = optuna_backend.storage(study)
    for t in trials:
        try:  # a trial already told raises and is skipped; the reason first (a finished
            # trial takes no attribute)
            storage.set_trial_system_attr(optuna_backend.trial_id(t), "ehfls_error", reason)
            storage.set_trial_state_values(optuna_backend.trial_id(t), TrialState.FAIL)
        except Exception:  # noqa: BLE001 - finished already, or storage gone (heartbeat fails them)
            pass


def _evaluate_and_tell(
    problem: TuningProblem, study: optuna.Study, trials: list, origin: str, penalise: bool, stop=None
) -> int:
    spec = problem.spec
    t0 = time.perf_counter()
    with Heartbeat(study, [optuna_backend.trial_id(t) for t in trials]):
        X = np.vstack([suggest(t, problem) for t in trials])
        ev = evaluate_abandonable(problem, X, stop)
    dt = (time.perf_counter() - t0) / len(trials)
    items = [
        (
            optuna_backend.trial_id(t),
            {
                RECORD_ATTR: {
                    "objectives": [float(v) for v in ev.F[i]],
                    "per_scenario": ev.per_scenario(i),
                    "origin": origin,
                    "eval_s": dt,
                }
            },
            {CONSTRAINTS_KEY: [float(v) for v in ev.G[i]]},
        )
        for i, t in enumerate(trials)
    ]
    check_claim(study)
    with_retries(lambda: set_trial_attrs(study, items), "tell")
    # Optuna's CMA-ES ignores constraints: the penalty stands in
    penalised_f = penalised(ev.F[:, 0], ev.G, spec.optimizer.penalty) if penalise else None
    for i, t in enumerate(trials):
        f = [float(v) for v in ev.F[i]]
        if penalise:
            f = [float(penalised_f[i])]
        # a retry after a tell that was committed but whose answer was lost is not an error
        with_retries(lambda t=t, f=f: study.tell(t, f if len(f) > 1 else f[0], skip_if_finished=True), "tell")
    return len(trials)


def best_feasible_value(study: optuna.Study) -> float | None:
    vals = [
        trial_record(t)["objectives"][0]
        for t in study.get_trials(deepcopy=False)
        if t.state == optuna.trial.TrialState.COMPLETE
        and "objectives" in trial_record(t)
        and all(g <= 0 for g in constraints_of(t))
    ]
    return min(vals) if vals else None
