# ehfls_tune plant file (docs/calibration.md): an identified plant model, its 95 %
# intervals and provenance.  Read by `simulate --plant`, study files (plant:) and
# uncertainty: {from_plant: true}.
schema_version: 1
kind: ehfls_plant
parameters:
  bulk_modulus_Pa:
    value: 699962519.2813288
    unit: Pa
  total_volume_m3:
    value: 0.00038
    unit: m^3
  piston_area_m2:
    value: 0.00188
    unit: m^2
  moving_mass_kg:
    value: 583.1603139579798
    unit: kg
  viscous_damping_Ns_per_m:
    value: 13927.922769433286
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
    value: 3.4502998212233606e-12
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
    value: 13927.922769433286
    unit: N*s/m
    ci95:
    - 13634.073785053222
    - 14228.104947177453
    identifiable: true
  leakage_m3_per_s_Pa:
    value: 3.4502998212233606e-12
    unit: m^3/(s*Pa)
    ci95:
    - 3.4478163035487983e-12
    - 3.452785127815747e-12
    identifiable: true
  bulk_modulus_Pa:
    value: 699962519.2813288
    unit: Pa
    ci95:
    - 699877920.043441
    - 700047128.7453301
    identifiable: true
  moving_mass_kg:
    value: 583.1603139579798
    unit: kg
    ci95:
    - 582.6230924537266
    - 583.6980308201213
    identifiable: true
unidentifiable: []
fit:
  fit_percent:
    force_N: 98.9481665878909
    piston_velocity_m_s: 92.7607928807837
    load_pressure_Pa: 99.51017601621713
  residual_std:
    force_N: 20.003635596252973
    piston_velocity_m_s: 0.001005309550936008
    load_pressure_Pa: 20002.107038588856
  correlation:
    viscous_damping_Ns_per_m:
      viscous_damping_Ns_per_m: 1.0
      leakage_m3_per_s_Pa: -0.21774085745817595
      bulk_modulus_Pa: 0.06649121100499711
      moving_mass_kg: 0.014390703292718245
    leakage_m3_per_s_Pa:
      viscous_damping_Ns_per_m: -0.21774085745817595
      leakage_m3_per_s_Pa: 1.0
      bulk_modulus_Pa: -0.3765345616208307
      moving_mass_kg: -0.005057168111210223
    bulk_modulus_Pa:
      viscous_damping_Ns_per_m: 0.06649121100499711
      leakage_m3_per_s_Pa: -0.3765345616208307
      bulk_modulus_Pa: 1.0
      moving_mass_kg: 0.5049112229403382
    moving_mass_kg:
      viscous_damping_Ns_per_m: 0.014390703292718243
      leakage_m3_per_s_Pa: -0.00505716811121022
      bulk_modulus_Pa: 0.5049112229403381
      moving_mass_kg: 1.0
  force_offset_N: 0.0
  validation_fit_percent:
    force_N: 99.04530282388328
    piston_velocity_m_s: 94.31698829327911
    load_pressure_Pa: 99.52137841324065
provenance:
  log: results/calibration/logs/log_fit.csv
  log_sha256: 76a02bcfa6597d9f4b5bacfdcf247b47e695c39b8a8e12fab12be0c9513f2215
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
  validation_log_sha256: ea1cb3251efe9e2f213abaef4e8c47c70bd73e123d3fbf6f0f0cb42b71de5147
  toolkit_version: 0.1.0
  source_revision: f0494ea70bc38e2682768b1de4f2b709b2b8917d
  created_utc: '2026-12-13T12:07:04Z'
