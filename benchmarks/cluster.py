"""Batches of a study on Dask distributed (``run --cluster``): one process with 2 threads
against a LocalCluster of 1 and of 2 worker processes (1 thread each), the overhead per
generation (submit, transfer, gather) and a projection to 8, 32 and 128 workers.

    python benchmarks/cluster.py [--study studies/rasmc_robust.yaml] [--batches 10,20,40]
    [--repeats 3] [--json]

The batches are generation-sized slices of the committed trials in visit order
(``results/<study>/trials.csv``: what the default search really evaluates; ipop-cmaes on 10
gains starts with 10 candidates per generation, its restarts double that, the polish
evaluates ≥ 16 points).  Each batch is evaluated the three ways side by side, and F and G
are checked to be bit-identical to the one-process evaluation.

Per cluster call: ``compute_s`` of each chunk is timed inside the worker; the generation's
compute is its longest chunk (the critical path), ``overhead_s`` = wall − that (submit,
transfer, scheduling, gather, assembling), split into its lead-in (submit to the last
chunk's compute done, less the longest compute), tail (that chunk's result reaching the
driver) and the assembling (``CallStats``; wall clocks of one host).  The projection uses the per-candidate cost
of one thread and the overhead per chunk measured here (see the closing note).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ehfls_tune.tuning.problem.cluster import Cluster, chunk_bounds  # noqa: E402
from ehfls_tune.tuning.problem.tuning_problem import TuningProblem  # noqa: E402
from ehfls_tune.tuning.spec.study_file import load_study_file  # noqa: E402

PROJECT_WORKERS = (8, 32, 128)


def batches_of(problem: TuningProblem, study: Path, sizes: list[int]) -> list[np.ndarray]:
    """Consecutive slices of the committed trials (visit order), from the middle of the run."""
    csv = ROOT / "results" / study.stem / "trials.csv"
    X = pd.read_csv(csv).sort_values("number")[problem.names].to_numpy()
    start, out = len(X) // 2, []
    for n in sizes:
        out.append(X[start : start + n])
        start += n
    return out


def one_process(problem: TuningProblem, batches, repeats: int, threads: int) -> list[dict]:
    import numba

    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    rows = []
    for X in batches:
        walls = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            ev = problem.evaluate(X)
            walls.append(time.perf_counter() - t0)
        rows.append({"n": len(X), "wall_s": statistics.median(walls), "F": ev.F, "G": ev.G})
    return rows


def on_cluster(problem: TuningProblem, batches, repeats: int, workers: int, reference) -> dict:
    t0 = time.perf_counter()
    with Cluster(f"local:{workers}", quiet=True) as cluster:
        cluster.attach(problem)
        start_s = time.perf_counter() - t0
        rows = []
        for X, ref in zip(batches, reference):
            cluster.calls.clear()
            for _ in range(repeats):
                ev = problem.evaluate(X)
            identical = np.array_equal(ev.F, ref["F"], equal_nan=True) and np.array_equal(
                ev.G, ref["G"], equal_nan=True
            )
            calls = list(cluster.calls)
            med = lambda f, calls=calls: statistics.median(f(c) for c in calls)  # noqa: E731
            rows.append(
                {
                    "n": len(X),
                    "chunks": len(calls[0].compute_s),
                    "wall_s": med(lambda c: c.wall_s),
                    "compute_s": med(lambda c: max(c.compute_s)),
                    "compute_total_s": med(lambda c: sum(c.compute_s)),
                    "overhead_s": med(lambda c: c.overhead_s),
                    "overhead_share": med(lambda c: c.overhead_s / max(c.compute_s)),
                    # where the overhead goes (medians; CallStats): submit → the last chunk's
                    # compute done, less the longest compute; → its result here; assembling
                    "lead_in_s": med(lambda c: c.lead_in_s),
                    "tail_s": med(lambda c: c.tail_s),
                    "assemble_s": med(lambda c: c.assemble_s),
                    "identical": bool(identical),
                }
            )
        problem.spread = None
    return {"workers": workers, "startup_s": start_s, "batches": rows}


def projection(problem: TuningProblem, one: dict, two: dict, sizes: list[int]) -> dict:
    """Generation wall time and speed-up at 8, 32, 128 workers from the measured cost per
    candidate on one thread and the overhead per chunk (1 → 2 chunks)."""
    n_inst = len(problem.instances.labels)
    per_cand = statistics.median(r["compute_total_s"] / r["n"] for r in two["batches"])
    o1 = statistics.median(r["overhead_s"] for r in one["batches"])
    o2 = statistics.median(r["overhead_s"] for r in two["batches"])
    per_chunk = max(o2 - o1, 0.0)
    fixed = max(o1 - per_chunk, 0.0)
    out = {"per_candidate_s": per_cand, "overhead_fixed_s": fixed, "overhead_per_chunk_s": per_chunk}
    table = {}
    for w in PROJECT_WORKERS:
        table[w] = {}
        for n in sizes:
            bounds = chunk_bounds(n, n_inst, w)
            longest = max(b - a for a, b in bounds)
            t = longest * per_cand + fixed + per_chunk * len(bounds)
            table[w][n] = {"chunks": len(bounds), "wall_s": t, "speedup": n * per_cand / t}
    out["by_workers"] = table
    return out


def note(problem: TuningProblem, proj: dict) -> str:
    n_inst = len(problem.instances.labels)
    return (
        "Projection: a generation of n candidates takes (largest chunk) × "
        f"{proj['per_candidate_s'] * 1e3:.1f} ms per candidate + {proj['overhead_fixed_s'] * 1e3:.1f} ms "
        f"+ {proj['overhead_per_chunk_s'] * 1e3:.2f} ms per chunk; speed-up against one thread.  It assumes "
        "workers as fast per core as this machine's, a scheduler whose cost grows linearly in the chunks "
        "as measured from 1 to 2 workers here, transfers as cheap as on localhost (the problem is shipped "
        "once; a chunk carries its rows of X and returns F, G and the metrics, a few kB), and — the limit — "
        f"at most one chunk per lane block: {n_inst} instances per candidate, so a chunk holds at least "
        f"{16 // np.gcd(16, n_inst)} candidates and a generation of n candidates keeps at most n/"
        f"{16 // np.gcd(16, n_inst)} workers busy (scenario instances are not split across workers).  "
        "Measured on the shared 2-core machine: compare the figures of one run only."
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", default="studies/rasmc_robust.yaml")
    ap.add_argument("--batches", default="10,20,40", help="generation sizes (candidates per evaluate call)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    sizes = [int(s) for s in args.batches.split(",")]
    spec, base = load_study_file(ROOT / args.study)
    problem = TuningProblem(spec, base)
    batches = batches_of(problem, Path(args.study), sizes)
    problem.compile_ahead()
    problem.evaluate(batches[0])  # every kernel built and warm before timing
    local = one_process(problem, batches, args.repeats, threads=2)
    one = on_cluster(problem, batches, args.repeats, 1, local)
    two = on_cluster(problem, batches, args.repeats, 2, local)
    proj = projection(problem, one, two, sizes)
    result = {
        "study": spec.name,
        "instances": len(problem.instances.labels),
        "one_process_2_threads": [{"n": r["n"], "wall_s": r["wall_s"]} for r in local],
        "local_cluster_1": one,
        "local_cluster_2": two,
        "speedup_2_workers_vs_1_process": [r["wall_s"] / c["wall_s"] for r, c in zip(local, two["batches"])],
        "max_overhead_share_2_workers": max(r["overhead_share"] for r in two["batches"]),
        "projection": proj,
        "note": note(problem, proj),
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print(f"{spec.name}: {result['instances']} instances per candidate; medians of {args.repeats} calls")
    print(
        f"{'n':>4} {'1 proc 2 thr s':>15} {'1 worker s':>11} {'2 workers s':>12} "
        f"{'compute s':>10} {'overhead s':>11} {'overhead %':>11} {'identical':>9}"
    )
    for r, a, b in zip(local, one["batches"], two["batches"]):
        print(
            f"{r['n']:>4} {r['wall_s']:>15.3f} {a['wall_s']:>11.3f} {b['wall_s']:>12.3f} "
            f"{b['compute_s']:>10.3f} {b['overhead_s']:>11.4f} {100 * b['overhead_share']:>10.1f}% "
            f"{a['identical'] and b['identical']!s:>9}"
        )
    print(
        "overhead on 2 workers, ms: lead-in (submit, scheduling, pick-up) + tail (result back) + assembling"
    )
    for b in two["batches"]:
        print(
            f"  n={b['n']}: {1e3 * b['lead_in_s']:.1f} + {1e3 * b['tail_s']:.1f} + {1e3 * b['assemble_s']:.1f}"
            " (medians: their sum is near, not equal to, the median overhead)"
        )
    print(
        f"cluster start-up (LocalCluster, attach, warm-up): {one['startup_s']:.1f} s, {two['startup_s']:.1f} s"
    )
    print("projected generation speed-up against one thread:")
    for w, by_n in proj["by_workers"].items():
        print(f"  {w:>4} workers: " + ", ".join(f"n={n}: {v['speedup']:.1f}×" for n, v in by_n.items()))
    print(result["note"])


if __name__ == "__main__":
    main()
