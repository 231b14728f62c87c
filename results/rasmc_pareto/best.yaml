# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers controller, options, sample rate, gains, nominal model and valve.
schema_version: 1
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 221.56768736047792
    unit: 1/s
  beta:
    value: 0.0310347328697165
    unit: N/s^2
  c1:
    value: 298.94527667587835
    unit: 1/s
  c2:
    value: 104.22912285504769
    unit: 1/s
  k1_bar:
    value: 7.929543110663762
    unit: 1/s^2
  k2_bar:
    value: 165.35972092022809
    unit: 1/s
  eps1:
    value: 0.0
    unit: adaptation gain
  eps2:
    value: 0.0
    unit: adaptation gain
  eps3:
    value: 3.1831133831523827e-07
    unit: adaptation gain
  phi:
    value: 9898018.870289432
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
provenance:
  toolkit_version: 0.1.0
  source_revision: 11a22d49c2202d6c44a0595ce6ad123d65223f18+dirty
  created_utc: '2026-12-13T01:00:45Z'
  study: rasmc_pareto
  study_hash: a696e79f6d009d72
  trial: 591
  origin: optuna
  optimizer: nsga2
  seed: 4
  objectives:
    rmse_mean: 50.86375154605773
    chattering_energy_worst: 30.252445452430916
  per_scenario:
    rmse_N@multisine/step/ideal: 39.47042908824894
    rmse_N@multisine/random/ideal: 62.25707400386651
    peak_error_N@multisine/step/ideal: 168.9621547451934
    peak_error_N@multisine/random/ideal: 153.01516517070104
    chattering_energy_V2@multisine/step/ideal: 30.252445452430916
    chattering_energy_V2@multisine/random/ideal: 0.48364675967503507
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
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.999999993834055
    worst_vertex: B_p*0.5,C_ip*5,beta_e*1.3,m_p*0.9 at F0=5000 N
    neutral_modes: 2
    lmi_status: optimal
  q_margin_lmi:
    margin: 0.009847703697756694
    margin_eig: 0.009847703697696488
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:8018dd43bdae9a1570c748f4edfd3344ad8a1d10849cc5a9f634f8509f4f571e
