"""The multi-objective search (``sampler: nsga2``): NSGA-II with Deb's constrained
domination, driven by the toolkit at the simulator's throughput.

* **Ranking.**  Candidate a dominates b when a is feasible and b is not, when both are
  infeasible and a violates less (``violation = Σ max(g, 0)``, g ≤ 0 feasible), or when
  both are feasible and a is no worse in every objective and better in one
  (:func:`constrained_fronts`).  Within a front, candidates are spread by their crowding
  distance (:func:`crowding_distance`).
* **Generations.**  Generation 0 is a Latin hypercube of the unit box
  (:mod:`.search_space`, log10 for log-scaled gains); each later generation is bred from
  the parents by binary tournaments on (front, crowding), simulated binary crossover and
  polynomial mutation (Deb's bounded forms, :data:`ETA_CROSSOVER`, :data:`ETA_MUTATION`),
  and the next parents are the best ``population`` of parents ∪ offspring.  The population
  is ``optimizer.batch_size``, fixed when the study is created (:data:`SEARCH_ATTR`).
* **Storage and resume.**  A whole generation is one :meth:`TuningProblem.evaluate` call
  and one storage transaction (:func:`.trial_store.evaluate_unit_batch`); every evaluation
  is a COMPLETE trial with ``origin`` ``nsga2``, its unit-box point ``u`` and its place
  ``search`` = (generation, member).  Generation g draws from ``default_rng([seed, g])``
  only, so the search is a function of the seed and the stored trials: a rerun replays the
  stored generations (their stored values), re-evaluates nothing and carries on up to the
  new ``n_trials``.  Trials the search did not make (imported, another sampler) count
  towards ``n_trials`` and are not bred from.  One process drives the search, so
  distributed workers are refused (``runner``; Optuna's NSGA-II: ``sampler: optuna-nsga2``).

Per trial the search costs well under a millisecond (a non-dominated sort of
2·population points per generation and the bulk write), flat in the number of trials.
"""

from __future__ import annotations

import time

import numpy as np
import optuna

from ..problem.constraints import violation
from ..problem.tuning_problem import TuningProblem
from ..store.storage import with_retries
from ..store.trial_store import evaluate_unit_batch, stored_search_records
from .interrupt import StopFlag
from .progress import SearchProgress

__all__ = [
    "ORIGIN",
    "SEARCH_ATTR",
    "P_CROSSOVER",
    "P_CROSSOVER_VAR",
    "ETA_CROSSOVER",
    "ETA_MUTATION",
    "MIN_POPULATION",
    "pareto_fronts",
    "constrained_fronts",
    "crowding_distance",
    "rank_and_crowding",
    "select_survivors",
    "latin_hypercube",
    "sbx",
    "polynomial_mutation",
    "offspring",
    "population_size",
    "run_nsga2_search",
]

ORIGIN = "nsga2"
SEARCH_ATTR = "ehfls_nsga2"
#: simulated binary crossover: probability per pair, per variable, distribution index
P_CROSSOVER = 0.9
P_CROSSOVER_VAR = 0.5
ETA_CROSSOVER = 15.0
#: polynomial mutation: distribution index (probability per variable 1/d)
ETA_MUTATION = 20.0
MIN_POPULATION = 4


# ----------------------------------------------------------------- ranking
def _objectives(F: np.ndarray) -> np.ndarray:
    """Objectives as ranked: NaN counts as +inf (worst)."""
    F = np.asarray(F, float)
    return np.where(np.isnan(F), np.inf, F)


def pareto_fronts(F: np.ndarray) -> list[np.ndarray]:
    """Non-dominated fronts of the rows of F (n, m), all minimised: lists of row indices,
    first front first (each in increasing index order)."""
    F = _objectives(F)
    n = len(F)
    if n == 0:
        return []
    le = np.all(F[:, None, :] <= F[None, :, :], axis=2)
    lt = np.any(F[:, None, :] < F[None, :, :], axis=2)
    dominates = le & lt  # [i, j]: i dominates j
    count = dominates.sum(axis=0)
    fronts, left = [], np.ones(n, bool)
    while left.any():
        front = np.flatnonzero(left & (count == 0))
        fronts.append(front)
        left[front] = False
        count = count - dominates[front].sum(axis=0)
    return fronts


def constrained_fronts(F: np.ndarray, G: np.ndarray) -> list[np.ndarray]:
    """Fronts under Deb's constrained domination: the feasible candidates' Pareto fronts,
    then the infeasible ones by increasing violation (equal violations share a front)."""
    v = violation(G)
    feasible = np.flatnonzero(v == 0)
    fronts = [feasible[f] for f in pareto_fronts(np.asarray(F)[feasible])]
    infeasible = np.flatnonzero(v > 0)
    for level in np.unique(v[infeasible]):  # increasing; a NaN constraint (inf) last
        fronts.append(infeasible[v[infeasible] == level])
    return fronts


