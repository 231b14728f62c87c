"""The study's Optuna sampler, seeded so that workers and resumed runs never replay a stream."""

from __future__ import annotations

import numpy as np
import optuna

from ..spec.study_file import StudySpec

__all__ = ["sampler_seed", "make_sampler"]


def sampler_seed(seed: int, rank: int = 0, n_existing: int = 0) -> int:
    """The study seed itself for a fresh single run; otherwise a 32-bit seed derived from
    (seed, rank, n_existing) by numpy's SeedSequence: always in [0, 2**32)."""
    if rank == 0 and n_existing == 0:
        return int(seed) % 2**32
    return int(np.random.SeedSequence([int(seed), int(rank), int(n_existing)]).generate_state(1)[0])


def make_sampler(spec: StudySpec, rank: int = 0, n_existing: int = 0) -> optuna.samplers.BaseSampler:
    """The study's sampler.  Its seed is the study seed shifted by the worker ``rank`` and by
    the number of trials already stored, so that parallel workers and resumed runs never
    replay an earlier random stream (reproducible: it depends only on seed, rank, history)."""
    o = spec.optimizer
    seed = sampler_seed(o.seed, rank, n_existing)
    startup = o.n_startup_trials if o.n_startup_trials is not None else max(10, o.batch_size)
    if o.sampler in ("tpe", "motpe"):
        return optuna.samplers.TPESampler(
            seed=seed, n_startup_trials=startup, multivariate=True, constant_liar=True
        )
    if o.sampler == "optuna-nsga2":  # `nsga2` is the toolkit's own (tuning/search/nsga2_search.py)
        return optuna.samplers.NSGAIISampler(seed=seed, population_size=max(o.batch_size, 4))
    if o.sampler == "cmaes":
        return optuna.samplers.CmaEsSampler(
            seed=seed, n_startup_trials=0, popsize=max(o.batch_size, 4), warn_independent_sampling=False
        )
    return optuna.samplers.RandomSampler(seed=seed)
