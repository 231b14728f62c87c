# Tiny single-objective study for the report tests (regenerate with
# `python tests/data/make_results.py`).  PI, RMSE, 0.5 s.
name: tiny_step
description: Tiny PI study (test data).
controller: pi
tune:
  kp: {low: 1.0e-7, high: 1.0e-2}
  ki: {low: 1.0e-9, high: 1.0e-2}
scenarios:
  - {reference: multisine, disturbance: step}
duration_s: 0.5
n_sub: 4
objectives:
  - {metric: rmse, aggregate: mean}
constraints:
  - {type: saturation_fraction, max: 0.01}
optimizer: {sampler: tpe, n_trials: 30, batch_size: 15, seed: 1}
