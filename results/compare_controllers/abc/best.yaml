# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers controller, options, sample rate, gains, nominal model and valve.
schema_version: 1
controller: abc
options:
  scaling: scaled
sample_rate_hz: 1000.0
gains:
  k1:
    value: 689.649536401584
    unit: 1/s
  k2:
    value: 772.5214035493777
    unit: 1/s
  k3:
    value: 590.750095142591
    unit: 1/s
  gamma2:
    value: 7.770477195404862e-19
    unit: adaptation gain
  gamma4:
    value: 1.244879842574567e-11
    unit: adaptation gain
  gamma5:
    value: 8.778846146491204e-24
    unit: adaptation gain
  F1:
    value: 0.0
    unit: robust gain (z1-rate unit)
  F2:
    value: 0.0
    unit: robust gain (z2-rate unit)
  F3:
    value: 40536.974796090944
    unit: robust gain (z3-rate unit)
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
  created_utc: '2026-12-13T01:00:49Z'
  study: compare_controllers-abc
  study_hash: 5b98a985702b1732
  trial: 294
  origin: optuna
  optimizer: tpe
  seed: 5
  objectives:
    rmse_mean: 6.34055324090958
  per_scenario:
    rmse_N@multisine/step/ideal: 5.014914039542688
    rmse_N@multisine/random/ideal: 7.666192442276471
    peak_error_N@multisine/step/ideal: 38.15358835392908
    peak_error_N@multisine/random/ideal: 19.451216235073844
    chattering_energy_V2@multisine/step/ideal: 5134.886272127414
    chattering_energy_V2@multisine/random/ideal: 3306.2390455885748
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
  violations:
  - sampled-data loop not certified (spectral radius 1.9402706264813046, worst B_p*2,C_ip*0.5,beta_e*1.3,m_p*0.9
    at F0=5000 N)
  sampled_data:
    sampled_data_certified: false
    spectral_radius_max: 1.9402706264813046
    worst_vertex: B_p*2,C_ip*0.5,beta_e*1.3,m_p*0.9 at F0=5000 N
    neutral_modes: 3
    lmi_status: 'skipped: spectral radius >= 1'
checksum: sha256:a8ddd035e537f26e53f9c47f75cc5270c71faae267c22dee7d361531bb02e73b
