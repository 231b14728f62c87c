"""Batched Optuna search (ask/tell) with resumable storage and problem identity.

Each batch of ``optimizer.batch_size`` trials is asked from the sampler, evaluated by one
:meth:`TuningProblem.evaluate` call and told back.  Constraints go through Optuna's
constraint mechanism once per trial: the list under Optuna's ``constraints`` system
attribute (what Optuna's samplers and optuna-dashboard read), the names once per study
(:data:`CONSTRAINT_NAMES_ATTR`); a batch's records and constraints go to the storage in one
transaction (:mod:`.trial_store`).  Optuna's CMA-ES does not take constraints, so it
minimises objective + penalty × Σ max(g, 0) instead (the raw objective is kept in the
trial's record).
"""

from __future__ import annotations

import json
import os
import signal
import threading
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import optuna
from optuna.trial import TrialState

from .problem import TuningProblem
from .spec import StudySpec
from .trial_store import CONSTRAINTS_KEY, add_finished_trials, set_trial_attrs

optuna.logging.set_verbosity(optuna.logging.WARNING)
# we record heartbeats ourselves around each ask/tell batch (see _Heartbeat)
warnings.filterwarnings("ignore", message="Heartbeat of storage is supposed to be used with Study.optimize")
warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
# constraints are stored for every sampler (results, dashboards); Optuna's CMA-ES sees the penalty
warnings.filterwarnings("ignore", message="Constraints have been set, but CmaEsSampler will not use them")

#: heartbeat of running trials and the silence after which they count as dead [s]
HEARTBEAT_S = int(os.environ.get("EHFLS_HEARTBEAT_S", "5"))
GRACE_S = int(os.environ.get("EHFLS_GRACE_S", "20"))

HASH_ATTR = "ehfls_problem_hash"
SPEC_ATTR = "ehfls_spec"
FILES_ATTR = "ehfls_file_sha256"   # sha256 of each recorded signal file, when the study was created
#: study attribute: names of the entries of every trial's constraint list
CONSTRAINT_NAMES_ATTR = "ehfls_constraint_names"


class StudyMismatch(RuntimeError):
    """The stored study was made for another problem definition."""


#: one user attribute per trial holds everything the toolkit records (one storage write)
RECORD_ATTR = "ehfls"


def trial_record(trial: optuna.trial.FrozenTrial) -> dict:
    """What the toolkit recorded on a trial: objectives, per_scenario, origin, eval_s
    (empty for a trial that never finished an evaluation; constraints: :func:`constraints_of`)."""
    rec = trial.user_attrs.get(RECORD_ATTR)
    return rec if rec is not None else trial.user_attrs   # studies written before 0.1.0 final


def constraints_of(trial: optuna.trial.FrozenTrial) -> list[float]:
    """Constraint values (g ≤ 0 feasible) recorded on a trial (studies before 0.2 kept
    them in the record)."""
    g = trial.system_attrs.get(CONSTRAINTS_KEY)
    return list(g) if g is not None else list(trial_record(trial).get("constraints", [1.0]))


def sampler_seed(seed: int, rank: int = 0, n_existing: int = 0) -> int:
    """The study seed itself for a fresh single run; otherwise a 32-bit seed derived from
    (seed, rank, n_existing) by numpy's SeedSequence: always in [0, 2**32)."""
    if rank == 0 and n_existing == 0:
        return int(seed) % 2**32
    return int(np.random.SeedSequence([int(seed), int(rank), int(n_existing)]).generate_state(1)[0])


