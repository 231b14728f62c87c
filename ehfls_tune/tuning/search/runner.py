"""The search side of running a study: workers joining a shared storage, local worker
processes, storage checks.  Running a study file end to end (and writing its results
folder) is ``app/run.py``."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

from ...errors import ComputeFailure
from ..problem.tuning_problem import TuningProblem
from ..search_registry import Search
from ..spec.checks import check_run_size
from ..spec.names import check_study_name
from ..spec.study_file import ComparisonSpec, load_study_file
from ..store.budget import n_complete
from ..store.integrity import check_storage_counts, record_budget
from ..store.ownership import folder_state
from ..store.quiet import quiet_optuna
from ..store.storage import check_storage_url
from ..store.writer_lock import lock_mode, release_study
from .ask_tell import run_batches
from .searches import search_of
from .study import open_study

__all__ = [
    "WorkerError",
    "stored_trials",
    "up_to_date",
    "refuse_one_process",
    "check_concurrent_storage",
    "run_local_workers",
    "run_worker",
]


class WorkerError(ComputeFailure):
    """Workers could not be started or did not finish."""


def stored_trials(url: str, study_name: str) -> list | None:
    """The trials of ``study_name`` in ``url`` without creating anything (None: no such study)."""
    from ..store.storage import make_storage, missing_sqlite_file, with_retries

    if missing_sqlite_file(url):
        return None

    st = make_storage(url)
    try:
        sid = with_retries(lambda: st.get_study_id_from_name(study_name), "open the study", retries=0)
    except KeyError:
        return None
    return with_retries(lambda: st.get_all_trials(sid, deepcopy=False), "read the trials", retries=0)


def up_to_date(out: Path, name: str, problem_hash: str, study) -> bool:
    """The folder already holds this study's results for exactly the stored trials."""
    state = folder_state(out)
    return (
        state.study_name == name
        and state.problem_hash == problem_hash
        and state.n_trials == len(study.get_trials(deepcopy=False))
        and all((out / f).is_file() for f in ("summary.md", "convergence.png"))
    )


def refuse_one_process(search: Search, where: str) -> None:
    """``where: why`` as a :class:`WorkerError` when ``search`` runs in one process only
    (``Search.multi_process``): ``run --workers`` and ``worker`` share a study between processes."""
    if not search.multi_process:
        raise WorkerError(f"{where}: {search.one_process}")


def check_concurrent_storage(url: str, workers: int) -> None:
    """Several workers need a server database: SQLite is refused (one writer at a time)."""
    if workers > 1 and url.startswith("sqlite"):
        raise WorkerError(
            f"--workers {workers} on SQLite ({url}) is refused: SQLite allows one writer at a "
            "time; use --storage postgresql://USER@HOST/DB (docs/distributed.md)"
        )


def run_local_workers(
    study_file, url: str, study_name: str, total: int, workers: int, quiet: bool = True, study=None
) -> None:
    """Start ``workers`` worker processes on ``url`` and wait for them; unless ``quiet``,
    one progress bar over all workers (complete trials read from ``study``'s storage)."""
    check_concurrent_storage(url, workers)
    if study_file is None:
        raise WorkerError("local workers need the study file")
    cmd = [
        sys.executable,
        "-m",
        "ehfls_tune.cli",
        "worker",
        str(study_file),
        "--storage",
        url,
        "--study-name",
        study_name,
        "--n-trials",
        str(total),
        "--quiet",
    ]
    procs = [subprocess.Popen(cmd + ["--rank", str(i)]) for i in range(workers)]
    try:
        if not quiet and study is not None:
            _workers_progress(procs, study, study_name, total, workers)
        codes = [p.wait() for p in procs]
    except KeyboardInterrupt:
        for p in procs:
            p.send_signal(signal.SIGINT)
        codes = [p.wait() for p in procs]
    bad = [c for c in codes if c != 0]
    if bad:
        raise WorkerError(
            f"{len(bad)} of {workers} workers exited with status {bad}; the study is intact — rerun to continue"
        )


def _workers_progress(procs, study, study_name: str, total: int, workers: int, poll_s: float = 1.0) -> None:
    """One progress bar over every worker until they all exit: complete trials in the storage."""
    from ...sim.engine import needs_compiling
    from ..store.storage import with_retries
    from .progress import SearchProgress

    done0 = with_retries(lambda: n_complete(study), "read the trials")
    todo = max(total - done0, 0)
    with SearchProgress(todo, f"{study_name} ({workers} workers)", compiling=needs_compiling()) as bar:
        done = 0
        while any(p.poll() is None for p in procs):
            time.sleep(poll_s)
            now = min(with_retries(lambda: n_complete(study), "read the trials") - done0, todo)
            if now > done:
                bar.update(now - done)
                done = now


@quiet_optuna()
def run_worker(
    path: str | Path,
    *,
    storage: str,
    study_name: str | None = None,
    n_trials: int | None = None,
    rank: int = 0,
    progress: bool = False,
):
    """Join the study on ``storage`` and evaluate batches until its total is reached."""
    if study_name is not None:
        check_study_name(study_name, "--study-name")
    spec, base = load_study_file(path)
    try:
        check_run_size(spec, path)  # before any scenario array is allocated
    except ValueError as exc:
        raise WorkerError(str(exc)) from None
    if isinstance(spec, ComparisonSpec):
        raise WorkerError(f"{path}: comparison studies run with `ehfls-tune run`, not workers")
    refuse_one_process(search_of(spec), str(path))
    check_study_name(study_name or spec.name, "--study-name")
    check_storage_url(storage)
    total = n_trials if n_trials is not None else spec.optimizer.n_trials
    # a study corrupted earlier (duplicate numbers, over its budget): refused before any write
    check_storage_counts(storage, study_name or spec.name, total, command="worker")
    problem = TuningProblem(spec, base)
    # workers share a server database; on SQLite a worker is the one writer of its study
    mode = lock_mode(storage, shared=True)
    study = open_study(spec, storage, study_name or spec.name, rank=rank, lock=mode, command=f"worker {rank}")
    try:
        record_budget(study, total)
        return run_batches(problem, study, total, progress=progress)
    finally:
        release_study(study)
