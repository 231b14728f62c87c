"""Local refinement of the best black-box trials (hybrid pipeline) and the SciPy DE engine.

Every local result is re-scored on the exact (unsmoothed) simulator and stored as a trial
of the same study, tagged with its origin (``ipopt``, ``nelder-mead``, ``powell``,
``scipy-de``); the per-run report (start and end gains, objective on the smoothed and exact
models, iterations, first-order optimality, wall time) goes to the study's user attributes
and to ``results/<study>/local_runs.csv``.  A local result worse on the exact simulator
than its warm start is flagged ``worse_than_start`` (the best-trial choice always takes
the best feasible trial, so the warm start stays the answer).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import optuna
import pandas as pd

from ..problem.tuning_problem import TuningProblem
from ..store.budget import n_complete
from ..store.trial_store import LOCAL_RUNS_ATTR, tell_external

__all__ = ["run_local_phase", "feasible_along_segment", "run_scipy_de"]


def _plain(d: dict) -> dict:
    return json.loads(json.dumps(d, default=lambda v: v.item() if hasattr(v, "item") else str(v)))


def run_local_phase(problem: TuningProblem, study: optuna.Study, out: Path) -> list[dict]:
    """Refine the ``n_local`` best feasible black-box trials not refined before."""
    from ..results.trials import trials_frame
    from .gradient import refine_ipopt
    from .scipy_search import refine_derivative_free

    o = problem.spec.optimizer
    runs = list(study.user_attrs.get(LOCAL_RUNS_ATTR, []))
    done = {r["start_trial"] for r in runs}
    results = {r["trial"] for r in runs if "trial" in r}  # this phase's own trials
    df = trials_frame(study, problem)
    obj = problem.objective_names[0]
    # every search trial may be a start, the default search's polish (origin polish) too
    starts = df[df.feasible & ~df.number.isin(results)].sort_values(obj).head(o.n_local)
    for row in starts.itertuples():
        n = int(row.number)
        if n in done:
            continue
        start = {name: float(getattr(row, name)) for name in problem.names}
        if o.local == "ipopt":
            r = refine_ipopt(problem, start, widths=o.smoothing, max_iter=o.local_iterations, start_trial=n)
            rec, end = r.as_row(), r.end_gains
            if not r.feasible_end:
                # IPOPT sees only the smooth constraints (Q ≻ 0, bounds): walk back towards
                # the feasible start until the exact constraints hold again
                end, t, f_end = feasible_along_segment(problem, start, end)
                rec.update(
                    {
                        "backtracked_to": t,
                        "exact_end": f_end,
                        "feasible_end": t > 0,
                        "worse_than_start": f_end > rec["exact_start"],
                        **{f"end_{k}": v for k, v in end.items()},
                    }
                )
        else:
            method = {"nelder-mead": "Nelder-Mead", "powell": "Powell"}[o.local]
            d = refine_derivative_free(
                problem, start, method=method, max_evals=o.local_iterations * 10, penalty=o.penalty
            )
            end = d["end"]
            ex = problem.evaluate(
                np.array([[start[k] for k in problem.names], [end[k] for k in problem.names]])
            )
            rec = {
                "start_trial": n,
                "method": method,
                "exact_start": float(ex.F[0, 0]),
                "exact_end": float(ex.F[1, 0]),
                "iterations": d["evaluations"],
                "first_order_optimality": None,
                "status": d["message"],
                "wall_s": d["wall_s"],
                "worse_than_start": bool(ex.F[1, 0] > ex.F[0, 0]),
                "feasible_end": bool(ex.feasible[1]),
                **{f"start_{k}": v for k, v in start.items()},
                **{f"end_{k}": v for k, v in end.items()},
            }
        numbers = tell_external(
            study,
            problem,
            np.array([[end[k] for k in problem.names]]),
            origin=o.local,
            extra=[{"local_start_trial": n}],
        )
        rec["trial"] = numbers[0]
        runs.append(_plain(rec))
        study.set_user_attr(LOCAL_RUNS_ATTR, runs)
    if runs:
        from ...safe_io import atomic_write_with

        atomic_write_with(out / "local_runs.csv", lambda tmp: pd.DataFrame(runs).to_csv(tmp, index=False))
    return runs


def feasible_along_segment(
    problem: TuningProblem, start: dict, end: dict, n_bisect: int = 8
) -> tuple[dict, float, float]:
    """Largest t in [0, 1] (bisection in search coordinates) whose point on the segment
    start → end is feasible on the exact simulator; returns (gains, t, objective)."""
    space = problem.space
    z0 = space.to_search(np.array([[start[k] for k in problem.names]]))[0]
    z1 = space.to_search(np.array([[end[k] for k in problem.names]]))[0]
    lo, hi = 0.0, 1.0
    for _ in range(n_bisect):
        mid = 0.5 * (lo + hi)
        ev = problem.evaluate(space.to_gains(z0 + mid * (z1 - z0)))
        lo, hi = (mid, hi) if ev.feasible[0] else (lo, mid)
    x = space.to_gains(z0 + lo * (z1 - z0))[0]
    f = float(problem.evaluate(x[None, :]).F[0, 0])
    return dict(zip(problem.names, map(float, x))), lo, f


def run_scipy_de(problem: TuningProblem, study: optuna.Study, total: int, out: Path) -> dict | None:
    """Differential evolution as the global engine; every generation is recorded as trials."""
    from .scipy_search import run_differential_evolution

    remaining = total - n_complete(study)
    if remaining <= 0:
        return None
    o = problem.spec.optimizer

    def record(X, ev):
        tell_external(study, problem, X, origin="scipy-de", evaluation=ev)

    summary = run_differential_evolution(
        problem, remaining, popsize=o.batch_size, seed=o.seed, penalty=o.penalty, record=record
    )
    study.set_user_attr("ehfls_scipy_de", _plain(summary))
    from ...safe_io import atomic_write_text

    atomic_write_text(out / "scipy_de.json", json.dumps(_plain(summary), indent=1))
    return summary
