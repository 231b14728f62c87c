# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 2
controller: pi
options: {}
sample_rate_hz: 1000.0
gains:
  kp:
    value: 1.3624052933876126e-05
    unit: V/N
  ki:
    value: 3.0403590186678737e-05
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
provenance:
  toolkit_version: 0.1.0
  source_revision: 10859ed095e3209e9859a6991577726809477184
  created_utc: '2026-12-13T13:06:57Z'
  law_hash: sha256:2988c7839d07f83901ed30d87233ac4a65b7db6fa80c862668601782602bce93
  study: compare_controllers-pi
  study_hash: 6f77346d0a66fb00
  trial: 999
  origin: nelder-mead
  optimizer: ipop-cmaes
  seed: 5
  objectives:
    rmse_mean: 809.6807732420368
  per_scenario:
    rmse_N@multisine/step/ideal: 948.0007070320463
    rmse_N@multisine/random/ideal: 671.3608394520273
    peak_error_N@multisine/step/ideal: 2447.3161744262743
    peak_error_N@multisine/random/ideal: 2103.923252720643
    chattering_energy_V2@multisine/step/ideal: 1.6808551996789451
    chattering_energy_V2@multisine/random/ideal: 0.8374481953654718
    saturation_fraction@multisine/step/ideal: 0.0
    saturation_fraction@multisine/random/ideal: 0.0
    diverged@multisine/step/ideal: 0.0
    diverged@multisine/random/ideal: 0.0
  scenarios:
  - reference: multisine
    disturbance: step
    sensors: ideal
    seed: 0
  - reference: multisine
    disturbance: random
    sensors: ideal
    seed: 0
  duration_s: 2.0
  n_sub: 10
  nominal_model_origin:
    source: docs/model.md §1 (paper Table 1)
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.9999999989965463
    worst_vertex: B_p*0.5,C_ip*0.5,beta_e*0.7,m_p*1.1 at F0=0 N
    neutral_modes: 0
    lmi_status: infeasible
checksum: sha256:ca863c9012818823daf2fabbe7d02f6feafbb3050d8cb821968d7cfbfe7b78e2
