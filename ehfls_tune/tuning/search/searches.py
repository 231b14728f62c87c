"""The built-in searches, registered (:mod:`ehfls_tune.tuning.search_registry`): the default
ipop-cmaes and nsga2 (one process each), the Optuna samplers (batched ask/tell, shared by
``run --workers`` and ``worker`` processes) and SciPy's differential evolution.

Importing this module registers them; :func:`search_of` is the search a study runs.  A
hybrid study's local phase (``optimizer.local``: ipopt, nelder-mead, powell) runs after the
search of its ``global`` sampler (``tuning/search/local.py``).
"""

from __future__ import annotations

from pathlib import Path

import optuna

from ..problem.tuning_problem import TuningProblem
from ..search_registry import Search, SearchOutcome, get_search, register_search, search_name
from .ask_tell import run_batches

__all__ = ["BUILT_IN", "search_of"]


def _ipop_cmaes(
    problem: TuningProblem, study: optuna.Study, n_trials: int, *, progress: bool, warm_start, out: Path
) -> SearchOutcome:
    from .cmaes_search import run_cma_search  # imported when it runs (the cmaes package)

    summary = run_cma_search(problem, study, n_trials, progress=progress, warm_start=warm_start)
    return SearchOutcome(interrupted=summary["interrupted"])


def _nsga2(
    problem: TuningProblem, study: optuna.Study, n_trials: int, *, progress: bool, warm_start, out: Path
) -> SearchOutcome:
    from .nsga2_search import run_nsga2_search

    summary = run_nsga2_search(problem, study, n_trials, progress=progress)
    return SearchOutcome(interrupted=summary["interrupted"])


def _optuna_batches(
    problem: TuningProblem, study: optuna.Study, n_trials: int, *, progress: bool, warm_start, out: Path
) -> SearchOutcome:
    """The study's Optuna sampler (``tuning/search/samplers.py``) in batches of ask/evaluate/tell."""
    rep = run_batches(problem, study, n_trials, progress=progress)
    return SearchOutcome(interrupted=rep.interrupted, n_new=rep.n_new)


def _scipy_de(
    problem: TuningProblem, study: optuna.Study, n_trials: int, *, progress: bool, warm_start, out: Path
) -> SearchOutcome:
    from .local import run_scipy_de

    run_scipy_de(problem, study, n_trials, out)
    return SearchOutcome()


def _one_process(name: str, kind: str, alternative: str) -> str:
    return (
        f"optimizer.sampler {name} runs in one process (`ehfls-tune run`; the {kind}-objective "
        f"default); for workers name an Optuna sampler, e.g. sampler: {alternative}"
    )


#: the built-in searches, in the order of the study files' ``optimizer.sampler`` values
BUILT_IN: tuple[Search, ...] = (
    Search(
        "ipop-cmaes",
        _ipop_cmaes,
        one_process=_one_process("ipop-cmaes", "single", "tpe"),
        summary=lambda o: (
            f"ipop-cmaes (CMA-ES ranked feasible first, IPOP restarts, polish: feasible-direction walk and "
            f"Nelder–Mead), seed {o.seed}"
        ),
    ),
    Search("tpe", _optuna_batches, multi_process=True, multi_objective=True),
    Search("motpe", _optuna_batches, multi_process=True, multi_objective=True),
    Search(
        "cmaes",
        _optuna_batches,
        multi_process=True,
        summary=lambda o: (
            f"cmaes, batch {o.batch_size}, seed {o.seed} — CMA-ES cannot take constraints: it minimised "
            f"f + {o.penalty:g}·Σmax(g, 0)·(1 + |f|); the values below are unpenalised"
        ),
    ),
    Search(
        "nsga2",
        _nsga2,
        multi_objective=True,
        one_process=_one_process("nsga2", "multi", "optuna-nsga2 or motpe"),
        summary=lambda o: (
            f"nsga2 (NSGA-II, constrained domination, population {o.batch_size}), seed {o.seed}"
        ),
    ),
    Search("optuna-nsga2", _optuna_batches, multi_process=True, multi_objective=True),
    Search("random", _optuna_batches, multi_process=True, multi_objective=True),
    Search(
        "scipy-de",
        _scipy_de,
        keeps_budget=False,  # whole generations: the last one may pass the budget
        one_process="optimizer.type scipy-de runs in one process (`ehfls-tune run`); workers drive Optuna samplers",
    ),
)

for _search in BUILT_IN:
    register_search(_search)


def search_of(spec) -> Search:
    """The registered search the study ``spec`` runs (its ``optimizer`` section)."""
    return get_search(search_name(spec.optimizer))
