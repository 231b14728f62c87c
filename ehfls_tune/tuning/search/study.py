"""A study in its storage: created or loaded with its problem identity (problem hash, the
study file, the sha256 of recorded signal files, the names of the constraint list).

The search itself: :mod:`.ask_tell` (Optuna batches), :mod:`.cmaes_search` (the default),
:mod:`.local` (SciPy and IPOPT); around it :mod:`.samplers`; the storage (opening, retries,
heartbeats, what a trial records): ``tuning/store/``.
"""

from __future__ import annotations

from pathlib import Path

import optuna

from ...errors import StorageFailure
from ..problem.constraints import constraint_names
from ..spec.study_file import StudySpec
from ..store.quiet import quiet_optuna
from ..store.storage import make_storage, safe_url, with_retries
from ..store.trial_store import CONSTRAINT_NAMES_ATTR
from .samplers import make_sampler

__all__ = ["FILES_ATTR", "HASH_ATTR", "SPEC_ATTR", "StudyMismatch", "open_study"]


HASH_ATTR = "ehfls_problem_hash"
SPEC_ATTR = "ehfls_spec"
FILES_ATTR = "ehfls_file_sha256"  # sha256 of each recorded signal file, when the study was created


class StudyMismatch(StorageFailure):
    """The stored study was made for another problem definition."""


@quiet_optuna()
def open_study(
    spec: StudySpec,
    storage: str,
    study_name: str,
    rank: int = 0,
    *,
    lock: str | None = None,
    command: str = "run",
    unique: bool = False,
) -> optuna.Study:
    """Create or load the study; refuse one stored with another problem hash.

    With ``lock`` (:data:`.writer_lock.EXCLUSIVE` or :data:`.writer_lock.SHARED`) the study
    is claimed for this process before anything is written to it (:mod:`.writer_lock`;
    :class:`.writer_lock.StudyBusy` when another live run holds it); the caller releases
    the claim with :func:`.writer_lock.release_study`; ``unique``: no other live holder may
    run ``command`` (a second ``run --workers`` parent of a study with a local phase)."""
    directions = ["minimize"] * len(spec.objectives)
    study = with_retries(
        lambda: optuna.create_study(  # nothing to recover yet: no retries
            storage=make_storage(storage),
            study_name=study_name,
            directions=directions,
            sampler=make_sampler(spec, rank),
            load_if_exists=True,
        ),
        "open the study",
        retries=0,
    )
    if lock is not None:
        from ..store.writer_lock import claim_study, release_study

        claim_study(study, lock, command, safe_url(storage), unique)
        try:
            return _check_identity(spec, storage, study_name, rank, study)
        except BaseException:
            release_study(study)
            raise
    return _check_identity(spec, storage, study_name, rank, study)


def _check_identity(spec: StudySpec, storage: str, study_name: str, rank: int, study: optuna.Study):
    n_existing = len(with_retries(lambda: study.get_trials(deepcopy=False), "read the trials"))
    if n_existing or rank:
        study.sampler = make_sampler(spec, rank, n_existing)
    stored = study.user_attrs.get(HASH_ATTR)
    h = spec.problem_hash()
    from ..spec.checks import changed_files, file_digests

    digests = file_digests(spec, spec._base_dir or Path("."))
    if stored is None:
        study.set_user_attr(HASH_ATTR, h)
        study.set_user_attr(SPEC_ATTR, spec.model_dump(mode="json"))
        if digests:
            study.set_user_attr(FILES_ATTR, digests)
    elif stored != h:
        changed = changed_files(spec, study.user_attrs.get(FILES_ATTR, {}), digests)
        if changed:
            raise StudyMismatch(
                f"study {study_name!r}: {changed} changed since the study was created; its trials "
                "were scored on the old contents — restore the file, or use --study-name NEW_NAME "
                "(and --results-dir) for a new study"
            )
        raise StudyMismatch(
            f"study {study_name!r} in {storage} was created for another problem definition "
            f"(hash {stored}, this file {h}); its trials are not comparable — "
            f"use --study-name NEW_NAME for a new study"
        )
    if CONSTRAINT_NAMES_ATTR not in study.user_attrs:
        study.set_user_attr(CONSTRAINT_NAMES_ATTR, constraint_names(spec))
    if study.metric_names is None:  # optuna-dashboard's axis and column names
        study.set_metric_names([o.label for o in spec.objectives])
    return study
