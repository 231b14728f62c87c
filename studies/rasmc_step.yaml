# THE IDEAL LOOP, kept to show the difference: RASMC, all gains including the three
# adaptation rates (log-scaled over decades, as the kappa-consistent law needs), tuned for
# RMSE under the paper's step disturbance on a loop without computation delay and with
# ideal sensors — a loop no rig runs.  The default margins (delay margin >= 1 sample among
# them) keep its gains stable on the rig's one-sample-delay loop; for the rig, tune on the
# rig loop (every other committed study).
name: rasmc_step
description: IDEAL LOOP (no delay, ideal sensors; for comparison, not the rig's tuning) - RASMC tuned for RMSE on the multisine reference with the 0.5 mm / 2 Hz step disturbance.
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
  - {reference: multisine, disturbance: step, sensors: ideal, delay_samples: 0}   # the IDEAL loop, on purpose
objectives:
  - {metric: rmse, aggregate: mean}
constraints:
  - {type: saturation_fraction, max: 0.01}
  - {type: q_margin, min: 0}
  - {type: sampled_data}            # linearised 1 kHz loop stable over the uncertainty box
optimizer: {n_trials: 2000, seed: 1}       # no sampler named: the default ipop-cmaes
