# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 3
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 264.832128495052
    unit: 1/s
  beta:
    value: 1000000.0
    unit: N/s^2
  c1:
    value: 62.453216507898915
    unit: 1/s
  c2:
    value: 25.742978752016647
    unit: 1/s
  k1_bar:
    value: 75886.72038015607
    unit: 1/s^2
  k2_bar:
    value: 48.77632998756366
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
    value: 700424496.4266374
    unit: Pa
  total_volume:
    value: 0.00038
    unit: m^3
  piston_area:
    value: 0.00188
    unit: m^2
  moving_mass:
    value: 584.7915812466767
    unit: kg
  viscous_damping:
    value: 14245.98055389752
    unit: N*s/m
  sensor_stiffness:
    value: 19000000.0
    unit: N/m
  leakage:
    value: 3.4499463632021307e-12
    unit: m^3/(s*Pa)
  disturbance_bandwidth:
    value: 100.0
    unit: rad/s
  theta1:
    value: 3.2148205622115113e-06
    unit: m^2/kg
  theta2:
    value: 24.360782560391
    unit: 1/s
  theta3:
    value: 0.0017100109373465486
    unit: 1/kg
  theta4:
    value: 13861032139.81135
    unit: N/(m^3)
  theta5:
    value: 25.436073096260646
    unit: 1/s
  theta6:
    value: 7372889436069.867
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
  source_revision: 9c246ab35cc3a15e3820d498511085b7a9ae1662
  created_utc: '2026-12-25T12:37:26Z'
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
  study_hash: 2399138aeb7cc69f
  trial: 2992
  origin: polish
  optimizer: ipop-cmaes
  seed: 0
  objectives:
    rmse_mean: 76.3806356309731
  per_scenario:
    rmse_N@sine/step/rig: 97.40074210763892
    rmse_N@sine/random/rig: 55.36052915430729
    peak_error_N@sine/step/rig: 500.6822687861031
    peak_error_N@sine/random/rig: 168.08584974484006
    chattering_energy_V2@sine/step/rig: 40.13833853639462
    chattering_energy_V2@sine/random/rig: 23.38292449180711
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
    plant_sha256: 85f3dd70bfbdb1dd8b82c5d41a711aafa5b40018e7de7d6c3811555217cefcaf
    log_sha256: 5b3e836165d3acb415c90c7710c7ce826e4a28bec436d3fb09573e27dbfb3a64
    method: simulation-error least squares (scipy trf), log-scaled, finite-difference
      Jacobian
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.9643171749169973
    worst_vertex: B_p*0.5,C_ip*0.5,beta_e*0.7,m_p*1.1 at F0=10000 N
    neutral_modes: 3
    lmi_status: infeasible
    delay_samples: 1
    gain_margin_dB: 6.000704154159774
    gain_margin_low_dB: null
    phase_margin_deg: 32.65819270885033
    delay_margin_samples: 1.0249731466329595
    crossover_Hz: 88.50690602679204
    margins_valid: true
    requirements:
      spectral_radius_max: 0.999
      gain_margin_dB: 6.0
      phase_margin_deg: 30.0
      delay_margin_samples: 1.0
  q_margin_lmi:
    margin: -0.009707186026616571
    margin_eig: -0.009707186026241137
    positive_definite: false
    solver: CLARABEL
    status: optimal
    required: false
checksum: sha256:84ba8ad5ffc16014c45955ff686f6678f9b61bff099601a3ef1f21a90f08cfb6
