# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 2
controller: abc
options:
  scaling: scaled
sample_rate_hz: 1000.0
gains:
  k1:
    value: 536.9084757174785
    unit: 1/s
  k2:
    value: 504.6781863473959
    unit: 1/s
  k3:
    value: 506.8444851704883
    unit: 1/s
  gamma2:
    value: 2.0189952264148673e-21
    unit: 1/N^2
  gamma4:
    value: 2.2754943578714595e-06
    unit: s^4/m^6
  gamma5:
    value: 1.7502654122697294e-28
    unit: s^2/N^2
  F1:
    value: 0.0
    unit: N/s^5
  F2:
    value: 0.0
    unit: N/s^4
  F3:
    value: 270.37031593783587
    unit: N/s^3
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
  created_utc: '2026-12-13T13:07:06Z'
  law_hash: sha256:9143cd6c2259add1ccbb106125c9c8bb90e82f8a2b37ab585fdb0d56ee5d742a
  study: compare_controllers-abc
  study_hash: 08b026b6c4b8cdb1
  trial: 966
  origin: nelder-mead
  optimizer: ipop-cmaes
  seed: 5
  objectives:
    rmse_mean: 11.470834541087175
  per_scenario:
    rmse_N@multisine/step/ideal: 8.785109673284976
    rmse_N@multisine/random/ideal: 14.156559408889375
    peak_error_N@multisine/step/ideal: 47.76998305710458
    peak_error_N@multisine/random/ideal: 34.8140531508252
    chattering_energy_V2@multisine/step/ideal: 217.7276994573636
    chattering_energy_V2@multisine/random/ideal: 2.317002623092973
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
    spectral_radius_max: 0.9999982641427192
    worst_vertex: B_p*2,C_ip*0.5,beta_e*1.3,m_p*0.9 at F0=5000 N
    neutral_modes: 3
    lmi_status: optimal
checksum: sha256:10e327f2f6762fad93cddb911a18b0034667a8821401c3fa6640efbd8d1656b6
