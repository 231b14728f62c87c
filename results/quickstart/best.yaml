# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers controller, options, sample rate, gains, nominal model and valve.
schema_version: 1
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 914.8624225979624
    unit: 1/s
  beta:
    value: 0.5434703748197741
    unit: N/s^2
  c1:
    value: 439.06125095711025
    unit: 1/s
  c2:
    value: 44.90363057506893
    unit: 1/s
  k1_bar:
    value: 126.8396390067732
    unit: 1/s^2
  k2_bar:
    value: 756.1289783401594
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
  created_utc: '2026-12-13T01:00:27Z'
  study: quickstart
  study_hash: 9f0c6c0f34c838f0
  trial: 35
  origin: optuna
  optimizer: tpe
  seed: 0
  objectives:
    rmse_mean: 11.289973045291855
  per_scenario:
    rmse_N@sine/step/ideal: 10.886243947510529
    rmse_N@sine/random/ideal: 11.69370214307318
    peak_error_N@sine/step/ideal: 66.03275021622085
    peak_error_N@sine/random/ideal: 55.70916591468722
    chattering_energy_V2@sine/step/ideal: 75455.37323428263
    chattering_energy_V2@sine/random/ideal: 78072.46141974819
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
certificates:
  violations:
  - sampled-data loop not certified (spectral radius 2.1317937323427465, worst B_p*2,C_ip*0.5,beta_e*1.3,m_p*0.9
    at F0=0 N)
  sampled_data:
    sampled_data_certified: false
    spectral_radius_max: 2.1317937323427465
    worst_vertex: B_p*2,C_ip*0.5,beta_e*1.3,m_p*0.9 at F0=0 N
    neutral_modes: 3
    lmi_status: 'skipped: spectral radius >= 1'
  q_margin_lmi:
    margin: 0.0013807902492332085
    margin_eig: 0.001380790249299493
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:43cdc098d606147358d036bbd7d70228ec8cd8230620045fa9a53a8a5da67220