def make_sampler(spec: StudySpec, rank: int = 0, n_existing: int = 0) -> optuna.samplers.BaseSampler:
    """The study's sampler.  Its seed is the study seed shifted by the worker ``rank`` and by
    the number of trials already stored, so that parallel workers and resumed runs never
    replay an earlier random stream (reproducible: it depends only on seed, rank, history)."""
    o = spec.optimizer
    seed = sampler_seed(o.seed, rank, n_existing)
    startup = o.n_startup_trials if o.n_startup_trials is not None else max(10, o.batch_size)
    if o.sampler in ("tpe", "motpe"):
        return optuna.samplers.TPESampler(seed=seed, n_startup_trials=startup,
                                          multivariate=True, constant_liar=True)
    if o.sampler == "nsga2":
        return optuna.samplers.NSGAIISampler(seed=seed, population_size=max(o.batch_size, 4))
    if o.sampler == "cmaes":
        return optuna.samplers.CmaEsSampler(seed=seed, n_startup_trials=0, popsize=max(o.batch_size, 4),
                                            warn_independent_sampling=False)
    return optuna.samplers.RandomSampler(seed=seed)


def default_storage(results_dir: Path) -> str:
    return f"sqlite:///{results_dir / 'study.db'}"


def make_storage(url: str) -> optuna.storages.BaseStorage:
    """Optuna RDB storage for ``url``.  SQLite files run in WAL mode with
    ``synchronous=NORMAL``: durable across a killed process (not across power loss) and
    several times faster per trial than the default rollback journal."""
    from sqlalchemy.exc import SQLAlchemyError

    from .storage import StorageError, cause_of, check_storage_url, engine_kwargs, safe_url

    check_storage_url(url)
    for attempt in range(4):
        try:
            storage = optuna.storages.RDBStorage(url, heartbeat_interval=HEARTBEAT_S, grace_period=GRACE_S,
                                                 engine_kwargs=engine_kwargs(url))
            break
        except (SQLAlchemyError, optuna.exceptions.StorageInternalError) as exc:
            cause = exc.__cause__ if isinstance(exc, optuna.exceptions.StorageInternalError) and exc.__cause__ else exc
            text = str(cause).lower()
            racing = ("already exists", "database is locked", "unique constraint")
            if attempt < 3 and any(m in text for m in racing):
                time.sleep(0.2 * (attempt + 1))      # two processes creating the same new database
                continue
            raise StorageError(f"cannot open the study storage {safe_url(url)}: {cause_of(cause)}") from None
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


def open_study(spec: StudySpec, storage: str, study_name: str, rank: int = 0) -> optuna.Study:
    """Create or load the study; refuse one stored with another problem hash."""
    directions = ["minimize"] * len(spec.objectives)
    study = with_retries(lambda: optuna.create_study(   # nothing to recover yet: no retries
        storage=make_storage(storage), study_name=study_name, directions=directions,
        sampler=make_sampler(spec, rank), load_if_exists=True), "open the study", retries=0)
    n_existing = len(with_retries(lambda: study.get_trials(deepcopy=False), "read the trials"))
    if n_existing or rank:
        study.sampler = make_sampler(spec, rank, n_existing)
    stored = study.user_attrs.get(HASH_ATTR)
    h = spec.problem_hash()
    from .spec_checks import changed_files, file_digests

    digests = file_digests(spec, spec._base_dir or Path("."))
    if stored is None:
        study.set_user_attr(HASH_ATTR, h)
        study.set_user_attr(SPEC_ATTR, spec.model_dump(mode="json"))
        if digests:
            study.set_user_attr(FILES_ATTR, digests)
    elif stored != h:
        changed = changed_files(spec, study.user_attrs.get(FILES_ATTR, {}), digests)
        if changed:
            raise StudyMismatch(f"study {study_name!r}: {changed} changed since the study was created; its trials "
                                "were scored on the old contents — restore the file, or use --study-name NEW_NAME "
                                "(and --results-dir) for a new study")
        raise StudyMismatch(
            f"study {study_name!r} in {storage} was created for another problem definition "
            f"(hash {stored}, this file {h}); its trials are not comparable — "
            f"use --study-name NEW_NAME for a new study")
    if CONSTRAINT_NAMES_ATTR not in study.user_attrs:
        study.set_user_attr(CONSTRAINT_NAMES_ATTR, ["diverged"] + [c.type for c in spec.constraints])
    return study


