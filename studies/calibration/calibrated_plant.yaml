# ehfls_tune plant file (docs/calibration.md): an identified plant model, its 95 %
# intervals and provenance.  Read by `simulate --plant`, study files (plant:) and
# uncertainty: {from_plant: true}.
schema_version: 1
kind: ehfls_plant
parameters:
  bulk_modulus_Pa:
    value: 700074745.8413981
    unit: Pa
  total_volume_m3:
    value: 0.00038
    unit: m^3
  piston_area_m2:
    value: 0.00188
    unit: m^2
  moving_mass_kg:
    value: 583.1697029923874
    unit: kg
  viscous_damping_Ns_per_m:
    value: 14054.433749928561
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
    value: 3.4476626514733094e-12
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
    value: 14054.433749928561
    unit: N*s/m
    ci95:
    - 13804.859889246116
    - 14308.51958048507
    identifiable: true
  leakage_m3_per_s_Pa:
    value: 3.4476626514733094e-12
    unit: m^3/(s*Pa)
    ci95:
    - 3.444744135310338e-12
    - 3.4505836403124097e-12
    identifiable: true
  bulk_modulus_Pa:
    value: 700074745.8413981
    unit: Pa
    ci95:
    - 699995459.657623
    - 700154041.0056585
    identifiable: true
  moving_mass_kg:
    value: 583.1697029923874
    unit: kg
    ci95:
    - 582.7225747559295
    - 583.617174314335
    identifiable: true
unidentifiable: []
fit:
  fit_percent:
    force_N: 98.96915766971529
    piston_velocity_m_s: 93.75545057250079
    load_pressure_Pa: 99.54673120604359
  residual_std:
    force_N: 20.0002704267287
    piston_velocity_m_s: 0.001005316058055496
    load_pressure_Pa: 20000.75083293554
  correlation:
    viscous_damping_Ns_per_m:
      viscous_damping_Ns_per_m: 0.9999999999999999
      leakage_m3_per_s_Pa: -0.21794223003124946
      bulk_modulus_Pa: 0.07444016998163747
      moving_mass_kg: 0.014703197105295652
    leakage_m3_per_s_Pa:
      viscous_damping_Ns_per_m: -0.21794223003124946
      leakage_m3_per_s_Pa: 1.0
      bulk_modulus_Pa: -0.47051046535550706
      moving_mass_kg: -0.010062662360147778
    bulk_modulus_Pa:
      viscous_damping_Ns_per_m: 0.07444016998163747
      leakage_m3_per_s_Pa: -0.47051046535550706
      bulk_modulus_Pa: 1.0
      moving_mass_kg: 0.5110538733761197
    moving_mass_kg:
      viscous_damping_Ns_per_m: 0.014703197105295652
      leakage_m3_per_s_Pa: -0.010062662360147766
      bulk_modulus_Pa: 0.5110538733761197
      moving_mass_kg: 1.0
  force_offset_N: 0.0
  validation_fit_percent:
    force_N: 99.0630601915402
    piston_velocity_m_s: 94.8389248042376
    load_pressure_Pa: 99.55767983627952
provenance:
  log: results/calibration/logs/log_fit.csv
  log_sha256: 09acbb9f14b123c2b000cec46c8e3a5c66c9b0f4faf4a7fa42bf6632587f6e50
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
  validation_log_sha256: 9e098b46d767808f54f2c14ec5d7f11b76f7a25e6ce82aecf079bc6fd6d620de
  toolkit_version: 0.1.0
  source_revision: 8b2b7d0db35ba74cbee3dd0f7c58fc90e56480e2
  created_utc: '2026-12-13T13:21:01Z'
