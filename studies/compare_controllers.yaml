# PI, ABC and RASMC each tuned on the same scenarios (the paper's multisine reference with
# the step and random disturbances): the Tables 2-3 analogue with tuned gains.
name: compare_controllers
description: PI, ABC and RASMC tuned for mean RMSE over the paper's two disturbance scenarios; rig loop (rig sensors, one-sample delay).
controllers:
  pi:
    tune:
      kp: {low: 1.0e-7, high: 1.0e-2}
      ki: {low: 1.0e-9, high: 1.0e-2}
    constraints:
      - {type: saturation_fraction, max: 0.01}
      - {type: sampled_data, max_radius: 0.999}
      - {type: gain_margin, min_dB: 4}   # at the worst of the box's 17 plants (see the note below)
  abc:
    tune:
      k1: {low: 1, high: 3000}
      k2: {low: 1, high: 3000}
      k3: {low: 1, high: 3000}
      gamma2: {low: 1.0e-30, high: 1.0e-16}
      gamma4: {low: 1.0e-14, high: 1.0e-2}
      gamma5: {low: 1.0e-36, high: 1.0e-22}
      F3: {low: 1.0e-2, high: 1.0e8}
    fixed: {F1: 0, F2: 0}
    constraints:
      - {type: saturation_fraction, max: 0.01}
      - {type: sampled_data, max_radius: 0.999}
      - {type: gain_margin, min_dB: 4}   # at the worst of the box's 17 plants (see the note below)
  rasmc:
    tune:
      h: {low: 0.1, high: 1000}
      beta: {low: 0.01, high: 1.0e6}
      c1: {low: 10, high: 3000}
      c2: {low: 10, high: 3000}
      k1_bar: {low: 1, high: 1.0e5}
      k2_bar: {low: 10, high: 3000}
      eps3: {low: 1.0e-10, high: 1.0}
    fixed: {eps1: 0, eps2: 0}
    constraints:
      - {type: saturation_fraction, max: 0.01}
      - {type: sampled_data, max_radius: 0.999}
      - {type: gain_margin, min_dB: 4}   # at the worst of the box's 17 plants (see the note below)
      # no q_margin: Q > 0 and the margins of the one-sample-delay loop exclude each other (studies/quickstart.yaml)
scenarios:
  - {reference: multisine, disturbance: step, sensors: rig}
  - {reference: multisine, disturbance: random, sensors: rig}
objectives:
  - {metric: rmse, aggregate: mean}
# gain margin 4 dB, not the default 6: it is required at the worst vertex of the parameter box
# (B_p, C_ip halved, beta_e +30 %), which already carries the plant's uncertainty; with one
# sample of delay ABC reached at most 5.3 dB there in 1000 trials (0 feasible at 6 dB).
optimizer: {n_trials: 1000, seed: 5}       # per controller; no sampler named: the default ipop-cmaes
