"""The default single-objective search (``sampler: ipop-cmaes``): CMA-ES ranked
feasible-before-infeasible, IPOP restarts, and a polish around the incumbent.

* **Ranking.**  A generation is ordered by the key ``(violation > 0, violation, objective)``
  with ``violation = Σ max(g, 0)`` (g ≤ 0 feasible), :func:`feasibility_order`: every
  feasible candidate precedes every infeasible one, whatever the sizes.  CMA-ES only uses
  the order within a generation, so it is told the ranks.
* **Restarts (IPOP).**  A run that stalls — its best key improved by less than
  :data:`STALL_RTOL` over ``patience`` generations, its step size below 1e-6 of the box, or
  ``cmaes``' own stopping tests — or that has spent :data:`RUN_SHARE` of the budget (but at
  least :data:`RUN_GENERATIONS` generations; a run that starts with nothing feasible known
  runs until it finds a feasible point, then that share more) ends; the next restarts from
  a random mean with twice the population and its own seed.
* **Polish (local phase).**  After each global run that improved the incumbent (the best
  feasible point met so far, in the order the search visits its points), and over the
  last :data:`POLISH_SHARE` of the budget (:meth:`_Search.local_phase`): first the
  feasible-direction walk (:mod:`.feasible_direction`: finite-difference gradients of f
  and of every g, Zoutendijk's direction and linearised steps; it follows an active
  margin's boundary, where simplices stall), not cut short by :data:`LOCAL_SHARE` while it
  descends; then Nelder–Mead simplices in lockstep from the incumbent (on at most
  :data:`LOCAL_SHARE` of the budget after a global run), all their trial points and the
  incumbent's projections onto the box's faces in one simulator call (≥ 16 points: whole
  SIMD blocks).  Measured against the 10 000-trial reference runs (benchmarks/
  tuning_quality.py, committed budgets), before → after the walk: rasmc_random 55.21 →
  48.86 N (reference 48.70), compare_controllers' rasmc 82.14 → 74.08 N (74.06), rasmc_step
  49.71 → 49.55 N (49.42), rasmc_robust 163.7 → 162.2 N (162.3).
* **Storage and resume.**  Every evaluation is a COMPLETE trial of the study, written one
  transaction per batch, with ``origin`` ``ipop-cmaes`` / ``polish`` (walk and simplices) and its place in
  the search (``search``: restart, generation, member, or ``local``, round, generation,
  member; ``u``: unit-box coordinates).  The search state is a function of the seed and the
  stored trials only: a rerun replays stored generations (same seeds, stored values told)
  and re-evaluates nothing, then carries on up to the new ``n_trials``.  One process drives
  the search, so distributed workers are refused (``runner``).

Search coordinates: the unit box, affine in log10 of log-scaled gains
(:meth:`~.search_space.SearchSpace.from_unit`); constraints: the study's constraint
objects' values, ranked by their violation (:func:`~.constraints.violation`).
"""

from __future__ import annotations

import math

import numpy as np
import optuna
from cmaes import CMA

from ..problem.constraints import violation
from ..problem.search_space import SearchSpace
from ..problem.tuning_problem import TuningProblem
from ..store.storage import with_retries
from ..store.trial_store import RECORD_ATTR, constraints_of, evaluate_unit_batch
from . import cmaes_state, feasible_direction
from .interrupt import StopFlag
from .progress import SearchProgress

__all__ = [
    "ORIGIN",
    "SEARCH_ATTR",
    "LOCAL_ORIGIN",
    "POLISH_SHARE",
    "SIGMA0",
    "BIG",
    "LOCAL_STEP",
    "STEP_DIVISOR",
    "LOCAL_STEP_MIN",
    "WALKER_END",
    "WALKER_PATIENCE",
    "SIMPLEX_STEPS",
    "MAX_RESTARTS",
    "RUN_SHARE",
    "RUN_GENERATIONS",
    "LOCAL_SHARE",
    "STALL_RTOL",
    "LOCAL_RTOL",
    "PATIENCE",
    "PATIENCE_PER_DIM",
    "FIRST_BLOCKS",
    "feasibility_order",
    "ranks",
    "default_population",
    "run_cma_search",
    "first_population",
    "warm_point",
    "scalar_key",
    "nelder_mead",
]