def crowding_distance(F: np.ndarray) -> np.ndarray:
    """Crowding distance of the rows of F (n, m) within one front: the sum over objectives
    of the normalised gap between a point's neighbours; the ends of each objective: inf."""
    F = _objectives(F)
    n, m = F.shape
    d = np.zeros(n)
    if n <= 2:
        return np.full(n, np.inf)
    for k in range(m):
        o = np.argsort(F[:, k], kind="stable")
        f = F[o, k]
        d[o[0]] = d[o[-1]] = np.inf
        span = f[-1] - f[0]
        if not np.isfinite(span) or span <= 0:
            continue
        d[o[1:-1]] += (f[2:] - f[:-2]) / span
    return np.where(np.isnan(d), np.inf, d)


def rank_and_crowding(F: np.ndarray, G: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Front number (0 = best) and crowding distance of every candidate."""
    rank = np.empty(len(F), int)
    crowd = np.empty(len(F))
    for r, front in enumerate(constrained_fronts(F, G)):
        rank[front] = r
        crowd[front] = crowding_distance(np.asarray(F)[front])
    return rank, crowd


def select_survivors(F: np.ndarray, G: np.ndarray, n: int) -> np.ndarray:
    """Indices of the ``n`` best candidates: whole fronts first, the last front cut by
    decreasing crowding distance (ties: lower index)."""
    chosen: list[int] = []
    for front in constrained_fronts(F, G):
        if len(chosen) + len(front) <= n:
            chosen += list(front)
        else:
            cd = crowding_distance(np.asarray(F)[front])
            chosen += list(front[np.argsort(-cd, kind="stable")[: n - len(chosen)]])
        if len(chosen) >= n:
            break
    return np.array(chosen, int)


# ----------------------------------------------------------------- variation (unit box)
def latin_hypercube(n: int, d: int, rng: np.random.Generator) -> np.ndarray:
    """n points of [0, 1]^d, one in each of n equal slices of every axis."""
    U = (np.argsort(rng.random((n, d)), axis=0) + rng.random((n, d))) / n
    return np.clip(U, 0.0, 1.0)


def sbx(a: np.ndarray, b: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Deb's bounded simulated binary crossover of parent rows a, b in [0, 1]^d."""
    n, d = a.shape
    pair = rng.random(n) < P_CROSSOVER
    var = rng.random((n, d)) < P_CROSSOVER_VAR
    r = rng.random((n, d))
    swap = rng.random((n, d)) < 0.5
    y1, y2 = np.minimum(a, b), np.maximum(a, b)
    delta = y2 - y1
    do = pair[:, None] & var & (delta > 1e-14)
    delta = np.where(do, delta, 1.0)
    e = ETA_CROSSOVER + 1.0

    def spread(beta):
        alpha = 2.0 - beta**-e
        return np.where(r <= 1.0 / alpha, (r * alpha) ** (1.0 / e), (1.0 / (2.0 - r * alpha)) ** (1.0 / e))

    c1 = 0.5 * (y1 + y2 - spread(1.0 + 2.0 * y1 / delta) * delta)
    c2 = 0.5 * (y1 + y2 + spread(1.0 + 2.0 * (1.0 - y2) / delta) * delta)
    c1, c2 = np.clip(c1, 0.0, 1.0), np.clip(c2, 0.0, 1.0)
    first, second = np.where(swap, c2, c1), np.where(swap, c1, c2)
    return np.where(do, first, a), np.where(do, second, b)


def polynomial_mutation(
    U: np.ndarray, rng: np.random.Generator, force: np.ndarray | None = None
) -> np.ndarray:
    """Deb's bounded polynomial mutation in [0, 1]^d, each variable with probability 1/d;
    rows flagged in ``force`` change at least one (random) variable."""
    n, d = U.shape
    do = rng.random((n, d)) < 1.0 / d
    pick = rng.integers(d, size=n)
    r = rng.random((n, d))
    if force is not None:
        do[np.flatnonzero(force), pick[force]] = True
    reset = rng.random(n)
    e = ETA_MUTATION + 1.0
    lower = 2.0 * r + (1.0 - 2.0 * r) * (1.0 - U) ** e
    upper = 2.0 * (1.0 - r) + 2.0 * (r - 0.5) * U**e
    step = np.where(r < 0.5, lower ** (1.0 / e) - 1.0, 1.0 - upper ** (1.0 / e))
    out = np.clip(np.where(do, U + step, U), 0.0, 1.0)
    if force is not None:  # a step of 0 (a variable on its bound): reset it uniformly
        still = np.flatnonzero(force & np.all(out == U, axis=1))
        out[still, pick[still]] = reset[still]
    return out


def offspring(
    U: np.ndarray, rank: np.ndarray, crowd: np.ndarray, n: int, rng: np.random.Generator
) -> np.ndarray:
    """``n`` children of the parents U: binary tournaments on (rank, −crowding), SBX,
    polynomial mutation; a child equal to one of its parents mutates at least once."""
    m = -(-n // 2)
    i, j = rng.integers(len(U), size=(2, 2 * m))
    better = (rank[i] < rank[j]) | ((rank[i] == rank[j]) & (crowd[i] >= crowd[j]))
    winners = np.where(better, i, j)
    a, b = U[winners[:m]], U[winners[m:]]
    c1, c2 = sbx(a, b, rng)
    kids = np.vstack([c1, c2])
    parents_a, parents_b = np.vstack([a, b]), np.vstack([b, a])
    same = np.all(kids == parents_a, axis=1) | np.all(kids == parents_b, axis=1)
    return polynomial_mutation(kids, rng, force=same)[:n]


# ----------------------------------------------------------------- the search
class _Generations:
    """Stored search trials by (generation, member), and the writer of new ones."""

    def __init__(self, problem: TuningProblem, study: optuna.Study, progress: bool, n_trials: int):
        self.problem, self.study = problem, study
        t0 = time.perf_counter()
        self.by_position: dict[tuple, tuple[list[float], list[float], list[float]]] = {}
        trials, found = stored_search_records(study)
        self.n_total = sum(t.state == optuna.trial.TrialState.COMPLETE for t in trials)
        for rec, F, G in found:
            if rec.get("origin") == ORIGIN and "search" in rec:
                self.by_position[tuple(rec["search"])] = (F, G, list(rec["u"]))
        self.read_s = time.perf_counter() - t0
        self.evaluate_s = 0.0
        self.n_new = 0
        self.best: float | None = None
        self.bar = SearchProgress.compiled_for(problem, max(n_trials - self.n_total, 0), enabled=progress)

    def evaluate(self, U: np.ndarray, positions: list[tuple]) -> None:
        ev, extra, eval_s = evaluate_unit_batch(self.study, self.problem, U, ORIGIN, positions)
        self.evaluate_s += eval_s
        for i, p in enumerate(positions):
            self.by_position[p] = ([float(v) for v in ev.F[i]], [float(v) for v in ev.G[i]], extra[i]["u"])
        self.n_total += len(U)
        self.n_new += len(U)
        feasible = ev.F[ev.feasible, 0]
        if len(feasible) and (self.best is None or feasible.min() < self.best):
            self.best = float(feasible.min())
        name = self.problem.objective_names[0]
        self.bar.update(len(U), None if self.best is None else f"best {name}={self.best:.4g}")

    def close(self) -> None:
        self.bar.close()


def population_size(study: optuna.Study, batch_size: int) -> int:
    """The population, chosen once (``batch_size``, at least :data:`MIN_POPULATION`) and
    kept in the study (:data:`SEARCH_ATTR`) so that a resumed run replays the same search."""
    state = study.user_attrs.get(SEARCH_ATTR)
    if state is None:
        state = {"population": max(int(batch_size), MIN_POPULATION)}
        with_retries(lambda: study.set_user_attr(SEARCH_ATTR, state), "store the search settings")
    return int(state["population"])


def run_nsga2_search(
    problem: TuningProblem, study: optuna.Study, n_trials: int, *, progress: bool = True
) -> dict:
    """Run (or resume) NSGA-II until the study holds ``n_trials`` complete trials.
    Returns a summary: generations, population, new trials, seconds in the simulator
    (``evaluate_s``) and in the whole search after compiling (``wall_s``), interrupted."""
    n = population_size(study, problem.spec.optimizer.batch_size)
    seed = problem.spec.optimizer.seed
    d = problem.space.d
    memo = _Generations(problem, study, progress, n_trials)  # compiles first if needed
    t0 = time.perf_counter() - memo.read_s  # the search's seconds, without compiling
    summary = {"population": n, "generations": 0, "interrupted": False}
    try:
        with StopFlag() as stop:
            U = F = G = None
            gen = 0
            while True:
                rng = np.random.default_rng([seed, gen])
                if gen == 0:
                    kids = latin_hypercube(n, d, rng)
                else:
                    rank, crowd = rank_and_crowding(F, G)
                    kids = offspring(U, rank, crowd, n, rng)
                pos = [(gen, i) for i in range(n)]
                missing = [i for i in range(n) if pos[i] not in memo.by_position]
                if missing:
                    room = n_trials - memo.n_total
                    if stop.requested:
                        summary["interrupted"] = True
                        break
                    if room <= 0:
                        break
                    todo = missing[:room]
                    memo.evaluate(kids[todo], [pos[i] for i in todo])
                    if len(todo) < len(missing):
                        break  # the budget ends inside this generation
                stored = [memo.by_position[p] for p in pos]
                Fk = np.array([s[0] for s in stored], float)
                Gk = np.array([s[1] for s in stored], float)
                Uk = np.array([s[2] for s in stored], float)
                if gen == 0:
                    U, F, G = Uk, Fk, Gk
                else:
                    U, F, G = np.vstack([U, Uk]), np.vstack([F, Fk]), np.vstack([G, Gk])
                keep = select_survivors(F, G, n)
                U, F, G = U[keep], F[keep], G[keep]
                gen += 1
                summary["generations"] = gen
    finally:
        memo.close()
    summary.update(
        {"trials_new": memo.n_new, "evaluate_s": memo.evaluate_s, "wall_s": time.perf_counter() - t0}
    )
    return summary
