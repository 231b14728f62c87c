# Tiny multi-objective study for the report / notebook tests (regenerate with
# `python tests/data/make_results.py`).  RASMC, RMSE against chattering, 0.5 s.
name: tiny_pareto
description: Tiny RASMC Pareto front (test data).
controller: rasmc
tune:
  h: {low: 0.1, high: 1000}
  beta: {low: 0.01, high: 1.0e6}
  c1: {low: 10, high: 3000}
  c2: {low: 10, high: 3000}
  k1_bar: {low: 1, high: 1.0e5}
  k2_bar: {low: 10, high: 3000}
  eps3: {low: 1.0e-10, high: 1.0}
fixed: {eps1: 0, eps2: 0}
scenarios:
  - {reference: multisine, disturbance: step}
  - {reference: multisine, disturbance: random}
duration_s: 0.5
n_sub: 4
objectives:
  - {metric: rmse, aggregate: mean}
  - {metric: chattering_energy, aggregate: worst}
constraints:
  - {type: saturation_fraction, max: 0.01}
  - {type: q_margin, min: 0}
optimizer: {sampler: nsga2, n_trials: 60, batch_size: 30, seed: 4}
