# ehfls_tune plant file (docs/calibration.md): an identified plant model, its 95 %
# intervals and provenance.  Read by `simulate --plant`, study files (plant:) and
# uncertainty: {from_plant: true}.
schema_version: 1
kind: ehfls_plant
parameters:
  bulk_modulus_Pa:
    value: 700424496.4266374
    unit: Pa
  total_volume_m3:
    value: 0.00038
    unit: m^3
  piston_area_m2:
    value: 0.00188
    unit: m^2
  moving_mass_kg:
    value: 584.7915812466767
    unit: kg
  viscous_damping_Ns_per_m:
    value: 14245.98055389752
    unit: N*s/m
  sensor_stiffness_N_per_m:
    value: 19000000.0
    unit: N/m
  valve_max_input_V:
    value: 10.0
    unit: V
  rated_flow_m3_per_s:
    value: 0.0006333333333333333
    unit: m^3/s
  rated_pressure_drop_Pa:
    value: 7000000.0
    unit: Pa
  leakage_m3_per_s_Pa:
    value: 3.4499463632021307e-12
    unit: m^3/(s*Pa)
  supply_pressure_Pa:
    value: 9000000.0
    unit: Pa
  sample_period_s:
    value: 0.001
    unit: s
  disturbance_bandwidth_rad_s:
    value: 100.0
    unit: rad/s
estimates:
  viscous_damping_Ns_per_m:
    value: 14245.98055389752
    unit: N*s/m
    ci95:
    - 13877.360322213277
    - 14624.392336139792
    identifiable: true
  leakage_m3_per_s_Pa:
    value: 3.4499463632021307e-12
    unit: m^3/(s*Pa)
    ci95:
    - 3.449644628889943e-12
    - 3.4502481239064853e-12
    identifiable: true
  bulk_modulus_Pa:
    value: 700424496.4266374
    unit: Pa
    ci95:
    - 699696400.4447391
    - 701153350.0567937
    identifiable: true
  moving_mass_kg:
    value: 584.7915812466767
    unit: kg
    ci95:
    - 583.2873441882145
    - 586.2996975751943
    identifiable: true
unidentifiable: []
fit:
  fit_percent:
    force_N: 98.96316512141924
    piston_velocity_m_s: 25.41575304235344
    load_pressure_Pa: 98.04946160127429
  residual_std:
    force_N: 20.004581036532255
    piston_velocity_m_s: 0.0010053180312966836
    load_pressure_Pa: 19995.24530571371
  correlation:
    viscous_damping_Ns_per_m:
      viscous_damping_Ns_per_m: 0.9999999999999999
      leakage_m3_per_s_Pa: -0.01166217968581198
      bulk_modulus_Pa: 0.4705983455345569
      moving_mass_kg: 0.12766908792452303
    leakage_m3_per_s_Pa:
      viscous_damping_Ns_per_m: -0.01166217968581198
      leakage_m3_per_s_Pa: 0.9999999999999998
      bulk_modulus_Pa: -0.10554560824629886
      moving_mass_kg: -0.025176099473553124
    bulk_modulus_Pa:
      viscous_damping_Ns_per_m: 0.4705983455345569
      leakage_m3_per_s_Pa: -0.10554560824629886
      bulk_modulus_Pa: 0.9999999999999998
      moving_mass_kg: 0.24217302435009022
    moving_mass_kg:
      viscous_damping_Ns_per_m: 0.12766908792452303
      leakage_m3_per_s_Pa: -0.025176099473553124
      bulk_modulus_Pa: 0.24217302435009022
      moving_mass_kg: 1.0
  force_offset_N: 0.0
  ci95_method: sandwich covariance A^-1 B A^-1 (Huber-White) with a Newey-West HAC
    estimate of B (Bartlett kernel, Politis-White 2004 automatic bandwidth, pilot
    lag from a heteroskedasticity-robust autocorrelation band), L = 1 samples
  residual_whiteness:
    force_N: 0.8479064723971905
    piston_velocity_m_s: 0.2681993172539193
    load_pressure_Pa: 0.35480019821665226
  validation_fit_percent:
    force_N: 99.04649896482425
    piston_velocity_m_s: 90.99651327386445
    load_pressure_Pa: 98.2326722295373
provenance:
  log: results/calibration/logs/log_fit.csv
  log_sha256: 5b3e836165d3acb415c90c7710c7ce826e4a28bec436d3fb09573e27dbfb3a64
  time_range_s:
  - 0.0
  - 9.999
  sample_rate_hz: 999.9999999999991
  n_samples: 10000
  channels:
  - force_N
  - piston_velocity_m_s
  - load_pressure_Pa
  disturbance_input: none (disturbance_position_m is zero)
  method: simulation-error least squares (scipy trf), log-scaled, finite-difference
    Jacobian
  n_starts: 3
  n_sub: 10
  validation_log: results/calibration/logs/log_heldout.csv
  validation_log_sha256: 7202c5d866f6bd2f83f45bcc3b6b782c1a53d7a6fa8e2aa93ada9f5e51bb605b
  toolkit_version: 0.1.0
  source_revision: 9c246ab35cc3a15e3820d498511085b7a9ae1662