ORIGIN = "ipop-cmaes"
SEARCH_ATTR = "ehfls_ipop_cmaes"
LOCAL_ORIGIN = "polish"
#: share of the trial budget at the end that only runs the local phase
POLISH_SHARE = 0.3
SIGMA0 = 0.25  # initial step size of a global run, share of the unit box
#: score of an infeasible point in :func:`scalar_key`: above every feasible objective
BIG = 1e30
#: first simplex step of the local phase [share of the unit box], its divisor after a
#: simplex that did not improve the incumbent, and the smallest step the phase tries
LOCAL_STEP = 0.05
STEP_DIVISOR = 5.0
LOCAL_STEP_MIN = 1e-4
#: a simplex has converged when it spans less than WALKER_END of its start step, or when
#: its best point has not improved for WALKER_PATIENCE·(d + 1) iterations
WALKER_END = 0.01
WALKER_PATIENCE = 3
#: the local phase's simplices, their first steps as multiples of LOCAL_STEP (alternately
#: oriented towards and away from the box's centre): at least 4 × 4 points per simulator call
SIMPLEX_STEPS = (1.0, 1.0, 2.0, 0.5)
MAX_RESTARTS = 12
#: a global run ends after RUN_SHARE of the budget at the latest (then the local phase), but
#: runs at least RUN_GENERATIONS generations
RUN_SHARE = 0.15
RUN_GENERATIONS = 4
#: the polish after a global run (before the last POLISH_SHARE) ends after this share at the latest
LOCAL_SHARE = 0.1
#: a run stalls when its best key improved by less than STALL_RTOL (relative) over
#: PATIENCE + PATIENCE_PER_DIM·d/λ generations; a local run improved the incumbent when it
#: lowered it by more than LOCAL_RTOL (relative)
STALL_RTOL = 1e-2
LOCAL_RTOL = 1e-4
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
        self.n_search = self.n_local = 0
        self.best: float | None = None  # best feasible objective stored (the progress bar's)
        trials = with_retries(lambda: study.get_trials(deepcopy=False), "read the trials")
        self.n_total = sum(t.state == optuna.trial.TrialState.COMPLETE for t in trials)
        self.n_feasible = 0
        for t in trials:
            rec = t.user_attrs.get(RECORD_ATTR) or {}
            if t.state != optuna.trial.TrialState.COMPLETE or "objectives" not in rec:
                continue
            self._remember(rec, rec["objectives"][0], constraints_of(t))
        self.bar = SearchProgress.compiled_for(problem, max(n_trials - self.n_total, 0), enabled=progress)

    def _remember(self, rec: dict, f: float, g: list[float]) -> None:
        if rec.get("origin") == LOCAL_ORIGIN:
            self.n_local += 1
        elif "search" in rec:
            self.n_search += 1
        if "u" in rec:
            self.by_point[tuple(rec["u"])] = (f, g)
            if "search" in rec:
                self.by_position[tuple(rec["search"])] = (f, g, list(rec["u"]))
        if violation(np.array([g]))[0] == 0:
            self.n_feasible += 1
            if self.best is None or f < self.best:
                self.best = f

    def evaluate(self, U: np.ndarray, origin: str, positions: list[tuple] | None = None) -> None:
        """Evaluate unit-box points in one simulator call and store them as trials."""
        ev, extra, _ = evaluate_unit_batch(self.study, self.problem, U, origin, positions)
        for i in range(len(U)):
            self._remember({**extra[i], "origin": origin}, float(ev.F[i, 0]), [float(v) for v in ev.G[i]])
        self.n_total += len(U)
        note = self.bar.best_note(self.problem.objective_names[0], self.best, self.n_total)
        self.bar.update(len(U), note)

    def close(self):
        self.bar.close()


class _Budget(Exception):
    """The budget (or a Ctrl-C) ends the search inside a generation."""


class _Limit(Exception):
    """A phase's share of the budget ends inside a generation."""


