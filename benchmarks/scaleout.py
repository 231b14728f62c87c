"""Scale-out figures: trials/s with 1 and 2 workers on PostgreSQL, and the storage
overhead per trial on SQLite and PostgreSQL (same study, same seed budget).

    python benchmarks/scaleout.py [--study studies/rasmc_hybrid.yaml] [--trials 300]
    [--pg postgresql://postgres@127.0.0.1:5432/test] [--json]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
import uuid
from pathlib import Path

import numpy as np
import optuna

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ehfls_tune.tuning.problem.tuning_problem import TuningProblem  # noqa: E402
from ehfls_tune.tuning.spec.study_file import load_study  # noqa: E402
from ehfls_tune.tuning.store.budget import n_complete  # noqa: E402
from ehfls_tune.tuning.store.storage import make_storage  # noqa: E402


def workers_run(study: Path, url: str, n_trials: int, workers: int) -> float:
    name = f"bench_{uuid.uuid4().hex[:8]}"
    cmd = [
        sys.executable,
        "-m",
        "ehfls_tune.cli",
        "worker",
        str(study),
        "--storage",
        url,
        "--study-name",
        name,
        "--n-trials",
        str(n_trials),
        "--quiet",
    ]
    # create the study first so that start-up is not timed
    subprocess.run(cmd[:-3] + ["--n-trials", "1", "--quiet"], check=True)
    t0 = time.perf_counter()
    procs = [subprocess.Popen(cmd + ["--rank", str(r + 1)]) for r in range(workers)]
    for p in procs:
        p.wait()
    wall = time.perf_counter() - t0
    done = n_complete(optuna.load_study(study_name=name, storage=make_storage(url)))
    return (done - 1) / wall


def storage_overhead(url: str, n: int = 200) -> float:
    """Seconds of storage work per trial for the writes a batch trial makes
    (ask, one suggest, the record attribute, 3 constraints, tell) without any simulation."""
    study = optuna.create_study(storage=make_storage(url), study_name=f"ovh_{uuid.uuid4().hex[:8]}")
    t0 = time.perf_counter()
    for _ in range(n):
        t = study.ask()
        t.suggest_float("h", 1, 10)
        t.set_user_attr("ehfls", {"constraints": [-1.0] * 3, "objectives": [1.0], "origin": "optuna"})
        for k in ("diverged", "saturation_fraction", "q_margin"):
            t.set_constraint(k, -1.0)
        study.tell(t, 1.0)
    return (time.perf_counter() - t0) / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--study", default=str(ROOT / "studies" / "rasmc_hybrid.yaml"))
    ap.add_argument("--trials", type=int, default=300)
    ap.add_argument("--pg", default="postgresql://postgres@127.0.0.1:5432/test")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    spec, base = load_study(a.study)
    TuningProblem(spec, base).evaluate(np.ones((1, len(spec.tune))))  # compile / load the cache
    one = workers_run(Path(a.study), a.pg, a.trials, 1)
    two = workers_run(Path(a.study), a.pg, a.trials, 2)
    with tempfile.TemporaryDirectory() as d:
        sq = storage_overhead(f"sqlite:///{d}/o.db")
    pg = storage_overhead(a.pg)
    out = {
        "study": Path(a.study).stem,
        "trials": a.trials,
        "trials_per_s_1_worker": one,
        "trials_per_s_2_workers": two,
        "speedup_2_over_1": two / one,
        "storage_s_per_trial_sqlite": sq,
        "storage_s_per_trial_postgresql": pg,
    }
    if a.json:
        print(json.dumps(out))
        return
    print(f"{out['study']}, {a.trials} trials, PostgreSQL storage")
    print(f"  1 worker : {one:8.1f} trials/s")
    print(f"  2 workers: {two:8.1f} trials/s   speed-up {two / one:.2f}x")
    print(
        f"  storage time per trial (ask + attrs + constraints + tell): "
        f"SQLite {1e3 * sq:.1f} ms, PostgreSQL {1e3 * pg:.1f} ms"
    )
    print(
        "  (1 worker spends per trial: storage above + one share of the batch's simulation and "
        "sampled-data certificate)"
    )


if __name__ == "__main__":
    main()
