# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers controller, options, sample rate, gains, nominal model and valve.
schema_version: 1
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 505.5098034095967
    unit: 1/s
  beta:
    value: 0.13718065674786542
    unit: N/s^2
  c1:
    value: 599.7990463148723
    unit: 1/s
  c2:
    value: 441.05897407309226
    unit: 1/s
  k1_bar:
    value: 415.4311435480955
    unit: 1/s^2
  k2_bar:
    value: 18.748278978026704
    unit: 1/s
  eps1:
    value: 0.0
    unit: adaptation gain
  eps2:
    value: 0.0
    unit: adaptation gain
  eps3:
    value: 0.0
    unit: adaptation gain
  phi:
    value: 0.0
    unit: N/s^2
nominal_model:
  bulk_modulus:
    value: 699962519.2813288
    unit: Pa
  total_volume:
    value: 0.00038
    unit: m^3
  piston_area:
    value: 0.00188
    unit: m^2
  moving_mass:
    value: 583.1603139579798
    unit: kg
  viscous_damping:
    value: 13927.922769433286
    unit: N*s/m
  sensor_stiffness:
    value: 19000000.0
    unit: N/m
  leakage:
    value: 3.4502998212233606e-12
    unit: m^3/(s*Pa)
  disturbance_bandwidth:
    value: 100.0
    unit: rad/s
  theta1:
    value: 3.2238133408637013e-06
    unit: m^2/kg
  theta2:
    value: 23.883522997137415
    unit: 1/s
  theta3:
    value: 0.0017147943302466496
    unit: 1/kg
  theta4:
    value: 13851889855.251558
    unit: N/(m^3)
  theta5:
    value: 25.421900580414967
    unit: 1/s
  theta6:
    value: 7368026518750.829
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
  source_revision: 950692baf2b357c7369c819845df21a2358b7909
  created_utc: '2026-12-13T12:16:54Z'
  study: quickstart_calibrated
  study_hash: ddcb9e435f5252a7
  trial: 382
  origin: optuna
  optimizer: tpe
  seed: 0
  objectives:
    rmse_mean: 12.625600852445945
  per_scenario:
    rmse_N@sine/step/ideal: 10.229146546787169
    rmse_N@sine/random/ideal: 15.02205515810472
    peak_error_N@sine/step/ideal: 84.44129886525297
    peak_error_N@sine/random/ideal: 77.41025017131142
    chattering_energy_V2@sine/step/ideal: 518.1730680647263
    chattering_energy_V2@sine/random/ideal: 0.8180040708890399
    saturation_fraction@sine/step/ideal: 0.0
    saturation_fraction@sine/random/ideal: 0.0
    diverged@sine/step/ideal: 0.0
    diverged@sine/random/ideal: 0.0
  scenarios:
  - reference: sine
    disturbance: step
    sensors: ideal
    seed: 0
  - reference: sine
    disturbance: random
    sensors: ideal
    seed: 0
  duration_s: 2.0
  n_sub: 10
  nominal_model_origin:
    plant_file: /work/wt/calib/studies/calibration/calibrated_plant.yaml
    plant_sha256: 98c94137e488fd4d20002c1b767301c55ebfea983d4ecc4d68701fddad49791e
    log_sha256: 76a02bcfa6597d9f4b5bacfdcf247b47e695c39b8a8e12fab12be0c9513f2215
    method: simulation-error least squares (scipy trf), log-scaled, finite-difference
      Jacobian
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.9811589291481493
    worst_vertex: B_p*2,C_ip*5,beta_e*1.3,m_p*0.9 at F0=0 N
    neutral_modes: 3
    lmi_status: optimal
  q_margin_lmi:
    margin: 0.0030502555435773454
    margin_eig: 0.0030502555432361123
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:691a1e56a63ba5eca9b668c7613c7f87e4102d3987238655b2418001e1597f70
