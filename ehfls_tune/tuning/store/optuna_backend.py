"""Every use of Optuna's private API, in one place (issue 25: third-party internals behind
adapters).  The rest of the toolkit calls these functions, never ``study._storage``,
``trial._trial_id`` or ``optuna.storages._rdb``; ``tests/project/test_third_party_adapters.py`` checks every name of
:data:`PRIVATE_API` against the installed Optuna and names what changed upstream.

Why private at all: Optuna has no public API for a study's storage and id under a
``Study`` object, for a frozen trial's storage id, or for writing many trials' rows in one
transaction (``Study.add_trial`` commits one trial at a time: 3000 trials of the quick-start
study would be 3000 SQLite transactions)."""

from __future__ import annotations

import optuna

from .quiet import quiet_optuna

__all__ = [
    "PRIVATE_API",
    "storage",
    "study_id",
    "trial_id",
    "rdb_backend",
    "bulk_backend",
    "rdb_models",
    "scoped_session",
    "set_trial_attr_in_session",
]

#: what this module uses, for the contract check: (object path, attribute)
PRIVATE_API = (
    ("optuna.Study", "_storage"),
    ("optuna.Study", "_study_id"),
    ("optuna.trial.FrozenTrial", "_trial_id"),
    ("optuna.trial.Trial", "_trial_id"),
    ("optuna.storages.RDBStorage", "_set_trial_attr_without_commit"),
    ("optuna.storages.RDBStorage", "_get_prepared_new_trial"),
    ("optuna.storages._rdb.storage", "_create_scoped_session"),
    ("optuna.storages._rdb.models", "TrialModel"),
    ("optuna.storages._rdb.models", "StudyModel"),
    ("optuna.storages._rdb.models", "TrialUserAttributeModel"),
    ("optuna.storages._rdb.models", "TrialSystemAttributeModel"),
    ("optuna.storages._CachedStorage", "_backend"),
)


def storage(study: optuna.Study) -> optuna.storages.BaseStorage:
    """The storage object under ``study`` (Optuna's cached/heartbeat wrappers included)."""
    return study._storage


def study_id(study: optuna.Study) -> int:
    """The storage's id of ``study``."""
    return study._study_id


def trial_id(trial: optuna.trial.FrozenTrial) -> int:
    """The storage's id of ``trial`` (not its number)."""
    return trial._trial_id


@quiet_optuna()
def rdb_backend(study: optuna.Study) -> optuna.storages.RDBStorage | None:
    """The SQLAlchemy storage under ``study`` (through Optuna's cached/heartbeat wrappers), or
    None for an in-memory or other storage."""
    backend = getattr(study._storage, "_backend", study._storage)
    return backend if isinstance(backend, optuna.storages.RDBStorage) else None


def bulk_backend(study: optuna.Study) -> optuna.storages.RDBStorage | None:
    """:func:`rdb_backend` when it offers what the one-transaction writers need, else None
    (then the writers fall back to Optuna's public per-trial calls)."""
    backend = rdb_backend(study)
    ok = (
        backend is not None
        and hasattr(backend, "_get_prepared_new_trial")
        and hasattr(backend, "_set_trial_attr_without_commit")
    )
    return backend if ok else None


def rdb_models():
    """Optuna's SQLAlchemy models module (``TrialModel``, ``StudyModel``, attribute models)."""
    from optuna.storages._rdb import models

    return models


def scoped_session(backend: optuna.storages.RDBStorage, ignore_integrity_error: bool = False):
    """A session of ``backend`` that commits on exit and rolls back on error (Optuna's own)."""
    from optuna.storages._rdb.storage import _create_scoped_session

    return _create_scoped_session(backend.scoped_session, ignore_integrity_error)


def set_trial_attr_in_session(backend, session, model, trial_id: int, key: str, value) -> None:
    """Set one user or system attribute (``model``: one of :func:`rdb_models`' attribute
    models) of a trial inside ``session``, without committing."""
    backend._set_trial_attr_without_commit(session, model, trial_id, key, value)
