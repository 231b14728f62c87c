# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 3
controller: pi
options: {}
sample_rate_hz: 1000.0
gains:
  kp:
    value: 1.2226507500859836e-05
    unit: V/N
  ki:
    value: 7.8022400563614e-08
    unit: V/N per sample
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
  created_utc: '2026-12-25T12:32:52Z'
  law_hash: sha256:2988c7839d07f83901ed30d87233ac4a65b7db6fa80c862668601782602bce93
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
  study: compare_controllers-pi
  study_hash: 5777c58a0e77bae6
  trial: 286
  origin: polish
  optimizer: ipop-cmaes
  seed: 5
  objectives:
    rmse_mean: 3428.6157253152114
  per_scenario:
    rmse_N@multisine/step/rig: 3049.502315321628
    rmse_N@multisine/random/rig: 3807.7291353087944
    peak_error_N@multisine/step/rig: 7074.0853269787285
    peak_error_N@multisine/random/rig: 11649.114341502684
    chattering_energy_V2@multisine/step/rig: 0.0016537061337137634
    chattering_energy_V2@multisine/random/rig: 0.005583606464308808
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
    spectral_radius_max: 0.9989999999891735
    worst_vertex: B_p*0.5,C_ip*5,beta_e*1.3,m_p*1.1 at F0=10000 N
    neutral_modes: 0
    lmi_status: infeasible
    delay_samples: 1
    gain_margin_dB: 4.000000000430703
    gain_margin_low_dB: null
    phase_margin_deg: 55.167056502375395
    delay_margin_samples: 130.78963122855194
    crossover_Hz: 0.9713755512468973
    margins_valid: true
    requirements:
      spectral_radius_max: 0.999
      gain_margin_dB: 4.0
      phase_margin_deg: 30.0
      delay_margin_samples: 1.0
checksum: sha256:394275968bbbe890d113bff153e31bdc4471d1b35f4be81f6df14d86df3a3fe2
