# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 2
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 238.84707216882745
    unit: 1/s
  beta:
    value: 2.499558435137848
    unit: N/s^2
  c1:
    value: 255.6311745373781
    unit: 1/s
  c2:
    value: 17.289419444247766
    unit: 1/s
  k1_bar:
    value: 175.76475421268745
    unit: 1/s^2
  k2_bar:
    value: 283.89891152542396
    unit: 1/s
  eps1:
    value: 7.683880111198684e-23
    unit: s^2
  eps2:
    value: 1.8193305387783107e-29
    unit: m^2/N^2
  eps3:
    value: 0.9980160209108179
    unit: s^2/m^4
  phi:
    value: 5923.8193318891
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
provenance:
  toolkit_version: 0.1.0
  source_revision: 10859ed095e3209e9859a6991577726809477184
  created_utc: '2026-12-13T13:06:20Z'
  law_hash: sha256:45e78131a339c6edddd7f45958425f389efbdb69cb3121293d3baae2fa798121
  study: rasmc_robust
  study_hash: e19e548152aa8ea3
  trial: 766
  origin: nelder-mead
  optimizer: ipop-cmaes
  seed: 3
  objectives:
    rmse_cvar0.9: 142.63106120682158
  per_scenario:
    rmse_N@multisine/step/rig#0: 69.93648783827102
    rmse_N@multisine/step/rig#1: 77.95865067444683
    rmse_N@multisine/step/rig#2: 116.9298080769763
    rmse_N@multisine/step/rig#3: 64.06963974127272
    rmse_N@multisine/step/rig#4: 63.12677432579236
    rmse_N@multisine/step/rig#5: 77.58302118256833
    rmse_N@multisine/step/rig#6: 61.791363676067576
    rmse_N@multisine/step/rig#7: 92.55359187714095
    rmse_N@multisine/step/rig#8: 59.8673151756533
    rmse_N@multisine/step/rig#9: 101.73000622920547
    rmse_N@multisine/step/rig#10: 109.11311592750974
    rmse_N@multisine/step/rig#11: 86.69394194546173
    rmse_N@multisine/step/rig#12: 70.96908095127337
    rmse_N@multisine/step/rig#13: 120.62938612614418
    rmse_N@multisine/step/rig#14: 90.61680605942287
    rmse_N@multisine/step/rig#15: 84.26736534720982
    rmse_N@multisine/step/rig#16: 95.89835143289693
    rmse_N@multisine/step/rig#17: 71.00594519153124
    rmse_N@multisine/step/rig#18: 79.20528533658879
    rmse_N@multisine/step/rig#19: 85.16427900967915
    rmse_N@multisine/step/rig#20: 90.68428962506667
    rmse_N@multisine/step/rig#21: 138.08551403285477
    rmse_N@multisine/step/rig#22: 81.22478121086958
    rmse_N@multisine/step/rig#23: 90.65897007660743
    rmse_N@multisine/step/rig#24: 71.29176841868671
    rmse_N@multisine/step/rig#25: 98.56780768663002
    rmse_N@multisine/step/rig#26: 80.87641061655856
    rmse_N@multisine/step/rig#27: 63.21219707166279
    rmse_N@multisine/step/rig#28: 69.22721919244049
    rmse_N@multisine/step/rig#29: 95.15040850257654
    rmse_N@multisine/step/rig#30: 69.18674069163397
    rmse_N@multisine/step/rig#31: 82.7341503362099
    rmse_N@multisine/random/rig#0: 77.86138773515431
    rmse_N@multisine/random/rig#1: 125.94824247031318
    rmse_N@multisine/random/rig#2: 96.24422268180557
    rmse_N@multisine/random/rig#3: 77.00906209509482
    rmse_N@multisine/random/rig#4: 120.31870856185404
    rmse_N@multisine/random/rig#5: 99.69565069839769
    rmse_N@multisine/random/rig#6: 112.97735788047656
    rmse_N@multisine/random/rig#7: 151.68887512723137
    rmse_N@multisine/random/rig#8: 101.7066673855352
    rmse_N@multisine/random/rig#9: 63.0332017029237
    rmse_N@multisine/random/rig#10: 151.6384907604431
    rmse_N@multisine/random/rig#11: 100.30849675096408
    rmse_N@multisine/random/rig#12: 72.24102510932939
    rmse_N@multisine/random/rig#13: 105.83131148150156
    rmse_N@multisine/random/rig#14: 134.39945155747694
    rmse_N@multisine/random/rig#15: 138.29032947565716
    rmse_N@multisine/random/rig#16: 55.88452394583728
    rmse_N@multisine/random/rig#17: 84.69215123189625
    rmse_N@multisine/random/rig#18: 58.66494071143028
    rmse_N@multisine/random/rig#19: 111.20805180968182
    rmse_N@multisine/random/rig#20: 69.06944955554015
    rmse_N@multisine/random/rig#21: 140.5462485266424
    rmse_N@multisine/random/rig#22: 129.89112715906876
    rmse_N@multisine/random/rig#23: 93.12030065862807
    rmse_N@multisine/random/rig#24: 132.1327222031927
    rmse_N@multisine/random/rig#25: 96.88808909053176
    rmse_N@multisine/random/rig#26: 64.68132307442733
    rmse_N@multisine/random/rig#27: 128.15695977498507
    rmse_N@multisine/random/rig#28: 95.55651125733264
    rmse_N@multisine/random/rig#29: 64.39082787339655
    rmse_N@multisine/random/rig#30: 68.04246291980863
    rmse_N@multisine/random/rig#31: 143.76851896744523
    peak_error_N@multisine/step/rig#0: 362.952374816733
    peak_error_N@multisine/step/rig#1: 479.49339274887825
    peak_error_N@multisine/step/rig#2: 696.4549024462431
    peak_error_N@multisine/step/rig#3: 337.9412805308002
    peak_error_N@multisine/step/rig#4: 369.8063743986918
    peak_error_N@multisine/step/rig#5: 364.0684137766675
    peak_error_N@multisine/step/rig#6: 330.3318470912891
    peak_error_N@multisine/step/rig#7: 440.1094889016658
    peak_error_N@multisine/step/rig#8: 311.75895150823635
    peak_error_N@multisine/step/rig#9: 584.5748971969679
    peak_error_N@multisine/step/rig#10: 455.7660189964831
    peak_error_N@multisine/step/rig#11: 361.35128885134736
    peak_error_N@multisine/step/rig#12: 372.74553061082406
    peak_error_N@multisine/step/rig#13: 729.862759868467
    peak_error_N@multisine/step/rig#14: 389.81255698320547
    peak_error_N@multisine/step/rig#15: 364.78099531177486
    peak_error_N@multisine/step/rig#16: 589.0799075414543
    peak_error_N@multisine/step/rig#17: 420.48833914420493
    peak_error_N@multisine/step/rig#18: 293.6675143329194
    peak_error_N@multisine/step/rig#19: 362.03800893504194
    peak_error_N@multisine/step/rig#20: 502.5360359270744
    peak_error_N@multisine/step/rig#21: 793.5509078959276
    peak_error_N@multisine/step/rig#22: 364.2695121288107
    peak_error_N@multisine/step/rig#23: 399.37160259085067
    peak_error_N@multisine/step/rig#24: 325.3013934994269
    peak_error_N@multisine/step/rig#25: 462.4595918397408
    peak_error_N@multisine/step/rig#26: 346.7267659334184
    peak_error_N@multisine/step/rig#27: 364.49787722390283
    peak_error_N@multisine/step/rig#28: 406.80073108502984
    peak_error_N@multisine/step/rig#29: 507.9116110662253
    peak_error_N@multisine/step/rig#30: 387.2470543227814
    peak_error_N@multisine/step/rig#31: 377.3157304432266
    peak_error_N@multisine/random/rig#0: 281.3559029474982
    peak_error_N@multisine/random/rig#1: 521.7137238978066
    peak_error_N@multisine/random/rig#2: 383.68607611439256
    peak_error_N@multisine/random/rig#3: 341.486677079487
    peak_error_N@multisine/random/rig#4: 421.0565613160452
    peak_error_N@multisine/random/rig#5: 411.94689764709074
    peak_error_N@multisine/random/rig#6: 503.0983278304757
    peak_error_N@multisine/random/rig#7: 518.8251075019343
    peak_error_N@multisine/random/rig#8: 375.3581472291753
    peak_error_N@multisine/random/rig#9: 238.71189658286767
    peak_error_N@multisine/random/rig#10: 557.6681589778982
    peak_error_N@multisine/random/rig#11: 309.6625363721323
    peak_error_N@multisine/random/rig#12: 266.8961886267771
    peak_error_N@multisine/random/rig#13: 327.1370804569124
    peak_error_N@multisine/random/rig#14: 567.2878333920198
    peak_error_N@multisine/random/rig#15: 416.78234234171214
    peak_error_N@multisine/random/rig#16: 192.48580998831403
    peak_error_N@multisine/random/rig#17: 243.1990558744783
    peak_error_N@multisine/random/rig#18: 179.0761654799071
    peak_error_N@multisine/random/rig#19: 488.1195402594967
    peak_error_N@multisine/random/rig#20: 221.08203097414662
    peak_error_N@multisine/random/rig#21: 449.00351932292324
    peak_error_N@multisine/random/rig#22: 397.66392346009343
    peak_error_N@multisine/random/rig#23: 276.7323157887722
    peak_error_N@multisine/random/rig#24: 441.9109795462364
    peak_error_N@multisine/random/rig#25: 380.3773541684859
    peak_error_N@multisine/random/rig#26: 273.7303106293384
    peak_error_N@multisine/random/rig#27: 385.34070138535026
    peak_error_N@multisine/random/rig#28: 532.3763424087556
    peak_error_N@multisine/random/rig#29: 268.0546382025441
    peak_error_N@multisine/random/rig#30: 241.2719189499644
    peak_error_N@multisine/random/rig#31: 541.5054481606385
    chattering_energy_V2@multisine/step/rig#0: 182.46722758836617
    chattering_energy_V2@multisine/step/rig#1: 232.29143621900354
    chattering_energy_V2@multisine/step/rig#2: 86.35988972548552
    chattering_energy_V2@multisine/step/rig#3: 115.69001394522513
    chattering_energy_V2@multisine/step/rig#4: 83.78520856793473
    chattering_energy_V2@multisine/step/rig#5: 1030.2461909035833
    chattering_energy_V2@multisine/step/rig#6: 166.77329569419376
    chattering_energy_V2@multisine/step/rig#7: 91.570312763741
    chattering_energy_V2@multisine/step/rig#8: 141.6035633501397
    chattering_energy_V2@multisine/step/rig#9: 124.93636978053388
    chattering_energy_V2@multisine/step/rig#10: 3295.1339395199966
    chattering_energy_V2@multisine/step/rig#11: 109.51685201462733
    chattering_energy_V2@multisine/step/rig#12: 116.46135704800786
    chattering_energy_V2@multisine/step/rig#13: 131.29788108907306
    chattering_energy_V2@multisine/step/rig#14: 1537.8170466914314
    chattering_energy_V2@multisine/step/rig#15: 89.30815700048404
    chattering_energy_V2@multisine/step/rig#16: 143.7620514854999
    chattering_energy_V2@multisine/step/rig#17: 76.0673658266993
    chattering_energy_V2@multisine/step/rig#18: 1185.8252411005947
    chattering_energy_V2@multisine/step/rig#19: 96.39428366867902
    chattering_energy_V2@multisine/step/rig#20: 101.44308931090798
    chattering_energy_V2@multisine/step/rig#21: 2697.868905567645
    chattering_energy_V2@multisine/step/rig#22: 604.2060060419619
    chattering_energy_V2@multisine/step/rig#23: 95.35038936900743
    chattering_energy_V2@multisine/step/rig#24: 246.87468575757384
    chattering_energy_V2@multisine/step/rig#25: 101.94259610588522
    chattering_energy_V2@multisine/step/rig#26: 461.85797597459344
    chattering_energy_V2@multisine/step/rig#27: 116.23414603631204
    chattering_energy_V2@multisine/step/rig#28: 95.3462367219297
    chattering_energy_V2@multisine/step/rig#29: 244.4978577577739
    chattering_energy_V2@multisine/step/rig#30: 252.44481892985704
    chattering_energy_V2@multisine/step/rig#31: 168.35091802049143
    chattering_energy_V2@multisine/random/rig#0: 92.10272299755741
    chattering_energy_V2@multisine/random/rig#1: 53.86261175289094
    chattering_energy_V2@multisine/random/rig#2: 228.74773731003313
    chattering_energy_V2@multisine/random/rig#3: 45.76333167385386
    chattering_energy_V2@multisine/random/rig#4: 60.7898213547266
    chattering_energy_V2@multisine/random/rig#5: 56.60820960829672
    chattering_energy_V2@multisine/random/rig#6: 1584.338934407607
    chattering_energy_V2@multisine/random/rig#7: 92.41042195916569
    chattering_energy_V2@multisine/random/rig#8: 539.9563708925531
    chattering_energy_V2@multisine/random/rig#9: 43.268828696057646
    chattering_energy_V2@multisine/random/rig#10: 46.97931317359292
    chattering_energy_V2@multisine/random/rig#11: 45.68323832570945
    chattering_energy_V2@multisine/random/rig#12: 89.41503422818634
    chattering_energy_V2@multisine/random/rig#13: 3078.872668841625
    chattering_energy_V2@multisine/random/rig#14: 2796.2314261015276
    chattering_energy_V2@multisine/random/rig#15: 4220.062541661057
    chattering_energy_V2@multisine/random/rig#16: 69.75328112636844
    chattering_energy_V2@multisine/random/rig#17: 51.177480650768594
    chattering_energy_V2@multisine/random/rig#18: 58.570958353338966
    chattering_energy_V2@multisine/random/rig#19: 48.43060601837653
    chattering_energy_V2@multisine/random/rig#20: 47.587630510562484
    chattering_energy_V2@multisine/random/rig#21: 50.71354477347613
    chattering_energy_V2@multisine/random/rig#22: 141.47821613980847
    chattering_energy_V2@multisine/random/rig#23: 45.103030661624324
    chattering_energy_V2@multisine/random/rig#24: 45.94132852789574
    chattering_energy_V2@multisine/random/rig#25: 60.85991794461066
    chattering_energy_V2@multisine/random/rig#26: 469.2548522504183
    chattering_energy_V2@multisine/random/rig#27: 39.513894322648206
    chattering_energy_V2@multisine/random/rig#28: 43.797407580705354
    chattering_energy_V2@multisine/random/rig#29: 78.08413974986375
    chattering_energy_V2@multisine/random/rig#30: 549.9070230988967
    chattering_energy_V2@multisine/random/rig#31: 45.23886488009281
    saturation_fraction@multisine/step/rig#0: 0.0
    saturation_fraction@multisine/step/rig#1: 0.0
    saturation_fraction@multisine/step/rig#2: 0.0
    saturation_fraction@multisine/step/rig#3: 0.0
    saturation_fraction@multisine/step/rig#4: 0.0
    saturation_fraction@multisine/step/rig#5: 0.0
    saturation_fraction@multisine/step/rig#6: 0.0
    saturation_fraction@multisine/step/rig#7: 0.0
    saturation_fraction@multisine/step/rig#8: 0.0
    saturation_fraction@multisine/step/rig#9: 0.0
    saturation_fraction@multisine/step/rig#10: 0.0
    saturation_fraction@multisine/step/rig#11: 0.0
    saturation_fraction@multisine/step/rig#12: 0.0
    saturation_fraction@multisine/step/rig#13: 0.0
    saturation_fraction@multisine/step/rig#14: 0.0
    saturation_fraction@multisine/step/rig#15: 0.0
    saturation_fraction@multisine/step/rig#16: 0.0
    saturation_fraction@multisine/step/rig#17: 0.0
    saturation_fraction@multisine/step/rig#18: 0.0
    saturation_fraction@multisine/step/rig#19: 0.0
    saturation_fraction@multisine/step/rig#20: 0.0
    saturation_fraction@multisine/step/rig#21: 0.0
    saturation_fraction@multisine/step/rig#22: 0.0
    saturation_fraction@multisine/step/rig#23: 0.0
    saturation_fraction@multisine/step/rig#24: 0.0
    saturation_fraction@multisine/step/rig#25: 0.0
    saturation_fraction@multisine/step/rig#26: 0.0
    saturation_fraction@multisine/step/rig#27: 0.0
    saturation_fraction@multisine/step/rig#28: 0.0
    saturation_fraction@multisine/step/rig#29: 0.0
    saturation_fraction@multisine/step/rig#30: 0.0
    saturation_fraction@multisine/step/rig#31: 0.0
    saturation_fraction@multisine/random/rig#0: 0.0
    saturation_fraction@multisine/random/rig#1: 0.0
    saturation_fraction@multisine/random/rig#2: 0.0
    saturation_fraction@multisine/random/rig#3: 0.0
    saturation_fraction@multisine/random/rig#4: 0.0
    saturation_fraction@multisine/random/rig#5: 0.0
    saturation_fraction@multisine/random/rig#6: 0.0
    saturation_fraction@multisine/random/rig#7: 0.0
    saturation_fraction@multisine/random/rig#8: 0.0
    saturation_fraction@multisine/random/rig#9: 0.0
    saturation_fraction@multisine/random/rig#10: 0.0
    saturation_fraction@multisine/random/rig#11: 0.0
    saturation_fraction@multisine/random/rig#12: 0.0
    saturation_fraction@multisine/random/rig#13: 0.0
    saturation_fraction@multisine/random/rig#14: 0.0
    saturation_fraction@multisine/random/rig#15: 0.0
    saturation_fraction@multisine/random/rig#16: 0.0
    saturation_fraction@multisine/random/rig#17: 0.0
    saturation_fraction@multisine/random/rig#18: 0.0
    saturation_fraction@multisine/random/rig#19: 0.0
    saturation_fraction@multisine/random/rig#20: 0.0
    saturation_fraction@multisine/random/rig#21: 0.0
    saturation_fraction@multisine/random/rig#22: 0.0
    saturation_fraction@multisine/random/rig#23: 0.0
    saturation_fraction@multisine/random/rig#24: 0.0
    saturation_fraction@multisine/random/rig#25: 0.0
    saturation_fraction@multisine/random/rig#26: 0.0
    saturation_fraction@multisine/random/rig#27: 0.0
    saturation_fraction@multisine/random/rig#28: 0.0
    saturation_fraction@multisine/random/rig#29: 0.0
    saturation_fraction@multisine/random/rig#30: 0.0
    saturation_fraction@multisine/random/rig#31: 0.0
    diverged@multisine/step/rig#0: 0.0
    diverged@multisine/step/rig#1: 0.0
    diverged@multisine/step/rig#2: 0.0
    diverged@multisine/step/rig#3: 0.0
    diverged@multisine/step/rig#4: 0.0
    diverged@multisine/step/rig#5: 0.0
    diverged@multisine/step/rig#6: 0.0
    diverged@multisine/step/rig#7: 0.0
    diverged@multisine/step/rig#8: 0.0
    diverged@multisine/step/rig#9: 0.0
    diverged@multisine/step/rig#10: 0.0
    diverged@multisine/step/rig#11: 0.0
    diverged@multisine/step/rig#12: 0.0
    diverged@multisine/step/rig#13: 0.0
    diverged@multisine/step/rig#14: 0.0
    diverged@multisine/step/rig#15: 0.0
    diverged@multisine/step/rig#16: 0.0
    diverged@multisine/step/rig#17: 0.0
    diverged@multisine/step/rig#18: 0.0
    diverged@multisine/step/rig#19: 0.0
    diverged@multisine/step/rig#20: 0.0
    diverged@multisine/step/rig#21: 0.0
    diverged@multisine/step/rig#22: 0.0
    diverged@multisine/step/rig#23: 0.0
    diverged@multisine/step/rig#24: 0.0
    diverged@multisine/step/rig#25: 0.0
    diverged@multisine/step/rig#26: 0.0
    diverged@multisine/step/rig#27: 0.0
    diverged@multisine/step/rig#28: 0.0
    diverged@multisine/step/rig#29: 0.0
    diverged@multisine/step/rig#30: 0.0
    diverged@multisine/step/rig#31: 0.0
    diverged@multisine/random/rig#0: 0.0
    diverged@multisine/random/rig#1: 0.0
    diverged@multisine/random/rig#2: 0.0
    diverged@multisine/random/rig#3: 0.0
    diverged@multisine/random/rig#4: 0.0
    diverged@multisine/random/rig#5: 0.0
    diverged@multisine/random/rig#6: 0.0
    diverged@multisine/random/rig#7: 0.0
    diverged@multisine/random/rig#8: 0.0
    diverged@multisine/random/rig#9: 0.0
    diverged@multisine/random/rig#10: 0.0
    diverged@multisine/random/rig#11: 0.0
    diverged@multisine/random/rig#12: 0.0
    diverged@multisine/random/rig#13: 0.0
    diverged@multisine/random/rig#14: 0.0
    diverged@multisine/random/rig#15: 0.0
    diverged@multisine/random/rig#16: 0.0
    diverged@multisine/random/rig#17: 0.0
    diverged@multisine/random/rig#18: 0.0
    diverged@multisine/random/rig#19: 0.0
    diverged@multisine/random/rig#20: 0.0
    diverged@multisine/random/rig#21: 0.0
    diverged@multisine/random/rig#22: 0.0
    diverged@multisine/random/rig#23: 0.0
    diverged@multisine/random/rig#24: 0.0
    diverged@multisine/random/rig#25: 0.0
    diverged@multisine/random/rig#26: 0.0
    diverged@multisine/random/rig#27: 0.0
    diverged@multisine/random/rig#28: 0.0
    diverged@multisine/random/rig#29: 0.0
    diverged@multisine/random/rig#30: 0.0
    diverged@multisine/random/rig#31: 0.0
  scenarios:
  - reference: multisine
    disturbance: step
    sensors: rig
    seed: 1
    uncertainty:
      n_plants: 32
      seed: 11
      include_nominal: true
  - reference: multisine
    disturbance: random
    sensors: rig
    seed: 2
    uncertainty:
      n_plants: 32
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
    spectral_radius_max: 0.9810516627151753
    worst_vertex: B_p*0.5,C_ip*5,beta_e*1.3,m_p*1.1 at F0=0 N
    neutral_modes: 2
    lmi_status: optimal
  q_margin_lmi:
    margin: 0.0032734567474918845
    margin_eig: 0.003273456747511534
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:736308ba0e21a262ae275e94411898d56f495f7d8a46feb1b856a7114d2b4860
