"""Local refinement on a finished study: the best black-box trial refined by IPOPT (smoothed
rollout, exact re-scoring) with the stability requirements in the NLP and without them (only
Q ≻ 0; the walk back of the hybrid pipeline), by Nelder–Mead (exact simulator), and
differential evolution with the study's trial budget — objective on the exact simulator,
feasibility, iterations and wall time; plus the smoothed objective against the exact one at
the start and the gradient check of the NLP's stability constraints (their Jacobian against
central differences of the study's own constraints).

    python benchmarks/local_refinement.py [results/rasmc_step ...] [--iterations 60] [--ipopt-only] [--json]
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
from ehfls_tune.tuning.search.gradient import SmoothedRollout, refine_ipopt  # noqa: E402
from ehfls_tune.tuning.search.local import feasible_along_segment  # noqa: E402
from ehfls_tune.tuning.search.scipy_search import refine_derivative_free, run_differential_evolution  # noqa: E402
from ehfls_tune.tuning.search.stability_nlp import StabilityBlock, jacobian_check  # noqa: E402


def ipopt_row(r, problem) -> dict:
    """The figures of one IPOPT refinement (:class:`~ehfls_tune.tuning.search.gradient.LocalResult`),
    with the constraints IPOPT's own end violates on the exact simulator and certificate."""
    ev = problem.evaluate(np.array([[r.ipopt_gains[n] for n in problem.names]]))
    return {
        "violated_at_ipopt_end": [n for n, g in zip(problem.constraint_names, ev.G[0]) if not g <= 0],
        "exact_start": r.exact_start,
        "exact_end": r.exact_end,
        "feasible_end": r.feasible_end,
        "smoothed_start": r.smoothed_start,
        "smoothed_end": r.smoothed_end,
        "exact_ipopt_end": r.exact_ipopt_end,
        "feasible_ipopt_end": r.feasible_ipopt_end,
        "backoff_share": r.backoff_share,
        "iterations": r.iterations,
        "first_order_optimality": r.first_order_optimality,
        "status": r.status,
        "certificate_passes": r.certificate_passes,
        "wall_s": r.wall_s,
    }


def study_figures(path: str, iterations: int, ipopt_only: bool) -> dict:
    """Every figure of one results folder (see the module docstring)."""
    res = open_results(path)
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
    exact0 = problem.evaluate(np.array([[start[n] for n in problem.names]]))
    smooth0 = SmoothedRollout(problem).evaluate(problem.gains_of(start))
    out["agreement"] = {
        "exact_rmse_N": exact0.scored["rmse_N"][0].tolist(),
        "smoothed_rmse_N": smooth0["rmse_N"].tolist(),
    }
    block = StabilityBlock(problem)
    z0 = problem.space.trust_box(start, 0.5)[2]
    out["gradient_check"] = {
        k: {"rel_error": c["rel_error"], "nlp": c["nlp"].tolist(), "fd": c["fd"].tolist()}
        for k, c in jacobian_check(block, np.array(z0)).items()
    }
    r = refine_ipopt(problem, start, max_iter=iterations, start_trial=int(best["number"]))
    out["ipopt_certificate"] = ipopt_row(r, problem)
    r = refine_ipopt(problem, start, max_iter=iterations, start_trial=int(best["number"]), certificate=False)
    out["ipopt"] = ipopt_row(r, problem)
    out["ipopt"]["exact_ipopt_end"] = r.exact_ipopt_end
    if not r.feasible_ipopt_end:  # what the hybrid pipeline recorded before: walked back to feasibility
        t0 = time.perf_counter()
        _, t, f = feasible_along_segment(problem, start, r.ipopt_gains)
        out["ipopt"].update(
            {"walked_back_to": t, "exact_end_feasible": f, "wall_s": r.wall_s + time.perf_counter() - t0}
        )
    if ipopt_only:
        return out

    nm = refine_derivative_free(
        problem,
        start,
        method="Nelder-Mead",
        max_evals=10 * iterations,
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
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("results", nargs="*", default=[str(ROOT / "results" / "rasmc_step")])
    ap.add_argument("--iterations", type=int, default=60)
    ap.add_argument("--ipopt-only", action="store_true", help="leave out Nelder-Mead and DE")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    for path in a.results:
        out = study_figures(path, a.iterations, a.ipopt_only)
        if a.json:
            print(json.dumps(out))
        else:
            report(out)


def report(out: dict) -> None:
    """The figures of :func:`study_figures` as text."""
    obj = out["objective"]
    print(
        f"{out['study']}: best black-box trial {out['best_trial']} of {out['n_trials']}, {obj} = {out['black_box_best']:.6g}"
    )
    ag = out["agreement"]
    print(
        "  smoothed vs exact rmse at the start [N]: "
        + ", ".join(f"{s:.6g} vs {e:.6g}" for s, e in zip(ag["smoothed_rmse_N"], ag["exact_rmse_N"]))
    )
    print(
        "  gradient check (NLP Jacobian vs central differences of the study's constraints, max rel. error): "
        + ", ".join(f"{k} {c['rel_error']:.1e}" for k, c in out["gradient_check"].items())
    )
    for key, label in (
        ("ipopt_certificate", "IPOPT, certificate in the NLP"),
        ("ipopt", "IPOPT, Q only (before)"),
    ):
        i = out[key]
        print(
            f"  {label}: {i['exact_start']:.6g} -> {i['exact_end']:.6g} exact, feasible {i['feasible_end']} "
            f"(IPOPT's own end {i['exact_ipopt_end']:.6g}, feasible {i['feasible_ipopt_end']}; back-off share "
            f"{i['backoff_share']}), {i['iterations']} it, status {i['status']}, "
            f"{i['certificate_passes']} certificate passes, {i['wall_s']:.1f} s"
        )
        if i["violated_at_ipopt_end"]:
            print(f"      IPOPT's own end violates: {', '.join(i['violated_at_ipopt_end'])}")
        if "walked_back_to" in i:
            print(
                f"      walked back to t = {i['walked_back_to']:.3f} of the step: {i['exact_end_feasible']:.6g} feasible"
            )
    if "nelder_mead" not in out:
        return
    i = out["ipopt"]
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
