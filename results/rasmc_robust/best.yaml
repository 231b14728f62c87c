# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 3
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 223.98444702327762
    unit: 1/s
  beta:
    value: 381.2713850129636
    unit: N/s^2
  c1:
    value: 52.34413792570986
    unit: 1/s
  c2:
    value: 56.09338852822033
    unit: 1/s
  k1_bar:
    value: 83166.81953521434
    unit: 1/s^2
  k2_bar:
    value: 33.05938350304603
    unit: 1/s
  eps1:
    value: 2.1693826336373606e-17
    unit: s^2
  eps2:
    value: 1.6902119106437913e-28
    unit: m^2/N^2
  eps3:
    value: 1.0
    unit: s^2/m^4
  phi:
    value: 233466.43611714093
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
  source_revision: 10c532d1a5c02962f757cef8b88a5f995937413e
  created_utc: '2026-12-17T10:40:35Z'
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
  trial: 1995
  origin: nelder-mead
  optimizer: ipop-cmaes
  seed: 3
  objectives:
    rmse_cvar0.9: 163.26822479541957
  per_scenario:
    rmse_N@multisine/step/rig#0: 103.68887808253605
    rmse_N@multisine/step/rig#1: 104.64608497825898
    rmse_N@multisine/step/rig#2: 163.26822479541957
    rmse_N@multisine/step/rig#3: 110.56813619317452
    rmse_N@multisine/random/rig#0: 71.8134501324223
    rmse_N@multisine/random/rig#1: 108.50107597142922
    rmse_N@multisine/random/rig#2: 72.1348261224119
    rmse_N@multisine/random/rig#3: 87.43387839261035
    peak_error_N@multisine/step/rig#0: 564.9734181180665
    peak_error_N@multisine/step/rig#1: 613.3899565201373
    peak_error_N@multisine/step/rig#2: 1198.0280065025763
    peak_error_N@multisine/step/rig#3: 580.9860206353283
    peak_error_N@multisine/random/rig#0: 267.02131369733524
    peak_error_N@multisine/random/rig#1: 735.407660963152
    peak_error_N@multisine/random/rig#2: 261.4927658159145
    peak_error_N@multisine/random/rig#3: 651.0412403385999
    chattering_energy_V2@multisine/step/rig#0: 11.226759395251504
    chattering_energy_V2@multisine/step/rig#1: 12.037605058771769
    chattering_energy_V2@multisine/step/rig#2: 11.152108103405912
    chattering_energy_V2@multisine/step/rig#3: 11.573130060976409
    chattering_energy_V2@multisine/random/rig#0: 6.445293861430647
    chattering_energy_V2@multisine/random/rig#1: 6.780902344621027
    chattering_energy_V2@multisine/random/rig#2: 6.876905377497861
    chattering_energy_V2@multisine/random/rig#3: 6.776762182145143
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
    spectral_radius_max: 0.9791847030054759
    worst_vertex: B_p*0.5,C_ip*5,beta_e*1.3,m_p*1.1 at F0=0 N
    neutral_modes: 2
    lmi_status: optimal
    delay_samples: 1
    gain_margin_dB: 6.189063007691206
    gain_margin_low_dB: null
    phase_margin_deg: 34.70667004782971
    delay_margin_samples: 1.000773820249505
    crossover_Hz: 96.33287247211506
    margins_valid: true
    requirements:
      spectral_radius_max: 0.9999
      gain_margin_dB: 4.0
      phase_margin_deg: 30.0
      delay_margin_samples: 1.0
  q_margin_lmi:
    margin: -0.004456347752870918
    margin_eig: -0.004456347752759489
    positive_definite: false
    solver: CLARABEL
    status: optimal
    required: false
checksum: sha256:c222339b7147781f946429c6ce785cf51a1084138a009c237e658de472b96ccd
