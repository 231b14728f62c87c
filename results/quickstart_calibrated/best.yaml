# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 3
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 263.0245525823794
    unit: 1/s
  beta:
    value: 5.639365871299316
    unit: N/s^2
  c1:
    value: 60.36793864255749
    unit: 1/s
  c2:
    value: 35.86434749471594
    unit: 1/s
  k1_bar:
    value: 78621.94617712882
    unit: 1/s^2
  k2_bar:
    value: 40.6722147592779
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
    value: 700411931.5277807
    unit: Pa
  total_volume:
    value: 0.00038
    unit: m^3
  piston_area:
    value: 0.00188
    unit: m^2
  moving_mass:
    value: 584.7494947527912
    unit: kg
  viscous_damping:
    value: 14245.738195711245
    unit: N*s/m
  sensor_stiffness:
    value: 19000000.0
    unit: N/m
  leakage:
    value: 3.44994883161244e-12
    unit: m^3/(s*Pa)
  disturbance_bandwidth:
    value: 100.0
    unit: rad/s
  theta1:
    value: 3.2150519442428745e-06
    unit: m^2/kg
  theta2:
    value: 24.36212142728533
    unit: 1/s
  theta3:
    value: 0.0017101340128951462
    unit: 1/kg
  theta4:
    value: 13860783487.076078
    unit: N/(m^3)
  theta5:
    value: 25.435634998122936
    unit: 1/s
  theta6:
    value: 7372757173976.638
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
timing:
  delay_samples: 1
  sample_period_s: 0.001
provenance:
  toolkit_version: 0.1.0
  source_revision: 715eedb1d251ddf07955e99330836b1b133f589f
  created_utc: '2026-12-17T09:51:20Z'
  law_hash: sha256:ca104403dda6c4fd2802ac66bc434535d0fbd630317f7b4528e67a7b1b509894
  versions:
    python: 3.11.7
    numpy: 2.4.6
    scipy: 1.17.1
    numba: 0.68.1
    casadi: 3.8.2
    cvxpy: 1.9.4
    clarabel: 0.11.1
    optuna: 5.1.0
    cmaes: 0.13.1
    pandas: 3.1.2
  study: quickstart_calibrated
  study_hash: 6d38641ac704310a
  trial: 2899
  origin: nelder-mead
  optimizer: ipop-cmaes
  seed: 0
  objectives:
    rmse_mean: 78.8001264848497
  per_scenario:
    rmse_N@sine/step/rig: 99.50642275626183
    rmse_N@sine/random/rig: 58.093830213437556
    peak_error_N@sine/step/rig: 507.2151373273091
    peak_error_N@sine/random/rig: 167.20682335191532
    chattering_energy_V2@sine/step/rig: 36.90128828120223
    chattering_energy_V2@sine/random/rig: 21.056340222217226
    saturation_fraction@sine/step/rig: 0.0
    saturation_fraction@sine/random/rig: 0.0
    diverged@sine/step/rig: 0.0
    diverged@sine/random/rig: 0.0
  scenarios:
  - reference: sine
    disturbance: step
    sensors: rig
    seed: 0
  - reference: sine
    disturbance: random
    sensors: rig
    seed: 0
  duration_s: 2.0
  n_sub: 10
  nominal_model_origin:
    plant_file: ../../studies/calibration/calibrated_plant.yaml
    plant_sha256: ecc29f974fcff40a041c105ffd4873420487293c599d22b152de9251c024be8d
    log_sha256: a188ff2d05aa193c483ffd0d448d58d390cd015e2bc1fabcb13e2a1831875e42
    method: simulation-error least squares (scipy trf), log-scaled, finite-difference
      Jacobian
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.96674572397801
    worst_vertex: B_p*0.5,C_ip*0.5,beta_e*0.7,m_p*0.9 at F0=10000 N
    neutral_modes: 3
    lmi_status: infeasible
    delay_samples: 1
    gain_margin_dB: 6.000081682322485
    gain_margin_low_dB: null
    phase_margin_deg: 30.06784424992736
    delay_margin_samples: 1.0017595861419903
    crossover_Hz: 54.285154197218695
    margins_valid: true
    requirements:
      spectral_radius_max: 0.999
      gain_margin_dB: 6.0
      phase_margin_deg: 30.0
      delay_margin_samples: 1.0
  q_margin_lmi:
    margin: -0.006969054920107804
    margin_eig: -0.006969054920081752
    positive_definite: false
    solver: CLARABEL
    status: optimal
    required: false
checksum: sha256:4c024cc1206c97fb4870d3d910bb85000f02d081c6b9e9856519474c3ef1fecc