class _Search:
    """The search's path: global and local CMA-ES runs, replayed from the stored trials
    where they exist.  ``visited`` counts the points of the path so far (stored or new) and
    ``incumbent`` is the best feasible (objective, u) among them, so every decision is a
    function of the seed and the stored trials."""

    def __init__(self, memo: _Evaluations, seed: int, d: int, n_trials: int, stop, summary: dict):
        self.memo, self.seed, self.d, self.n, self.stop, self.summary = memo, seed, d, n_trials, stop, summary
        self.lam0 = first_population(memo.study, memo.problem, d)
        self.seen: set[tuple] = set()  # unit-box points of the path so far
        self.incumbent: tuple[float, np.ndarray] | None = None
        self.warm: np.ndarray | None = None  # the first run's mean and first candidate
        self.local_rounds = 0

    @property
    def visited(self) -> int:
        return len(self.seen)

    def generation(self, cma: CMA, lam: int, prefix: tuple, gen: int, origin: str, limit: int):
        """Ask, evaluate what is not stored (up to ``limit`` visited points), tell; returns
        the generation's f, G.  Raises :class:`_Budget` when the budget or a Ctrl-C ends it,
        :class:`_Limit` when ``limit`` does."""
        memo = self.memo
        U = np.array([cma.ask() for _ in range(lam)])
        if self.warm is not None and prefix == (0,) and gen == 0:
            U[0] = self.warm
        pos = [(*prefix, gen, i) for i in range(lam)]
        missing = [i for i in range(lam) if pos[i] not in memo.by_position]
        room = len(missing)
        if missing:
            if self.stop.requested:
                self.summary["interrupted"] = True
                raise _Budget
            stored_new = {tuple(memo.by_position[p][2]) for p in pos if p in memo.by_position} - self.seen
            by_limit = limit - self.visited - len(stored_new)
            by_total = self.n - memo.n_total
            room = min(by_limit, by_total)
            if room > 0:
                memo.evaluate(U[missing[:room]], origin, [pos[i] for i in missing[:room]])
        have = [p for p in pos if p in memo.by_position]
        stored = [memo.by_position[p] for p in have]
        f = np.array([s[0] for s in stored])
        G = np.array([s[1] for s in stored])
        Us = np.array([s[2] for s in stored])
        self.seen.update(tuple(s[2]) for s in stored)
        if stored:
            self._better(f, G, Us)
        if room < len(missing):  # the budget ends inside this generation
            raise _Limit if by_limit < by_total else _Budget
        r = ranks(f, G)
        cma.tell([(Us[i], float(r[i])) for i in range(lam)])
        return f, G

    def _better(self, f: np.ndarray, G: np.ndarray, U: np.ndarray) -> None:
        """Take the best feasible of these points as the incumbent if it improves it."""
        feas = violation(G) == 0
        if feas.any():
            k = int(np.argmin(np.where(feas, f, np.inf)))
            if self.incumbent is None or f[k] < self.incumbent[0]:
                self.incumbent = (float(f[k]), U[k].copy())

    def run(
        self,
        mean,
        sigma: float,
        lam: int,
        prefix: tuple,
        rng,
        origin: str,
        limit: int,
        share: int | None = None,
    ) -> None:
        """One CMA-ES run (its seed drawn from ``rng``) until it stalls; a run that starts
        with no feasible point known ends ``share`` visited points after it finds one."""
        cma = CMA(
            mean=np.asarray(mean, float),
            sigma=sigma,
            bounds=np.array([[0.0, 1.0]] * self.d),
            seed=int(rng.integers(2**31)),
            population_size=lam,
        )
        patience = PATIENCE + int(math.ceil(PATIENCE_PER_DIM * self.d / lam))
        best_key, since, gen = None, 0, 0
        uncapped = share is not None and self.incumbent is None
        while True:
            f, G = self.generation(cma, lam, prefix, gen, origin, limit)
            gen += 1
            if uncapped and self.incumbent is not None:
                limit, uncapped = min(limit, self.visited + share), False
            k = feasibility_order(f, G)[0]
            v = float(violation(G[k : k + 1])[0])
            key = (v > 0, v, float(f[k]))
            if best_key is None or (key < best_key and not _same(key, best_key, STALL_RTOL)):
                best_key, since = key, 0
            else:
                since += 1
            spread = cmaes_state.spread(cma)
            if since >= patience or spread < 1e-6 or cma.should_stop():
                return

    def global_run(self, restart: int, limit: int, share: int | None = None) -> None:
        lam = self.lam0 * 2**restart
        rng = np.random.default_rng([self.seed, restart])
        mean = np.full(self.d, 0.5) if restart == 0 else rng.uniform(0.15, 0.85, self.d)
        if restart == 0 and self.warm is not None:
            mean = self.warm
        self.summary["restarts"], self.summary["populations"] = restart, self.summary["populations"] + [lam]
        self.run(mean, SIGMA0, lam, (restart,), rng, ORIGIN, limit, share)

    def local_phase(self, limit: int, walk_limit: int | None = None) -> None:
        """The feasible-direction walk from the incumbent (:mod:`.feasible_direction`), then
        Nelder–Mead simplices in lockstep around the incumbent, one per entry of
        :data:`SIMPLEX_STEPS`: every step's trial points of all of them (4 each, a shrink d)
        in one simulator call, with the incumbent moved onto each face of the box the first
        time it is met (:func:`_faces`: a flat objective hides an optimum at a bound from
        CMA-ES).  A simplex that converges restarts at the incumbent, its step divided by
        :data:`STEP_DIVISOR` unless the incumbent improved meanwhile; simplices after the
        first ones are turned at random (seeded by the study's seed and their count).  The
        walk starts again (beside the simplices) whenever the incumbent is better than where
        it last started.  The simplices stop at ``limit`` visited points, the walk at
        ``walk_limit`` (default ``limit``: a walk that is still descending is not cut short
        by the share of a polish); the phase ends when both have stopped or every simplex
        step is below :data:`LOCAL_STEP_MIN` and the walk has ended."""
        walk_limit = limit if walk_limit is None else max(limit, walk_limit)
        steps = [LOCAL_STEP * s for s in SIMPLEX_STEPS]
        walkers: list = [None] * len(steps)  # (generator, incumbent objective at its start)
        requests: list = [None] * len(steps)
        probed: set[tuple] = set()
        walk, walk_request, walk_from = None, None, None
        while self.incumbent is not None:
            f_now, u_now = self.incumbent
            if walk is None and (walk_from is None or f_now < walk_from) and self.visited < walk_limit:
                walk_from = f_now
                walk = feasible_direction.walk(u_now, f_now, self.memo.by_point[tuple(u_now)][1])
                walk_request = next(walk)
            simplices = walk is None and self.visited < limit  # they start once the walk has ended
            for j, step in enumerate(steps):
                if walkers[j] is not None and self.visited >= limit:
                    walkers[j] = None  # the simplices' share is spent: the walk goes on alone
                if simplices and walkers[j] is None and step >= LOCAL_STEP_MIN:
                    axes = None  # the first simplices along the axes, later ones turned at random
                    if self.local_rounds >= len(steps):
                        rng = np.random.default_rng([self.seed, 2000, self.local_rounds])
                        axes = np.linalg.qr(rng.normal(size=(self.d, self.d)))[0]
                    walkers[j] = (
                        nelder_mead(_simplex(u_now, step, j % 2 == 1, axes), xatol=WALKER_END * step),
                        f_now,
                    )
                    requests[j] = next(walkers[j][0])
                    self.local_rounds += 1
            live = [j for j, w in enumerate(walkers) if w is not None]
            if not live and walk is None:
                return
            batch = [requests[j] for j in live]
            if walk is not None:
                batch.append(walk_request)
            if tuple(u_now) not in probed:
                probed.add(tuple(u_now))
                batch.append(_faces(u_now))
            values = self.evaluate_points(batch, walk_limit if walk is not None else limit)
            for j, v in zip(live, values):
                try:
                    requests[j] = walkers[j][0].send(v)
                except StopIteration:
                    f0 = walkers[j][1]
                    if self.incumbent[0] >= f0 - LOCAL_RTOL * abs(f0):
                        steps[j] /= STEP_DIVISOR
                    walkers[j] = None
            if walk is not None:
                stored = [self.memo.by_point[tuple(float(x) for x in u)] for u in walk_request]
                try:
                    walk_request = walk.send(
                        (np.array([s[0] for s in stored]), np.array([s[1] for s in stored], float))
                    )
                except StopIteration:
                    walk = None

    def evaluate_points(self, batch: list[np.ndarray], limit: int) -> list[np.ndarray]:
        """The :func:`scalar_key` of every point of every array of ``batch``: stored points
        read back, the others evaluated in one simulator call (up to ``limit`` visited)."""
        memo = self.memo
        keys = [[tuple(float(x) for x in u) for u in R] for R in batch]
        flat = list(dict.fromkeys(k for ks in keys for k in ks))
        new = [k for k in flat if k not in memo.by_point]
        room = len(new)
        if new:
            if self.stop.requested:
                self.summary["interrupted"] = True
                raise _Budget
            by_limit = limit - self.visited - sum(k in memo.by_point and k not in self.seen for k in flat)
            by_total = self.n - memo.n_total
            room = min(by_limit, by_total)
            if room > 0:
                memo.evaluate(np.array(new[:room]), LOCAL_ORIGIN)
        have = [k for k in flat if k in memo.by_point]
        self.seen.update(have)
        if have:
            self._better(
                np.array([memo.by_point[k][0] for k in have]),
                np.array([memo.by_point[k][1] for k in have]),
                np.array(have),
            )
        if room < len(new):
            raise _Limit if by_limit < by_total else _Budget
        return [np.array([scalar_key(*memo.by_point[k]) for k in ks]) for ks in keys]

    def search(self) -> None:
        tail = int(round(POLISH_SHARE * self.n)) if self.n >= 40 else 0
        global_end = self.n - tail
        restart = 0
        try:
            try:
                while self.visited < global_end and restart < MAX_RESTARTS:
                    before = self.incumbent
                    share = max(int(RUN_SHARE * self.n), RUN_GENERATIONS * self.lam0 * 2**restart)
                    # a run that starts with nothing feasible found yet is not cut short before
                    # it finds a feasible point (capped, a search with rare feasible points never
                    # reached them: compare_controllers' rasmc, 5 of 1000 feasible); it then ends
                    # `share` points later at the latest, so that the walk starts early
                    run_end = (
                        min(global_end, self.visited + share) if self.incumbent is not None else global_end
                    )
                    try:
                        self.global_run(restart, run_end, share)
                    except _Limit:
                        if self.visited >= global_end:
                            raise
                    restart += 1
                    if self.incumbent is not None and (before is None or self.incumbent[0] < before[0]):
                        # the run found a better basin: polish it now, on at most LOCAL_SHARE
                        local_end = min(global_end, self.visited + max(int(LOCAL_SHARE * self.n), 1))
                        try:
                            self.local_phase(local_end, global_end)
                        except _Limit:
                            if self.visited >= global_end:
                                raise
            except _Limit:
                pass
            while self.visited < self.n:  # the tail: local phases from the incumbent
                if self.incumbent is None:  # nothing feasible to start from: more restarts
                    if restart >= MAX_RESTARTS:
                        return
                    self.global_run(restart, self.n)
                    restart += 1
                    continue
                self.local_phase(self.n)
        except (_Budget, _Limit):
            return


