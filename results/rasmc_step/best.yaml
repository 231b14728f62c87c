# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 2
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 551.7662546668676
    unit: 1/s
  beta:
    value: 999890.1350545755
    unit: N/s^2
  c1:
    value: 492.6965182325193
    unit: 1/s
  c2:
    value: 404.3045255697498
    unit: 1/s
  k1_bar:
    value: 50.7392276253444
    unit: 1/s^2
  k2_bar:
    value: 100.17730877771028
    unit: 1/s
  eps1:
    value: 5.403157509075668e-19
    unit: s^2
  eps2:
    value: 8.160681564600247e-24
    unit: m^2/N^2
  eps3:
    value: 1.3255608886630885e-05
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
  created_utc: '2026-12-13T13:05:37Z'
  law_hash: sha256:ca104403dda6c4fd2802ac66bc434535d0fbd630317f7b4528e67a7b1b509894
  study: rasmc_step
  study_hash: 86c7623264114e6c
  trial: 1997
  origin: nelder-mead
  optimizer: ipop-cmaes
  seed: 1
  objectives:
    rmse_mean: 7.992518409299704
  per_scenario:
    rmse_N@multisine/step/ideal: 7.992518409299704
    peak_error_N@multisine/step/ideal: 45.32923716942241
    chattering_energy_V2@multisine/step/ideal: 247.80087053689405
    saturation_fraction@multisine/step/ideal: 0.0
    diverged@multisine/step/ideal: 0.0
  scenarios:
  - reference: multisine
    disturbance: step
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
    spectral_radius_max: 0.9999998865688942
    worst_vertex: B_p*0.5,C_ip*5,beta_e*1.3,m_p*1.1 at F0=5000 N
    neutral_modes: 2
    lmi_status: optimal
  q_margin_lmi:
    margin: 0.04138336462007284
    margin_eig: 0.041383364620068086
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:a93a008e39d71852cd6d4b171f311ab1137132a393454b0492cc8f0b615038d2