@dataclass
class RunReport:
    study: optuna.Study
    n_new: int
    wall_s: float
    interrupted: bool = False


class StorageLost(RuntimeError):
    """The storage stayed unreachable through every retry."""


def n_complete(study: optuna.Study) -> int:
    return len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))


def suggest(trial: optuna.Trial, problem: TuningProblem) -> np.ndarray:
    return np.array([trial.suggest_float(n, lo, hi, log=log)
                     for n, (lo, hi, log) in zip(problem.names, problem.bounds)])


def with_retries(fn, what: str, retries: int | None = None, first_wait_s: float = 0.5):
    """Call ``fn``; on a database connection error retry with exponential back-off, then
    raise :class:`StorageLost` (one clear message; nothing half-written: every Optuna
    storage call is one transaction)."""
    from sqlalchemy.exc import DBAPIError, OperationalError

    n = retries if retries is not None else int(os.environ.get("EHFLS_DB_RETRIES", "6"))
    wait = first_wait_s
    for attempt in range(n + 1):
        try:
            return fn()
        except (OperationalError, DBAPIError, optuna.exceptions.StorageInternalError) as exc:
            from .storage import cause_of, is_permanent

            exc = exc.__cause__ if isinstance(exc, optuna.exceptions.StorageInternalError) and exc.__cause__ else exc

            if is_permanent(exc):
                raise StorageLost(f"study storage failed while trying to {what}: {cause_of(exc)} — not retried "
                                  "(waiting cannot fix this); finished trials are safe") from None
            if attempt == n:
                msg = cause_of(exc)
                raise StorageLost(f"lost the study storage while trying to {what} ({msg}); gave up after "
                                  f"{n} retries — finished trials are safe, this batch's trials will be "
                                  "failed by the heartbeat; rerun to continue") from None
            time.sleep(wait)
            wait = min(2 * wait, 30.0)


class _Heartbeat:
    """Record heartbeats for a batch of running trials from a background thread."""

    def __init__(self, study: optuna.Study, trial_ids: list[int]):
        self.storage = study._storage
        self.ids = trial_ids
        interval = getattr(self.storage, "get_heartbeat_interval", lambda: None)()
        self.interval = interval
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._beat, daemon=True) if interval else None

    def _beat(self):
        while not self.stop.is_set():
            for tid in self.ids:
                try:
                    self.storage.record_heartbeat(tid)
                except Exception:  # noqa: BLE001 - a missed beat is retried next interval
                    pass
            self.stop.wait(self.interval)

    def __enter__(self):
        if self.thread:
            self.thread.start()
        return self

    def __exit__(self, *exc):
        self.stop.set()
        if self.thread:
            self.thread.join()


class _StopFlag:
    """First SIGINT: finish the current batch, then stop.  Second: abandon the batch."""

    def __init__(self):
        self.requested = False
        self.abandon = False      # second SIGINT seen
        self.waiting = False      # main thread only waits for the evaluation: safe to raise at once
        self._old = None

    def _handler(self, signum, frame):
        if self.requested:
            self.abandon = True
            if self.waiting:      # never inside a storage call: no trial half-created
                raise KeyboardInterrupt
            return
        self.requested = True

    def check(self):
        """Raise KeyboardInterrupt if a second SIGINT arrived (called between storage calls)."""
        if self.abandon:
            raise KeyboardInterrupt

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc):
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)


def _claim(study: optuna.Study, asked: list[optuna.Trial], n_trials: int) -> list[optuna.Trial]:
    """Keep the asked trials that fit in the budget; fail the surplus.

    Trial numbers are assigned atomically and increase, and an earlier trial can only
    leave the RUNNING/COMPLETE set (by failing), never join it.  So a trial whose earlier
    COMPLETE or RUNNING trials already fill the budget can never be needed: several
    workers racing for the last slots can never overshoot the total.
    """
    trials = with_retries(lambda: study.get_trials(deepcopy=False), "read the trials")
    live = sorted(t.number for t in trials if t.state in (TrialState.COMPLETE, TrialState.RUNNING))
    keep = []
    for t in asked:
        before = sum(1 for n in live if n < t.number)
        if before >= n_trials:
            with_retries(lambda t=t: t.set_user_attr("surplus", "budget filled by other workers"), "tell")
            with_retries(lambda t=t: study.tell(t, state=TrialState.FAIL), "tell")
        else:
            keep.append(t)
    return keep


