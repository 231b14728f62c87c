"""Run a study file end to end: open storage, search in batches, write results/<study>/."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from .problem import TuningProblem
from .results import write_results
from .spec import ComparisonSpec, StudySpec, load_study_file
from .study import default_storage, n_complete, open_study, run_batches


@dataclass
class StudyRun:
    spec: StudySpec
    study_name: str
    results_dir: Path
    storage: str
    info: dict
    n_new: int
    wall_s: float


def run_study(path: str | Path, *, n_trials: int | None = None, storage: str | None = None,
              study_name: str | None = None, results_root: str | Path = "results",
              progress: bool = True, workers: int = 1) -> StudyRun:
    """Run (or resume) the study in ``path`` up to its total trial count and write results.

    A comparison study runs one sub-study per controller (results/<name>/<controller>/)
    and writes ``comparison.csv`` / ``comparison.md`` beside them; the returned
    :class:`StudyRun` then carries the sub-runs in ``info["runs"]``.
    """
    spec, base = load_study_file(path)
    if isinstance(spec, ComparisonSpec):
        if workers > 1:
            raise WorkerError("--workers applies to single-controller studies")
        return _run_comparison(spec, base, n_trials=n_trials, storage=storage, study_name=study_name,
                               results_root=results_root, progress=progress)
    out = Path(results_root) / (study_name or spec.name)
    check_concurrent_storage(storage or spec.storage or default_storage(out), workers)
    if workers > 1 and spec.optimizer.type == "scipy-de":
        raise WorkerError("--workers needs an Optuna optimizer; scipy-de runs in one process")
    if workers > 1 and spec.optimizer.sampler == "ipop-cmaes":
        raise WorkerError(f"{path}: --workers needs an Optuna sampler (e.g. optimizer.sampler: tpe); "
                          "ipop-cmaes runs in one process")
    return _run_single(spec, base, n_trials=n_trials, storage=storage, study_name=study_name,
                       out=out, progress=progress, workers=workers, study_file=path)


class WorkerError(RuntimeError):
    """Workers could not be started or did not finish."""


def _run_single(spec: StudySpec, base: Path, *, n_trials, storage, study_name, out: Path,
                progress: bool, workers: int = 1, study_file: str | Path | None = None) -> StudyRun:
    name = study_name or spec.name
    out.mkdir(parents=True, exist_ok=True)
    url = storage or spec.storage or default_storage(out)
    problem = TuningProblem(spec, base)
    study = open_study(spec, url, name)
    total = n_trials if n_trials is not None else spec.optimizer.n_trials
    t0 = time.perf_counter()
    n0 = n_complete(study)
    if spec.optimizer.type == "scipy-de":
        from .local import run_scipy_de
        run_scipy_de(problem, study, total, out)
    elif workers > 1:
        run_local_workers(study_file, url, name, total, workers, quiet=not progress)
    elif spec.optimizer.sampler == "ipop-cmaes":
        from .cmaes_search import run_cma_search
        if run_cma_search(problem, study, total, progress=progress)["interrupted"]:
            info = write_results(study, problem, out, name, url)
            return StudyRun(spec, name, out, url, info, n_complete(study) - n0, time.perf_counter() - t0)
    else:
        rep = run_batches(problem, study, total, progress=progress)
        if rep.interrupted:       # SIGINT: keep what is done, skip the local phase
            info = write_results(study, problem, out, name, url)
            return StudyRun(spec, name, out, url, info, rep.n_new, rep.wall_s)
    if spec.optimizer.local is not None:
        from .local import run_local_phase
        run_local_phase(problem, study, out)
    n_new, wall = n_complete(study) - n0, time.perf_counter() - t0
    info = write_results(study, problem, out, name, url)
    return StudyRun(spec, name, out, url, info, n_new, wall)


def check_concurrent_storage(url: str, workers: int) -> None:
    """Several workers need a server database: SQLite is refused (one writer at a time)."""
    if workers > 1 and url.startswith("sqlite"):
        raise WorkerError(f"--workers {workers} on SQLite ({url}) is refused: SQLite allows one writer at a "
                          "time; use --storage postgresql://USER@HOST/DB (docs/distributed.md)")


def run_local_workers(study_file, url: str, study_name: str, total: int, workers: int,
                      quiet: bool = True) -> None:
    """Start ``workers`` worker processes on ``url`` and wait for them."""
    check_concurrent_storage(url, workers)
    if study_file is None:
        raise WorkerError("local workers need the study file")
    cmd = [sys.executable, "-m", "ehfls_tune.cli", "worker", str(study_file), "--storage", url,
           "--study-name", study_name, "--n-trials", str(total), "--quiet"]
    procs = [subprocess.Popen(cmd + ["--rank", str(i)]) for i in range(workers)]
    try:
        codes = [p.wait() for p in procs]
    except KeyboardInterrupt:
        for p in procs:
            p.send_signal(signal.SIGINT)
        codes = [p.wait() for p in procs]
    bad = [c for c in codes if c != 0]
    if bad:
        raise WorkerError(f"{len(bad)} of {workers} workers exited with status {bad}; the study is intact — rerun to continue")


def run_worker(path: str | Path, *, storage: str, study_name: str | None = None, n_trials: int | None = None,
               rank: int = 0, progress: bool = False):
    """Join the study on ``storage`` and evaluate batches until its total is reached."""
    spec, base = load_study_file(path)
    if isinstance(spec, ComparisonSpec):
        raise WorkerError(f"{path}: comparison studies run with `ehfls-tune run`, not workers")
    if spec.optimizer.type == "scipy-de":
        raise WorkerError(f"{path}: optimizer.type scipy-de runs in one process (`ehfls-tune run`); "
                          "workers drive Optuna samplers")
    if spec.optimizer.sampler == "ipop-cmaes":
        raise WorkerError(f"{path}: optimizer.sampler ipop-cmaes (the single-objective default) runs in one "
                          "process (`ehfls-tune run`); for workers name an Optuna sampler, e.g. sampler: tpe")
    problem = TuningProblem(spec, base)
    study = open_study(spec, storage, study_name or spec.name, rank=rank)
    total = n_trials if n_trials is not None else spec.optimizer.n_trials
    return run_batches(problem, study, total, progress=progress)


def _run_comparison(spec: ComparisonSpec, base: Path, *, n_trials, storage, study_name, results_root,
                    progress: bool) -> StudyRun:
    from .comparison import write_comparison

    name = study_name or spec.name
    root = Path(results_root) / name
    runs = []
    for sub in spec.studies():
        ctrl = sub.controller
        runs.append(_run_single(sub, base, n_trials=n_trials, storage=storage,
                                study_name=f"{name}-{ctrl}", out=root / ctrl, progress=progress))
    table = write_comparison(spec, base, runs, root)
    info = {"n_complete": sum(r.info["n_complete"] for r in runs),
            "n_feasible": sum(r.info["n_feasible"] for r in runs),
            "best_trial": {r.spec.controller: r.info["best_trial"] for r in runs},
            "runs": runs, "table": table}
    return StudyRun(spec, name, root, runs[0].storage, info, sum(r.n_new for r in runs),
                    sum(r.wall_s for r in runs))
