#!/usr/bin/env bash
# Worked example of docs/calibration.md, with the CLI only: the rig (a mismatched true plant,
# studies/calibration/true_plant.yaml) runs the gains tuned on the nominal model
# (results/quickstart); two 10 s logs are recorded; the plant is calibrated from one and
# checked on the other; the quick-start study is re-tuned on the calibrated plant; both gain
# sets are evaluated on the true plant.  About 5 minutes on 2 cores.
#
#   studies/calibration/example.sh [OUT]    everything into OUT (default example-output/calibration,
#                                           git-ignored): nothing tracked changes
#   studies/calibration/example.sh --committed
#                                           regenerate the committed results instead:
#                                           results/calibration/, results/quickstart_calibrated/ and
#                                           studies/calibration/calibrated_plant.yaml
#
# EXAMPLE_TRIALS=N: tune with N trials instead of the study's 3000 (a quick check of the script).
set -euo pipefail
cd "$(dirname "$0")/../.."
R=${EHFLS_TUNE:-ehfls-tune}
T=studies/calibration/true_plant.yaml
if [ "${1:-}" = "--committed" ]; then
  OUT=results/calibration
  PLANT=studies/calibration/calibrated_plant.yaml
  STUDY=studies/calibration/quickstart_calibrated.yaml
  RESULTS=results
else
  OUT=${1:-example-output/calibration}
  mkdir -p "$OUT"
  PLANT=$OUT/calibrated_plant.yaml
  STUDY=$OUT/quickstart_calibrated.yaml   # names its plant file relative to itself: $PLANT
  cp studies/calibration/quickstart_calibrated.yaml "$STUDY"
  RESULTS=$OUT/results
fi
TRIALS=()
if [ -n "${EXAMPLE_TRIALS:-}" ]; then TRIALS=(--n-trials "$EXAMPLE_TRIALS"); fi
LOGS=${CALIBRATION_LOGS:-$OUT/logs}
mkdir -p "$OUT" "$LOGS" "$RESULTS"

# 1. two rig logs (rig sensors: noise, 16-bit force ADC, one sample of computation delay)
$R export results/quickstart --best -o "$OUT/gains_nominal.yaml"
$R simulate --gains "$OUT/gains_nominal.yaml" --plant $T --reference multisine --sensors rig \
    --duration 10 --seed 1 --trace "$LOGS/log_fit.csv" --force --json > "$OUT/log_fit_run.json"
$R simulate --gains "$OUT/gains_nominal.yaml" --plant $T --reference multisine --sensors rig \
    --disturbance random --duration 10 --seed 2 --trace "$LOGS/log_heldout.csv" --force --json > "$OUT/log_heldout_run.json"

# 2. calibrate on the first log, validate on the second (--force: this script's own earlier
# outputs; the committed figure predates the figures' ehfls_tune mark, so it is removed first)
rm -f "$OUT/calibration_fit.png"
$R calibrate "$LOGS/log_fit.csv" --validate "$LOGS/log_heldout.csv" --force \
    --plant-out "$PLANT" --plot "$OUT/calibration_fit.png" --json \
    > "$OUT/calibration.json"

# 3. tune on the calibrated plant (same study as results/quickstart otherwise)
$R run "$STUDY" --results-dir "$RESULTS" --quiet --overwrite "${TRIALS[@]}"   # its plant file is new
$R export "$RESULTS/quickstart_calibrated" --best -o "$OUT/gains_calibrated.yaml"

# 4. both gain sets on the true plant (their own nominal models in the controller)
for g in nominal calibrated; do
  for d in step random; do
    $R simulate --gains "$OUT/gains_$g.yaml" --plant $T --disturbance $d --json > "$OUT/true_${g}_${d}.json"
  done
done

# 5. the table (results/calibration/comparison.md)
${PYTHON:-python3} - "$OUT" <<'PY'
import json, sys
from pathlib import Path
out = Path(sys.argv[1])
cal = json.loads((out / "calibration.json").read_text())
true = {"viscous_damping_Ns_per_m": 14000.0, "leakage_m3_per_s_Pa": 3.45e-12, "bulk_modulus_Pa": 7.0e8,
        "moving_mass_kg": 583.0}
lines = ["# Calibration example (studies/calibration/example.sh)", "",
         f"Log: {cal['log']} (sha256 {cal['log_sha256'][:16]}…), {cal['time_range_s'][1]:.3f} s at "
         f"{cal['sample_rate_hz']:g} Hz, channels {', '.join(cal['channels'])}; calibration {cal['wall_s']:.1f} s.", "",
         "| parameter | nominal | true | estimate | 95 % interval | error |", "|---|---|---|---|---|---|"]
for n, v in cal["estimates"].items():
    ci = cal["ci95"][n]
    lines.append(f"| {n} | {cal['nominal'][n]:.4g} | {true[n]:.4g} | {v:.5g} | "
                 + ("unidentifiable" if ci is None else f"[{ci[0]:.5g}, {ci[1]:.5g}]")
                 + f" | {100 * (v / true[n] - 1):+.2f} % |")
lines += ["", "Fit % (fitting log): " + ", ".join(f"{c} {v:.2f}" for c, v in cal["fit_percent"].items()),
          "Fit % (held-out log, random disturbance): "
          + ", ".join(f"{c} {v:.2f}" for c, v in cal["validation"]["fit_percent"].items()), "",
          "## Gains on the true plant (sine reference, 2 s, ideal sensors)", "",
          "| gains tuned on | step: RMSE (N) | random: RMSE (N) | step: peak (N) | random: peak (N) |",
          "|---|---|---|---|---|"]
for g, label in (("nominal", "nominal model (results/quickstart)"),
                 ("calibrated", "calibrated plant (results/quickstart_calibrated)")):
    r = {d: json.loads((out / f"true_{g}_{d}.json").read_text()) for d in ("step", "random")}
    lines.append(f"| {label} | {r['step']['rmse_N']:.2f} | {r['random']['rmse_N']:.2f} | "
                 f"{r['step']['peak_error_N']:.1f} | {r['random']['peak_error_N']:.1f} |")
(out / "comparison.md").write_text("\n".join(lines) + "\n")
print("\n".join(lines))
PY
