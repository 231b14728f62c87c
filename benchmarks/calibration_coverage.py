"""Coverage of the calibration's 95 % intervals on logs the calibrator did not make (issue 22).

N independent 10 s multisine logs from ``tests/rig_logs.py`` (the rig plant integrated with
64 RK4 steps per sample, the disturbance actuator moving between samples, noise on every
channel, 16-bit force ADC, one sample of computation delay), each with its own true plant
(log-uniform in the docs/model.md §2.4 box), noise seed, controller (PI, ABC, smooth RASMC,
chattering RASMC, in turn) and disturbance (none, step, random, in turn); each calibrated
with the defaults (four parameters, all channels).  Per parameter: coverage of the 95 %
interval, bias (mean relative error), median |error| / half-width, median half-width, and
the wall time.

    python benchmarks/calibration_coverage.py [--logs 40] [--duration 10] [--seed 0] [--json]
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
sys.path.insert(0, str(ROOT / "tests"))

from rig_logs import CONTROLLERS, rig_run, true_plant, write_log  # noqa: E402

from ehfls_tune.calibration.fit import DEFAULT_PARAMETERS, CalibrationError, calibrate  # noqa: E402
from ehfls_tune.calibration.log import load_log  # noqa: E402

DISTURBANCES = ("none", "step", "random")


def one_log(i: int, seed: int, duration: float, folder: Path) -> dict:
    """Generate log i, calibrate it, and score each estimate against the truth."""
    rng = np.random.default_rng(seed * 1000 + i)
    plant = true_plant(rng)
    ctrl = tuple(CONTROLLERS)[i % len(CONTROLLERS)]
    dist = DISTURBANCES[(i // len(CONTROLLERS)) % len(DISTURBANCES)]
    run = rig_run(plant, ctrl, dist, duration, seed=seed * 1000 + i)
    path = folder / f"log{i}.csv"
    write_log(run, path)
    t0 = time.perf_counter()
    try:
        r = calibrate(load_log(path), progress=False)
    except CalibrationError as exc:  # a refused fit: no interval at all
        return {"log": i, "controller": ctrl, "disturbance": dist, "refused": str(exc), "wall_s": 0.0}
    wall = time.perf_counter() - t0
    params = {}
    for n in DEFAULT_PARAMETERS:
        true, est, ci = getattr(plant, n), r.estimates[n], r.ci95[n]
        row = {"true": true, "estimate": est, "ci95": ci, "error": est / true - 1}
        if ci is not None:
            half = 0.5 * math.log(ci[1] / ci[0])
            row.update(
                covered=bool(ci[0] <= true <= ci[1]),
                half_width=math.exp(half) - 1,
                error_over_halfwidth=abs(math.log(est / true)) / half if half > 0 else math.inf,
            )
        params[n] = row
    out = {"log": i, "controller": ctrl, "disturbance": dist, "wall_s": wall, "parameters": params}
    for key in ("ci95_method", "residual_whiteness"):
        if hasattr(r, key):
            out[key] = getattr(r, key)
    return out


def summary(rows: list[dict]) -> dict:
    """Coverage, bias, median |error|/half-width and half-width per parameter."""
    out = {"n_logs": len(rows), "coverage": {}, "bias": {}, "median_error_over_halfwidth": {}}
    out["median_half_width"], out["identified"], out["max_abs_error"] = {}, {}, {}
    out["refused"] = [r["log"] for r in rows if "refused" in r]
    fitted = [r for r in rows if "refused" not in r]
    for n in DEFAULT_PARAMETERS:
        ps = [r["parameters"][n] for r in fitted]
        ident = [p for p in ps if p["ci95"] is not None]
        out["identified"][n] = len(ident)
        out["bias"][n] = float(np.mean([p["error"] for p in ps]))
        out.setdefault("bias_se", {})[n] = float(
            np.std([p["error"] for p in ps], ddof=1) / math.sqrt(len(ps))
        )
        out.setdefault("bias_by_disturbance", {})[n] = {
            d: float(np.mean([r["parameters"][n]["error"] for r in fitted if r["disturbance"] == d]))
            for d in DISTURBANCES
            if any(r["disturbance"] == d for r in fitted)
        }
        out.setdefault("median_half_width_by_disturbance", {})[n] = {
            d: float(
                np.median(
                    [r["parameters"][n].get("half_width", math.nan) for r in fitted if r["disturbance"] == d]
                )
            )
            for d in DISTURBANCES
            if any(r["disturbance"] == d for r in fitted)
        }
        out["max_abs_error"][n] = float(np.max(np.abs([p["error"] for p in ps])))
        out["coverage"][n] = float(np.mean([p["covered"] for p in ident])) if ident else None
        out["median_error_over_halfwidth"][n] = (
            float(np.median([p["error_over_halfwidth"] for p in ident])) if ident else None
        )
        out["median_half_width"][n] = float(np.median([p["half_width"] for p in ident])) if ident else None
    walls = [r["wall_s"] for r in fitted]
    white = [r["residual_whiteness"] for r in fitted if "residual_whiteness" in r]
    if white:
        out["coloured_logs"] = sum(any(p < 0.01 for p in w.values()) for w in white)
    out["wall_s"] = {"total": float(np.sum(walls)), "median_per_log": float(np.median(walls))}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--logs", type=int, default=40)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--rows", action="store_true", help="with --json: every log's figures too")
    a = ap.parse_args()
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as d:
        rows = []
        for i in range(a.logs):
            rows.append(one_log(i, a.seed, a.duration, Path(d)))
            if not a.json and "refused" in rows[-1]:
                print(f"log {i:3d} refused: {rows[-1]['refused']}")
            elif not a.json:
                r = rows[-1]
                errs = " ".join(
                    f"{n.split('_')[0]} {100 * p['error']:+.2f}%"
                    + (
                        ""
                        if p["ci95"] is None
                        else f"±{100 * p['half_width']:.2f}{'' if p['covered'] else '!'}"
                    )
                    for n, p in r["parameters"].items()
                )
                print(f"log {i:3d} {r['controller']:<17} {r['disturbance']:<7} {r['wall_s']:5.1f} s  {errs}")
    out = summary(rows)
    out["wall_s"]["benchmark"] = time.perf_counter() - t0
    out["duration_s"] = a.duration
    if a.json:
        if a.rows:
            out["rows"] = rows
        print(json.dumps(out, indent=1))
        return
    if out["refused"]:
        print(f"refused fits: logs {out['refused']}")
    print(
        f"\n{out['n_logs']} logs of {a.duration:g} s; calibration {out['wall_s']['median_per_log']:.1f} s median"
    )
    print(
        f"{'parameter':<28} {'coverage':>9} {'bias %':>8} {'med |e|/hw':>11} {'med hw %':>9} {'max|e| %':>9}"
    )
    for n in DEFAULT_PARAMETERS:
        cov, hw, eh = out["coverage"][n], out["median_half_width"][n], out["median_error_over_halfwidth"][n]
        print(
            f"{n:<28} {'-' if cov is None else f'{100 * cov:.0f} %':>9} {100 * out['bias'][n]:>+8.3f} "
            f"{100 * out['bias_se'][n]:>6.3f} "
            f"{'-' if eh is None else f'{eh:.2f}':>11} {'-' if hw is None else f'{100 * hw:.3f}':>9} "
            f"{100 * out['max_abs_error'][n]:>9.3f}"
        )


if __name__ == "__main__":
    main()
