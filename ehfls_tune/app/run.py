"""Run a study file end to end: open storage, search in batches (``tuning/``), write
results/<study>/ (``results_writer.py``) — and, for a comparison study, one sub-study per
controller and the comparison tables (``comparison.py``)."""

from __future__ import annotations

import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from ..errors import Interrupted
from ..safe_io import written_together
from ..tuning.problem.tuning_problem import TuningProblem
from ..tuning.results.evidence import check_before_seeding
from ..tuning.results.folder import folder_summary
from ..tuning.search.interrupt import Abandoned
from ..tuning.search.runner import (
    WorkerError,
    check_concurrent_storage,
    refuse_one_process,
    run_local_workers,
    stored_trials,
    up_to_date,
)
from ..tuning.search.searches import search_of
from ..tuning.search.study import open_study
from ..tuning.search_registry import SearchOutcome
from ..tuning.spec.checks import check_run_size
from ..tuning.spec.names import FolderError, check_study_name, results_path
from ..tuning.spec.study_file import ComparisonSpec, StudyError, StudySpec, load_study_file
from ..tuning.store.budget import n_complete
from ..tuning.store.integrity import (
    StudyCorrupted,
    check_storage_counts,
    delete_corrupted_study,
    record_budget,
)
from ..tuning.store.ownership import check_folder_owner
from ..tuning.store.quiet import quiet_optuna
from ..tuning.store.seed import seed_storage_from_folder
from ..tuning.store.storage import check_storage_url, default_storage, safe_url
from ..tuning.store.writer_lock import lock_mode, release_study
from .results_writer import write_results
from .warm_start import load_warm_start

__all__ = ["StudyRun", "ResultsInterrupted", "run_study", "best_line", "run_summary"]


@dataclass
class StudyRun:
    spec: StudySpec
    study_name: str
    results_dir: Path
    storage: str
    info: dict
    n_new: int
    wall_s: float
    interrupted: bool = False
    up_to_date: bool = False  # nothing new: the folder already held exactly these results


class ResultsInterrupted(Interrupted):
    """SIGINT/SIGTERM while ``run`` wrote its results folder: the search's trials are in the
    storage; the folder is either complete (``committed``) or exactly as it was."""

    def __init__(self, study_name: str, out: Path, n_complete: int, committed: bool):
        super().__init__(study_name)
        self.study_name, self.out, self.n_complete, self.committed = study_name, out, n_complete, committed


def _write_folder(study, problem, out: Path, name: str, url: str) -> dict:
    """write_results with every file renamed into place together (safe_io.written_together):
    an interrupt leaves the folder complete or as it was, never half old, half new."""
    group = None
    try:
        with written_together() as group:
            return write_results(study, problem, out, name, url)
    except Abandoned:
        raise
    except KeyboardInterrupt:
        try:
            done = n_complete(study)
        except Exception:  # noqa: BLE001 - the message does without the count
            done = -1
        raise ResultsInterrupted(name, out, done, bool(group is not None and group.committed)) from None


@quiet_optuna()
def run_study(
    path: str | Path,
    *,
    n_trials: int | None = None,
    storage: str | None = None,
    study_name: str | None = None,
    results_root: str | Path = "results",
    progress: bool = True,
    workers: int = 1,
    overwrite: bool = False,
    cluster: str | None = None,
) -> StudyRun:
    """Run (or resume) the study in ``path`` up to its total trial count and write results.

    A comparison study runs one sub-study per controller (results/<name>/<controller>/)
    and writes ``comparison.csv`` / ``comparison.md`` beside them; the returned
    :class:`StudyRun` then carries the sub-runs in ``info["runs"]``.

    ``cluster``: a Dask scheduler address (``tcp://host:8786``) or ``local:N`` (a
    LocalCluster of N worker processes): every batch is evaluated there, the search stays
    in this process (``tuning/problem/cluster.py``, docs/distributed.md); same trials as without it.
    """
    if study_name is not None:
        check_study_name(study_name, "--study-name")
    if cluster is not None:
        from ..tuning.problem.cluster import check_cluster_address

        check_cluster_address(cluster)
        if workers > 1:
            raise WorkerError(
                "--cluster and --workers exclude each other: --cluster spreads this process's batches "
                "over Dask workers, --workers starts Optuna workers on a shared storage (docs/distributed.md)"
            )
    spec, base = load_study_file(path)
    try:
        check_run_size(spec, path, workers)  # before any scenario array is allocated
    except ValueError as exc:
        raise StudyError(str(exc)) from None
    if cluster is None:
        return _run_study_file(
            path, spec, base, n_trials, storage, study_name, results_root, progress, workers, overwrite, None
        )
    from ..tuning.problem.cluster import Cluster

    with Cluster(cluster) as session:  # says what the workers did, also with --quiet
        return _run_study_file(
            path,
            spec,
            base,
            n_trials,
            storage,
            study_name,
            results_root,
            progress,
            workers,
            overwrite,
            session,
        )


