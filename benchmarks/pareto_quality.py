"""Pareto front quality and search overhead of a two-objective study, against an
ε-constraint reference.

The study's search runs from scratch on a temporary SQLite storage (after compiling), as
``run`` drives it.  Its feasible trials are compared with the reference: for every bound b
of the second objective (default chattering ≤ 200, 100, 60, 35, 20, 10, 5, 2.5 V²), one
``ipop-cmaes`` run minimising the first objective alone under the extra constraint
``objective 2 ≤ b`` (same problem otherwise), ``--reference-trials`` evaluations each.
The reference runs are cached in ``--out`` (``reference_<study>_<hash>.json``, keyed by
the problem hash, the bounds and the budget) and reused.

Reported (``--json``: one object):

* ``ratio_by_bound``: best first objective of the study with objective 2 ≤ b, divided by the
  reference's (1 = as good; null: no trial of the study meets the bound);
* ``hypervolume`` / ``hypervolume_reference``: area dominated by the study's feasible trials
  / by every feasible trial of the reference runs, in the box first objective ∈ [0, 1.1 ·
  reference at the tightest bound], log10 objective 2 ∈ [log10 min bound, log10 max bound],
  both normalised to [0, 1] (reference point (1, 1));
* ``trials``, ``wall_s`` (the search after compiling), ``evaluate_ms_per_trial`` (inside
  ``TuningProblem.evaluate``) and ``ms_per_trial_overhead`` = (wall − evaluation) / trials:
  asking, telling, storage.

    python benchmarks/pareto_quality.py [studies/rasmc_pareto.yaml] [--n-trials N]
        [--sampler nsga2|optuna-nsga2|motpe] [--reference-trials 3000] [--bounds ...] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ehfls_tune.safe_io import guard_output  # noqa: E402
from ehfls_tune.tuning.problem.tuning_problem import TuningProblem  # noqa: E402
from ehfls_tune.tuning.spec.study_file import StudySpec, load_study_file  # noqa: E402

BOUNDS = (200.0, 100.0, 60.0, 35.0, 20.0, 10.0, 5.0, 2.5)
OUT = ROOT / "benchmarks" / "out" / "pareto_quality"


def with_changes(spec: StudySpec, **changes) -> StudySpec:
    d = spec.model_dump(mode="python")
    opt = {k: v for k, v in d["optimizer"].items() if k != "global_sampler"}
    opt.update(changes.pop("optimizer", {}))
    d.update(changes, optimizer=opt)
    return StudySpec.model_validate(d)


def _own_reference(path: Path) -> bool:
    """A reference file this script wrote (its first key)."""
    return path.read_text()[:8] == '{\n "key"'


def run_search(spec: StudySpec, base: Path, n_trials: int, tmp: Path) -> dict:
    """Run the study's search from scratch on a new SQLite storage; returns its feasible
    (objective 1, objective 2) points and timings."""
    from ehfls_tune.tuning.search.ask_tell import run_batches
    from ehfls_tune.tuning.search.cmaes_search import run_cma_search
    from ehfls_tune.tuning.search.nsga2_search import run_nsga2_search
    from ehfls_tune.tuning.search.study import open_study
    from ehfls_tune.tuning.store.trial_store import constraints_of, trial_record

    problem = TuningProblem(spec, base)
    problem.compile_ahead()  # compiling is not the search's time
    calls = []  # (start, end, rows) of every TuningProblem.evaluate call, timed alike for every search
    evaluate = problem.evaluate

    def timed(X, traces=False):
        t = time.perf_counter()
        try:
            return evaluate(X, traces=traces)
        finally:
            calls.append((t, time.perf_counter(), len(X)))

    problem.evaluate = timed
    url = f"sqlite:///{tmp / f'{spec.name}_{time.monotonic_ns()}.db'}"
    study = open_study(spec, url, spec.name)
    search = {"nsga2": run_nsga2_search, "ipop-cmaes": run_cma_search}.get(spec.optimizer.sampler)
    t0 = time.perf_counter()
    if search is not None:
        search(problem, study, n_trials, progress=False)
    else:
        run_batches(problem, study, n_trials, progress=False)
    wall = time.perf_counter() - t0
    trials = [t for t in study.get_trials(deepcopy=False) if t.state.name == "COMPLETE"]
    recs = [trial_record(t) for t in trials if all(g <= 0 for g in constraints_of(t))]
    return {
        "feasible": recs,
        "trials": len(trials),
        "wall_s": wall,
        "evaluate_s": sum(b - a for a, b, _ in calls),
        "overhead_by_quarter": overhead_by_quarter(calls, t0, t0 + wall),
    }


def overhead_by_quarter(calls: list[tuple], start: float, end: float) -> list[float]:
    """ms per trial outside the evaluation (ask, tell, storage), for each quarter of the
    trials in evaluation order: the time from the end of one simulator call to the start of
    the next over the rows it evaluates (flat when the search's cost does not grow)."""
    if not calls:
        return []
    prev_end = [start] + [b for _, b, _ in calls[:-1]]
    gaps = np.array([a - p for (a, _, _), p in zip(calls, prev_end)])  # before each call
    gaps[-1] += end - calls[-1][1]  # and after the last one
    rows = np.array([n for _, _, n in calls], float)
    first_row = np.cumsum(rows) - rows
    quarter = np.minimum((4 * first_row / rows.sum()).astype(int), 3)
    out = []
    for q in range(4):
        sel = quarter == q
        out.append(round(1e3 * float(gaps[sel].sum()) / max(float(rows[sel].sum()), 1.0), 3))
    return out


def points(spec: StudySpec, records: list[dict]) -> np.ndarray:
    """(objective 1, objective 2) of ``spec`` for trial records of its problem (objective 2
    a worst-case metric, read from the per-scenario values: also for single-objective runs)."""
    from ehfls_tune.tuning.spec.labels import METRIC_FIELDS

    o2 = spec.objectives[1]
    field = METRIC_FIELDS[o2.metric] + "@"
    out = [
        (rec["objectives"][0], max(v for k, v in rec["per_scenario"].items() if k.startswith(field)))
        for rec in records
    ]
    return np.array(out, float).reshape(-1, 2)


def best_by_bound(F: np.ndarray, bounds) -> dict[str, float | None]:
    """Least objective 1 among points with objective 2 ≤ b, per bound (None: none)."""
    out = {}
    for b in bounds:
        ok = F[:, 1] <= b if len(F) else np.zeros(0, bool)
        out[f"{b:g}"] = float(F[ok, 0].min()) if ok.any() else None
    return out


def hypervolume(F: np.ndarray, box: tuple[float, float, float]) -> float:
    """Area dominated by the points F (objective 1, objective 2) in the normalised box
    (objective 1 / f1_max, log10 objective 2 between log10 c_lo and log10 c_hi), reference
    point (1, 1): 0 (nothing inside) … 1."""
    f1_max, c_lo, c_hi = box
    if not len(F):
        return 0.0
    x = F[:, 0] / f1_max
    y = (np.log10(np.maximum(F[:, 1], c_lo)) - math.log10(c_lo)) / (math.log10(c_hi) - math.log10(c_lo))
    inside = (x < 1) & (y < 1)
    x, y = x[inside], y[inside]
    if not len(x):
        return 0.0
    o = np.argsort(x, kind="stable")
    x, y = x[o], np.minimum.accumulate(y[o])
    widths = np.diff(np.append(x, 1.0))
    return float(np.sum(widths * (1.0 - y)))


def non_dominated(F: np.ndarray) -> np.ndarray:
    """The non-dominated rows of two-objective points, sorted by objective 1."""
    if not len(F):
        return F
    F = F[np.lexsort((F[:, 1], F[:, 0]))]
    keep = F[:, 1] < np.minimum.accumulate(np.append(np.inf, F[:-1, 1]))
    return F[keep]


def reference(spec: StudySpec, base: Path, bounds, n_ref: int, tmp: Path, out: Path, redo: bool) -> dict:
    """The ε-constraint reference (cached in ``out``)."""
    key = f"{spec.problem_hash(base)}_{n_ref}_" + "-".join(f"{b:g}" for b in bounds)
    path = out / f"reference_{spec.name}_{spec.problem_hash(base)}.json"
    if path.is_file() and not redo:
        ref = json.loads(path.read_text())
        if ref.get("key") == key:
            return ref
    obj2 = spec.objectives[1]
    if obj2.aggregate != "worst":
        raise SystemExit(f"{spec.name}: objective 2 must be a worst-case metric (a constraint bounds it)")
    runs, found = {}, []
    for b in bounds:
        sub = with_changes(
            spec,
            name=f"{spec.name}_eps",
            objectives=[spec.objectives[0].model_dump()],
            constraints=[c.model_dump() for c in spec.constraints] + [{"type": obj2.metric, "max": b}],
            optimizer={"sampler": "ipop-cmaes"},
        )
        r = run_search(sub, base, n_ref, tmp)
        F = points(spec, r["feasible"])
        best = float(F[:, 0].min()) if len(F) else None
        runs[f"{b:g}"] = {"best": best, "trials": r["trials"], "wall_s": round(r["wall_s"], 2)}
        found.append(F)
        print(
            f"reference: {obj2.label} <= {b:g}: best {best} ({r['wall_s']:.0f} s)",
            file=sys.stderr,
            flush=True,
        )
    front = non_dominated(np.vstack(found))
    ref = {
        "key": key,
        "study": spec.name,
        "trials_per_bound": n_ref,
        "by_bound": runs,
        "front": front.tolist(),
    }
    out.mkdir(parents=True, exist_ok=True)
    guard_output(path, "--out", own=_own_reference, force=True)
    path.write_text(json.dumps(ref, indent=1))
    return ref


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study", nargs="?", default=str(ROOT / "studies" / "rasmc_pareto.yaml"))
    ap.add_argument("--n-trials", type=int, default=0, help="the search's budget (0: the study file's)")
    ap.add_argument("--sampler", default=None, help="another multi-objective sampler than the file's")
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--reference-trials", type=int, default=3000, help="ipop-cmaes evaluations per bound")
    ap.add_argument("--bounds", type=float, nargs="+", default=list(BOUNDS))
    ap.add_argument("--redo-reference", action="store_true")
    ap.add_argument("--out", default=str(OUT))
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    a = ap.parse_args()
    spec, base = load_study_file(a.study)
    if len(spec.objectives) != 2:
        raise SystemExit(f"{a.study}: pareto_quality needs a study with two objectives")
    changes = {}
    if a.sampler:
        changes["sampler"] = a.sampler
    if a.seed is not None:
        changes["seed"] = a.seed
    run_spec = with_changes(spec, optimizer=changes) if changes else spec
    bounds = sorted(a.bounds, reverse=True)
    with tempfile.TemporaryDirectory() as tmpd:
        tmp = Path(tmpd)
        ref = reference(spec, base, bounds, a.reference_trials, tmp, Path(a.out), a.redo_reference)
        n = a.n_trials or spec.optimizer.n_trials
        res = run_search(run_spec, base, n, tmp)
    res["F"] = points(spec, res["feasible"])
    ref_best = {k: v["best"] for k, v in ref["by_bound"].items()}
    best = best_by_bound(res["F"], bounds)
    tight = ref_best[f"{bounds[-1]:g}"]
    if tight is None:
        raise SystemExit(
            f"the reference found no feasible point with {spec.objectives[1].label} <= {bounds[-1]:g}; "
            "raise --reference-trials or loosen --bounds"
        )
    box = (1.1 * tight, bounds[-1], bounds[0])
    hv, hv_ref = hypervolume(res["F"], box), hypervolume(np.array(ref["front"]).reshape(-1, 2), box)
    report = {
        "study": spec.name,
        "sampler": run_spec.optimizer.sampler,
        "seed": run_spec.optimizer.seed,
        "trials": res["trials"],
        "wall_s": round(res["wall_s"], 2),
        "evaluate_ms_per_trial": round(1e3 * res["evaluate_s"] / max(res["trials"], 1), 3),
        "ms_per_trial_overhead": round(1e3 * (res["wall_s"] - res["evaluate_s"]) / max(res["trials"], 1), 3),
        "ms_per_trial_overhead_by_quarter": res["overhead_by_quarter"],
        "hypervolume": round(hv, 5),
        "hypervolume_reference": round(hv_ref, 5),
        "hypervolume_ratio": round(hv / hv_ref, 4) if hv_ref else None,
        "ratio_by_bound": {
            k: (None if best[k] is None or not ref_best[k] else round(best[k] / ref_best[k], 4)) for k in best
        },
        "best_by_bound": best,
        "reference_by_bound": ref_best,
        "reference_trials_per_bound": ref["trials_per_bound"],
    }
    if a.json:
        print(json.dumps(report, indent=1))
        return
    for k, v in report.items():
        print(f"{k}: {v}")


if __name__ == "__main__":
    main()