def run_cma_search(
    problem: TuningProblem,
    study: optuna.Study,
    n_trials: int,
    *,
    progress: bool = True,
    warm_start: dict[str, float] | None = None,
) -> dict:
    """Run (or resume) the search until the study holds ``n_trials`` complete trials;
    ``warm_start``: tuned gains (clipped to the box) that are the first run's mean and its
    first candidate.  Returns a summary (restarts, populations, trials per phase, interrupted)."""
    memo = _Evaluations(problem, study, problem.space, progress, n_trials)
    summary = {"restarts": 0, "populations": [], "interrupted": False}
    try:
        with StopFlag() as stop:
            path = _Search(memo, problem.spec.optimizer.seed, problem.space.d, n_trials, stop, summary)
            path.warm = warm_point(study, problem, warm_start)
            if memo.n_total < n_trials:
                path.search()
            summary["interrupted"] = summary["interrupted"] or stop.requested
            summary["local_rounds"] = path.local_rounds
    finally:
        memo.close()
    summary.update({"trials_search": memo.n_search, "trials_polish": memo.n_local})
    return summary


def first_population(study: optuna.Study, problem: TuningProblem, d: int) -> int:
    """The first run's population, chosen once and kept in the study
    (:data:`SEARCH_ATTR`) so that a resumed run replays the same search."""
    from ...sim.engine import LANES

    state = study.user_attrs.get(SEARCH_ATTR)
    if state is None:
        state = {
            "first_population": default_population(d, len(problem.instances.labels), LANES, FIRST_BLOCKS)
        }
        with_retries(lambda: study.set_user_attr(SEARCH_ATTR, state), "store the search settings")
    return int(state["first_population"])


