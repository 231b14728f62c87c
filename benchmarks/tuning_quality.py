"""Tuning quality: best feasible objective against trials and against wall seconds, for
every search on the committed single-objective studies, next to a long reference run.

Each (study, search) pair runs the study's problem from scratch in a temporary results
folder (SQLite storage, the toolkit's own runner, so storage and polish costs count) with
the same trial budget.  Searches: ``tpe``, ``cmaes`` (Optuna's, penalty), ``ipop-cmaes``
(the default), ``random``, ``de`` (SciPy DE) and ``hybrid`` (TPE, then IPOPT from the best
trial).  ``--reference`` runs ``ipop-cmaes`` with ``--reference-trials`` (≥ 5 000)
evaluations per study and stores the result as ``reference_<study>.json`` in the output
folder; later runs draw it.  Writes ``tuning_quality.csv`` / ``.md`` / ``.png`` (one row
of two panels per study) and ``curves.csv``.

    python benchmarks/tuning_quality.py [--studies quickstart rasmc_step] [--searches ...]
        [--trials N] [--reference [--reference-trials 5000]] [--out benchmarks/out/tuning_quality]
        [--time-to-target]

``--time-to-target`` (each study file's budget unless ``--trials`` is given) also writes
``time_to_target.csv`` / ``.md``: per study and search, the trials (and their share of the
budget) and wall seconds until the best feasible objective first reaches 1.05 × and
1.01 × the reference run's best.  Every run starts cold: a study's ``warm_start`` is
dropped.

The default (quickstart and rasmc_step, 600 trials per run, six searches) takes tens of
minutes on 2 shared cores (the ask/tell samplers pay Optuna's per-trial storage);
``--trials 0`` uses each study file's budget; ``--studies all`` adds rasmc_random, rasmc_robust, rasmc_hybrid
and the three compare_controllers sub-studies.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ehfls_tune.app.run import _run_single  # noqa: E402
from ehfls_tune.tuning.results.trials import trials_frame  # noqa: E402
from ehfls_tune.tuning.spec.study_file import ComparisonSpec, StudySpec, load_study_file  # noqa: E402

SEARCHES = {
    "tpe": {"type": "optuna", "sampler": "tpe"},
    "cmaes": {"type": "optuna", "sampler": "cmaes"},
    "ipop-cmaes": {"type": "optuna", "sampler": "ipop-cmaes"},
    "random": {"type": "optuna", "sampler": "random"},
    "de": {"type": "scipy-de", "sampler": "random"},
    "hybrid": {"type": "hybrid", "sampler": "tpe", "local": "ipopt", "n_local": 1, "local_iterations": 60},
}
DEFAULT_STUDIES = ["quickstart", "rasmc_step"]
ALL_STUDIES = [
    "quickstart",
    "rasmc_step",
    "rasmc_random",
    "rasmc_robust",
    "rasmc_hybrid",
    "compare_controllers",
]


def single_objective_specs(names: list[str]) -> list[tuple[str, StudySpec, Path]]:
    out = []
    for name in names:
        spec, base = load_study_file(ROOT / "studies" / f"{name}.yaml")
        subs = spec.studies() if isinstance(spec, ComparisonSpec) else [spec]
        out += [(s.name, s, base) for s in subs if len(s.objectives) == 1]
    return out


def with_search(spec: StudySpec, search: str) -> StudySpec:
    d = spec.model_dump(mode="python")
    opt = {k: v for k, v in d["optimizer"].items() if k not in ("global_sampler", "warm_start")}
    opt.update({"local": None, **SEARCHES[search]})
    d["optimizer"] = opt
    return StudySpec.model_validate(d)


def run_one(spec: StudySpec, base: Path, n_trials: int, tmp: Path) -> tuple[pd.DataFrame, float]:
    """Run a study from scratch; returns trials (with best-so-far and seconds since start) and wall."""
    out = tmp / f"{spec.name}_{time.monotonic_ns()}"
    t0, wall0 = dt.datetime.now(), time.perf_counter()
    run = _run_single(
        spec, base, n_trials=n_trials, storage=None, study_name=spec.name, out=out, progress=False
    )
    wall = time.perf_counter() - wall0
    import optuna

    from ehfls_tune.tuning.problem.tuning_problem import TuningProblem
    from ehfls_tune.tuning.store.storage import make_storage

    study = optuna.load_study(study_name=spec.name, storage=make_storage(run.storage))
    df = trials_frame(study, TuningProblem(spec, base))
    df = df[df.state == "COMPLETE"].sort_values("number").reset_index(drop=True)
    obj = spec.objectives[0].label
    df["best_feasible"] = df[obj].where(df.feasible).cummin().ffill()
    df["seconds"] = [(dt.datetime.fromisoformat(s) - t0).total_seconds() for s in df.datetime_complete]
    return df, wall


def reach(df: pd.DataFrame, target: float) -> tuple[float, float]:
    hit = df[df.best_feasible <= target]
    return (np.nan, np.nan) if hit.empty else (int(hit.index[0]) + 1, float(hit.seconds.iloc[0]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--studies", nargs="+", default=DEFAULT_STUDIES, help="study names, or 'all'")
    ap.add_argument("--searches", nargs="+", default=list(SEARCHES), choices=list(SEARCHES))
    ap.add_argument(
        "--trials", type=int, default=None, help="trial budget per run (0: each study file's; default 600)"
    )
    ap.add_argument(
        "--time-to-target",
        action="store_true",
        help="trials and seconds to 1.05x and 1.01x the reference (default budget: each study file's)",
    )
    ap.add_argument("--reference", action="store_true", help="(re)compute the long reference runs")
    ap.add_argument("--reference-trials", type=int, default=5000)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "out" / "tuning_quality"))
    a = ap.parse_args()
    if a.trials is None:
        a.trials = 0 if a.time_to_target else 600
    names = ALL_STUDIES if a.studies == ["all"] else a.studies
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, curves = [], []
    with tempfile.TemporaryDirectory() as tmpd:
        tmp = Path(tmpd)
        for name, spec, base in single_objective_specs(names):
            ref_file = out / f"reference_{name}.json"
            obj = spec.objectives[0].label
            if a.reference:
                df, wall = run_one(with_search(spec, "ipop-cmaes"), base, max(a.reference_trials, 5000), tmp)
                best = df[df.feasible].sort_values(obj).head(1)
                ref = {
                    "study": name,
                    "objective": obj,
                    "evaluations": int(len(df)),
                    "wall_s": wall,
                    "best": float(best[obj].iloc[0]) if len(best) else None,
                    "gains": {n: float(best[n].iloc[0]) for n in spec.tune} if len(best) else None,
                }
                ref_file.write_text(json.dumps(ref, indent=1))
                print(f"reference {name}: {ref['best']} after {ref['evaluations']} evaluations, {wall:.0f} s")
            ref = json.loads(ref_file.read_text()) if ref_file.is_file() else None
            n = a.trials or spec.optimizer.n_trials
            for search in a.searches:
                df, wall = run_one(with_search(spec, search), base, n, tmp)
                best = float(df.best_feasible.iloc[-1]) if len(df) else np.nan
                row = {
                    "study": name,
                    "search": search,
                    "trials": int(len(df)),
                    "wall_s": round(wall, 1),
                    "best_feasible": best,
                    "n_feasible": int(df.feasible.sum()),
                }
                if ref and ref.get("best"):
                    row["reference"] = ref["best"]
                    row["ratio_to_reference"] = best / ref["best"]
                    for k in (1.05, 1.01):
                        row[f"trials_to_{k}ref"], row[f"seconds_to_{k}ref"] = reach(df, k * ref["best"])
                rows.append(row)
                curves.append(df[["number", "seconds", "best_feasible"]].assign(study=name, search=search))
                print(
                    " ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()),
                    flush=True,
                )
    table = pd.DataFrame(rows)
    table.to_csv(out / "tuning_quality.csv", index=False)
    (out / "tuning_quality.md").write_text(
        table.to_markdown(index=False, floatfmt=".4g") if _has_tabulate() else table.to_string(index=False)
    )
    pd.concat(curves).to_csv(out / "curves.csv", index=False)
    if a.time_to_target:
        _time_to_target(table, out)
    _figure(pd.concat(curves), out, names)
    print(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print(f"written: {out}/tuning_quality.csv, .md, .png, curves.csv")


def _time_to_target(table: pd.DataFrame, out: Path) -> None:
    """time_to_target.csv / .md: trials (share of the budget) and seconds to 1.05x / 1.01x."""
    from ehfls_tune.safe_io import guard_output

    if "reference" not in table:
        print("--time-to-target: no reference run in the output folder (run --reference first)")
        return
    t = table[["study", "search", "trials", "reference", "best_feasible", "ratio_to_reference"]].copy()
    for k in (1.05, 1.01):
        t[f"trials_to_{k}"] = table[f"trials_to_{k}ref"]
        t[f"share_{k}"] = table[f"trials_to_{k}ref"] / table.trials
        t[f"seconds_to_{k}"] = table[f"seconds_to_{k}ref"]
    own = lambda q: q.name.startswith("time_to_target.")  # noqa: E731 - this script's own outputs
    csv = guard_output(out / "time_to_target.csv", "--out", own=own, force=True, writer="tuning_quality.py")
    md = guard_output(out / "time_to_target.md", "--out", own=own, force=True, writer="tuning_quality.py")
    t.to_csv(csv, index=False)
    md.write_text(t.to_markdown(index=False, floatfmt=".4g") if _has_tabulate() else t.to_string(index=False))
    print(t.to_string(index=False, float_format=lambda v: f"{v:.4g}"))


def _has_tabulate() -> bool:
    try:
        import tabulate  # noqa: F401

        return True
    except ImportError:
        return False


def _figure(curves: pd.DataFrame, out: Path, names: list[str]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    studies = list(dict.fromkeys(curves.study))
    fig, axes = plt.subplots(len(studies), 2, figsize=(11, 3.2 * len(studies)), squeeze=False)
    for row, study in zip(axes, studies):
        ref_file = out / f"reference_{study}.json"
        ref = json.loads(ref_file.read_text()).get("best") if ref_file.is_file() else None
        for search, c in curves[curves.study == study].groupby("search", sort=False):
            row[0].plot(np.arange(1, len(c) + 1), c.best_feasible, label=search)
            row[1].plot(c.seconds, c.best_feasible, label=search)
        for ax, xl in zip(row, ("trials", "wall seconds")):
            if ref:
                ax.axhline(ref, color="k", ls="--", lw=0.8, label="reference")
                ax.axhline(1.05 * ref, color="k", ls=":", lw=0.8, label="1.05 × reference")
            ax.set_yscale("log")
            ax.set_xlabel(xl)
            ax.set_ylabel("best feasible objective")
            ax.set_title(study)
            ax.grid(alpha=0.3)
        row[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "tuning_quality.png", dpi=110)


if __name__ == "__main__":
    main()
