# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 3
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 190.18999264284747
    unit: 1/s
  beta:
    value: 90.7684749531306
    unit: N/s^2
  c1:
    value: 71.401240665171
    unit: 1/s
  c2:
    value: 58.34705628740798
    unit: 1/s
  k1_bar:
    value: 84682.70857826837
    unit: 1/s^2
  k2_bar:
    value: 32.304659681753975
    unit: 1/s
  eps1:
    value: 1.0e-12
    unit: s^2
  eps2:
    value: 9.172759353897765e-19
    unit: m^2/N^2
  eps3:
    value: 1.0
    unit: s^2/m^4
  phi:
    value: 7290138.970349251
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
  source_revision: 66147f0a9fa68700dceda960d4c9049761743ca9
  created_utc: '2026-12-25T12:32:38Z'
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
  study: rasmc_robust
  study_hash: 36f2427aba8cd008
  trial: 1982
  origin: polish
  optimizer: ipop-cmaes
  seed: 3
  objectives:
    rmse_cvar0.9: 162.23273023110488
  per_scenario:
    rmse_N@multisine/step/rig#0: 104.69442433312446
    rmse_N@multisine/step/rig#1: 104.99589667684195
    rmse_N@multisine/step/rig#2: 162.23273023110488
    rmse_N@multisine/step/rig#3: 110.73777667778067
    rmse_N@multisine/random/rig#0: 79.01251088363755
    rmse_N@multisine/random/rig#1: 117.00602467267494
    rmse_N@multisine/random/rig#2: 78.88949842627409
    rmse_N@multisine/random/rig#3: 94.12293800043359
    peak_error_N@multisine/step/rig#0: 577.1813155813506
    peak_error_N@multisine/step/rig#1: 608.3228354390722
    peak_error_N@multisine/step/rig#2: 1204.4733319055267
    peak_error_N@multisine/step/rig#3: 597.5867025774323
    peak_error_N@multisine/random/rig#0: 292.7098222513541
    peak_error_N@multisine/random/rig#1: 745.3775149210878
    peak_error_N@multisine/random/rig#2: 280.95511286534884
    peak_error_N@multisine/random/rig#3: 659.2854844522753
    chattering_energy_V2@multisine/step/rig#0: 11.124574855398826
    chattering_energy_V2@multisine/step/rig#1: 11.92680922021871
    chattering_energy_V2@multisine/step/rig#2: 11.134501932807852
    chattering_energy_V2@multisine/step/rig#3: 11.465721845685227
    chattering_energy_V2@multisine/random/rig#0: 6.698876763107287
    chattering_energy_V2@multisine/random/rig#1: 7.081519647838561
    chattering_energy_V2@multisine/random/rig#2: 7.108354208279256
    chattering_energy_V2@multisine/random/rig#3: 7.0528126357145515
    saturation_fraction@multisine/step/rig#0: 0.0
    saturation_fraction@multisine/step/rig#1: 0.0
    saturation_fraction@multisine/step/rig#2: 0.0
    saturation_fraction@multisine/step/rig#3: 0.0
    saturation_fraction@multisine/random/rig#0: 0.0
    saturation_fraction@multisine/random/rig#1: 0.0
    saturation_fraction@multisine/random/rig#2: 0.0
    saturation_fraction@multisine/random/rig#3: 0.0
    diverged@multisine/step/rig#0: 0.0
    diverged@multisine/step/rig#1: 0.0
    diverged@multisine/step/rig#2: 0.0
    diverged@multisine/step/rig#3: 0.0
    diverged@multisine/random/rig#0: 0.0
    diverged@multisine/random/rig#1: 0.0
    diverged@multisine/random/rig#2: 0.0
    diverged@multisine/random/rig#3: 0.0
  scenarios:
  - reference: multisine
    disturbance: step
    sensors: rig
    seed: 1
    uncertainty:
      n_plants: 4
      seed: 11
      include_nominal: true
  - reference: multisine
    disturbance: random
    sensors: rig
    seed: 2
    uncertainty:
      n_plants: 4
      seed: 12
      include_nominal: true
  duration_s: 2.0
  n_sub: 10
  nominal_model_origin:
    source: docs/model.md §1 (paper Table 1)
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.9747202173805675
    worst_vertex: B_p*0.5,C_ip*5,beta_e*1.3,m_p*1.1 at F0=0 N
    neutral_modes: 2
    lmi_status: infeasible
    delay_samples: 1
    gain_margin_dB: 6.434479797511262
    gain_margin_low_dB: null
    phase_margin_deg: 34.27474952613334
    delay_margin_samples: 1.0003199555505033
    crossover_Hz: 95.1771851039373
    margins_valid: true
    requirements:
      spectral_radius_max: 0.9999
      gain_margin_dB: 4.0
      phase_margin_deg: 30.0
      delay_margin_samples: 1.0
  q_margin_lmi:
    margin: -0.004284246288026205
    margin_eig: -0.004284246288053186
    positive_definite: false
    solver: CLARABEL
    status: optimal
    required: false
checksum: sha256:fc1f2db67dfcb4e0431553c47d27ddc1e86b58165bb5e3e444fc5f10fb7ffd1b
