# A hypothetical "true" rig for the calibration example (docs/calibration.md): the
# mismatched plant of issue 15 — B_p x 2, C_ip x 5, beta_e x 0.7, m_p x 1.1 of MODEL.md §1.
# Hand-written plant file: only provenance.method is required.
schema_version: 1
kind: ehfls_plant
parameters:
  bulk_modulus_Pa: {value: 7.0e+8, unit: Pa}
  total_volume_m3: {value: 3.8e-4, unit: m^3}
  piston_area_m2: {value: 1.88e-3, unit: m^2}
  moving_mass_kg: {value: 583.0, unit: kg}
  viscous_damping_Ns_per_m: {value: 14000.0, unit: N*s/m}
  sensor_stiffness_N_per_m: {value: 1.9e+7, unit: N/m}
  valve_max_input_V: {value: 10.0, unit: V}
  rated_flow_m3_per_s: {value: 6.333333333333333e-4, unit: m^3/s}
  rated_pressure_drop_Pa: {value: 7.0e+6, unit: Pa}
  leakage_m3_per_s_Pa: {value: 3.45e-12, unit: m^3/(s*Pa)}
  supply_pressure_Pa: {value: 9.0e+6, unit: Pa}
  sample_period_s: {value: 1.0e-3, unit: s}
  disturbance_bandwidth_rad_s: {value: 100.0, unit: rad/s}
provenance:
  method: hand-written (MODEL.md §1 with B_p x 2, C_ip x 5, beta_e x 0.7, m_p x 1.1)
