# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 2
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 560.0518705734477
    unit: 1/s
  beta:
    value: 1000000.0
    unit: N/s^2
  c1:
    value: 508.9058647217841
    unit: 1/s
  c2:
    value: 95.3708872468865
    unit: 1/s
  k1_bar:
    value: 816.403152814087
    unit: 1/s^2
  k2_bar:
    value: 413.0366125909335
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
    value: 700074745.8413981
    unit: Pa
  total_volume:
    value: 0.00038
    unit: m^3
  piston_area:
    value: 0.00188
    unit: m^2
  moving_mass:
    value: 583.1697029923874
    unit: kg
  viscous_damping:
    value: 14054.433749928561
    unit: N*s/m
  sensor_stiffness:
    value: 19000000.0
    unit: N/m
  leakage:
    value: 3.4476626514733094e-12
    unit: m^3/(s*Pa)
  disturbance_bandwidth:
    value: 100.0
    unit: rad/s
  theta1:
    value: 3.22376143745681e-06
    unit: m^2/kg
  theta2:
    value: 24.100075291654896
    unit: 1/s
  theta3:
    value: 0.0017147667220514947
    unit: 1/kg
  theta4:
    value: 13854110759.80872
    unit: N/(m^3)
  theta5:
    value: 25.406542678705872
    unit: 1/s
  theta6:
    value: 7369207850962.085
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
  source_revision: 259469bce2e6797fbe9aaf68f344751ff62865de
  created_utc: '2026-12-17T09:29:06Z'
  law_hash: sha256:ca104403dda6c4fd2802ac66bc434535d0fbd630317f7b4528e67a7b1b509894
  study: quickstart_calibrated
  study_hash: cd39865c683b5a9e
  trial: 2997
  origin: nelder-mead
  optimizer: ipop-cmaes
  seed: 0
  objectives:
    rmse_mean: 10.644433839089128
  per_scenario:
    rmse_N@sine/step/ideal: 9.26776770974262
    rmse_N@sine/random/ideal: 12.021099968435635
    peak_error_N@sine/step/ideal: 81.17870065607167
    peak_error_N@sine/random/ideal: 75.09748497570763
    chattering_energy_V2@sine/step/ideal: 585.7354387668065
    chattering_energy_V2@sine/random/ideal: 20.109173663010523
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
    plant_file: /work/wt-i22-cal/studies/calibration/calibrated_plant.yaml
    plant_sha256: 88fff1eb9e183c7317a35aec83c3872c46c1f5d90f204295fb44136226a4488b
    log_sha256: 4e0a45ea27641fa2da80b609a7d4e390cd4a0fa28e7116f3d353cef826139587
    method: simulation-error least squares (scipy trf), log-scaled, finite-difference
      Jacobian
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.9999999956512593
    worst_vertex: B_p*2,C_ip*5,beta_e*1.3,m_p*0.9 at F0=0 N
    neutral_modes: 3
    lmi_status: optimal
  q_margin_lmi:
    margin: 0.0006137808000163825
    margin_eig: 0.0006137808003640634
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:52ac566ca8d466e58dc675d0bcb2ed00890b866a9477d5ec398e38bc75b2b085
