# Trade-off between tracking and valve wear: mean RMSE against worst-case chattering
# energy over both paper disturbances (NSGA-II, constrained).
name: rasmc_pareto
description: RASMC Pareto front of RMSE against chattering energy, step and random disturbances; rig loop (rig sensors, one-sample delay).
controller: rasmc
tune:
  h: {low: 0.1, high: 1000}
  beta: {low: 0.01, high: 1.0e6}
  c1: {low: 10, high: 3000}
  c2: {low: 10, high: 3000}
  k1_bar: {low: 1, high: 1.0e5}
  k2_bar: {low: 10, high: 3000}
  eps3: {low: 1.0e-10, high: 1.0}
  phi: {low: 1.0, high: 1.0e7}
fixed: {eps1: 0, eps2: 0}
scenarios:
  - {reference: multisine, disturbance: step, sensors: rig}
  - {reference: multisine, disturbance: random, sensors: rig}
objectives:
  - {metric: rmse, aggregate: mean}
  - {metric: chattering_energy, aggregate: worst}
constraints:
  - {type: saturation_fraction, max: 0.01}
  # no q_margin: the paper's continuous-time Q > 0 (eq. 49-51) and the margins of the sampled
  # one-sample-delay loop exclude each other on this gain box (quickstart: 0 of 3000 trials
  # met both); the certificate and margins below are the evidence for the rig's loop
  - {type: sampled_data, max_radius: 0.999}   # linearised 1 kHz loop (its delay) stable over the box
  # margins: default -> gain margin >= 6 dB, phase margin >= 30 deg, delay margin >= 1 sample (docs/model.md §5)
optimizer: {sampler: nsga2, n_trials: 4000, batch_size: 80, seed: 4}   # 4000: within 1.015x of the epsilon-constraint reference at every bound, hypervolume 1.004x (benchmarks/pareto_quality.py); 6000 reach 1.009x but trials.csv passes 2 MB
