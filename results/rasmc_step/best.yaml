# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers controller, options, sample rate, gains, nominal model and valve.
schema_version: 1
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 705.1189707257311
    unit: 1/s
  beta:
    value: 0.3753552209693964
    unit: N/s^2
  c1:
    value: 716.156049142417
    unit: 1/s
  c2:
    value: 14.571918525582072
    unit: 1/s
  k1_bar:
    value: 15.36868139220084
    unit: 1/s^2
  k2_bar:
    value: 593.815600528555
    unit: 1/s
  eps1:
    value: 9.515538206806404e-19
    unit: adaptation gain
  eps2:
    value: 3.7091372786287403e-22
    unit: adaptation gain
  eps3:
    value: 0.0008380159725129599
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
  source_revision: 11a22d49c2202d6c44a0595ce6ad123d65223f18+dirty
  created_utc: '2026-12-13T01:00:32Z'
  study: rasmc_step
  study_hash: 77e4c95338ee6925
  trial: 345
  origin: optuna
  optimizer: tpe
  seed: 1
  objectives:
    rmse_mean: 4.88141099314394
  per_scenario:
    rmse_N@multisine/step/ideal: 4.88141099314394
    peak_error_N@multisine/step/ideal: 38.10122221007441
    chattering_energy_V2@multisine/step/ideal: 2089.596453848119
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
  violations:
  - sampled-data loop not certified (spectral radius 1.8900114422817345, worst B_p*2,C_ip*0.5,beta_e*1.3,m_p*0.9
    at F0=0 N)
  sampled_data:
    sampled_data_certified: false
    spectral_radius_max: 1.8900114422817345
    worst_vertex: B_p*2,C_ip*0.5,beta_e*1.3,m_p*0.9 at F0=0 N
    neutral_modes: 2
    lmi_status: 'skipped: spectral radius >= 1'
  q_margin_lmi:
    margin: 0.0017250532884404202
    margin_eig: 0.0017250532884263668
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:59fdc925b534403f32d6bf7186c8edc4cc0cedef8607e99a672140f8c7b3b0d4
