# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 3
controller: abc
options:
  scaling: scaled
sample_rate_hz: 1000.0
gains:
  k1:
    value: 137.57906069930144
    unit: 1/s
  k2:
    value: 138.60751595385298
    unit: 1/s
  k3:
    value: 135.10395354416113
    unit: 1/s
  gamma2:
    value: 1.0e-16
    unit: 1/N^2
  gamma4:
    value: 9.022153403980223e-10
    unit: s^4/m^6
  gamma5:
    value: 1.0e-36
    unit: s^2/N^2
  F1:
    value: 0.0
    unit: N/s^5
  F2:
    value: 0.0
    unit: N/s^4
  F3:
    value: 100000000.0
    unit: N/s^3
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
  source_revision: 66147f0a9fa68700dceda960d4c9049761743ca9
  created_utc: '2026-12-25T12:33:06Z'
  law_hash: sha256:9143cd6c2259add1ccbb106125c9c8bb90e82f8a2b37ab585fdb0d56ee5d742a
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
  study: compare_controllers-abc
  study_hash: 00d626f200848c75
  trial: 995
  origin: polish
  optimizer: ipop-cmaes
  seed: 5
  objectives:
    rmse_mean: 245.31299089199845
  per_scenario:
    rmse_N@multisine/step/rig: 163.7559035606567
    rmse_N@multisine/random/rig: 326.8700782233402
    peak_error_N@multisine/step/rig: 617.2334286442237
    peak_error_N@multisine/random/rig: 757.7993670413207
    chattering_energy_V2@multisine/step/rig: 11.27467382060344
    chattering_energy_V2@multisine/random/rig: 3.951522003729554
    saturation_fraction@multisine/step/rig: 0.0
    saturation_fraction@multisine/random/rig: 0.0
    diverged@multisine/step/rig: 0.0
    diverged@multisine/random/rig: 0.0
  scenarios:
  - reference: multisine
    disturbance: step
    sensors: rig
    seed: 0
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
    spectral_radius_max: 0.9623926919042687
    worst_vertex: B_p*0.5,C_ip*5,beta_e*1.3,m_p*1.1 at F0=0 N
    neutral_modes: 3
    lmi_status: optimal
    delay_samples: 1
    gain_margin_dB: 5.027194371132228
    gain_margin_low_dB: null
    phase_margin_deg: 41.113470224148365
    delay_margin_samples: 1.0003864630275152
    crossover_Hz: 114.15996535013743
    margins_valid: true
    requirements:
      spectral_radius_max: 0.999
      gain_margin_dB: 4.0
      phase_margin_deg: 30.0
      delay_margin_samples: 1.0
checksum: sha256:6d50fc84da5dc85801fe7ac7ef10a1ad8083750186be081023ebf6012da013c7
