"""What a trial records, and batched trial writes: one storage transaction per batch
instead of one per attribute.

A trial's record (objectives, per-scenario metrics, origin, evaluation time) is one user
attribute (:data:`RECORD_ATTR`), its constraint values Optuna's constraint list
(:data:`CONSTRAINTS_KEY`, in the order of the study's constraint objects).

Optuna's RDB storage commits every ``set_trial_*`` call and every ``add_trial`` on its own
and builds every row through the ORM (≈ 15–40 ms per trial on SQLite WAL on this shared
machine).  Here a batch is written in one transaction: finished trials as bulk inserts of
the rows ``Study.add_trial`` writes, attributes of running trials with the storage's own
per-row helper.  Storages without that interface (in-memory, journal) fall back to the
public API, trial by trial.
"""

from __future__ import annotations

import datetime
import json
import time
from typing import TYPE_CHECKING, Any

import numpy as np
import optuna
from optuna.trial import FrozenTrial

from . import optuna_backend
from .storage import with_retries
from .writer_lock import check_claim

__all__ = [
    "CONSTRAINTS_KEY",
    "CONSTRAINT_NAMES_ATTR",
    "LOCAL_RUNS_ATTR",
    "RECORD_ATTR",
    "trial_record",
    "constraints_of",
    "add_finished_trials",
    "set_trial_attrs",
    "tell_external",
    "evaluate_unit_batch",
    "stored_search_records",
]

if TYPE_CHECKING:
    from ..problem.tuning_problem import TuningProblem

#: Optuna's (and optuna-dashboard's) system attribute holding a trial's constraint list
CONSTRAINTS_KEY = "constraints"

#: one user attribute per trial holds everything the toolkit records (one storage write)
RECORD_ATTR = "ehfls"
#: study attribute: names of the entries of every trial's constraint list
CONSTRAINT_NAMES_ATTR = "ehfls_constraint_names"
#: study attribute: the local refinements made (``tuning/search/local.py``), one dict per run
LOCAL_RUNS_ATTR = "ehfls_local_runs"


def trial_record(trial: optuna.trial.FrozenTrial) -> dict:
    """What the toolkit recorded on a trial: objectives, per_scenario, origin, eval_s
    (empty for a trial that never finished an evaluation; constraints: :func:`constraints_of`)."""
    rec = trial.user_attrs.get(RECORD_ATTR)
    return rec if rec is not None else trial.user_attrs  # studies written before 0.1.0 final


def constraints_of(trial: optuna.trial.FrozenTrial) -> list[float]:
    """Constraint values (g ≤ 0 feasible) recorded on a trial (studies before 0.2 kept
    them in the record)."""
    g = trial.system_attrs.get(CONSTRAINTS_KEY)
    return list(g) if g is not None else list(trial_record(trial).get("constraints", [1.0]))


#: (storage url, study id, parameter names) whose distributions were checked in this process
_CHECKED: set[tuple] = set()


def add_finished_trials(study: optuna.Study, trials: list[FrozenTrial]) -> list[int]:
    """Store finished trials (``optuna.trial.create_trial``) in one transaction: the rows
    ``Study.add_trial`` writes (trial, values, params, user and system attributes), inserted
    in bulk; numbers follow the stored trials (the study row is locked, as Optuna does).
    Returns the trial numbers."""
    for t in trials:
        t._validate()
    backend = optuna_backend.bulk_backend(study)
    if backend is None or not trials:
        numbers = []
        for t in trials:
            study.add_trial(t)
            numbers.append(study.get_trials(deepcopy=False)[-1].number)
        return numbers
    from optuna.distributions import (
        check_distribution_compatibility,
        distribution_to_json,
        json_to_distribution,
    )
    from sqlalchemy import func, insert

    models = optuna_backend.rdb_models()
    sid = optuna_backend.study_id(study)
    with optuna_backend.scoped_session(backend) as session:
        models.StudyModel.find_or_raise_by_id(sid, session, for_update=True)
        dists = trials[0].distributions
        checked = (
            str(backend.engine.url),
            sid,
            tuple(sorted(dists.items(), key=lambda kv: kv[0])).__repr__(),
        )
        for name, dist in (
            {} if checked in _CHECKED else dists
        ).items():  # as _set_trial_param_without_commit
            prev = (
                session.query(models.TrialParamModel)
                .join(models.TrialModel)
                .filter(models.TrialModel.study_id == sid, models.TrialParamModel.param_name == name)
                .first()
            )
            if prev is not None:
                check_distribution_compatibility(json_to_distribution(prev.distribution_json), dist)
        n0 = (
            session.query(func.count(models.TrialModel.trial_id))
            .filter(models.TrialModel.study_id == sid)
            .scalar()
        )
        # Core inserts (no ORM unit of work); the new trial ids: those above the largest
        # before, in number order (the transaction holds the study's write lock)
        trial_table = models.TrialModel.__table__
        last = session.query(func.max(models.TrialModel.trial_id)).scalar() or 0
        session.execute(
            insert(trial_table),
            [
                {
                    "number": n0 + i,
                    "study_id": sid,
                    "state": t.state,
                    "datetime_start": t.datetime_start,
                    "datetime_complete": t.datetime_complete,
                }
                for i, t in enumerate(trials)
            ],
        )
        ids = [
            tid
            for (tid,) in session.query(models.TrialModel.trial_id)
            .filter(models.TrialModel.study_id == sid, models.TrialModel.trial_id > last)
            .order_by(models.TrialModel.number, models.TrialModel.trial_id)
            .all()
        ]
        if len(ids) != len(trials):
            raise RuntimeError(f"stored {len(ids)} trial rows for {len(trials)} trials: another writer")
        dist_json: dict[tuple, str] = {}  # a distribution's JSON, once per batch
        values, params, user, system = [], [], [], []
        for tid, t in zip(ids, trials):
            for k, v in enumerate(t.values or []):
                stored, vtype = models.TrialValueModel.value_to_stored_repr(v)
                values.append({"trial_id": tid, "objective": k, "value": stored, "value_type": vtype})
            for name, v in t.params.items():
                dist = t.distributions[name]
                key = (name, id(dist))
                if key not in dist_json:
                    dist_json[key] = distribution_to_json(dist)
                params.append(
                    {
                        "trial_id": tid,
                        "param_name": name,
                        "param_value": dist.to_internal_repr(v),
                        "distribution_json": dist_json[key],
                    }
                )
            user += [
                {"trial_id": tid, "key": k, "value_json": json.dumps(v)} for k, v in t.user_attrs.items()
            ]
            system += [
                {"trial_id": tid, "key": k, "value_json": json.dumps(v)} for k, v in t.system_attrs.items()
            ]
        for model, batch in (
            (models.TrialValueModel, values),
            (models.TrialParamModel, params),
            (models.TrialUserAttributeModel, user),
            (models.TrialSystemAttributeModel, system),
        ):
            if batch:
                session.execute(insert(model.__table__), batch)
    if all(t.distributions == dists for t in trials):
        _CHECKED.add(checked)
    return [n0 + i for i in range(len(trials))]


