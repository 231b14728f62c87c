# Hybrid pipeline: the rasmc_step search, then IPOPT from its best trials (gradient through a
# smoothed rollout of the same model); every local result re-scored on the exact simulator.
name: rasmc_hybrid
description: RASMC, TPE over all gains then IPOPT refinement of the 3 best feasible trials through the smoothed CasADi rollout (step disturbance).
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
  - {reference: multisine, disturbance: step}
objectives:
  - {metric: rmse, aggregate: mean}
constraints:
  - {type: saturation_fraction, max: 0.01}
  - {type: q_margin, min: 0}
  - {type: sampled_data}            # linearised 1 kHz loop stable over the uncertainty box
optimizer: {type: hybrid, global: tpe, local: ipopt, n_local: 3, local_iterations: 60, n_trials: 600, batch_size: 50, seed: 1}
