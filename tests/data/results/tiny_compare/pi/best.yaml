# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers controller, options, sample rate, gains, nominal model and valve.
schema_version: 1
controller: pi
options: {}
sample_rate_hz: 1000.0
gains:
  kp:
    value: 2.7672980940625734e-05
    unit: V/N
  ki:
    value: 1.915168721886656e-05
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
  source_revision: 1feed9254a8079c180c4869be72e8ef25c46a288+dirty
  created_utc: '2026-12-13T00:46:02Z'
  study: tiny_compare-pi
  study_hash: ba641f11942bbc77
  trial: 2
  origin: optuna
  optimizer: tpe
  seed: 5
  objectives:
    rmse_mean: 1530.9802376317061
  per_scenario:
    rmse_N@multisine/step/ideal: 1141.601854022094
    rmse_N@multisine/random/ideal: 1920.3586212413184
    peak_error_N@multisine/step/ideal: 3011.233980236604
    peak_error_N@multisine/random/ideal: 4826.301886602634
    chattering_energy_V2@multisine/step/ideal: 0.24786152782041507
    chattering_energy_V2@multisine/random/ideal: 0.6909907893943281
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
  - sampled-data loop not certified (spectral radius 1.0036678026146322, worst B_p*0.5,C_ip*0.5,beta_e*1.3,m_p*1.1
    at F0=0 N)
  sampled_data:
    sampled_data_certified: false
    spectral_radius_max: 1.0036678026146322
    worst_vertex: B_p*0.5,C_ip*0.5,beta_e*1.3,m_p*1.1 at F0=0 N
    neutral_modes: 0
    lmi_status: 'skipped: spectral radius >= 1'
checksum: sha256:d3e6099e2cb520ce6d5a6bdc836e9659b9e402178f39cd0768c37f930dc3bbee
