"""The default single-objective search (``sampler: ipop-cmaes``): CMA-ES ranked
feasible-before-infeasible, IPOP restarts, then a Nelder–Mead polish of the best feasible trial.

* **Ranking.**  A generation is ordered by the key ``(violation > 0, violation, objective)``
  with ``violation = Σ max(g, 0)`` (g ≤ 0 feasible), :func:`feasibility_order`: every
  feasible candidate precedes every infeasible one, whatever the sizes.  CMA-ES only uses
  the order within a generation, so it is told the ranks.
* **Restarts (IPOP).**  A run that stalls — its best key unchanged for ``patience``
  generations, its step size below 1e-6 of the box, or ``cmaes``' own stopping tests —
  restarts from a random mean with twice the population and its own seed.
* **Polish.**  The last :data:`POLISH_SHARE` of the budget runs Nelder–Mead in the unit box
  from the best feasible trial, on the same key (an infeasible point scores
  ``BIG·(1 + violation)``, above every feasible one), its four trial points per iteration in
  one simulator call (:func:`batched_nelder_mead`); rounds restart the simplex at the best
  point, smaller each time a round does not improve.
* **Storage and resume.**  Every evaluation is a COMPLETE trial of the study, written one
  transaction per batch, with ``origin`` ``ipop-cmaes`` / ``nelder-mead`` and its place in
  the search (``search``: restart, generation, member; ``u``: unit-box coordinates).  The
  search state is a function of the seed and the stored trials only: a rerun replays
  stored generations (same seeds, stored values told) and re-evaluates nothing, then
  carries on up to the new ``n_trials``.  One process drives the search, so distributed
  workers are refused (``runner``).

Search coordinates: the unit box, affine in log10 of log-scaled gains
(:meth:`~.search_space.SearchSpace.from_unit`); constraints: the study's constraint
objects' values, ranked by their violation (:func:`~.constraints.violation`).
"""

from __future__ import annotations

import math

import numpy as np
import optuna
from cmaes import CMA

from .constraints import violation
from .interrupt import StopFlag
from .problem import TuningProblem
from .progress import SearchProgress
from .search_space import SearchSpace
from .storage import with_retries
from .trial_store import evaluate_unit_batch, stored_search_records

ORIGIN = "ipop-cmaes"
SEARCH_ATTR = "ehfls_ipop_cmaes"
POLISH_ORIGIN = "nelder-mead"
#: share of the trial budget spent polishing the best feasible trial
POLISH_SHARE = 0.3
#: score of an infeasible point in the polish: above every feasible objective
BIG = 1e30
SIGMA0 = 0.25  # initial step size, share of the unit box
MAX_RESTARTS = 12
#: a restart stalls when its best key improved by less than STALL_RTOL (relative) over
#: PATIENCE + PATIENCE_PER_DIM·d/λ generations
STALL_RTOL = 1e-3
PATIENCE = 8
PATIENCE_PER_DIM = 10
#: the first population fills this many of the simulator's 16-run SIMD blocks per
#: generation (at least CMA-ES' default 4 + ⌊3 ln d⌋); a block costs what one run costs
FIRST_BLOCKS = 3


def feasibility_order(f: np.ndarray, G: np.ndarray) -> np.ndarray:
    """Indices sorting candidates by (violation > 0, violation, f): best first.
    NaN objectives sort last within their group."""
    v = violation(G)
    f = np.where(np.isnan(f), np.inf, np.asarray(f, float))
    return np.lexsort((f, v, v > 0))


def ranks(f: np.ndarray, G: np.ndarray) -> np.ndarray:
    """Rank of each candidate under :func:`feasibility_order` (0 = best)."""
    r = np.empty(len(f), int)
    r[feasibility_order(f, G)] = np.arange(len(f))
    return r


def scalar_key(f: float, g) -> float:
    """One number ordering points like :func:`feasibility_order` (for Nelder–Mead) as long
    as feasible objectives stay below :data:`BIG`."""
    v = float(violation(np.asarray(g, float)[None, :])[0])
    return float(f) if v == 0 else BIG * (1.0 + min(v, 1e12))


