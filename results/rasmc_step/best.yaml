# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 3
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 240.2298581690073
    unit: 1/s
  beta:
    value: 23729.944022827407
    unit: N/s^2
  c1:
    value: 196.03503221462952
    unit: 1/s
  c2:
    value: 93.8981926529675
    unit: 1/s
  k1_bar:
    value: 40.33373107854667
    unit: 1/s^2
  k2_bar:
    value: 149.3936921687827
    unit: 1/s
  eps1:
    value: 3.3807886329694217e-21
    unit: s^2
  eps2:
    value: 5.770386185832075e-21
    unit: m^2/N^2
  eps3:
    value: 4.294667643956913e-06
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
timing:
  delay_samples: 0
  sample_period_s: 0.001
provenance:
  toolkit_version: 0.1.0
  source_revision: cfb56374a5a8aaab832fb5297d0882a667772dea
  created_utc: '2026-12-17T09:39:00Z'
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
  study: rasmc_step
  study_hash: 86c7623264114e6c
  trial: 1998
  origin: nelder-mead
  optimizer: ipop-cmaes
  seed: 1
  objectives:
    rmse_mean: 53.62854788585712
  per_scenario:
    rmse_N@multisine/step/ideal: 53.62854788585712
    peak_error_N@multisine/step/ideal: 217.5241165765674
    chattering_energy_V2@multisine/step/ideal: 20.893091501468504
    saturation_fraction@multisine/step/ideal: 0.0
    diverged@multisine/step/ideal: 0.0
  scenarios:
  - reference: multisine
    disturbance: step
    sensors: ideal
    delay_samples: 0
    seed: 0
  duration_s: 2.0
  n_sub: 10
  nominal_model_origin:
    source: docs/model.md §1 (paper Table 1)
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.999998482133939
    worst_vertex: B_p*0.5,C_ip*5,beta_e*1.3,m_p*1.1 at F0=0 N
    neutral_modes: 2
    lmi_status: optimal
    delay_samples: 0
    gain_margin_dB: 7.271571950833775
    gain_margin_low_dB: null
    phase_margin_deg: 57.92311333053877
    delay_margin_samples: 1.0000543059974931
    crossover_Hz: 160.8887998025156
    margins_valid: true
    requirements:
      spectral_radius_max: 1.0
      gain_margin_dB: 6.0
      phase_margin_deg: 30.0
      delay_margin_samples: 1.0
  q_margin_lmi:
    margin: 0.010433203051162252
    margin_eig: 0.010433203051167869
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:cc1b9fd4a44f08fd202d404efb51b2ca9660606bd8566e2de0d0614021b66e16
