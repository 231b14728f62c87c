"""A study storage that an earlier run corrupted: duplicate trial numbers, more trials than the budget.

Before the writer claim (:mod:`.writer_lock`) existed, two ``run`` of one SQLite study at
once could leave ~4000 trial rows for ``n_trials: 2000``, hundreds of them sharing a trial
number (Optuna numbers a trial by counting the rows before it, so two transactions racing
get the same number); on PostgreSQL the numbers stay unique but the budget overshoots.
Optuna's reader shows such a study as if it were sound, so a rerun said "up to date".

:func:`trial_counts` counts with SQL on the ``trials`` table itself (cheap: two aggregate
queries, no trial is loaded); :func:`check_trial_counts` turns a corrupted study into one
:class:`StudyCorrupted` line naming the storage, the study, the counts and the way out.
``run`` / ``worker`` check before they claim or write anything; ``export``, ``report`` and
``show`` check the folder's own ``study.db`` (:mod:`.evidence`).

The budget of a study is the largest total any run or worker of it asked for (recorded in
the study's system attribute :data:`BUDGET_KEY`; a storage written before it existed
counts against the total of the current run).  The trials counted against it are the
COMPLETE ones minus those of the local phase (``ehfls_local_runs``: they refine, they do not
spend the budget).  ``scipy-de`` evaluates whole generations and may end above a small
budget; its studies are checked for duplicate numbers only.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass

from . import optuna_backend
from .storage import StorageError

__all__ = [
    "BUDGET_KEY",
    "Fetch",
    "StudyCorrupted",
    "TrialCounts",
    "trial_counts",
    "corruption",
    "check_storage_counts",
    "record_budget",
    "delete_corrupted_study",
]

#: study system attribute: the largest trial total any run or worker of the study asked for
BUDGET_KEY = "ehfls_budget"
#: study user attribute of the local phase's runs (:data:`.local.LOCAL_RUNS_ATTR`)
_LOCAL_RUNS = "ehfls_local_runs"
#: trial user attribute of the toolkit's record (:data:`.trial_store.RECORD_ATTR`)
_RECORD = "ehfls"

#: ``fetch(sql, params) -> list of rows``: the same SQL (named ``:params``) runs on a
#: SQLAlchemy connection (``text``) and on a ``sqlite3`` connection
Fetch = Callable[[str, dict], list]


class StudyCorrupted(StorageError):
    """The study's storage holds duplicate trial numbers or more trials than its budget (one line)."""


@dataclass(frozen=True)
class TrialCounts:
    rows: int  # trial rows in the table
    numbers: int  # distinct trial numbers
    complete: int  # COMPLETE rows
    local: int  # of which made by the local phase
    budget: int | None  # recorded budget (None: storage from before it was recorded)
    duplicated: tuple[int, ...]  # the first few numbers stored more than once

    @property
    def searched(self) -> int:
        """COMPLETE trials that spent the budget (the local phase's excluded)."""
        return self.complete - self.local


def _json(value):
    try:
        return json.loads(value) if isinstance(value, str) else None
    except ValueError:
        return None


def _attr(fetch: Fetch, table: str, study_id: int, key: str):
    """A study attribute's value read with SQL (None: absent or not JSON)."""
    rows = fetch(
        f"SELECT value_json FROM {table} WHERE study_id = :sid AND key = :k", {"sid": study_id, "k": key}
    )
    return _json(rows[0][0]) if rows else None


def trial_counts(fetch: Fetch, study_id: int) -> TrialCounts:
    """The trial counts of study ``study_id`` (see :class:`TrialCounts`)."""
    p = {"sid": study_id}
    rows, numbers, complete = fetch(
        "SELECT COUNT(*), COUNT(DISTINCT number), "
        "COALESCE(SUM(CASE WHEN state = 'COMPLETE' THEN 1 ELSE 0 END), 0) "
        "FROM trials WHERE study_id = :sid",
        p,
    )[0]
    dup = ()
    if numbers < rows:
        dup = tuple(
            int(r[0])
            for r in fetch(
                "SELECT number FROM trials WHERE study_id = :sid GROUP BY number "
                "HAVING COUNT(*) > 1 ORDER BY number LIMIT 3",
                p,
            )
        )
    local = _attr(fetch, "study_user_attributes", study_id, _LOCAL_RUNS)
    (marked,) = fetch(  # local trials carry their start trial in their record
        "SELECT COUNT(*) FROM trials t JOIN trial_user_attributes a ON a.trial_id = t.trial_id "
        "WHERE t.study_id = :sid AND t.state = 'COMPLETE' AND a.key = :k AND a.value_json LIKE :m",
        {**p, "k": _RECORD, "m": '%"local_start_trial"%'},
    )[0]
    budget = _attr(fetch, "study_system_attributes", study_id, BUDGET_KEY)
    return TrialCounts(
        int(rows),
        int(numbers),
        int(complete),
        max(len(local) if isinstance(local, list) else 0, int(marked)),
        budget if isinstance(budget, int) and not isinstance(budget, bool) else None,
        dup,
    )