def set_trial_attrs(study: optuna.Study, items: list[tuple[int, dict[str, Any], dict[str, Any]]]) -> None:
    """Set (trial_id, user_attrs, system_attrs) of running trials in one transaction."""
    backend = optuna_backend.bulk_backend(study)
    if backend is None:
        storage = optuna_backend.storage(study)
        for tid, user, system in items:
            for k, v in user.items():
                storage.set_trial_user_attr(tid, k, v)
            for k, v in system.items():
                storage.set_trial_system_attr(tid, k, v)
        return
    models = optuna_backend.rdb_models()
    with optuna_backend.scoped_session(backend, True) as session:
        for tid, user, system in items:
            for k, v in user.items():
                optuna_backend.set_trial_attr_in_session(
                    backend, session, models.TrialUserAttributeModel, tid, k, v
                )
            for k, v in system.items():
                optuna_backend.set_trial_attr_in_session(
                    backend, session, models.TrialSystemAttributeModel, tid, k, v
                )


def tell_external(
    study: optuna.Study,
    problem: TuningProblem,
    X: np.ndarray,
    origin: str,
    extra: list[dict] | None = None,
    evaluation=None,
) -> list[int]:
    """Record externally found candidates (local refinements, SciPy) as COMPLETE trials,
    scored on the exact simulator (``evaluation`` if already computed for X)."""
    ev = evaluation if evaluation is not None else problem.evaluate(X)
    dists = problem.space.distributions()
    new = []
    for i in range(len(X)):
        params = problem.space.clip_params(X[i], dists)
        attrs = {
            "objectives": [float(v) for v in ev.F[i]],
            "per_scenario": ev.per_scenario(i),
            "origin": origin,
            **(extra[i] if extra else {}),
        }
        now = datetime.datetime.now()
        new.append(  # as optuna.trial.create_trial builds it (validated in add_finished_trials)
            FrozenTrial(
                number=-1,
                trial_id=-1,
                state=optuna.trial.TrialState.COMPLETE,
                value=None,
                values=[float(v) for v in ev.F[i]],
                datetime_start=now,
                datetime_complete=now,
                params=params,
                distributions=dists,
                user_attrs={RECORD_ATTR: json.loads(json.dumps(attrs, default=float))},
                system_attrs={CONSTRAINTS_KEY: [float(v) for v in ev.G[i]]},
                intermediate_values={},
            )
        )
    check_claim(study)  # this process still holds the study (tuning/store/writer_lock.py)
    return with_retries(lambda: add_finished_trials(study, new), "store the trials")


def evaluate_unit_batch(
    study: optuna.Study, problem: TuningProblem, U: np.ndarray, origin: str, positions: list | None = None
):
    """Evaluate unit-box points ``U`` (n, d) of a toolkit search in one simulator call and
    store them as COMPLETE trials in one transaction; each record also holds its unit-box
    point ``u``, the evaluation seconds per candidate ``eval_s`` and, given ``positions``,
    its place in the search (``search``).  Returns (Evaluation, extra records, seconds
    spent in the evaluation)."""
    t0 = time.perf_counter()
    X = problem.space.from_unit(U)
    ev = problem.evaluate(X)
    eval_s = time.perf_counter() - t0
    extra = []
    for i, u in enumerate(U):
        e = {"u": [float(x) for x in u], "eval_s": eval_s / len(U)}
        if positions is not None:
            e["search"] = list(positions[i])
        extra.append(e)
    tell_external(study, problem, X, origin=origin, extra=extra, evaluation=ev)
    return ev, extra, eval_s


def stored_search_records(study: optuna.Study):
    """(all trials, [(record, objectives, constraints)] of the COMPLETE trials a toolkit
    search stored with their unit-box point ``u``), read once."""
    trials = with_retries(lambda: study.get_trials(deepcopy=False), "read the trials")
    found = []
    for t in trials:
        rec = t.user_attrs.get(RECORD_ATTR) or {}
        if t.state == optuna.trial.TrialState.COMPLETE and "u" in rec:
            found.append((rec, list(rec["objectives"]), constraints_of(t)))
    return trials, found
