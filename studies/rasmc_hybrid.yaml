# Hybrid pipeline: the rasmc_step search, then IPOPT from its best trials (gradient through a
# smoothed rollout of the same model); every local result re-scored on the exact simulator.
name: rasmc_hybrid
description: RASMC, TPE over all gains then IPOPT refinement of the 3 best feasible trials through the smoothed CasADi rollout (step disturbance); rig loop (rig sensors, one-sample delay).
controller: rasmc
tune:
  h: {low: 0.1, high: 1000}
  beta: {low: 0.01, high: 1.0e6}
  c1: {low: 10, high: 3000}
  c2: {low: 10, high: 3000}
  k1_bar: {low: 1, high: 1.0e5}
  k2_bar: {low: 10, high: 3000}
  eps1: {low: 1.0e-24, high: 1.0e-12}
  eps2: {low: 1.0e-30, high: 1.0e-18}
  eps3: {low: 1.0e-10, high: 1.0}
scenarios:
  - {reference: multisine, disturbance: step, sensors: rig}
objectives:
  - {metric: rmse, aggregate: mean}
constraints:
  - {type: saturation_fraction, max: 0.01}
  # no q_margin: the paper's continuous-time Q > 0 (eq. 49-51) and the margins of the sampled
  # one-sample-delay loop exclude each other on this gain box (quickstart: 0 of 3000 trials
  # met both); the certificate and margins below are the evidence for the rig's loop
  - {type: sampled_data, max_radius: 0.999}   # linearised 1 kHz loop (its delay) stable over the box
  # margins: default -> gain margin >= 6 dB, phase margin >= 30 deg, delay margin >= 1 sample (docs/model.md §5)
optimizer: {type: hybrid, global: tpe, local: ipopt, n_local: 3, local_iterations: 60, n_trials: 600, batch_size: 50, seed: 1}
