"""SciPy engines: vectorised differential evolution over the batched simulator, and
derivative-free local refinement (Nelder–Mead / Powell) on the exact simulator.

Both work in the study's search coordinates (log10 for log-scaled gains,
:class:`~.search_space.SearchSpace`) and minimise the first objective plus a penalty on
constraint violation, ``f + penalty · Σ max(g, 0) · (1 + |f|)``
(:func:`~.constraints.penalised`, also what Optuna's CMA-ES minimises).
"""

from __future__ import annotations

import time

import numpy as np
from scipy.optimize import differential_evolution, minimize

from ..problem.constraints import penalised as penalised_objective
from ..problem.search_space import SearchSpace
from ..problem.tuning_problem import TuningProblem

#: SearchSpace: re-exported from its former home
__all__ = ["SearchSpace", "penalised", "refine_derivative_free", "run_differential_evolution"]


def penalised(ev, penalty: float) -> np.ndarray:
    """The penalised first objective of an evaluation (:func:`.constraints.penalised`)."""
    return penalised_objective(ev.F[:, 0], ev.G, penalty)


def run_differential_evolution(
    problem: TuningProblem, n_evals: int, *, popsize: int, seed: int, penalty: float, record=None
) -> dict:
    """Vectorised DE: each generation is one simulator call.  ``record(X, ev)`` is called
    with every evaluated batch (e.g. to store trials).  Returns a summary dict."""
    space = problem.space
    d = len(space.names)
    pop_mult = max(1, int(np.ceil(popsize / d)))
    generations = max(1, n_evals // (pop_mult * d) - 1)
    t0 = time.perf_counter()
    count = {"n": 0}

    def f(Z):  # Z: (d, S)
        X = space.to_gains(Z.T)
        ev = problem.evaluate(X)
        count["n"] += len(X)
        if record is not None:
            record(X, ev)
        return penalised(ev, penalty)

    res = differential_evolution(
        f,
        space.scipy_bounds(),
        vectorized=True,
        updating="deferred",
        popsize=pop_mult,
        maxiter=generations,
        seed=seed,
        polish=False,
        tol=0,
    )
    best = space.to_gains(res.x)[0]
    return {
        "method": "differential_evolution",
        "best": dict(zip(space.names, map(float, best))),
        "objective": float(res.fun),
        "generations": int(res.nit),
        "evaluations": count["n"],
        "wall_s": time.perf_counter() - t0,
        "message": str(res.message),
    }


def refine_derivative_free(
    problem: TuningProblem,
    start: dict,
    *,
    method: str = "Nelder-Mead",
    max_evals: int = 300,
    penalty: float = 1e3,
) -> dict:
    """Nelder–Mead or Powell from ``start`` on the exact simulator (one run per call)."""
    space = problem.space
    z0 = space.to_search(np.array([[start[n] for n in space.names]]))[0]
    t0 = time.perf_counter()

    def f(z):
        return float(penalised(problem.evaluate(space.to_gains(z)), penalty)[0])

    f0 = f(z0)
    res = minimize(
        f,
        z0,
        method=method,
        bounds=space.scipy_bounds(),
        options={"maxfev": max_evals, "xatol": 1e-4, "fatol": 1e-6}
        if method == "Nelder-Mead"
        else {"maxfev": max_evals},
    )
    end = space.to_gains(res.x)[0]
    return {
        "method": method,
        "start": dict(start),
        "end": dict(zip(space.names, map(float, end))),
        "objective_start": f0,
        "objective_end": float(res.fun),
        "evaluations": int(res.nfev),
        "wall_s": time.perf_counter() - t0,
        "message": str(res.message),
    }