def warm_point(
    study: optuna.Study, problem: TuningProblem, gains: dict[str, float] | None
) -> np.ndarray | None:
    """The warm start in the unit box (clipped), chosen by the study's first run and kept in
    the study (:data:`SEARCH_ATTR`): a resumed run replays the same first generation."""
    state = dict(study.user_attrs.get(SEARCH_ATTR) or {})
    if "warm_start_u" not in state:
        u = None
        if gains is not None and study.get_trials(deepcopy=False) == []:
            x = np.array([[gains[n] for n in problem.space.names]])
            u = [float(v) for v in np.clip(problem.space.to_unit(x)[0], 0.0, 1.0)]
        state["warm_start_u"] = u
        with_retries(lambda: study.set_user_attr(SEARCH_ATTR, state), "store the search settings")
    u = state["warm_start_u"]
    return None if u is None else np.array(u, float)


def _same(a: tuple, b: tuple, rtol: float = 1e-4) -> bool:
    """Two keys equal up to a relative improvement of rtol (a stall, not progress)."""
    return a[0] == b[0] and abs(a[1] - b[1]) <= rtol * abs(b[1]) and abs(a[2] - b[2]) <= rtol * abs(b[2])


def scalar_key(f: float, g) -> float:
    """One number ordering points like :func:`feasibility_order` (for Nelder–Mead) as long
    as feasible objectives stay below :data:`BIG`."""
    v = float(violation(np.asarray(g, float)[None, :])[0])
    return float(f) if v == 0 else BIG * (1.0 + min(v, 1e12))


