"""Tuning on the calibrated plant vs tuning on the true plant (issue 22, "done when").

One 10 s closed-loop log of ``tests/rig_logs.py`` (the rig plant integrated with 64 RK4
steps per sample, noise on every channel, 16-bit force ADC, one sample of computation
delay) on a true plant (issue 15's mismatched plant, ``studies/calibration/true_plant.yaml``,
or one drawn in the docs/model.md §2.4 box with ``--draw SEED``); ``calibrate`` on it (the
defaults) writes the calibrated plant file.  The quick-start study (``studies/quickstart.yaml``:
RASMC, sine reference, step and random disturbances, rig sensors, mean RMSE) is run with
``--n-trials`` on each plant as its nominal model (``plant:``), the best trial of each is
exported, and both gain sets are simulated on the **true** plant in the study's scenarios
(``simulate --gains … --plant TRUE``).  Reported: each study's best objective on its own
plant, and each gain set's mean RMSE on the true plant, with the calibrated-over-true ratio.
Everything runs through the CLI (``python -m ehfls_tune.cli``) in a temporary folder.

    python benchmarks/calibrated_tuning.py [--n-trials 300] [--controller rasmc_chattering]
                                           [--disturbance step] [--draw SEED] [--json]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from rig_logs import CONTROLLERS, rig_run, true_plant, write_log  # noqa: E402

from ehfls_tune.calibration.fit import DEFAULT_PARAMETERS, calibrate  # noqa: E402
from ehfls_tune.calibration.log import load_log  # noqa: E402
from ehfls_tune.calibration.plantfile import (  # noqa: E402
    PLANT_UNITS,
    load_plant_file,
    plant_document,
    write_plant_file,
)

SCENARIOS = ("step", "random")  # the quick-start study's disturbances


def cli(*args: str) -> str:
    """stdout of one ``ehfls-tune`` command (raises with its stderr if it fails)."""
    p = subprocess.run(
        [sys.executable, "-m", "ehfls_tune.cli", *args], capture_output=True, text=True, cwd=ROOT
    )
    if p.returncode != 0:
        raise RuntimeError(f"ehfls-tune {' '.join(args)}: exit {p.returncode}: {p.stderr.strip()}")
    return p.stdout


def tune(folder: Path, name: str, plant_file: Path, n_trials: int) -> tuple[Path, float]:
    """The quick-start study on ``plant_file`` → (best gain file, best objective [N])."""
    spec = yaml.safe_load((ROOT / "studies" / "quickstart.yaml").read_text())
    spec.update(name=name, plant=str(plant_file))
    study = folder / f"{name}.yaml"
    study.write_text(yaml.safe_dump(spec, sort_keys=False))
    cli("run", str(study), "--n-trials", str(n_trials), "--results-dir", str(folder / "results"), "--quiet")
    gains = folder / f"gains_{name}.yaml"
    cli("export", str(folder / "results" / name), "--best", "-o", str(gains))
    return gains, mean_rmse(gains, plant_file)


def mean_rmse(gains: Path, plant_file: Path) -> float:
    """Mean RMSE [N] of ``gains`` on ``plant_file`` over the study's scenarios (sine
    reference, 2 s, rig sensors; the controller on the gain file's nominal model)."""
    rmse = []
    for d in SCENARIOS:
        out = cli(
            "simulate", "--gains", str(gains), "--plant", str(plant_file), "--disturbance", d,
            "--sensors", "rig", "--json",
        )  # fmt: skip
        rmse.append(json.loads(out)["rmse_N"])
    return float(np.mean(rmse))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n-trials", type=int, default=300)
    ap.add_argument("--controller", default="rasmc_chattering", choices=tuple(CONTROLLERS))
    ap.add_argument("--disturbance", default="step", choices=("none", "step", "random"))
    ap.add_argument("--duration", type=float, default=10.0, help="log length [s]")
    ap.add_argument("--seed", type=int, default=1, help="noise seed of the log")
    ap.add_argument("--draw", type=int, default=None, help="true plant drawn in the §2.4 box with this seed")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    t0 = time.perf_counter()
    true_file = ROOT / "studies" / "calibration" / "true_plant.yaml"
    with tempfile.TemporaryDirectory() as d:
        folder = Path(d)
        if a.draw is None:
            plant = load_plant_file(true_file).plant
        else:
            plant = true_plant(np.random.default_rng(a.draw))
            true_file = folder / "true_plant.yaml"
            doc = {
                "schema_version": 1,
                "kind": "ehfls_plant",
                "parameters": {
                    f: {"value": float(getattr(plant, f)), "unit": u} for f, u in PLANT_UNITS.items()
                },
                "provenance": {"method": f"drawn in the docs/model.md §2.4 box (seed {a.draw})"},
            }
            true_file.write_text(yaml.safe_dump(doc, sort_keys=False))
        log_path = folder / "log.csv"
        write_log(rig_run(plant, a.controller, a.disturbance, a.duration, seed=a.seed), log_path)
        log = load_log(log_path)
        r = calibrate(log, progress=False)
        cal_file = folder / "calibrated_plant.yaml"
        write_plant_file(plant_document(r, log), cal_file)
        _, best_true = tune(folder, "on_true", true_file, a.n_trials)
        g_cal, best_cal = tune(folder, "on_calibrated", cal_file, a.n_trials)
        cross = mean_rmse(g_cal, true_file)
    out = {
        "log": {
            "controller": a.controller,
            "disturbance": a.disturbance,
            "duration_s": a.duration,
            "seed": a.seed,
        },
        "true_plant": "issue 15 (studies/calibration/true_plant.yaml)"
        if a.draw is None
        else f"drawn, seed {a.draw}",
        "estimate_error": {n: r.estimates[n] / getattr(plant, n) - 1 for n in DEFAULT_PARAMETERS},
        "ci95": r.ci95,
        "n_trials": a.n_trials,
        "best_rmse_on_true_N": best_true,
        "best_rmse_on_calibrated_N": best_cal,
        "calibrated_gains_on_true_N": cross,
        "cross_over_true": cross / best_true,
        "wall_s": time.perf_counter() - t0,
    }
    if a.json:
        print(json.dumps(out, indent=1))
        return
    print(
        f"log: {a.controller}, {a.disturbance} disturbance, {a.duration:g} s; true plant {out['true_plant']}"
    )
    for n, e in out["estimate_error"].items():
        print(f"  {n:<28} error {100 * e:+.3f} %")
    print(f"quick-start study, {a.n_trials} trials, mean RMSE over step + random (sine, 2 s, rig sensors):")
    print(f"  tuned on the true plant, on the true plant:        {best_true:8.3f} N")
    print(f"  tuned on the calibrated plant, on that plant:      {best_cal:8.3f} N")
    print(
        f"  tuned on the calibrated plant, on the true plant:  {cross:8.3f} N ({100 * (cross / best_true - 1):+.2f} %)"
    )
    print(f"wall {out['wall_s']:.0f} s")


if __name__ == "__main__":
    main()
