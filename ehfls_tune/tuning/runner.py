"""Run a study file end to end: open storage, search in batches, write results/<study>/."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .problem import TuningProblem
from .results import write_results
from .spec import StudySpec, load_study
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
    """Run (or resume) the study in ``path`` up to its total trial count and write results."""
    spec, base = load_study(path)
    name = study_name or spec.name
    out = Path(results_root) / name
    out.mkdir(parents=True, exist_ok=True)
    url = storage or spec.storage or default_storage(out)
    problem = TuningProblem(spec, base)
    study = open_study(spec, url, name)
    total = n_trials if n_trials is not None else spec.optimizer.n_trials
    rep = run_batches(problem, study, total, progress=progress)
    info = write_results(study, problem, out, name, url)
    return StudyRun(spec, name, out, url, info, rep.n_new, rep.wall_s)
