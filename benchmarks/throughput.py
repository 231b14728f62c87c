"""Throughput of the batched numba engine (RASMC), next to the hand-written C reference.

Throughput = n_candidates × simulated seconds / wall second, on scenario reference
``sine``, disturbance ``step`` (2 s, ideal sensors, nominal plant), ``n_sub`` = 10 RK4
substeps per 1 ms sample.  Every timing is the best of ``--repeats`` calls after an
untimed warm-up call (that first call compiles the kernel or loads it from numba's
disk cache, and starts the thread pool).  Measure on a quiet machine if you can; the
numba/C ratio is always taken from timings made side by side in the same run.

Peak memory is measured with ``tracemalloc`` during one extra, untimed call: it counts
the Python and numpy allocations of the call (gain matrix, output arrays, scenario
arrays already built are not counted), not numba's internal per-block work arrays or
the C library's stack.  The process-wide ``resource.getrusage`` maxrss is reported too
(``maxrss_MB`` in JSON; it only ever grows, so it is an upper bound for the whole run).

Usage (from the repository root)::

    python benchmarks/throughput.py                      # table, batches 1 64 1024 8192
    python benchmarks/throughput.py --batch 1024 --json  # one JSON object on stdout
    python benchmarks/throughput.py --gains random --no-c --repeats 5
"""

from __future__ import annotations

import argparse
import json
import resource
import shutil
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # `python benchmarks/throughput.py` from anywhere
    sys.path.insert(0, str(ROOT))

import numba  # noqa: E402

from benchmarks.c_reference import build as cref  # noqa: E402
from ehfls_tune.model.scenarios import Scenario, build_instances  # noqa: E402
from ehfls_tune.sim.simulate import simulate  # noqa: E402

DEFAULT_BATCHES = (1, 64, 1024, 8192)
NUMPY_BATCH = 64
#: stable but non-trivial RASMC gains: h, beta, c1, c2, k1_bar, k2_bar, eps1, eps2, eps3, phi
TILED_GAINS = np.array([10.0, 1.0, 300.0, 300.0, 9e4, 300.0, 1e-19, 1e-25, 1e-5, 0.0])


def gain_matrix(kind: str, n: int, seed: int) -> np.ndarray:
    """(n, 10) RASMC gains: the tiled stable set, or log-uniform random gains (phi = 0)."""
    if kind == "tiled":
        return np.tile(TILED_GAINS, (n, 1))
    g9 = cref.random_gains(n, np.random.default_rng(seed))
    return np.hstack([g9, np.zeros((n, 1))])


def best_times(fns, repeats: int) -> list[float]:
    """Best wall time of each function over ``repeats`` rounds.  The functions are
    called in turn within each round, so on a noisy machine they see the same load
    and their ratio is meaningful."""
    best = [np.inf] * len(fns)
    for _ in range(max(1, repeats)):
        for i, fn in enumerate(fns):
            t0 = time.perf_counter()
            fn()
            best[i] = min(best[i], time.perf_counter() - t0)
    return best


def traced_peak_MB(fn) -> float:
    """Peak traced (Python + numpy) allocation of one call, MB."""
    tracemalloc.start()
    tracemalloc.reset_peak()
    try:
        fn()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return peak / 1e6


def maxrss_MB() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3  # Linux: kB


def c_available(no_c: bool) -> tuple[bool, str]:
    if no_c:
        return False, "disabled (--no-c)"
    if shutil.which("gcc") is None:
        return False, "gcc not found"
    try:
        cref.build()
    except RuntimeError as exc:
        return False, str(exc).splitlines()[0]
    return True, ""


def measure(
    batch: int,
    *,
    inst,
    gains_kind: str,
    seed: int,
    n_sub: int,
    repeats: int,
    use_c: bool,
    threads: int,
    with_numpy: bool,
) -> dict:
    """Time numba (and optionally C / numpy) at one batch size; returns a result row."""
    sim_s = inst.n_samples * 1e-3
    G = gain_matrix(gains_kind, batch, seed)
    ref, xc = inst.reference[0], inst.disturbance[0]

    def numba_call():
        return simulate("rasmc", G, inst, n_sub=n_sub)

    def c_call():
        return cref.run(G[:, :9], ref, xc, n_sub=n_sub, n_threads=threads)

    res = numba_call()  # warm-up (compile / cache load)
    c_out = c_call() if use_c else None  # warm-up (library load)
    walls = best_times([numba_call, c_call] if use_c else [numba_call], repeats)
    wall = walls[0]
    row = {
        "batch": batch,
        "wall_s": wall,
        "throughput": batch * sim_s / wall,
        "peak_memory_MB": traced_peak_MB(numba_call),
        "memory_method": "tracemalloc",
        "sim_seconds_per_run": sim_s,
        "n_sub": n_sub,
        "threads": threads,
        "gains": gains_kind,
        "repeats": repeats,
        "diverged_runs": int(res.diverged.sum()),
    }
    if use_c:
        c_wall = walls[1]
        rm_nb, rm_c = res.rmse_N[:, 0], c_out["rmse"]
        rel = np.abs(rm_nb - rm_c) / np.maximum(np.abs(rm_c), 1e-300)
        row.update(
            c_wall_s=c_wall,
            c_throughput=batch * sim_s / c_wall,
            ratio_vs_c=c_wall / wall,
            rmse_rel_diff_vs_c=float(rel.max()),
            diverged_flags_equal_c=bool(np.all(res.diverged[:, 0] == c_out["diverged"])),
        )
    if with_numpy:
        (np_wall,) = best_times([lambda: cref.run_numpy(G[:, :9], ref, xc, n_sub=n_sub)], 1)
        row.update(numpy_wall_s=np_wall, numpy_throughput=batch * sim_s / np_wall)
    row["maxrss_MB"] = maxrss_MB()
    return row


