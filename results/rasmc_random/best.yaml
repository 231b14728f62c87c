# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 3
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 245.00331344015697
    unit: 1/s
  beta:
    value: 1000000.0
    unit: N/s^2
  c1:
    value: 48.259759908080746
    unit: 1/s
  c2:
    value: 24.15932654708156
    unit: 1/s
  k1_bar:
    value: 100000.0
    unit: 1/s^2
  k2_bar:
    value: 18.445007096242723
    unit: 1/s
  eps1:
    value: 1.0e-24
    unit: s^2
  eps2:
    value: 1.0e-30
    unit: m^2/N^2
  eps3:
    value: 1.0e-10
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
  source_revision: fb57cb82b1c6a557132f8de8a2810363822253c4+dirty
  created_utc: '2026-12-17T13:06:06Z'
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
  study: rasmc_random
  study_hash: 28d3588adf1910fd
  trial: 1965
  origin: nelder-mead
  optimizer: ipop-cmaes
  seed: 2
  objectives:
    rmse_mean: 55.212096946612625
  per_scenario:
    rmse_N@multisine/random/rig: 55.212096946612625
    peak_error_N@multisine/random/rig: 173.94411663955725
    chattering_energy_V2@multisine/random/rig: 7.611403839829559
    saturation_fraction@multisine/random/rig: 0.0
    diverged@multisine/random/rig: 0.0
  scenarios:
  - reference: multisine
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
    spectral_radius_max: 0.9822871104714077
    worst_vertex: B_p*0.5,C_ip*0.5,beta_e*0.7,m_p*1.1 at F0=10000 N
    neutral_modes: 3
    lmi_status: infeasible
    delay_samples: 1
    gain_margin_dB: 7.0406051925688455
    gain_margin_low_dB: null
    phase_margin_deg: 35.6569995661963
    delay_margin_samples: 1.1551198538015817
    crossover_Hz: 54.53894931654309
    margins_valid: true
    requirements:
      spectral_radius_max: 0.999
      gain_margin_dB: 6.0
      phase_margin_deg: 30.0
      delay_margin_samples: 1.0
  q_margin_lmi:
    margin: -0.010343247204141563
    margin_eig: -0.010343247204246741
    positive_definite: false
    solver: CLARABEL
    status: optimal
    required: false
checksum: sha256:acbe7159e71005f6edcb4de127853a4b0cb13b4dcd84943a4192d5ff2101e99f
