"""Coverage of the calibration's 95 % intervals on logs the calibrator did not make (issue 22).

N independent 10 s multisine logs from ``tests/rig_logs.py`` (the rig plant integrated with
64 RK4 steps per sample, the disturbance actuator moving between samples, noise on every
channel, 16-bit force ADC, one sample of computation delay), each with its own true plant
(log-uniform in the docs/model.md §2.4 box), noise seed, controller (PI, ABC, smooth RASMC,
chattering RASMC, in turn) and disturbance (none, step, random, in turn); each calibrated
with the defaults (four parameters, all channels).  Per parameter: coverage of the 95 %
interval (with its Clopper–Pearson 95 % interval and the binomial probability of covering
that few at a true 95 %), bias (mean relative error), median |error| / half-width, median
half-width, and the wall time.  A log's error is mostly its noise draw, so the mean error of
N logs scatters by its standard error (``bias_se``), dominated by the logs that inform a
parameter least; ``z_mean`` (the mean of error / σ, σ = half-width / 1.96 in log) and the
inverse-variance weighted bias ``bias_weighted`` tell a bias of the method from that
scatter (issue 22).

    python benchmarks/calibration_coverage.py [--logs 40] [--duration 10] [--seed 0] [--json] [--rows]
    python benchmarks/calibration_coverage.py --summarize ROWS.json   # a --json --rows output again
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

from rig_logs import CONTROLLERS, NOISE, rig_run, true_plant, write_log  # noqa: E402

from ehfls_tune.calibration.fit import (  # noqa: E402
    DEFAULT_PARAMETERS,
    STATE_SCALE,
    CalibrationError,
    _Problem,
    calibrate,
)
from ehfls_tune.calibration.intervals import floored_inverse  # noqa: E402
from ehfls_tune.calibration.log import load_log  # noqa: E402
from ehfls_tune.model.parameters import PAPER_PARAMETERS  # noqa: E402

DISTURBANCES = ("none", "step", "random")
Z95 = 1.959963984540054
NOMINAL_COVERAGE = 0.95


def oracle(run, log, n_sub: int) -> dict[str, float]:
    """z of the first-order noise term at the truth: −(JᵀJ)⁻¹Jᵀr / σ with J and r of the true
    plant from its true initial state, each channel weighted by 1/(its true noise σ), J with
    the initial state as the calibrator's.  For a noise independent of J this is exactly
    N(0, 1) (σ the white-noise σ of that J): the error the log's own noise draw gives an
    estimator that knows the model, the noise level and where to linearise — what no
    correct interval of this log covers when |z| > 1.96."""
    plant = run.plant
    prob = _Problem(
        log, PAPER_PARAMETERS, list(DEFAULT_PARAMETERS), {}, {c: 1 / NOISE[c] for c in log.outputs}, n_sub
    )
    f0 = float(run.true_force_N[0])  # the rig starts at rest on its reference
    s0 = np.array([f0, 0.0, f0 / plant.piston_area_m2])
    x = np.concatenate(
        [
            prob.scaled({n: getattr(plant, n) for n in DEFAULT_PARAMETERS}),
            (s0 - prob.state_guess) / STATE_SCALE,
        ]
    )
    J, r = prob.jac(x), prob.fun(x)
    cov = floored_inverse(J.T @ J)
    dx = -cov @ (J.T @ r)
    return {n: float(dx[k] / math.sqrt(cov[k, k])) for k, n in enumerate(DEFAULT_PARAMETERS)}


def one_log(i: int, seed: int, duration: float, folder: Path, with_oracle: bool = False) -> dict:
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
    if with_oracle:
        for n, z in oracle(run, load_log(path), r.n_sub).items():
            params[n]["oracle_z"] = z
    return out


def interval_statistics(ident: list[dict]) -> dict:
    """Over the logs whose interval of a parameter exists (rows of :func:`one_log`): z = log
    error / σ per log (σ = the log half-width / 1.96), its mean (with its standard error) and
    spread, the inverse-variance weighted bias (relative, with its standard error if the σ are
    right), and the coverage's Clopper–Pearson 95 % interval and binomial tail probability
    P(covered <= observed | 95 %)."""
    from scipy.stats import beta, binom

    if not ident:
        return {}
    err = np.array([math.log(p["estimate"] / p["true"]) for p in ident])
    sig = np.array([0.5 * math.log(p["ci95"][1] / p["ci95"][0]) / Z95 for p in ident])
    z = err / sig
    n, k = len(ident), sum(bool(p["covered"]) for p in ident)
    w = 1.0 / sig**2
    zo = [p["oracle_z"] for p in ident if "oracle_z" in p]
    orc = (
        {
            "oracle_coverage": float(np.mean(np.abs(zo) <= Z95)),
            "oracle_z_mean": float(np.mean(zo)),
            "oracle_z_std": float(np.std(zo, ddof=1)) if len(zo) > 1 else math.nan,
        }
        if len(zo) == len(ident)
        else {}
    )
    return orc | {
        "z_mean": float(np.mean(z)),
        "z_mean_se": float(np.std(z, ddof=1) / math.sqrt(n)) if n > 1 else math.nan,
        "z_std": float(np.std(z, ddof=1)) if n > 1 else math.nan,
        "bias_weighted": float(math.expm1(np.sum(w * err) / np.sum(w))),
        "bias_weighted_se": float(1.0 / math.sqrt(np.sum(w))),
        "coverage_interval": [
            float(beta.ppf(0.025, k, n - k + 1)) if k > 0 else 0.0,
            float(beta.ppf(0.975, k + 1, n - k)) if k < n else 1.0,
        ],
        "coverage_p": float(binom.cdf(k, n, NOMINAL_COVERAGE)),
    }


def summary(rows: list[dict]) -> dict:
    """Coverage, bias, median |error|/half-width and half-width per parameter, and the
    statistics of :func:`interval_statistics`."""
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
        for key, value in interval_statistics(ident).items():
            out.setdefault(key, {})[n] = value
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
    ap.add_argument(
        "--oracle",
        action="store_true",
        help="also the first-order noise term at the truth per log (oracle_z; oracle_coverage, oracle_z_mean)",
    )
    ap.add_argument("--summarize", metavar="ROWS.json", help="summarize a saved --json --rows output instead")
    a = ap.parse_args()
    t0 = time.perf_counter()
    rows = []
    if a.summarize:
        saved = json.loads(Path(a.summarize).read_text())
        if "rows" not in saved:
            sys.exit(f"{a.summarize}: no 'rows' key (write it with --json --rows)")
        rows, a.logs, a.duration = saved["rows"], 0, saved.get("duration_s", a.duration)
    with tempfile.TemporaryDirectory() as d:
        for i in range(a.logs):
            rows.append(one_log(i, a.seed, a.duration, Path(d), a.oracle))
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
    out["wall_s"]["benchmark"] = saved["wall_s"]["benchmark"] if a.summarize else time.perf_counter() - t0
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
        f"{'parameter':<28} {'coverage':>9} {'P(<=|95%)':>9} {'bias % ± se':>16} {'weighted bias %':>17} "
        f"{'z mean ± se':>14} {'z sd':>5} {'med |e|/hw':>11} {'med hw %':>9} {'max|e| %':>9}"
        + (f" {'oracle cov':>10}" if "oracle_coverage" in out else "")
    )
    for n in DEFAULT_PARAMETERS:
        cov, hw, eh = out["coverage"][n], out["median_half_width"][n], out["median_error_over_halfwidth"][n]
        stats = (
            ""
            if cov is None
            else (
                f"{out['coverage_p'][n]:>9.3f} {100 * out['bias'][n]:>+8.3f} ± {100 * out['bias_se'][n]:<5.3f} "
                f"{100 * out['bias_weighted'][n]:>+8.4f} ± {100 * out['bias_weighted_se'][n]:<6.4f} "
                f"{out['z_mean'][n]:>+6.2f} ± {out['z_mean_se'][n]:<5.2f} {out['z_std'][n]:>5.2f}"
            )
        )
        print(
            f"{n:<28} {'-' if cov is None else f'{100 * cov:.1f} %':>9} {stats} "
            f"{'-' if eh is None else f'{eh:.2f}':>11} {'-' if hw is None else f'{100 * hw:.3f}':>9} "
            f"{100 * out['max_abs_error'][n]:>9.3f}"
            + (f" {100 * out['oracle_coverage'][n]:>8.1f} %" if n in out.get("oracle_coverage", {}) else "")
        )


if __name__ == "__main__":
    main()
