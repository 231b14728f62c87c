"""Calibration wall time and accuracy vs log length: closed-loop rig logs (RASMC tuned on the
nominal model, rig sensors, multisine reference) on issue 15's mismatched plant, calibrated
with the default settings (four parameters, 3 starts) — recovered vs true values, 95 %
intervals, fit % on a held-out log (random disturbance), wall time.

    python benchmarks/calibration.py [--durations 10,60] [--channels force|all] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ehfls_tune.calibration.fit import calibrate, validate  # noqa: E402
from ehfls_tune.calibration.log import REQUIRED, load_log, log_frame  # noqa: E402
from ehfls_tune.calibration.plantfile import load_plant_file  # noqa: E402
from ehfls_tune.model.scenarios import Scenario, build_instances  # noqa: E402
from ehfls_tune.rig.gainfile import load_gain_file  # noqa: E402
from ehfls_tune.sim.simulate import simulate  # noqa: E402


def make_log(path: Path, true, gains, duration: float, seed: int, disturbance: str, channels: str):
    sc = Scenario(
        reference="multisine", disturbance=disturbance, sensors="rig", duration_s=duration, seed=seed
    )
    df = log_frame(simulate("rasmc", gains.gains, build_instances([sc], true), traces=True))
    if channels == "force":
        df = df[list(REQUIRED) + (["disturbance_position_m"] if disturbance != "none" else [])]
    df.to_csv(path, index=False)
    return load_log(path)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--durations", default="10,60")
    ap.add_argument("--channels", default="all", choices=("force", "all"))
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    true = load_plant_file(ROOT / "studies" / "calibration" / "true_plant.yaml").plant
    gains = load_gain_file(ROOT / "results" / "quickstart" / "best.yaml")
    rows = []
    with tempfile.TemporaryDirectory() as d:
        held = make_log(Path(d) / "held.csv", true, gains, 10.0, 2, "random", a.channels)
        calibrate(
            make_log(Path(d) / "warm.csv", true, gains, 1.0, 0, "none", a.channels), n_starts=1
        )  # compile
        for dur in (float(x) for x in a.durations.split(",")):
            log = make_log(Path(d) / f"log{dur:g}.csv", true, gains, dur, 1, "none", a.channels)
            t0 = time.perf_counter()
            r = calibrate(log)
            wall = time.perf_counter() - t0
            vfit, _ = validate(held, r.plant, r.force_offset_N)
            rows.append(
                {
                    "duration_s": dur,
                    "wall_s": wall,
                    "unidentifiable": r.unidentifiable,
                    "fit_percent": r.fit_percent,
                    "heldout_fit_percent": vfit,
                    "parameters": {
                        n: {
                            "true": getattr(true, n),
                            "estimate": r.estimates[n],
                            "ci95": r.ci95[n],
                            "error_percent": 100 * (r.estimates[n] / getattr(true, n) - 1),
                        }
                        for n in r.names
                    },
                }
            )
    if a.json:
        print(json.dumps(rows, indent=1))
        return
    for row in rows:
        print(
            f"{row['duration_s']:g} s log ({a.channels} channels): {row['wall_s']:.1f} s wall; "
            f"fit % {', '.join(f'{c} {v:.2f}' for c, v in row['fit_percent'].items())}; held-out "
            f"{', '.join(f'{c} {v:.2f}' for c, v in row['heldout_fit_percent'].items())}; "
            f"unidentifiable: {row['unidentifiable'] or 'none'}"
        )
        for n, p in row["parameters"].items():
            ci = p["ci95"]
            print(
                f"  {n:<26} true {p['true']:<11.5g} estimate {p['estimate']:<11.5g} ({p['error_percent']:+.2f} %)  "
                + (
                    "no interval"
                    if ci is None
                    else f"95 % [{ci[0]:.5g}, {ci[1]:.5g}] "
                    + ("contains" if ci[0] <= p["true"] <= ci[1] else "MISSES")
                    + " the truth"
                )
            )


if __name__ == "__main__":
    main()