def _run_study_file(
    path, spec, base, n_trials, storage, study_name, results_root, progress, workers, overwrite, session
) -> StudyRun:
    """:func:`run_study` after its checks, with the cluster ``session`` (or None) open."""
    if isinstance(spec, ComparisonSpec):
        if workers > 1:
            raise WorkerError("--workers applies to single-controller studies")
        return _run_comparison(
            spec,
            base,
            n_trials=n_trials,
            storage=storage,
            study_name=study_name,
            results_root=results_root,
            progress=progress,
            overwrite=overwrite,
            session=session,
        )
    out = results_path(results_root, study_name or spec.name)
    check_concurrent_storage(storage or spec.storage or default_storage(out), workers)
    if workers > 1:
        refuse_one_process(search_of(spec), f"{path}: --workers")
    return _run_single(
        spec,
        base,
        n_trials=n_trials,
        storage=storage,
        study_name=study_name,
        out=out,
        progress=progress,
        workers=workers,
        study_file=path,
        overwrite=overwrite,
        session=session,
    )


def _run_single(
    spec: StudySpec,
    base: Path,
    *,
    n_trials,
    storage,
    study_name,
    out: Path,
    progress: bool,
    workers: int = 1,
    study_file: str | Path | None = None,
    overwrite: bool = False,
    session=None,
) -> StudyRun:
    name = study_name or spec.name
    check_study_name(name, "--study-name")
    if storage is not None or spec.storage:
        check_storage_url(storage if storage is not None else spec.storage)  # before creating anything
    warm_start = load_warm_start(spec, base, study_file)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FolderError(f"cannot create the results folder {str(out)!r}: {exc.strerror or exc}") from None
    url = storage if storage is not None else spec.storage or default_storage(out)
    check_storage_url(url)
    total = n_trials if n_trials is not None else spec.optimizer.n_trials
    try:  # a study corrupted by two runs at once before the writer claim (tuning/store/integrity.py)
        check_storage_counts(url, name, total, check_budget=search_of(spec).keeps_budget)
    except StudyCorrupted:
        if not overwrite:
            raise
        delete_corrupted_study(url, name)  # --overwrite: start the study again
    stored = stored_trials(url, name)
    state = check_folder_owner(out, name, spec.problem_hash(base), stored, url, overwrite, spec=spec)
    problem = TuningProblem(spec, base)
    if not overwrite and state.n_trials > 0 and not stored:
        check_before_seeding(out, problem)  # an edited trials.csv is not imported as evidence
    with _attached(session, problem):  # workers checked and warmed up before the study is opened
        return _open_and_search(
            spec,
            base,
            problem,
            url,
            name,
            state,
            out,
            n_trials,
            progress,
            workers,
            study_file,
            overwrite,
            warm_start,
        )


@contextmanager
def _attached(session, problem: TuningProblem):
    """``problem``'s batches on the cluster ``session`` while the block runs (None: here)."""
    if session is None:
        yield
        return
    session.attach(problem)
    try:
        yield
    finally:
        session.detach(problem)


def _open_and_search(
    spec, base, problem, url, name, state, out, n_trials, progress, workers, study_file, overwrite, warm_start
) -> StudyRun:
    # one writer per study: a plain run holds it alone, local workers share it (tuning/store/writer_lock.py)
    # … and with a local phase a second `run --workers` parent is refused: it runs once per study
    study = open_study(
        spec,
        url,
        name,
        lock=lock_mode(url, shared=workers > 1),
        command="run",
        unique=workers > 1 and spec.optimizer.local is not None,
    )
    try:
        return _search_and_write(
            spec,
            base,
            problem,
            study,
            n_trials,
            url,
            name,
            state,
            out,
            progress,
            workers,
            study_file,
            overwrite,
            warm_start,
        )
    finally:
        release_study(study)


def _search_and_write(
    spec,
    base,
    problem,
    study,
    n_trials,
    url,
    name,
    state,
    out,
    progress,
    workers,
    study_file,
    overwrite,
    warm_start,
) -> StudyRun:
    if not overwrite and state.n_trials > 0 and not study.get_trials(deepcopy=False):
        n = seed_storage_from_folder(study, out, problem)
        print(
            f"{out}: no storage held its trials; rebuilt study {name!r} in {safe_url(url)} from "
            f"{out / 'trials.csv'} ({n} trials)",
            file=sys.stderr,
        )
    total = n_trials if n_trials is not None else spec.optimizer.n_trials
    record_budget(study, total)
    t0 = time.perf_counter()
    n0 = n_complete(study)
    if workers > 1:  # the study's Optuna sampler in worker processes (checked: multi_process)
        run_local_workers(study_file, url, name, total, workers, quiet=not progress, study=study)
        outcome = SearchOutcome()
    else:
        outcome = search_of(spec).run(
            problem, study, total, progress=progress, warm_start=warm_start, out=out
        )
    if outcome.interrupted:  # SIGINT: keep what is done, skip the local phase
        info = _write_folder(study, problem, out, name, url)
        n_new = outcome.n_new if outcome.n_new is not None else n_complete(study) - n0
        return StudyRun(spec, name, out, url, info, n_new, time.perf_counter() - t0, interrupted=True)
    n1 = n_complete(study)
    if spec.optimizer.local is not None:
        from ..tuning.search.local import run_local_phase

        run_local_phase(problem, study, out)
    # trials THIS process made (another run on the same storage may have added its own)
    n_new = (outcome.n_new if outcome.n_new is not None else n1 - n0) + n_complete(study) - n1
    wall = time.perf_counter() - t0
    if not overwrite and n_new == 0 and up_to_date(out, name, spec.problem_hash(base), study):
        info = folder_summary(out, problem.objective_names)
        return StudyRun(spec, name, out, url, info, 0, wall, up_to_date=True)
    info = _write_folder(study, problem, out, name, url)
    return StudyRun(spec, name, out, url, info, n_new, wall)


