"""Batched trial writes: one storage transaction per batch instead of one per attribute.

Optuna's RDB storage commits every ``set_trial_*`` call and every ``add_trial`` on its own
(≈ 2–5 ms each on SQLite WAL, more under load).  A batch of trials is written here inside
one session with the storage's own per-row helpers, so the rows are exactly those Optuna
writes itself.  Storages without that interface (in-memory, journal) fall back to the
public API, trial by trial.
"""

from __future__ import annotations

from typing import Any

import optuna
from optuna.trial import FrozenTrial

#: Optuna's (and optuna-dashboard's) system attribute holding a trial's constraint list
CONSTRAINTS_KEY = "constraints"


def _rdb_backend(study: optuna.Study):
    backend = getattr(study._storage, "_backend", study._storage)
    ok = (isinstance(backend, optuna.storages.RDBStorage)
          and hasattr(backend, "_get_prepared_new_trial") and hasattr(backend, "_set_trial_attr_without_commit"))
    return backend if ok else None


def add_finished_trials(study: optuna.Study, trials: list[FrozenTrial]) -> None:
    """Store finished trials (``optuna.trial.create_trial``) in one transaction."""
    for t in trials:
        t._validate()
    backend = _rdb_backend(study)
    if backend is None:
        for t in trials:
            study.add_trial(t)
        return
    from optuna.storages._rdb import models
    from optuna.storages._rdb.storage import _create_scoped_session

    with _create_scoped_session(backend.scoped_session) as session:
        # the study row lock serialises trial numbering against other workers, as add_trial does
        models.StudyModel.find_or_raise_by_id(study._study_id, session, for_update=True)
        for t in trials:
            backend._get_prepared_new_trial(study._study_id, t, session)


def set_trial_attrs(study: optuna.Study, items: list[tuple[int, dict[str, Any], dict[str, Any]]]) -> None:
    """Set (trial_id, user_attrs, system_attrs) of running trials in one transaction."""
    backend = _rdb_backend(study)
    if backend is None:
        for tid, user, system in items:
            for k, v in user.items():
                study._storage.set_trial_user_attr(tid, k, v)
            for k, v in system.items():
                study._storage.set_trial_system_attr(tid, k, v)
        return
    from optuna.storages._rdb import models
    from optuna.storages._rdb.storage import _create_scoped_session

    with _create_scoped_session(backend.scoped_session, True) as session:
        for tid, user, system in items:
            for k, v in user.items():
                backend._set_trial_attr_without_commit(session, models.TrialUserAttributeModel, tid, k, v)
            for k, v in system.items():
                backend._set_trial_attr_without_commit(session, models.TrialSystemAttributeModel, tid, k, v)
