# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 3
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 221.21015034333428
    unit: 1/s
  beta:
    value: 624.6682938082023
    unit: N/s^2
  c1:
    value: 53.52933044280843
    unit: 1/s
  c2:
    value: 63.836105013693604
    unit: 1/s
  k1_bar:
    value: 82625.04915759909
    unit: 1/s^2
  k2_bar:
    value: 25.304399875042307
    unit: 1/s
  eps1:
    value: 1.0e-12
    unit: s^2
  eps2:
    value: 1.0e-18
    unit: m^2/N^2
  eps3:
    value: 1.0
    unit: s^2/m^4
  phi:
    value: 985462.3102566849
    unit: N/s^2
nominal_model:
  bulk_modulus:
    value: 1000000000.0
    unit: Pa
  total_volume:
    value: 0.00038
    unit: m^3
  piston_area:
    value: 0.00188
    unit: m^2
  moving_mass:
    value: 530.0
    unit: kg
  viscous_damping:
    value: 7000.0
    unit: N*s/m
  sensor_stiffness:
    value: 19000000.0
    unit: N/m
  leakage:
    value: 6.9e-13
    unit: m^3/(s*Pa)
  disturbance_bandwidth:
    value: 100.0
    unit: rad/s
  theta1:
    value: 3.5471698113207544e-06
    unit: m^2/kg
  theta2:
    value: 13.20754716981132
    unit: 1/s
  theta3:
    value: 0.0018867924528301887
    unit: 1/kg
  theta4:
    value: 19789473684.210526
    unit: N/(m^3)
  theta5:
    value: 7.263157894736842
    unit: 1/s
  theta6:
    value: 10526315789473.684
    unit: Pa/m^3
valve:
  u_max:
    value: 10.0
    unit: V
  rated_flow:
    value: 0.0006333333333333333
    unit: m^3/s
  rated_pressure_drop:
    value: 7000000.0
    unit: Pa
  supply_pressure:
    value: 9000000.0
    unit: Pa
timing:
  delay_samples: 1
  sample_period_s: 0.001
provenance:
  toolkit_version: 0.1.0
  source_revision: fb57cb82b1c6a557132f8de8a2810363822253c4+dirty
  created_utc: '2026-12-17T13:06:36Z'
  law_hash: sha256:ca104403dda6c4fd2802ac66bc434535d0fbd630317f7b4528e67a7b1b509894
  versions:
    python: 3.11.7
    numpy: 2.4.6
    scipy: 1.17.1
    numba: 0.68.1
    casadi: 3.8.2
    cvxpy: 1.9.4
    clarabel: 0.11.1
    optuna: 5.1.0
    cmaes: 0.13.1
    pandas: 3.1.2
  study: rasmc_robust
  study_hash: 36f2427aba8cd008
  trial: 1737
  origin: nelder-mead
  optimizer: ipop-cmaes
  seed: 3
  objectives:
    rmse_cvar0.9: 163.7268079261936
  per_scenario:
    rmse_N@multisine/step/rig#0: 104.17686361188419
    rmse_N@multisine/step/rig#1: 105.08974949046771
    rmse_N@multisine/step/rig#2: 163.7268079261936
    rmse_N@multisine/step/rig#3: 110.8537178254328
    rmse_N@multisine/random/rig#0: 72.73830511777786
    rmse_N@multisine/random/rig#1: 109.82037656244098
    rmse_N@multisine/random/rig#2: 72.96899153305233
    rmse_N@multisine/random/rig#3: 88.36765617735523
    peak_error_N@multisine/step/rig#0: 566.6990829345696
    peak_error_N@multisine/step/rig#1: 615.0488573984258
    peak_error_N@multisine/step/rig#2: 1202.8130905248054
    peak_error_N@multisine/step/rig#3: 583.0460180482187
    peak_error_N@multisine/random/rig#0: 270.36085971068405
    peak_error_N@multisine/random/rig#1: 739.9251395956289
    peak_error_N@multisine/random/rig#2: 264.22648316480854
    peak_error_N@multisine/random/rig#3: 654.3723326245454
    chattering_energy_V2@multisine/step/rig#0: 11.088566121110459
    chattering_energy_V2@multisine/step/rig#1: 11.885830975416626
    chattering_energy_V2@multisine/step/rig#2: 11.019714280755794
    chattering_energy_V2@multisine/step/rig#3: 11.433754374632272
    chattering_energy_V2@multisine/random/rig#0: 6.353749048472926
    chattering_energy_V2@multisine/random/rig#1: 6.684432476700026
    chattering_energy_V2@multisine/random/rig#2: 6.7750065126636985
    chattering_energy_V2@multisine/random/rig#3: 6.683580050313798
    saturation_fraction@multisine/step/rig#0: 0.0
    saturation_fraction@multisine/step/rig#1: 0.0
    saturation_fraction@multisine/step/rig#2: 0.0
    saturation_fraction@multisine/step/rig#3: 0.0
    saturation_fraction@multisine/random/rig#0: 0.0
    saturation_fraction@multisine/random/rig#1: 0.0
    saturation_fraction@multisine/random/rig#2: 0.0
    saturation_fraction@multisine/random/rig#3: 0.0
    diverged@multisine/step/rig#0: 0.0
    diverged@multisine/step/rig#1: 0.0
    diverged@multisine/step/rig#2: 0.0
    diverged@multisine/step/rig#3: 0.0
    diverged@multisine/random/rig#0: 0.0
    diverged@multisine/random/rig#1: 0.0
    diverged@multisine/random/rig#2: 0.0
    diverged@multisine/random/rig#3: 0.0
  scenarios:
  - reference: multisine
    disturbance: step
    sensors: rig
    seed: 1
    uncertainty:
      n_plants: 4
      seed: 11
      include_nominal: true
  - reference: multisine
    disturbance: random
    sensors: rig
    seed: 2
    uncertainty:
      n_plants: 4
      seed: 12
      include_nominal: true
  duration_s: 2.0
  n_sub: 10
  nominal_model_origin:
    source: docs/model.md §1 (paper Table 1)
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.9788473722303022
    worst_vertex: B_p*0.5,C_ip*5,beta_e*1.3,m_p*1.1 at F0=0 N
    neutral_modes: 2
    lmi_status: optimal
    delay_samples: 1
    gain_margin_dB: 6.2397406583517405
    gain_margin_low_dB: null
    phase_margin_deg: 34.987085135565174
    delay_margin_samples: 1.0105546466537967
    crossover_Hz: 96.17129357684996
    margins_valid: true
    requirements:
      spectral_radius_max: 0.9999
      gain_margin_dB: 4.0
      phase_margin_deg: 30.0
      delay_margin_samples: 1.0
  q_margin_lmi:
    margin: -0.0039159139832589205
    margin_eig: -0.00391591398327292
    positive_definite: false
    solver: CLARABEL
    status: optimal
    required: false
checksum: sha256:118dc120e89887114b37dea4420da69de2c95a6fd61471045b3248d371e184d0