def print_table(rows: list[dict], use_c: bool, c_note: str, threads: int) -> None:
    def fmt(x, spec):
        return format(x, spec) if x is not None else "-"

    print(
        f"RASMC, scenario sine/step, {rows[0]['sim_seconds_per_run']:g} s, "
        f"n_sub={rows[0]['n_sub']}, gains={rows[0]['gains']}, {threads} threads, "
        f"best of {rows[0]['repeats']}"
    )
    print("throughput = n_candidates x simulated s / wall s  [sim-s/s]")
    if not use_c:
        print(f"C reference: {c_note}")
    head = (
        f"{'batch':>6} {'numba':>10} {'wall ms':>9} {'C ref':>10} {'C ms':>9} "
        f"{'numba/C':>8} {'numpy':>9} {'peak MB':>8} {'RMSE rel diff':>13}"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        print(
            f"{r['batch']:6d} {r['throughput']:10.4g} {r['wall_s'] * 1e3:9.2f} "
            f"{fmt(r.get('c_throughput'), '10.4g'):>10} "
            f"{fmt(r['c_wall_s'] * 1e3 if 'c_wall_s' in r else None, '9.2f'):>9} "
            f"{fmt(r.get('ratio_vs_c'), '8.3f'):>8} "
            f"{fmt(r.get('numpy_throughput'), '9.4g'):>9} "
            f"{r['peak_memory_MB']:8.3f} "
            f"{fmt(r.get('rmse_rel_diff_vs_c'), '13.2e'):>13}"
        )
    print(
        "numba/C = throughput ratio (>1: numba faster); numpy = run_numpy at batch "
        f"{NUMPY_BATCH} only; peak MB = tracemalloc peak of one call (Python + numpy "
        "allocations, not numba's internal block arrays)"
    )
    one = next((r for r in rows if r["batch"] == 1), None)
    if one is not None:
        c_part = f", C reference {one['c_wall_s'] * 1e3:.2f} ms" if "c_wall_s" in one else ""
        print(f"batch 1: numba {one['wall_s'] * 1e3:.2f} ms per call{c_part}")
    if use_c:
        worst = max(r["rmse_rel_diff_vs_c"] for r in rows)
        flags = all(r["diverged_flags_equal_c"] for r in rows)
        print(
            f"numba vs C agreement: max relative RMSE difference {worst:.2e} over all "
            f"batches; diverged flags equal: {flags}"
        )
    print(f"process maxrss: {rows[-1]['maxrss_MB']:.1f} MB")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--batch",
        type=int,
        action="append",
        help=f"batch size (repeatable; default {' '.join(map(str, DEFAULT_BATCHES))}, "
        "with --json exactly one, default 1024)",
    )
    ap.add_argument(
        "--json", action="store_true", help="print exactly one JSON object (needs a single --batch)"
    )
    ap.add_argument("--repeats", type=int, default=3, help="best of k timed calls (default 3)")
    ap.add_argument("--no-c", action="store_true", help="skip the C reference")
    ap.add_argument(
        "--no-numpy",
        action="store_true",
        help=f"skip the numpy-loop reference (table mode, batch {NUMPY_BATCH})",
    )
    ap.add_argument(
        "--gains",
        choices=("tiled", "random"),
        default="tiled",
        help="tiled stable gain set (default) or log-uniform random gains",
    )
    ap.add_argument("--seed", type=int, default=0, help="seed of --gains random")
    ap.add_argument("--n-sub", type=int, default=10, help="RK4 substeps per sample (default 10)")
    args = ap.parse_args(argv)

    if args.json:
        if args.batch and len(args.batch) > 1:
            ap.error("--json takes a single --batch")
        batches = args.batch or [1024]
    else:
        batches = args.batch or list(DEFAULT_BATCHES)
    if any(b < 1 for b in batches) or args.repeats < 1 or args.n_sub < 1:
        ap.error("--batch, --repeats and --n-sub must be >= 1")

    use_c, c_note = c_available(args.no_c)
    threads = numba.get_num_threads()
    inst = build_instances([Scenario(reference="sine", disturbance="step", duration_s=2.0)])
    rows = [
        measure(
            b,
            inst=inst,
            gains_kind=args.gains,
            seed=args.seed,
            n_sub=args.n_sub,
            repeats=args.repeats,
            use_c=use_c,
            threads=threads,
            with_numpy=(not args.json and not args.no_numpy and b == NUMPY_BATCH),
        )
        for b in batches
    ]
    if args.json:
        row = rows[0]
        if not use_c:
            row["c_reference"] = c_note
        print(json.dumps(row))
    else:
        print_table(rows, use_c, c_note, threads)
    return 0


if __name__ == "__main__":
    sys.exit(main())