def _run_comparison(
    spec: ComparisonSpec,
    base: Path,
    *,
    n_trials,
    storage,
    study_name,
    results_root,
    progress: bool,
    overwrite: bool = False,
    session=None,
) -> StudyRun:
    from .comparison import check_comparison_root, write_comparison

    name = study_name or spec.name
    root = results_path(results_root, name)
    check_comparison_root(spec, root, overwrite)  # the output rule, before any sub-study runs
    runs = []
    for sub in spec.studies():
        ctrl = sub.controller
        runs.append(
            _run_single(
                sub,
                base,
                n_trials=n_trials,
                storage=storage,
                study_name=f"{name}-{ctrl}",
                out=root / ctrl,
                progress=progress,
                overwrite=overwrite,
                session=session,
            )
        )
        if runs[-1].interrupted:
            break
    if any(r.interrupted for r in runs):
        return StudyRun(
            spec,
            name,
            root,
            runs[0].storage,
            runs[-1].info,
            sum(r.n_new for r in runs),
            sum(r.wall_s for r in runs),
            interrupted=True,
        )
    table = None
    if all(r.up_to_date for r in runs) and (root / "comparison.csv").is_file():
        from ..api import read_comparison
        from ..rig.export import ExportError

        try:
            table = read_comparison(root / "comparison.csv")  # nothing new: the committed table stands
        except ExportError:
            table = None  # damaged: written anew from the sub-studies
    if table is None:
        table = write_comparison(spec, base, runs, root)
    info = {
        "n_complete": sum(r.info["n_complete"] for r in runs),
        "n_feasible": sum(r.info["n_feasible"] for r in runs),
        "best_trial": {r.spec.controller: r.info["best_trial"] for r in runs},
        "runs": runs,
        "table": table,
    }
    return StudyRun(
        spec, name, root, runs[0].storage, info, sum(r.n_new for r in runs), sum(r.wall_s for r in runs)
    )


def best_line(info: dict, objective_names: list[str]) -> str:
    """``best trial 2973: rmse_mean 10.72 N (feasible, 1758 of 3000 feasible)``."""
    from ..tuning.spec.labels import unit_of

    counts = f"{info['n_feasible']} of {info['n_complete']} feasible"
    if info.get("best_trial") is None or not info.get("best"):
        return f"no feasible trial ({counts})"
    values = ", ".join(
        f"{n} {info['best'][n]:.4g}" + (f" {unit_of(n)}" if unit_of(n) else "") for n in objective_names
    )
    return f"best trial {info['best_trial']}: {values} (feasible, {counts})"


def run_summary(r: StudyRun) -> dict:
    """The JSON-ready summary of a run (``run --json``): study, counts, best trial with units,
    wall time, storage (password hidden), results folder and its files."""
    info = r.info
    names = [o.label for o in r.spec.objectives]
    out = {
        "study": r.study_name,
        "results_dir": str(r.results_dir),
        "storage": safe_url(r.storage),
        "n_new": int(r.n_new),
        "wall_s": float(r.wall_s),
        "n_complete": int(info.get("n_complete", 0)),
        "n_feasible": int(info.get("n_feasible", 0)),
        "interrupted": bool(r.interrupted),
        "up_to_date": bool(r.up_to_date),
        "files": sorted(p.name for p in Path(r.results_dir).iterdir() if p.name != "study.db")
        if Path(r.results_dir).is_dir()
        else [],
    }
    if "runs" in info:  # a comparison: one entry per controller
        out["runs"] = [{"controller": sub.spec.controller, **run_summary(sub)} for sub in info["runs"]]
        out["best_line"] = "; ".join(f"{s['controller']}: {s['best_line']}" for s in out["runs"])
        return out
    from ..tuning.spec.labels import unit_of

    out["objectives"] = {n: unit_of(n) for n in names}
    out["best_trial"] = info.get("best_trial")
    out["best"] = info.get("best")
    out["best_line"] = best_line(info, names)
    out["at_bound"] = dict(info.get("at_bound", {}))  # gain → "low" / "high" (show.gains_at_bound)
    return out
