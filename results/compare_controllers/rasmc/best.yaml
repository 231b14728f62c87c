# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 2
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 592.4515267160093
    unit: 1/s
  beta:
    value: 997683.5891502821
    unit: N/s^2
  c1:
    value: 550.4761139415746
    unit: 1/s
  c2:
    value: 273.13729066824027
    unit: 1/s
  k1_bar:
    value: 40.60688286980855
    unit: 1/s^2
  k2_bar:
    value: 131.5138639521418
    unit: 1/s
  eps1:
    value: 0.0
    unit: s^2
  eps2:
    value: 0.0
    unit: m^2/N^2
  eps3:
    value: 1.1630851705530449e-05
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
  created_utc: '2026-12-13T13:07:14Z'
  law_hash: sha256:ca104403dda6c4fd2802ac66bc434535d0fbd630317f7b4528e67a7b1b509894
  study: compare_controllers-rasmc
  study_hash: 8bd00a09541d1ca7
  trial: 996
  origin: nelder-mead
  optimizer: ipop-cmaes
  seed: 5
  objectives:
    rmse_mean: 10.016844513677896
  per_scenario:
    rmse_N@multisine/step/ideal: 8.160070493040381
    rmse_N@multisine/random/ideal: 11.873618534315408
    peak_error_N@multisine/step/ideal: 46.06183263413368
    peak_error_N@multisine/random/ideal: 31.717773802725787
    chattering_energy_V2@multisine/step/ideal: 248.65611229367607
    chattering_energy_V2@multisine/random/ideal: 11.12144572085216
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
  nominal_model_origin:
    source: docs/model.md §1 (paper Table 1)
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.9999999115258285
    worst_vertex: B_p*0.5,C_ip*5,beta_e*1.3,m_p*0.9 at F0=0 N
    neutral_modes: 2
    lmi_status: optimal
  q_margin_lmi:
    margin: 0.022286013121236365
    margin_eig: 0.022286013121327112
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:b3c9b8ec7fa0e50ff10560e76283d916e0d5ec51a969f5aa92bdf3f03a23632a
