# RASMC, all gains including the three adaptation rates (log-scaled over decades, as the
# kappa-consistent law needs), tuned for RMSE under the paper's random disturbance.
name: rasmc_random
description: RASMC tuned for RMSE on the multisine reference with the 1 mm / 10 Hz random disturbance; rig loop (rig sensors, one-sample delay).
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
  - {reference: multisine, disturbance: random, sensors: rig}
objectives:
  - {metric: rmse, aggregate: mean}
constraints:
  - {type: saturation_fraction, max: 0.01}
  # no q_margin: the paper's continuous-time Q > 0 (eq. 49-51) and the margins of the sampled
  # one-sample-delay loop exclude each other on this gain box (quickstart: 0 of 3000 trials
  # met both); the certificate and margins below are the evidence for the rig's loop
  - {type: sampled_data, max_radius: 0.999}   # linearised 1 kHz loop (its delay) stable over the box
  # margins: default -> gain margin >= 6 dB, phase margin >= 30 deg, delay margin >= 1 sample (docs/model.md §5)
optimizer: {n_trials: 2000, seed: 2}       # no sampler named: the default ipop-cmaes
