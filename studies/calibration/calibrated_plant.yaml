# ehfls_tune plant file (docs/calibration.md): an identified plant model, its 95 %
# intervals and provenance.  Read by `simulate --plant`, study files (plant:) and
# uncertainty: {from_plant: true}.
schema_version: 1
kind: ehfls_plant
parameters:
  bulk_modulus_Pa:
    value: 700411931.5277807
    unit: Pa
  total_volume_m3:
    value: 0.00038
    unit: m^3
  piston_area_m2:
    value: 0.00188
    unit: m^2
  moving_mass_kg:
    value: 584.7494947527912
    unit: kg
  viscous_damping_Ns_per_m:
    value: 14245.738195711245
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
    value: 3.44994883161244e-12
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
    value: 14245.738195711245
    unit: N*s/m
    ci95:
    - 13909.306266978996
    - 14590.30758583071
    identifiable: true
  leakage_m3_per_s_Pa:
    value: 3.44994883161244e-12
    unit: m^3/(s*Pa)
    ci95:
    - 3.449681139158319e-12
    - 3.450216544839278e-12
    identifiable: true
  bulk_modulus_Pa:
    value: 700411931.5277807
    unit: Pa
    ci95:
    - 699703331.0380555
    - 701121249.6282871
    identifiable: true
  moving_mass_kg:
    value: 584.7494947527912
    unit: kg
    ci95:
    - 583.3462863253094
    - 586.1560785234218
    identifiable: true
unidentifiable: []
fit:
  fit_percent:
    force_N: 98.96323414037869
    piston_velocity_m_s: 25.50533798919563
    load_pressure_Pa: 98.04982408668756
  residual_std:
    force_N: 20.006843134576826
    piston_velocity_m_s: 0.0010053187465656952
    load_pressure_Pa: 19995.339977489213
  correlation:
    viscous_damping_Ns_per_m:
      viscous_damping_Ns_per_m: 1.0
      leakage_m3_per_s_Pa: -0.23032310127786793
      bulk_modulus_Pa: 0.40516157894996474
      moving_mass_kg: -0.2111476573077932
    leakage_m3_per_s_Pa:
      viscous_damping_Ns_per_m: -0.23032310127786793
      leakage_m3_per_s_Pa: 1.0
      bulk_modulus_Pa: -0.08784038471750179
      moving_mass_kg: -0.059231852187477355
    bulk_modulus_Pa:
      viscous_damping_Ns_per_m: 0.40516157894996474
      leakage_m3_per_s_Pa: -0.08784038471750179
      bulk_modulus_Pa: 1.0
      moving_mass_kg: 0.09774843734746332
    moving_mass_kg:
      viscous_damping_Ns_per_m: -0.2111476573077932
      leakage_m3_per_s_Pa: -0.059231852187477355
      bulk_modulus_Pa: 0.09774843734746332
      moving_mass_kg: 1.0
  force_offset_N: 0.0
  ci95_method: sandwich covariance A^-1 B A^-1 (Huber-White) with a Newey-West HAC
    estimate of B (Bartlett kernel, bandwidth 2x the scores' decorrelation lag, Politis-White
    2004), L = 134 samples
  residual_whiteness:
    force_N: 0.8710689326220757
    piston_velocity_m_s: 0.2681852814872884
    load_pressure_Pa: 0.35490337788707327
  validation_fit_percent:
    force_N: 99.0466663640997
    piston_velocity_m_s: 90.99613607310101
    load_pressure_Pa: 98.23303597734007
provenance:
  log: results/calibration/logs/log_fit.csv
  log_sha256: a188ff2d05aa193c483ffd0d448d58d390cd015e2bc1fabcb13e2a1831875e42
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
  validation_log_sha256: a67f709cc414b6d526de59c2e3fa5601f28cdacc717250eb977a8c01b7c79cf8
  toolkit_version: 0.1.0
  source_revision: 715eedb1d251ddf07955e99330836b1b133f589f