def corruption(counts: TrialCounts, total: int | None, check_budget: bool = True) -> str | None:
    """What is wrong with a study of these counts (None: nothing); ``total``: the trial
    total of the current run (None: only a recorded budget counts)."""
    if counts.numbers < counts.rows:
        n_dup = counts.rows - counts.numbers
        eg = ", ".join(map(str, counts.duplicated))
        return (
            f"holds {counts.rows} trial rows but only {counts.numbers} trial numbers ({n_dup} rows "
            f"repeat a number, e.g. {eg}) — written by two runs at once"
        )
    limits = [b for b in (counts.budget, total) if b is not None]
    if check_budget and limits and counts.searched > max(limits):
        return (
            f"holds {counts.searched} complete trials for a budget of {max(limits)} "
            "(n_trials) — written by two runs at once"
        )
    return None


def _sqlalchemy_fetch(conn) -> Fetch:
    from sqlalchemy import text

    return lambda sql, params: list(conn.execute(text(sql), params))


def check_storage_counts(
    url: str, study_name: str, total: int, *, check_budget: bool = True, command: str = "run"
) -> None:
    """``run`` / ``worker``: refuse a study of ``url`` that :func:`corruption` finds corrupted
    (:class:`StudyCorrupted`, nothing written); a missing storage or study passes."""
    from .storage import make_storage, missing_sqlite_file, safe_url, with_retries

    if missing_sqlite_file(url):
        return
    storage = make_storage(url)

    def read():
        with storage.engine.connect() as c:
            fetch = _sqlalchemy_fetch(c)
            row = fetch("SELECT study_id FROM studies WHERE study_name = :n", {"n": study_name})
            return trial_counts(fetch, int(row[0][0])) if row else None

    counts = with_retries(read, "count the stored trials", retries=0)
    if counts is None:
        return
    what = corruption(counts, total, check_budget)
    if what:
        raise StudyCorrupted(
            f"storage {safe_url(url)}: study {study_name!r} {what}; refused, nothing changed — "
            + (
                "rerun with --overwrite to delete the study and start it again"
                if command == "run"
                else "delete it and start it again with `ehfls-tune run STUDY.yaml --storage URL --overwrite`"
            )
            + ", or use --study-name NEW"
            + (
                "; if an earlier run asked for more with --n-trials, pass that --n-trials"
                if counts.numbers == counts.rows
                else ""
            )
        )


def record_budget(study, total: int) -> None:
    """Remember the largest total asked of the study (call while holding its claim, after a
    study rebuilt from its folder's trials.csv was seeded: those trials count as asked for)."""
    from optuna.trial import TrialState

    from .storage import with_retries

    trials = with_retries(
        lambda: study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)), "read the trials"
    )
    runs = study.user_attrs.get(_LOCAL_RUNS)
    marked = sum(
        isinstance(t.user_attrs.get(_RECORD), dict) and "local_start_trial" in t.user_attrs[_RECORD]
        for t in trials
    )
    searched = len(trials) - max(len(runs) if isinstance(runs, list) else 0, marked)
    want = max(int(total), searched)
    old = with_retries(
        lambda: optuna_backend.storage(study).get_study_system_attrs(optuna_backend.study_id(study)),
        "read the budget",
    ).get(BUDGET_KEY)
    if not isinstance(old, int) or isinstance(old, bool) or want > old:
        with_retries(
            lambda: optuna_backend.storage(study).set_study_system_attr(
                optuna_backend.study_id(study), BUDGET_KEY, want
            ),
            "record the budget",
        )


def delete_corrupted_study(url: str, study_name: str) -> None:
    """``run --overwrite`` on a corrupted study: delete it (unless a live run holds it) so the
    run starts it again."""
    import optuna

    from .storage import make_storage
    from .writer_lock import EXCLUSIVE, StudyLock

    storage = make_storage(url)
    study = optuna.load_study(study_name=study_name, storage=storage)
    from .storage import safe_url

    StudyLock(study, EXCLUSIVE, "run --overwrite", safe_url(url)).acquire().release()  # StudyBusy if held
    optuna.delete_study(study_name=study_name, storage=storage)
