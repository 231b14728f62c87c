# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers controller, options, sample rate, gains, nominal model and valve.
schema_version: 1
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 31.208676943110405
    unit: 1/s
  beta:
    value: 0.046288486471101724
    unit: N/s^2
  c1:
    value: 188.39026623695898
    unit: 1/s
  c2:
    value: 312.67992569987325
    unit: 1/s
  k1_bar:
    value: 2.115139724970426
    unit: 1/s^2
  k2_bar:
    value: 72.55696214441102
    unit: 1/s
  eps1:
    value: 0.0
    unit: adaptation gain
  eps2:
    value: 0.0
    unit: adaptation gain
  eps3:
    value: 3.8797249844466545e-10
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
  source_revision: 1feed9254a8079c180c4869be72e8ef25c46a288+dirty
  created_utc: '2026-12-13T00:45:58Z'
  study: tiny_pareto
  study_hash: f260cafea3d883dd
  trial: 56
  origin: optuna
  optimizer: nsga2
  seed: 4
  objectives:
    rmse_mean: 203.8425750778387
    chattering_energy_worst: 4.812455503327308
  per_scenario:
    rmse_N@multisine/step/ideal: 119.23026296515387
    rmse_N@multisine/random/ideal: 288.4548871905235
    peak_error_N@multisine/step/ideal: 360.7105153883358
    peak_error_N@multisine/random/ideal: 504.45539234861553
    chattering_energy_V2@multisine/step/ideal: 4.812455503327308
    chattering_energy_V2@multisine/random/ideal: 0.3872744533206925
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
  duration_s: 0.5
  n_sub: 4
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.9791002473581814
    worst_vertex: B_p*2,C_ip*0.5,beta_e*0.7,m_p*0.9 at F0=10000 N
    neutral_modes: 3
    lmi_status: optimal
  q_margin_lmi:
    margin: 0.0729076328485329
    margin_eig: 0.07290763284853302
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:5b685472d9b3ce725641b8353548f178e197550753a6ecd6382e072adc5048f1
