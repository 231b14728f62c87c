# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 2
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 550.2069739838976
    unit: 1/s
  beta:
    value: 999833.0845376938
    unit: N/s^2
  c1:
    value: 494.5090690145892
    unit: 1/s
  c2:
    value: 432.1253206879617
    unit: 1/s
  k1_bar:
    value: 999.7285022830547
    unit: 1/s^2
  k2_bar:
    value: 72.15225943502098
    unit: 1/s
  eps1:
    value: 0.0
    unit: s^2
  eps2:
    value: 0.0
    unit: m^2/N^2
  eps3:
    value: 0.0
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
  created_utc: '2026-12-13T13:05:19Z'
  law_hash: sha256:ca104403dda6c4fd2802ac66bc434535d0fbd630317f7b4528e67a7b1b509894
  study: quickstart
  study_hash: 91acd6b0c0fb2293
  trial: 2973
  origin: nelder-mead
  optimizer: ipop-cmaes
  seed: 0
  objectives:
    rmse_mean: 10.72118245662833
  per_scenario:
    rmse_N@sine/step/ideal: 9.280289929621583
    rmse_N@sine/random/ideal: 12.162074983635078
    peak_error_N@sine/step/ideal: 81.86565753163632
    peak_error_N@sine/random/ideal: 76.7301580382873
    chattering_energy_V2@sine/step/ideal: 242.2868347246536
    chattering_energy_V2@sine/random/ideal: 7.0270338954144185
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
    source: docs/model.md §1 (paper Table 1)
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.9999999489785282
    worst_vertex: B_p*2,C_ip*5,beta_e*1.3,m_p*0.9 at F0=0 N
    neutral_modes: 3
    lmi_status: optimal
  q_margin_lmi:
    margin: 1.1406721741418822e-08
    margin_eig: 1.1407030863633425e-08
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:efff03ee01157b6eeeaeea455ae3ed78c7fa801278019501bb2d006c8e679146
