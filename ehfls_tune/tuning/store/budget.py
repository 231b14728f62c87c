"""The trial budget of a study shared by several workers: claimed before a trial is asked.

The budget counts COMPLETE trials.  A slot of it is taken by a COMPLETE or a RUNNING
trial; a FAIL trial takes none (a run that really failed, or the RUNNING trials of a
killed worker that Optuna's heartbeat ends FAIL) — the other workers re-run its slot.

A worker asks trials from Optuna only for slots it has claimed, so it never creates a
trial it cannot run and the storage ends with exactly ``n_trials`` trial records (plus
the FAIL ones of real failures and killed workers).  The claim is one critical section
of the storage — :func:`budget_mutex` — in which the worker counts the slots taken
(COMPLETE + RUNNING: that count is the atomic counter of the budget, kept by the storage
itself) and asks at most the free ones: every trial asked is RUNNING in the storage
before the section ends, so the next worker's count includes it.

* PostgreSQL: the section is a session-level advisory lock of the database server keyed
  by the study (``pg_try_advisory_lock``), taken on a connection of its own.  The server
  drops it when that connection closes, so a worker killed (``kill -9``) inside the
  section never blocks the others.
* SQLite: one writer per study (:mod:`.writer_lock`, exclusive claim): nothing to
  serialise, the count and the asks are this process's own.

Before this, workers asked first and then failed the trials over the budget (user
attribute ``surplus``): two tpe workers started together left 120 COMPLETE + 8 FAIL
records for ``n_trials: 120``.  No path needs that any more.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import optuna
from optuna.trial import TrialState

from . import optuna_backend
from .storage import with_retries

__all__ = ["LOCK_CLASS", "n_complete", "budget_mutex", "claim_trials", "fail_orphans"]

#: first key of the advisory lock (``'EHFS'``); the second is the study's id
LOCK_CLASS = 0x45484653
#: wait between two tries of the advisory lock [s]
_TRY_S = 0.02


def n_complete(study: optuna.Study) -> int:
    """Number of COMPLETE trials in the study (every worker's)."""
    return len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))


def _postgres_engine(study: optuna.Study):
    backend = optuna_backend.rdb_backend(study)
    return backend.engine if backend is not None and backend.engine.dialect.name == "postgresql" else None


@contextmanager
def budget_mutex(study: optuna.Study) -> Iterator[None]:
    """The storage's critical section of ``study``'s budget (a no-op but on PostgreSQL)."""
    engine = _postgres_engine(study)
    if engine is None:
        yield
        return
    from sqlalchemy import text

    def connect():
        conn = engine.connect().execution_options(isolation_level="AUTOCOMMIT")
        try:
            while not conn.execute(
                text("SELECT pg_try_advisory_lock(:c, :s)"),
                {"c": LOCK_CLASS, "s": optuna_backend.study_id(study)},
            ).scalar():
                time.sleep(_TRY_S)
        except BaseException:
            conn.invalidate()  # closes it: the server drops whatever it held
            conn.close()
            raise
        return conn

    conn = with_retries(connect, "claim the budget")
    try:
        yield
    finally:
        try:
            conn.execute(
                text("SELECT pg_advisory_unlock(:c, :s)"),
                {"c": LOCK_CLASS, "s": optuna_backend.study_id(study)},
            )
        except Exception:  # noqa: BLE001 - closing the connection below releases it as well
            conn.invalidate()
        conn.close()


def claim_trials(
    study: optuna.Study,
    n_trials: int,
    batch_size: int,
    asked: list,
    ask: Callable[[], optuna.Trial],
    stopping: Callable[[], bool] = lambda: False,
) -> int:
    """Claim up to ``batch_size`` free slots of the budget and ask one trial per slot into
    ``asked`` (appended one by one, so that the caller can fail them on an error).

    Returns the number of COMPLETE trials.  Nothing is asked when the budget is complete,
    when the other workers' RUNNING trials hold the remaining slots, or once ``stopping()``.
    """
    backend = optuna_backend.rdb_backend(study)
    beats = backend is not None and backend.get_heartbeat_interval() is not None
    with budget_mutex(study):
        if beats:
            with_retries(lambda: fail_orphans(study), "fail orphaned trials")
        trials = with_retries(lambda: study.get_trials(deepcopy=False), "read the trials")
        complete = sum(t.state == TrialState.COMPLETE for t in trials)
        running = sum(t.state == TrialState.RUNNING for t in trials)
        for _ in range(min(batch_size, n_trials - complete - running)):
            if stopping():  # Ctrl-C while asking: the batch is what was asked
                break
            trial = ask()
            asked.append(trial)
            if beats:  # the first beat inside the section: never an orphan once it ends
                with_retries(
                    lambda t=trial: optuna_backend.storage(study).record_heartbeat(
                        optuna_backend.trial_id(t)
                    ),
                    "record a heartbeat",
                )
    return complete


def fail_orphans(study: optuna.Study) -> list[int]:
    """Fail the study's RUNNING trials that have no heartbeat (their worker died between
    the ask and its first beat; call inside :func:`budget_mutex`).  Returns their numbers."""
    models = optuna_backend.rdb_models()

    session = optuna_backend.rdb_backend(study).scoped_session()
    try:
        rows = (
            session.query(models.TrialModel.trial_id, models.TrialModel.number)
            .outerjoin(models.TrialHeartbeatModel)
            .filter(models.TrialModel.study_id == optuna_backend.study_id(study))
            .filter(models.TrialModel.state == TrialState.RUNNING)
            .filter(models.TrialHeartbeatModel.trial_heartbeat_id.is_(None))
            .all()
        )
    finally:
        session.close()
    for trial_id, _ in rows:  # the reason first: a finished trial takes no attribute
        optuna_backend.storage(study).set_trial_system_attr(
            trial_id, "ehfls_error", "its worker stopped between asking the trial and its first heartbeat"
        )
        optuna_backend.storage(study).set_trial_state_values(trial_id, TrialState.FAIL)
    return [number for _, number in rows]
