# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 2
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 485.9861958540479
    unit: 1/s
  beta:
    value: 42.108316931267176
    unit: N/s^2
  c1:
    value: 539.1259436916962
    unit: 1/s
  c2:
    value: 139.94672701576872
    unit: 1/s
  k1_bar:
    value: 171.31556626781105
    unit: 1/s^2
  k2_bar:
    value: 383.8566042046011
    unit: 1/s
  eps1:
    value: 3.1720057052535626e-13
    unit: s^2
  eps2:
    value: 4.589776660125634e-24
    unit: m^2/N^2
  eps3:
    value: 3.6666270464975516e-06
    unit: s^2/m^4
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
  source_revision: 10859ed095e3209e9859a6991577726809477184
  created_utc: '2026-12-13T13:05:56Z'
  law_hash: sha256:ca104403dda6c4fd2802ac66bc434535d0fbd630317f7b4528e67a7b1b509894
  study: rasmc_random
  study_hash: bcd483e1e5d13f64
  trial: 1998
  origin: nelder-mead
  optimizer: ipop-cmaes
  seed: 2
  objectives:
    rmse_mean: 14.161632773179367
  per_scenario:
    rmse_N@multisine/random/ideal: 14.161632773179367
    peak_error_N@multisine/random/ideal: 34.826700784138666
    chattering_energy_V2@multisine/random/ideal: 2.3210227227319438
    saturation_fraction@multisine/random/ideal: 0.0
    diverged@multisine/random/ideal: 0.0
  scenarios:
  - reference: multisine
    disturbance: random
    sensors: ideal
    seed: 0
  duration_s: 2.0
  n_sub: 10
  nominal_model_origin:
    source: docs/model.md §1 (paper Table 1)
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.9999999228290019
    worst_vertex: B_p*0.5,C_ip*5,beta_e*1.3,m_p*0.9 at F0=0 N
    neutral_modes: 2
    lmi_status: optimal
  q_margin_lmi:
    margin: 0.0032907340871722213
    margin_eig: 0.0032907340872781942
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:0a62af04d1286b36065f8d2e0b5669dbd318452106a4826f3a80701a1d730490
