# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers controller, options, sample rate, gains, nominal model and valve.
schema_version: 1
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 630.6164742809925
    unit: 1/s
  beta:
    value: 4.813502412098121
    unit: N/s^2
  c1:
    value: 87.30965057541287
    unit: 1/s
  c2:
    value: 10.226136607168515
    unit: 1/s
  k1_bar:
    value: 1.334068043125135
    unit: 1/s^2
  k2_bar:
    value: 662.7662577145627
    unit: 1/s
  eps1:
    value: 1.7459487055641854e-20
    unit: adaptation gain
  eps2:
    value: 3.639369179072221e-20
    unit: adaptation gain
  eps3:
    value: 0.00021877996943963968
    unit: adaptation gain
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
provenance:
  toolkit_version: 0.1.0
  source_revision: a7ef72d7f72d5530014cb241a9e17664713b5c30
  created_utc: '2026-12-13T01:04:45Z'
  study: rasmc_step
  study_hash: 3f11ac0e0a078864
  trial: 588
  origin: optuna
  optimizer: tpe
  seed: 1
  objectives:
    rmse_mean: 20.454801118486163
  per_scenario:
    rmse_N@multisine/step/ideal: 20.454801118486163
    peak_error_N@multisine/step/ideal: 87.867894171628
    chattering_energy_V2@multisine/step/ideal: 153.57972483487853
    saturation_fraction@multisine/step/ideal: 0.0
    diverged@multisine/step/ideal: 0.0
  scenarios:
  - reference: multisine
    disturbance: step
    sensors: ideal
    seed: 0
  duration_s: 2.0
  n_sub: 10
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.9999871566221801
    worst_vertex: B_p*0.5,C_ip*5,beta_e*1.3,m_p*1.1 at F0=0 N
    neutral_modes: 2
    lmi_status: optimal
  q_margin_lmi:
    margin: 0.0015320667638156452
    margin_eig: 0.001532066763734953
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:1709b208544717dd0e66ecf085a6cd9372240e64cfcda4e9204b6c19c7ef65e6