def run_batches(problem: TuningProblem, study: optuna.Study, n_trials: int, *, progress: bool = True,
                origin: str = "optuna", poll_s: float = 1.0) -> RunReport:
    """Ask/evaluate/tell batches until the study holds ``n_trials`` complete trials.

    Safe with several workers on one storage (see :func:`_claim`); trials of dead workers
    are failed through Optuna's heartbeat (``fail_stale_trials``) and replaced.  SIGINT
    finishes the current batch and returns (``interrupted``); a second SIGINT abandons
    the batch (its trials are told FAIL) and re-raises.
    """
    spec = problem.spec
    start = time.perf_counter()
    todo = max(0, n_trials - with_retries(lambda: n_complete(study), "read the trials"))
    bar = None
    if progress and todo:
        from tqdm import tqdm
        bar = tqdm(total=todo, unit="trial", desc=spec.name, dynamic_ncols=True)
        from ..sim.engine import needs_compiling
        if needs_compiling(problem.controller):
            bar.set_postfix_str("compiling, first run only")
            bar.refresh()
    done = 0
    penalise = spec.optimizer.sampler == "cmaes"
    interrupted = False
    with _StopFlag() as stop:
        try:
            while True:
                with_retries(lambda: optuna.storages.fail_stale_trials(study), "check heartbeats")
                trials_now = with_retries(lambda: study.get_trials(deepcopy=False), "read the trials")
                complete = sum(t.state == TrialState.COMPLETE for t in trials_now)
                running = sum(t.state == TrialState.RUNNING for t in trials_now)
                if complete >= n_trials:
                    break
                if stop.requested:
                    interrupted = True
                    break
                free = n_trials - complete - running
                if free <= 0:            # other workers hold the remaining slots
                    time.sleep(poll_s)
                    continue
                n = min(spec.optimizer.batch_size, free)
                asked: list = []
                try:
                    for _ in range(n):
                        asked.append(with_retries(study.ask, "ask for a trial"))
                        stop.check()
                        if stop.requested:   # Ctrl-C while asking: this batch is what was asked
                            break
                    trials = _claim(study, asked, n_trials)
                    if trials:
                        done += _evaluate_and_tell(problem, study, trials, origin, penalise, stop)
                except BaseException as exc:   # never leave RUNNING trials behind
                    _fail_unfinished(study, asked, exc)
                    raise
                if not trials:
                    continue
                if bar is not None:
                    bar.update(min(len(trials), bar.total - bar.n))
                    best = best_feasible_value(study)
                    if best is not None:
                        bar.set_postfix_str(f"best {problem.objective_names[0]}={best:.4g}")
        finally:
            if bar is not None:
                bar.close()
    return RunReport(study, done, time.perf_counter() - start, interrupted)


def _fail_unfinished(study: optuna.Study, trials: list, exc: BaseException) -> None:
    """Tell FAIL every trial of ``trials`` still RUNNING (best effort: the original error wins)."""
    reason = f"{type(exc).__name__}: {exc}".strip().splitlines()[0][:500] if str(exc) else type(exc).__name__
    storage = study._storage
    for t in trials:
        try:   # one transaction per trial; a trial already told raises and is skipped
            if storage.set_trial_state_values(t._trial_id, TrialState.FAIL):
                storage.set_trial_system_attr(t._trial_id, "ehfls_error", reason)
        except Exception:  # noqa: BLE001 - finished already, or storage gone (heartbeat fails them)
            pass


