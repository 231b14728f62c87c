# Trade-off between tracking and valve wear: mean RMSE against worst-case chattering
# energy over both paper disturbances (NSGA-II, constrained).
name: rasmc_pareto
description: RASMC Pareto front of RMSE against chattering energy, step and random disturbances.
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
  - {reference: multisine, disturbance: step}
  - {reference: multisine, disturbance: random}
objectives:
  - {metric: rmse, aggregate: mean}
  - {metric: chattering_energy, aggregate: worst}
constraints:
  - {type: saturation_fraction, max: 0.01}
  - {type: q_margin, min: 0}
  - {type: sampled_data}            # linearised 1 kHz loop stable over the uncertainty box
optimizer: {sampler: nsga2, n_trials: 800, batch_size: 80, seed: 4}
