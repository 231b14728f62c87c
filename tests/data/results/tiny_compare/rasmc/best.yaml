# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers controller, options, sample rate, gains, nominal model and valve.
schema_version: 1
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 190.29521149278222
    unit: 1/s
  beta:
    value: 230748.63070624645
    unit: N/s^2
  c1:
    value: 150.94678605348358
    unit: 1/s
  c2:
    value: 383.33010247743687
    unit: 1/s
  k1_bar:
    value: 9.925570816519727
    unit: 1/s^2
  k2_bar:
    value: 1057.481484340386
    unit: 1/s
  eps1:
    value: 0.0
    unit: adaptation gain
  eps2:
    value: 0.0
    unit: adaptation gain
  eps3:
    value: 0.009336373696409312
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
  created_utc: '2026-12-13T00:46:07Z'
  study: tiny_compare-rasmc
  study_hash: 775cdf0047a3fa96
  trial: 14
  origin: optuna
  optimizer: tpe
  seed: 5
  objectives:
    rmse_mean: 48.486856255834844
  per_scenario:
    rmse_N@multisine/step/ideal: 23.554003389969285
    rmse_N@multisine/random/ideal: 73.41970912170041
    peak_error_N@multisine/step/ideal: 109.39129510565635
    peak_error_N@multisine/random/ideal: 157.69262665104088
    chattering_energy_V2@multisine/step/ideal: 97.47360943292163
    chattering_energy_V2@multisine/random/ideal: 10.165599507571242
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
  violations:
  - sampled-data loop not certified (spectral radius 1.3549169973353745, worst B_p*2,C_ip*0.5,beta_e*1.3,m_p*0.9
    at F0=0 N)
  sampled_data:
    sampled_data_certified: false
    spectral_radius_max: 1.3549169973353745
    worst_vertex: B_p*2,C_ip*0.5,beta_e*1.3,m_p*0.9 at F0=0 N
    neutral_modes: 2
    lmi_status: 'skipped: spectral radius >= 1'
  q_margin_lmi:
    margin: 0.0012879415632474772
    margin_eig: 0.0012879415632270554
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:30539c4b72dc64316a82934e30789c3770dbb3382b7d13474cb042acb485cd3d
