# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers controller, options, sample rate, gains, nominal model and valve.
schema_version: 1
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 515.0878913452351
    unit: 1/s
  beta:
    value: 200123.67471055724
    unit: N/s^2
  c1:
    value: 495.2846178073188
    unit: 1/s
  c2:
    value: 502.27017711053145
    unit: 1/s
  k1_bar:
    value: 1.9699681799851718
    unit: 1/s^2
  k2_bar:
    value: 15.78799239686398
    unit: 1/s
  eps1:
    value: 4.694671010412892e-18
    unit: adaptation gain
  eps2:
    value: 1.389266519697523e-26
    unit: adaptation gain
  eps3:
    value: 0.12519658688772578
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
  created_utc: '2026-12-13T01:05:38Z'
  study: rasmc_random
  study_hash: a88850d2e4d163ee
  trial: 581
  origin: optuna
  optimizer: tpe
  seed: 2
  objectives:
    rmse_mean: 14.013164837783142
  per_scenario:
    rmse_N@multisine/random/ideal: 14.013164837783142
    peak_error_N@multisine/random/ideal: 34.949713746191264
    chattering_energy_V2@multisine/random/ideal: 2.224359879711722
    saturation_fraction@multisine/random/ideal: 0.0
    diverged@multisine/random/ideal: 0.0
  scenarios:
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
    spectral_radius_max: 0.9989024443975526
    worst_vertex: B_p*0.5,C_ip*5,beta_e*1.3,m_p*1.1 at F0=0 N
    neutral_modes: 2
    lmi_status: optimal
  q_margin_lmi:
    margin: 2.029760817997582
    margin_eig: 2.0297608179976603
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:55e0672597bc8d0171b74f068641f774868aa275394ce9cc6aecddacd6b79348