def nelder_mead(simplex: np.ndarray, *, xatol: float = 1e-5, max_iter: int = 10_000):
    """Nelder–Mead (coefficients 1, 2, ½, ½) in the unit box as a generator: it yields the
    points it needs (the start simplex; then an iteration's four trial points — reflection,
    expansion, outside and inside contraction — or a shrink's d points), clipped to the
    box, and is sent their values; the same path as the sequential method.  Ends when the
    simplex spans at most ``xatol`` (unit-box coordinates) or its best point stalls
    (:data:`WALKER_PATIENCE`)."""
    X = np.clip(np.asarray(simplex, float), 0.0, 1.0)
    F = np.asarray((yield X), float)
    best, since = np.inf, 0
    for _ in range(max_iter):
        o = np.argsort(F, kind="stable")
        X, F = X[o], F[o]
        best, since = (F[0], 0) if F[0] < best - 1e-9 * abs(best) else (best, since + 1)
        if np.max(np.abs(X[1:] - X[0])) <= xatol or since > WALKER_PATIENCE * len(X):
            return
        c = X[:-1].mean(axis=0)
        d = c - X[-1]
        P = np.clip(np.array([c + d, c + 2 * d, c + 0.5 * d, c - 0.5 * d]), 0.0, 1.0)
        fr, fe, foc, fic = yield P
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
            F[1:] = yield X[1:]


def _faces(u: np.ndarray) -> np.ndarray:
    """``u`` with one coordinate at 0 or at 1: the 2d projections onto the box's faces."""
    P = np.repeat(u[None, :], 2 * len(u), axis=0)
    for i in range(len(u)):
        P[2 * i, i], P[2 * i + 1, i] = 0.0, 1.0
    return P


def _simplex(u: np.ndarray, step: float, flip: bool = False, axes: np.ndarray | None = None) -> np.ndarray:
    """The start simplex at ``u``: one step along each coordinate axis towards the box's
    centre (``flip``: away from it), or along the rows of ``axes``; clipped to the box."""
    if axes is None:
        axes = np.diag(np.where(u <= 0.5, 1.0, -1.0))
    return np.vstack([u, np.clip(u + step * (-1.0 if flip else 1.0) * axes, 0.0, 1.0)])
