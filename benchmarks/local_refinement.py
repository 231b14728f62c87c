"""Local refinement on a finished study: the best black-box trial refined by IPOPT (smoothed
rollout, exact re-scoring) and by Nelder–Mead (exact simulator), and differential
evolution with the study's trial budget — objective on the exact simulator and wall time.

    python benchmarks/local_refinement.py [results/rasmc_step] [--iterations 60] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ehfls_tune.api import open_results  # noqa: E402
from ehfls_tune.tuning.gradient import refine_ipopt  # noqa: E402
from ehfls_tune.tuning.local import feasible_along_segment  # noqa: E402
from ehfls_tune.tuning.scipy_search import refine_derivative_free, run_differential_evolution  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("results", nargs="?", default=str(ROOT / "results" / "rasmc_step"))
    ap.add_argument("--iterations", type=int, default=60)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    res = open_results(a.results)
    problem = res.problem()
    best = res.best()
    start = {n: float(best[n]) for n in problem.names}
    obj = problem.objective_names[0]
    out = {
        "study": res.name,
        "objective": obj,
        "best_trial": int(best["number"]),
        "black_box_best": float(best[obj]),
        "n_trials": int(len(res.trials)),
    }
    r = refine_ipopt(problem, start, max_iter=a.iterations, start_trial=int(best["number"]))
    out["ipopt"] = {
        "exact_start": r.exact_start,
        "exact_end": r.exact_end,
        "smoothed_end": r.smoothed_end,
        "iterations": r.iterations,
        "first_order_optimality": r.first_order_optimality,
        "status": r.status,
        "wall_s": r.wall_s,
        "feasible_end": r.feasible_end,
    }
    if not r.feasible_end:  # what the hybrid pipeline records: walked back to feasibility
        t0 = time.perf_counter()
        _, t, f = feasible_along_segment(problem, start, r.end_gains)
        out["ipopt"].update(
            {"walked_back_to": t, "exact_end_feasible": f, "wall_s": r.wall_s + time.perf_counter() - t0}
        )
    nm = refine_derivative_free(
        problem,
        start,
        method="Nelder-Mead",
        max_evals=10 * a.iterations,
        penalty=problem.spec.optimizer.penalty,
    )
    ex = problem.evaluate(np.array([[nm["end"][n] for n in problem.names]]))
    out["nelder_mead"] = {
        "exact_end": float(ex.F[0, 0]),
        "feasible_end": bool(ex.feasible[0]),
        "evaluations": nm["evaluations"],
        "wall_s": nm["wall_s"],
    }
    t0 = time.perf_counter()
    de = run_differential_evolution(
        problem,
        len(res.trials),
        popsize=problem.spec.optimizer.batch_size,
        seed=problem.spec.optimizer.seed,
        penalty=problem.spec.optimizer.penalty,
    )
    ex = problem.evaluate(np.array([[de["best"][n] for n in problem.names]]))
    out["differential_evolution"] = {
        "exact_best": float(ex.F[0, 0]),
        "feasible": bool(ex.feasible[0]),
        "evaluations": de["evaluations"],
        "generations": de["generations"],
        "wall_s": time.perf_counter() - t0,
    }
    if a.json:
        print(json.dumps(out))
        return
    print(
        f"{out['study']}: best black-box trial {out['best_trial']} of {out['n_trials']}, {obj} = {out['black_box_best']:.6g}"
    )
    i = out["ipopt"]
    print(
        f"  IPOPT (smoothed rollout): {i['exact_start']:.6g} -> {i['exact_end']:.6g} exact "
        f"({i['smoothed_end']:.6g} smoothed), {i['iterations']} it, status {i['status']}, "
        f"feasible {i['feasible_end']}, {i['wall_s']:.1f} s"
    )
    if "walked_back_to" in i:
        print(
            f"      walked back to t = {i['walked_back_to']:.3f} of the step: {i['exact_end_feasible']:.6g} feasible"
        )
    n = out["nelder_mead"]
    print(
        f"  Nelder-Mead (exact):      {i['exact_start']:.6g} -> {n['exact_end']:.6g}, {n['evaluations']} evals, "
        f"feasible {n['feasible_end']}, {n['wall_s']:.1f} s"
    )
    d = out["differential_evolution"]
    print(
        f"  differential evolution:   {d['exact_best']:.6g} after {d['evaluations']} evals "
        f"({d['generations']} generations), feasible {d['feasible']}, {d['wall_s']:.1f} s"
    )


if __name__ == "__main__":
    main()