def default_population(d: int, n_instances: int = 1, lanes: int = 16, blocks: int = 1) -> int:
    """CMA-ES' default 4 + ⌊3 ln d⌋ raised to fill at least ``blocks`` of the engine's SIMD
    blocks of ``lanes`` runs (``n_instances`` runs per candidate) and whole blocks."""
    lam = max(4 + int(3 * math.log(d)), blocks * lanes // n_instances)
    n_blocks = -(-lam * n_instances // lanes)
    return max(lam, n_blocks * lanes // n_instances)


class _Evaluations:
    """Stored search trials by position, and the writer of new ones."""

    def __init__(
        self, problem: TuningProblem, study: optuna.Study, space: SearchSpace, progress: bool, n_trials: int
    ):
        self.problem, self.study, self.space = problem, study, space
        self.by_position: dict[tuple, tuple[float, list[float], list[float]]] = {}
        self.by_point: dict[tuple, tuple[float, list[float]]] = {}
        self.n_search = self.n_polish = 0
        self.best: tuple | None = None  # (key tuple, u) of the best feasible point
        trials, found = stored_search_records(study)
        self.n_total = sum(t.state == optuna.trial.TrialState.COMPLETE for t in trials)
        for rec, F, G in found:
            self._remember(rec, F[0], G)
        self.bar = SearchProgress.compiled_for(problem, max(n_trials - self.n_total, 0), enabled=progress)

    def _remember(self, rec: dict, f: float, g: list[float]) -> None:
        u = tuple(rec["u"])
        self.by_point[u] = (f, g)
        if rec.get("origin") == POLISH_ORIGIN:
            self.n_polish += 1
        elif "search" in rec:
            self.by_position[tuple(rec["search"])] = (f, g, list(u))
            self.n_search += 1
        if violation(np.array([g]))[0] == 0 and (self.best is None or f < self.best[0]):
            self.best = (f, np.array(u))

    def evaluate(self, U: np.ndarray, origin: str, positions: list[tuple] | None = None) -> None:
        """Evaluate unit-box points in one simulator call and store them as trials."""
        ev, extra, _ = evaluate_unit_batch(self.study, self.problem, U, origin, positions)
        for i in range(len(U)):
            self._remember({**extra[i], "origin": origin}, float(ev.F[i, 0]), [float(v) for v in ev.G[i]])
        self.n_total += len(U)
        best = None if self.best is None else f"best {self.problem.objective_names[0]}={self.best[0]:.4g}"
        self.bar.update(len(U), best)

    def close(self):
        self.bar.close()


def run_cma_search(
    problem: TuningProblem, study: optuna.Study, n_trials: int, *, progress: bool = True
) -> dict:
    """Run (or resume) the search until the study holds ``n_trials`` complete trials.
    Returns a summary (restarts, populations, trials per phase, interrupted)."""
    space = problem.space
    memo = _Evaluations(problem, study, space, progress, n_trials)
    n_polish_budget = int(round(POLISH_SHARE * n_trials)) if n_trials >= 40 else 0
    n_search_budget = n_trials - n_polish_budget
    summary = {"restarts": 0, "populations": [], "interrupted": False}
    try:
        with StopFlag() as stop:
            _cma_phase(memo, problem.spec.optimizer.seed, space.d, n_search_budget, n_trials, stop, summary)
            if not summary["interrupted"]:
                _polish_phase(memo, n_trials, stop, summary)
            if not (summary["interrupted"] or stop.requested) and memo.n_total < n_trials:
                # no feasible point to polish, or the polish converged: back to the restarts
                _cma_phase(
                    memo,
                    problem.spec.optimizer.seed,
                    space.d,
                    n_trials - memo.n_polish,
                    n_trials,
                    stop,
                    summary,
                )
    finally:
        memo.close()
    summary.update({"trials_search": memo.n_search, "trials_polish": memo.n_polish})
    return summary


def first_population(study: optuna.Study, problem: TuningProblem, d: int) -> int:
    """The first run's population, chosen once and kept in the study
    (:data:`SEARCH_ATTR`) so that a resumed run replays the same search."""
    from ..sim.engine import LANES

    state = study.user_attrs.get(SEARCH_ATTR)
    if state is None:
        state = {
            "first_population": default_population(d, len(problem.instances.labels), LANES, FIRST_BLOCKS)
        }
        with_retries(lambda: study.set_user_attr(SEARCH_ATTR, state), "store the search settings")
    return int(state["first_population"])


def _cma_phase(memo: _Evaluations, seed: int, d: int, budget: int, total: int, stop, summary) -> None:
    lam0 = first_population(memo.study, memo.problem, d)
    for restart in range(MAX_RESTARTS):
        lam = lam0 * 2**restart
        rng = np.random.default_rng([seed, restart])
        mean = np.full(d, 0.5) if restart == 0 else rng.uniform(0.15, 0.85, d)
        cma = CMA(
            mean=mean,
            sigma=SIGMA0,
            bounds=np.array([[0.0, 1.0]] * d),
            seed=int(rng.integers(2**31)),
            population_size=lam,
        )
        summary["restarts"], summary["populations"] = restart, summary["populations"] + [lam]
        patience = PATIENCE + int(math.ceil(PATIENCE_PER_DIM * d / lam))
        best_key, since = None, 0
        gen = 0
        while True:
            U = np.array([cma.ask() for _ in range(lam)])
            pos = [(restart, gen, i) for i in range(lam)]
            missing = [i for i in range(lam) if pos[i] not in memo.by_position]
            room = min(budget - memo.n_search, total - memo.n_total)
            if missing:
                if stop.requested:
                    summary["interrupted"] = True
                    return
                if room <= 0:
                    return
                todo = missing[:room]
                memo.evaluate(U[todo], ORIGIN, [pos[i] for i in todo])
                if len(todo) < len(missing):
                    return  # the budget ends inside this generation
            stored = [memo.by_position[p] for p in pos]
            f = np.array([s[0] for s in stored])
            G = np.array([s[1] for s in stored])
            Us = np.array([s[2] for s in stored])
            r = ranks(f, G)
            cma.tell([(Us[i], float(r[i])) for i in range(lam)])
            gen += 1
            k = feasibility_order(f, G)[0]
            key = (bool(violation(G[k : k + 1])[0] > 0), float(violation(G[k : k + 1])[0]), float(f[k]))
            if best_key is None or (key < best_key and not _same(key, best_key, STALL_RTOL)):
                best_key, since = key, 0
            else:
                since += 1
            spread = cma._sigma * math.sqrt(float(np.max(np.diag(cma._C))))
            if since >= patience or spread < 1e-6 or cma.should_stop():
                break


def _same(a: tuple, b: tuple, rtol: float = 1e-4) -> bool:
    """Two keys equal up to a relative improvement of rtol (a stall, not progress)."""
    return a[0] == b[0] and abs(a[1] - b[1]) <= rtol * abs(b[1]) and abs(a[2] - b[2]) <= rtol * abs(b[2])


class _BudgetSpent(Exception):
    pass


def _polish_phase(memo: _Evaluations, total: int, stop, summary) -> None:
    """Nelder–Mead rounds from the best feasible point until the budget is spent."""
    if memo.best is None:
        return
    step, rounds = 0.05, 0
    while step >= 1e-4 and memo.n_total < total and rounds < 50:
        f_start, u0 = memo.best
        rounds += 1

        def fun(U: np.ndarray) -> np.ndarray:
            keys = [tuple(float(x) for x in u) for u in np.clip(U, 0.0, 1.0)]
            new = list(dict.fromkeys(k for k in keys if k not in memo.by_point))
            if new:
                room = total - memo.n_total
                if stop.requested or room <= 0:
                    raise _BudgetSpent
                memo.evaluate(np.array(new[:room]), POLISH_ORIGIN)
                if len(new) > room:  # the budget ends inside this iteration
                    raise _BudgetSpent
            return np.array([scalar_key(*memo.by_point[k]) for k in keys])

        simplex = [u0] + [
            np.clip(u0 + step * e * (1 if u0 @ e <= 0.5 else -1), 0, 1) for e in np.eye(len(u0))
        ]
        try:
            batched_nelder_mead(fun, np.array(simplex))
        except _BudgetSpent:
            break
        if memo.best[0] >= f_start * (1 - 1e-4):
            step /= 5
    summary["polish_rounds"] = rounds
    summary["interrupted"] = summary["interrupted"] or stop.requested


def batched_nelder_mead(
    fun, simplex: np.ndarray, *, xatol: float = 1e-5, fatol: float = 1e-6, max_iter: int = 100_000
) -> tuple[np.ndarray, float]:
    """Nelder–Mead (coefficients 1, 2, ½, ½) in the unit box, its four trial points of an
    iteration (reflection, expansion, outside and inside contraction) evaluated in one
    call of ``fun(U) -> values``: the same path as the sequential method, one simulator
    call per iteration.  Returns the best point and value."""
    X = np.clip(simplex, 0.0, 1.0)
    F = fun(X)
    for _ in range(max_iter):
        o = np.argsort(F, kind="stable")
        X, F = X[o], F[o]
        if np.max(np.abs(X[1:] - X[0])) <= xatol and np.max(np.abs(F[1:] - F[0])) <= fatol:
            break
        c = X[:-1].mean(axis=0)
        d = c - X[-1]
        P = np.clip(np.array([c + d, c + 2 * d, c + 0.5 * d, c - 0.5 * d]), 0.0, 1.0)
        fr, fe, foc, fic = fun(P)
        if fr < F[0]:
            X[-1], F[-1] = (P[1], fe) if fe < fr else (P[0], fr)
        elif fr < F[-2]:
            X[-1], F[-1] = P[0], fr
        elif fr < F[-1] and foc <= fr:
            X[-1], F[-1] = P[2], foc
        elif fr >= F[-1] and fic < F[-1]:
            X[-1], F[-1] = P[3], fic
        else:  # shrink towards the best point
            X[1:] = X[0] + 0.5 * (X[1:] - X[0])
            F[1:] = fun(X[1:])
    i = int(np.argmin(F))
    return X[i], float(F[i])
