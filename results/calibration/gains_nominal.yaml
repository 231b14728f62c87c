# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 3
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 267.6663612543756
    unit: 1/s
  beta:
    value: 1000000.0
    unit: N/s^2
  c1:
    value: 28.982200783899025
    unit: 1/s
  c2:
    value: 41.89073181056628
    unit: 1/s
  k1_bar:
    value: 92008.84855784818
    unit: 1/s^2
  k2_bar:
    value: 37.25057652474766
    unit: 1/s
  eps1:
    value: 0.0
    unit: s^2
  eps2:
    value: 0.0
    unit: m^2/N^2
  eps3:
    value: 0.0
    unit: s^2/m^4
  phi:
    value: 0.0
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
  source_revision: 9c246ab35cc3a15e3820d498511085b7a9ae1662
  created_utc: '2026-12-25T12:31:31Z'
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
  study: quickstart
  study_hash: 3d7b711044ada111
  trial: 2952
  origin: polish
  optimizer: ipop-cmaes
  seed: 0
  objectives:
    rmse_mean: 72.32280322407786
  per_scenario:
    rmse_N@sine/step/rig: 92.78132182105351
    rmse_N@sine/random/rig: 51.86428462710222
    peak_error_N@sine/step/rig: 512.001996751459
    peak_error_N@sine/random/rig: 159.07879882827092
    chattering_energy_V2@sine/step/rig: 13.32651485506562
    chattering_energy_V2@sine/random/rig: 8.15177200436593
    saturation_fraction@sine/step/rig: 0.0
    saturation_fraction@sine/random/rig: 0.0
    diverged@sine/step/rig: 0.0
    diverged@sine/random/rig: 0.0
  scenarios:
  - reference: sine
    disturbance: step
    sensors: rig
    seed: 0
  - reference: sine
    disturbance: random
    sensors: rig
    seed: 0
  duration_s: 2.0
  n_sub: 10
  nominal_model_origin:
    source: docs/model.md §1 (paper Table 1)
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.968792982839608
    worst_vertex: B_p*0.5,C_ip*0.5,beta_e*0.7,m_p*1.1 at F0=10000 N
    neutral_modes: 3
    lmi_status: infeasible
    delay_samples: 1
    gain_margin_dB: 6.00151720757955
    gain_margin_low_dB: null
    phase_margin_deg: 34.5994578859442
    delay_margin_samples: 1.0037435514040012
    crossover_Hz: 95.75115586476161
    margins_valid: true
    requirements:
      spectral_radius_max: 0.999
      gain_margin_dB: 6.0
      phase_margin_deg: 30.0
      delay_margin_samples: 1.0
  q_margin_lmi:
    margin: -0.005966862750070315
    margin_eig: -0.005966862750317445
    positive_definite: false
    solver: CLARABEL
    status: optimal
    required: false
checksum: sha256:8cfca632e88a05e4bfe93166d09bb776752a0918a25bed00b02cf3bca0782f76