def _evaluate_abandonable(problem: TuningProblem, X: np.ndarray, stop=None):
    """``problem.evaluate(X)`` in a helper thread while the main thread waits, so that a
    second Ctrl-C (raised by :class:`_StopFlag` in the main thread) abandons the batch at
    once instead of after the compiled call returns."""
    if stop is None or threading.current_thread() is not threading.main_thread():
        return problem.evaluate(X)
    box: dict = {}

    def work():
        try:
            box["ev"] = problem.evaluate(X)
        except BaseException as exc:  # noqa: BLE001 - handed to the main thread
            box["exc"] = exc

    th = threading.Thread(target=work, name="ehfls-evaluate", daemon=True)
    stop.check()
    th.start()
    stop.waiting = True
    try:
        while th.is_alive():
            th.join(0.05)
    finally:
        stop.waiting = False
    stop.check()
    if "exc" in box:
        raise box["exc"]
    return box["ev"]


def _evaluate_and_tell(problem: TuningProblem, study: optuna.Study, trials: list, origin: str,
                       penalise: bool, stop=None) -> int:
    spec = problem.spec
    t0 = time.perf_counter()
    with _Heartbeat(study, [t._trial_id for t in trials]):
        X = np.vstack([suggest(t, problem) for t in trials])
        ev = _evaluate_abandonable(problem, X, stop)
    dt = (time.perf_counter() - t0) / len(trials)
    items = [(t._trial_id, {RECORD_ATTR: {"objectives": [float(v) for v in ev.F[i]],
                                          "per_scenario": ev.per_scenario(i), "origin": origin, "eval_s": dt}},
              {CONSTRAINTS_KEY: [float(v) for v in ev.G[i]]}) for i, t in enumerate(trials)]
    with_retries(lambda: set_trial_attrs(study, items), "tell")
    for i, t in enumerate(trials):
        g = [float(v) for v in ev.G[i]]
        f = [float(v) for v in ev.F[i]]
        if penalise:   # Optuna's CMA-ES ignores constraints: the penalty stands in
            f = [f[0] + spec.optimizer.penalty * sum(max(v, 0.0) for v in g) * (1 + abs(f[0]))]
        with_retries(lambda t=t, f=f: study.tell(t, f if len(f) > 1 else f[0]), "tell")
    return len(trials)


def best_feasible_value(study: optuna.Study) -> float | None:
    vals = [trial_record(t)["objectives"][0] for t in study.get_trials(deepcopy=False)
            if t.state == optuna.trial.TrialState.COMPLETE and "objectives" in trial_record(t)
            and all(g <= 0 for g in constraints_of(t))]
    return min(vals) if vals else None


def tell_external(study: optuna.Study, problem: TuningProblem, X: np.ndarray, origin: str,
                  extra: list[dict] | None = None, evaluation=None) -> list[int]:
    """Record externally found candidates (local refinements, SciPy) as COMPLETE trials,
    scored on the exact simulator (``evaluation`` if already computed for X)."""
    ev = evaluation if evaluation is not None else problem.evaluate(X)
    dists = {n: optuna.distributions.FloatDistribution(lo, hi, log=log)
             for n, (lo, hi, log) in zip(problem.names, problem.bounds)}
    new = []
    for i in range(len(X)):
        params = {n: float(min(max(v, dists[n].low), dists[n].high)) for n, v in zip(problem.names, X[i])}
        attrs = {"objectives": [float(v) for v in ev.F[i]], "per_scenario": ev.per_scenario(i),
                 "origin": origin, **(extra[i] if extra else {})}
        new.append(optuna.trial.create_trial(
            params=params, distributions=dists, values=[float(v) for v in ev.F[i]],
            user_attrs={RECORD_ATTR: json.loads(json.dumps(attrs, default=float))},
            system_attrs={CONSTRAINTS_KEY: [float(v) for v in ev.G[i]]}))
    return with_retries(lambda: add_finished_trials(study, new), "store the trials")
