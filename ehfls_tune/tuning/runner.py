"""Run a study file end to end: open storage, search in batches, write results/<study>/."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .problem import TuningProblem
from .results import write_results
from .spec import ComparisonSpec, StudySpec, load_study_file
from .study import default_storage, open_study, run_batches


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
              progress: bool = True) -> StudyRun:
    """Run (or resume) the study in ``path`` up to its total trial count and write results.

    A comparison study runs one sub-study per controller (results/<name>/<controller>/)
    and writes ``comparison.csv`` / ``comparison.md`` beside them; the returned
    :class:`StudyRun` then carries the sub-runs in ``info["runs"]``.
    """
    spec, base = load_study_file(path)
    if isinstance(spec, ComparisonSpec):
        return _run_comparison(spec, base, n_trials=n_trials, storage=storage, study_name=study_name,
                               results_root=results_root, progress=progress)
    return _run_single(spec, base, n_trials=n_trials, storage=storage, study_name=study_name,
                       out=Path(results_root) / (study_name or spec.name), progress=progress)


def _run_single(spec: StudySpec, base: Path, *, n_trials, storage, study_name, out: Path,
                progress: bool) -> StudyRun:
    name = study_name or spec.name
    out.mkdir(parents=True, exist_ok=True)
    url = storage or spec.storage or default_storage(out)
    problem = TuningProblem(spec, base)
    study = open_study(spec, url, name)
    total = n_trials if n_trials is not None else spec.optimizer.n_trials
    rep = run_batches(problem, study, total, progress=progress)
    info = write_results(study, problem, out, name, url)
    return StudyRun(spec, name, out, url, info, rep.n_new, rep.wall_s)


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
