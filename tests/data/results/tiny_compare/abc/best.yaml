# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers controller, options, sample rate, gains, nominal model and valve.
schema_version: 1
controller: abc
options:
  scaling: scaled
sample_rate_hz: 1000.0
gains:
  k1:
    value: 140.01319168857057
    unit: 1/s
  k2:
    value: 741.3558021992172
    unit: 1/s
  k3:
    value: 34.93480656634921
    unit: 1/s
  gamma2:
    value: 4.3215748928135627e-29
    unit: adaptation gain
  gamma4:
    value: 6.62592058035722e-11
    unit: adaptation gain
  gamma5:
    value: 1.2236296732615462e-24
    unit: adaptation gain
  F1:
    value: 0.0
    unit: robust gain (z1-rate unit)
  F2:
    value: 0.0
    unit: robust gain (z2-rate unit)
  F3:
    value: 0.12042967297651372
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
  source_revision: 1feed9254a8079c180c4869be72e8ef25c46a288+dirty
  created_utc: '2026-12-13T00:46:04Z'
  study: tiny_compare-abc
  study_hash: acb90d3cec9c371d
  trial: 13
  origin: optuna
  optimizer: tpe
  seed: 5
  objectives:
    rmse_mean: 176.35234862646206
  per_scenario:
    rmse_N@multisine/step/ideal: 99.9722537502901
    rmse_N@multisine/random/ideal: 252.73244350263406
    peak_error_N@multisine/step/ideal: 314.1527920419976
    peak_error_N@multisine/random/ideal: 441.6556350132705
    chattering_energy_V2@multisine/step/ideal: 13.729655418255222
    chattering_energy_V2@multisine/random/ideal: 0.619780058614969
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
    spectral_radius_max: 0.9753648533451894
    worst_vertex: B_p*2,C_ip*0.5,beta_e*0.7,m_p*0.9 at F0=0 N
    neutral_modes: 3
    lmi_status: optimal
checksum: sha256:a5e16fd31c16ffec7f487e901357eb3021c9d20a26ea7806c0049a666b91e6d6
