# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 3
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 134.30755258453797
    unit: 1/s
  beta:
    value: 0.8269731770399382
    unit: N/s^2
  c1:
    value: 14.698778199544973
    unit: 1/s
  c2:
    value: 20.87351363978976
    unit: 1/s
  k1_bar:
    value: 76567.69817184555
    unit: 1/s^2
  k2_bar:
    value: 24.766456035471872
    unit: 1/s
  eps1:
    value: 0.0
    unit: s^2
  eps2:
    value: 0.0
    unit: m^2/N^2
  eps3:
    value: 6.111214392146068e-09
    unit: s^2/m^4
  phi:
    value: 43.685145117318044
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
timing:
  delay_samples: 1
  sample_period_s: 0.001
provenance:
  toolkit_version: 0.1.0
  source_revision: 5a9ec841c9131dafbf7e0de5212d99f94098baab
  created_utc: '2026-12-25T14:07:00Z'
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
  study: rasmc_pareto
  study_hash: 430ab926d5b7fc04
  trial: 3977
  origin: nsga2
  optimizer: nsga2
  seed: 4
  objectives:
    rmse_mean: 139.50441287613677
    chattering_energy_worst: 3.6669247865989183
  per_scenario:
    rmse_N@multisine/step/rig: 168.48692874626036
    rmse_N@multisine/random/rig: 110.52189700601315
    peak_error_N@multisine/step/rig: 793.2890718927492
    peak_error_N@multisine/random/rig: 298.36273813114167
    chattering_energy_V2@multisine/step/rig: 3.6669247865989183
    chattering_energy_V2@multisine/random/rig: 2.5721584096910597
    saturation_fraction@multisine/step/rig: 0.0
    saturation_fraction@multisine/random/rig: 0.0
    diverged@multisine/step/rig: 0.0
    diverged@multisine/random/rig: 0.0
  scenarios:
  - reference: multisine
    disturbance: step
    sensors: rig
    seed: 0
  - reference: multisine
    disturbance: random
    sensors: rig
    seed: 0
  duration_s: 2.0
  n_sub: 10
  nominal_model_origin:
    source: docs/model.md §1 (paper Table 1)
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.9744556458209604
    worst_vertex: B_p*0.5,C_ip*0.5,beta_e*0.7,m_p*1.1 at F0=10000 N
    neutral_modes: 3
    lmi_status: optimal
    delay_samples: 1
    gain_margin_dB: 6.823055231182323
    gain_margin_low_dB: null
    phase_margin_deg: 47.576761631250015
    delay_margin_samples: 2.7555146377174613
    crossover_Hz: 39.87016028763736
    margins_valid: true
    requirements:
      spectral_radius_max: 0.999
      gain_margin_dB: 6.0
      phase_margin_deg: 30.0
      delay_margin_samples: 1.0
  q_margin_lmi:
    margin: -0.01196953229164787
    margin_eig: -0.011969532291525139
    positive_definite: false
    solver: CLARABEL
    status: optimal
    required: false
checksum: sha256:6a751e87557d2fd8cdcc7c7eb6a9bdebc355ec654efdf6960836a841abc26078
