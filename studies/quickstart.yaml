# Quick start: RASMC with the adaptation switched off, tuned for RMSE on a sine
# reference under the step and random disturbances (3000 evaluations, see README), on the
# loop as the rig runs it: rig sensors (noise, 16-bit force ADC) and one sample of
# computation delay (docs/rig-code.md), with the default stability margins (docs/model.md §5).
name: quickstart
description: RASMC sliding-surface and reaching-law gains for mean RMSE over step and random disturbances; rig loop (rig sensors, one-sample delay).
controller: rasmc
tune:
  h: {low: 0.1, high: 1000}
  beta: {low: 0.01, high: 1.0e6}
  c1: {low: 10, high: 3000}
  c2: {low: 10, high: 3000}
  k1_bar: {low: 100, high: 1.0e7}
  k2_bar: {low: 10, high: 3000}
fixed: {eps1: 0, eps2: 0, eps3: 0}
scenarios:
  - {reference: sine, disturbance: step, sensors: rig}
  - {reference: sine, disturbance: random, sensors: rig}
duration_s: 2.0
objectives:
  - {metric: rmse, aggregate: mean}
constraints:
  - {type: saturation_fraction, max: 0.01}
  # no q_margin: the paper's continuous-time Q > 0 (eq. 49-51) and the margins of the sampled
  # one-sample-delay loop exclude each other on this gain box (quickstart: 0 of 3000 trials
  # met both); the certificate and margins below are the evidence for the rig's loop
  - {type: sampled_data, max_radius: 0.999}   # linearised 1 kHz loop (its delay) stable over the box
  # margins: default -> gain margin >= 6 dB, phase margin >= 30 deg, delay margin >= 1 sample (docs/model.md §5)
# no sampler named: the default ipop-cmaes; its first generation starts from certified gains
# (warm_starts/quickstart.yaml: the best of a cold 3000-trial run of this study, 72.32 N,
# kept as a fixed input so that the committed results reproduce), so that even
# `run --n-trials 16` ends with a feasible trial
optimizer: {n_trials: 3000, seed: 0, warm_start: warm_starts/quickstart.yaml}
