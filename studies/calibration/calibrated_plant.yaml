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
    - 13791.622368835064
    - 14322.253230880444
    identifiable: true
  leakage_m3_per_s_Pa:
    value: 3.4476626514733094e-12
    unit: m^3/(s*Pa)
    ci95:
    - 3.4447388296756734e-12
    - 3.450588954949333e-12
    identifiable: true
  bulk_modulus_Pa:
    value: 700074745.8413981
    unit: Pa
    ci95:
    - 699990998.6964961
    - 700158503.005835
    identifiable: true
  moving_mass_kg:
    value: 583.1697029923874
    unit: kg
    ci95:
    - 582.7452676166964
    - 583.594447500384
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
      viscous_damping_Ns_per_m: 1.0
      leakage_m3_per_s_Pa: -0.22013801555874088
      bulk_modulus_Pa: 0.02415574349641614
      moving_mass_kg: -0.03819984263147015
    leakage_m3_per_s_Pa:
      viscous_damping_Ns_per_m: -0.22013801555874088
      leakage_m3_per_s_Pa: 1.0
      bulk_modulus_Pa: -0.5043416729897922
      moving_mass_kg: 0.0703924817797096
    bulk_modulus_Pa:
      viscous_damping_Ns_per_m: 0.02415574349641614
      leakage_m3_per_s_Pa: -0.5043416729897922
      bulk_modulus_Pa: 1.0
      moving_mass_kg: 0.518743932325927
    moving_mass_kg:
      viscous_damping_Ns_per_m: -0.03819984263147015
      leakage_m3_per_s_Pa: 0.0703924817797096
      bulk_modulus_Pa: 0.518743932325927
      moving_mass_kg: 1.0
  force_offset_N: 0.0
  ci95_method: sandwich covariance A^-1 B A^-1 (Huber-White) with a Newey-West HAC
    estimate of B (Bartlett kernel, bandwidth 2x the scores' decorrelation lag, Politis-White
    2004), L = 68 samples
  residual_whiteness:
    force_N: 0.8487388052126165
    piston_velocity_m_s: 0.26837180840779823
    load_pressure_Pa: 0.34372456085082737
  validation_fit_percent:
    force_N: 99.06261471725729
    piston_velocity_m_s: 94.83886318480765
    load_pressure_Pa: 99.55772113682914
provenance:
  log: results/calibration/logs/log_fit.csv
  log_sha256: 4e0a45ea27641fa2da80b609a7d4e390cd4a0fa28e7116f3d353cef826139587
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
  validation_log_sha256: 5bc1e2e09f939116e9b8d43f243107080c0ded6d64dc1656fc5a104b88238f59
  toolkit_version: 0.1.0
  source_revision: 259469bce2e6797fbe9aaf68f344751ff62865de
