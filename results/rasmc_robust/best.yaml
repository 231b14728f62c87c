# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers controller, options, sample rate, gains, nominal model and valve.
schema_version: 1
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 279.0497198147748
    unit: 1/s
  beta:
    value: 6.016823016762708
    unit: N/s^2
  c1:
    value: 193.26748326750553
    unit: 1/s
  c2:
    value: 249.0617708769106
    unit: 1/s
  k1_bar:
    value: 442.4186062070448
    unit: 1/s^2
  k2_bar:
    value: 103.17654914648048
    unit: 1/s
  eps1:
    value: 6.405902210006072e-18
    unit: adaptation gain
  eps2:
    value: 1.2683767253824353e-26
    unit: adaptation gain
  eps3:
    value: 0.2710176867905973
    unit: adaptation gain
  phi:
    value: 22987.638532163128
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
  source_revision: 11a22d49c2202d6c44a0595ce6ad123d65223f18+dirty
  created_utc: '2026-12-13T01:00:57Z'
  study: rasmc_robust
  study_hash: e9704042ec46a005
  trial: 374
  origin: optuna
  optimizer: cmaes
  seed: 3
  objectives:
    rmse_cvar0.9: 188.2447375853732
  per_scenario:
    rmse_N@multisine/step/rig#0: 68.13936808245806
    rmse_N@multisine/step/rig#1: 81.2179257310154
    rmse_N@multisine/step/rig#2: 147.3013100378209
    rmse_N@multisine/step/rig#3: 70.87732271966318
    rmse_N@multisine/step/rig#4: 60.66587039547781
    rmse_N@multisine/step/rig#5: 94.75842939542058
    rmse_N@multisine/step/rig#6: 65.75529635930725
    rmse_N@multisine/step/rig#7: 92.69027891311255
    rmse_N@multisine/step/rig#8: 60.33556193722919
    rmse_N@multisine/step/rig#9: 127.259892679527
    rmse_N@multisine/step/rig#10: 140.0147022145971
    rmse_N@multisine/step/rig#11: 84.87043711015704
    rmse_N@multisine/step/rig#12: 80.50438304491071
    rmse_N@multisine/step/rig#13: 165.64814534900128
    rmse_N@multisine/step/rig#14: 108.1045135331253
    rmse_N@multisine/step/rig#15: 80.41724998612602
    rmse_N@multisine/step/rig#16: 117.98250244915796
    rmse_N@multisine/step/rig#17: 69.14939129240433
    rmse_N@multisine/step/rig#18: 102.65700281428126
    rmse_N@multisine/step/rig#19: 81.18214498314175
    rmse_N@multisine/step/rig#20: 116.43655145128629
    rmse_N@multisine/step/rig#21: 218.49459693566166
    rmse_N@multisine/step/rig#22: 95.3928808775798
    rmse_N@multisine/step/rig#23: 89.57559213805646
    rmse_N@multisine/step/rig#24: 79.41504181197591
    rmse_N@multisine/step/rig#25: 134.13889928674902
    rmse_N@multisine/step/rig#26: 87.88610200032707
    rmse_N@multisine/step/rig#27: 63.24237582919012
    rmse_N@multisine/step/rig#28: 68.91548908671362
    rmse_N@multisine/step/rig#29: 120.95628039548141
    rmse_N@multisine/step/rig#30: 69.74489169591457
    rmse_N@multisine/step/rig#31: 79.94066611114916
    rmse_N@multisine/random/rig#0: 73.07809875848858
    rmse_N@multisine/random/rig#1: 153.54872542960817
    rmse_N@multisine/random/rig#2: 93.22454429524083
    rmse_N@multisine/random/rig#3: 104.56087003293563
    rmse_N@multisine/random/rig#4: 117.20121330956312
    rmse_N@multisine/random/rig#5: 132.38584141049768
    rmse_N@multisine/random/rig#6: 179.23762492851517
    rmse_N@multisine/random/rig#7: 174.563920140209
    rmse_N@multisine/random/rig#8: 100.58094606357126
    rmse_N@multisine/random/rig#9: 63.08759716480662
    rmse_N@multisine/random/rig#10: 175.03704353034598
    rmse_N@multisine/random/rig#11: 94.9618048799329
    rmse_N@multisine/random/rig#12: 89.37462244273803
    rmse_N@multisine/random/rig#13: 150.47618963038894
    rmse_N@multisine/random/rig#14: 201.04027817172522
    rmse_N@multisine/random/rig#15: 203.19789659920303
    rmse_N@multisine/random/rig#16: 61.63852653374047
    rmse_N@multisine/random/rig#17: 80.6217847818594
    rmse_N@multisine/random/rig#18: 60.702349484419734
    rmse_N@multisine/random/rig#19: 146.7516985299745
    rmse_N@multisine/random/rig#20: 64.71450943593533
    rmse_N@multisine/random/rig#21: 140.86923671335992
    rmse_N@multisine/random/rig#22: 148.9331065579407
    rmse_N@multisine/random/rig#23: 92.17632636956121
    rmse_N@multisine/random/rig#24: 128.72887548847785
    rmse_N@multisine/random/rig#25: 129.15204025978727
    rmse_N@multisine/random/rig#26: 93.97433623279412
    rmse_N@multisine/random/rig#27: 122.23266308673615
    rmse_N@multisine/random/rig#28: 128.57914639866553
    rmse_N@multisine/random/rig#29: 76.6482577890178
    rmse_N@multisine/random/rig#30: 84.42765324761896
    rmse_N@multisine/random/rig#31: 166.14180279195244
    peak_error_N@multisine/step/rig#0: 366.17884991420306
    peak_error_N@multisine/step/rig#1: 479.4372760738552
    peak_error_N@multisine/step/rig#2: 695.721051190043
    peak_error_N@multisine/step/rig#3: 364.3242786353203
    peak_error_N@multisine/step/rig#4: 355.140555667296
    peak_error_N@multisine/step/rig#5: 391.24497795451316
    peak_error_N@multisine/step/rig#6: 337.9003648522639
    peak_error_N@multisine/step/rig#7: 416.61472935766415
    peak_error_N@multisine/step/rig#8: 308.02869814472024
    peak_error_N@multisine/step/rig#9: 581.0430748057279
    peak_error_N@multisine/step/rig#10: 414.83209967071343
    peak_error_N@multisine/step/rig#11: 341.6231624460179
    peak_error_N@multisine/step/rig#12: 408.11880516025485
    peak_error_N@multisine/step/rig#13: 756.9788443117268
    peak_error_N@multisine/step/rig#14: 361.7303890703788
    peak_error_N@multisine/step/rig#15: 349.29761347290605
    peak_error_N@multisine/step/rig#16: 587.771796549112
    peak_error_N@multisine/step/rig#17: 400.13836573599747
    peak_error_N@multisine/step/rig#18: 422.4707346276823
    peak_error_N@multisine/step/rig#19: 353.10691855424557
    peak_error_N@multisine/step/rig#20: 494.33686507737366
    peak_error_N@multisine/step/rig#21: 926.0473012376733
    peak_error_N@multisine/step/rig#22: 386.7629508962618
    peak_error_N@multisine/step/rig#23: 398.5923265271422
    peak_error_N@multisine/step/rig#24: 333.6448710806126
    peak_error_N@multisine/step/rig#25: 470.8137122991666
    peak_error_N@multisine/step/rig#26: 367.67158359873156
    peak_error_N@multisine/step/rig#27: 339.75809958407444
    peak_error_N@multisine/step/rig#28: 386.74372865073383
    peak_error_N@multisine/step/rig#29: 512.1264984785103
    peak_error_N@multisine/step/rig#30: 376.1278752718149
    peak_error_N@multisine/step/rig#31: 364.65335491526685
    peak_error_N@multisine/random/rig#0: 246.32388251536304
    peak_error_N@multisine/random/rig#1: 550.399329179194
    peak_error_N@multisine/random/rig#2: 343.85407187496
    peak_error_N@multisine/random/rig#3: 393.68166106175704
    peak_error_N@multisine/random/rig#4: 400.2645153345784
    peak_error_N@multisine/random/rig#5: 438.67854616521254
    peak_error_N@multisine/random/rig#6: 606.7452395274504
    peak_error_N@multisine/random/rig#7: 591.4779894107887
    peak_error_N@multisine/random/rig#8: 356.4861742673279
    peak_error_N@multisine/random/rig#9: 259.89248919291913
    peak_error_N@multisine/random/rig#10: 578.9206083841818
    peak_error_N@multisine/random/rig#11: 302.26540835509377
    peak_error_N@multisine/random/rig#12: 297.1463908023634
    peak_error_N@multisine/random/rig#13: 450.89917560685717
    peak_error_N@multisine/random/rig#14: 745.8085243899568
    peak_error_N@multisine/random/rig#15: 611.8062643655103
    peak_error_N@multisine/random/rig#16: 200.044849087908
    peak_error_N@multisine/random/rig#17: 238.85199283389738
    peak_error_N@multisine/random/rig#18: 172.59659634483432
    peak_error_N@multisine/random/rig#19: 499.834752746483
    peak_error_N@multisine/random/rig#20: 202.06970677496565
    peak_error_N@multisine/random/rig#21: 446.56734940967544
    peak_error_N@multisine/random/rig#22: 452.07688588833844
    peak_error_N@multisine/random/rig#23: 294.27443121703436
    peak_error_N@multisine/random/rig#24: 437.33973958146316
    peak_error_N@multisine/random/rig#25: 409.5618103270426
    peak_error_N@multisine/random/rig#26: 284.92951573240316
    peak_error_N@multisine/random/rig#27: 358.30784278538067
    peak_error_N@multisine/random/rig#28: 589.0829721846658
    peak_error_N@multisine/random/rig#29: 275.2672736217555
    peak_error_N@multisine/random/rig#30: 253.91697312885435
    peak_error_N@multisine/random/rig#31: 543.3157726625304
    chattering_energy_V2@multisine/step/rig#0: 273.0427552690645
    chattering_energy_V2@multisine/step/rig#1: 371.1199681676175
    chattering_energy_V2@multisine/step/rig#2: 101.26799993761914
    chattering_energy_V2@multisine/step/rig#3: 144.64264769767763
    chattering_energy_V2@multisine/step/rig#4: 99.08563002314969
    chattering_energy_V2@multisine/step/rig#5: 2257.9630062859887
    chattering_energy_V2@multisine/step/rig#6: 240.37394330445989
    chattering_energy_V2@multisine/step/rig#7: 108.58475032518561
    chattering_energy_V2@multisine/step/rig#8: 189.2682112253619
    chattering_energy_V2@multisine/step/rig#9: 160.83734054229873
    chattering_energy_V2@multisine/step/rig#10: 6076.076615036228
    chattering_energy_V2@multisine/step/rig#11: 137.0110042731431
    chattering_energy_V2@multisine/step/rig#12: 146.00761311619914
    chattering_energy_V2@multisine/step/rig#13: 167.2011512550462
    chattering_energy_V2@multisine/step/rig#14: 3348.4869061612794
    chattering_energy_V2@multisine/step/rig#15: 106.21916605397577
    chattering_energy_V2@multisine/step/rig#16: 185.99036007386616
    chattering_energy_V2@multisine/step/rig#17: 89.4767570397805
    chattering_energy_V2@multisine/step/rig#18: 3016.36440644182
    chattering_energy_V2@multisine/step/rig#19: 117.6187696178732
    chattering_energy_V2@multisine/step/rig#20: 121.37356421619633
    chattering_energy_V2@multisine/step/rig#21: 5206.894211609873
    chattering_energy_V2@multisine/step/rig#22: 1621.7894895085228
    chattering_energy_V2@multisine/step/rig#23: 115.12363207639217
    chattering_energy_V2@multisine/step/rig#24: 418.325252732041
    chattering_energy_V2@multisine/step/rig#25: 120.59236998308599
    chattering_energy_V2@multisine/step/rig#26: 1182.0153594062767
    chattering_energy_V2@multisine/step/rig#27: 148.67487487029686
    chattering_energy_V2@multisine/step/rig#28: 115.4670910805197
    chattering_energy_V2@multisine/step/rig#29: 386.8154398301441
    chattering_energy_V2@multisine/step/rig#30: 413.26634537867557
    chattering_energy_V2@multisine/step/rig#31: 237.20615421042348
    chattering_energy_V2@multisine/random/rig#0: 141.5663956375976
    chattering_energy_V2@multisine/random/rig#1: 66.3282761389825
    chattering_energy_V2@multisine/random/rig#2: 569.7176283614968
    chattering_energy_V2@multisine/random/rig#3: 54.72898173360115
    chattering_energy_V2@multisine/random/rig#4: 81.25269609135157
    chattering_energy_V2@multisine/random/rig#5: 70.40412068720055
    chattering_energy_V2@multisine/random/rig#6: 3731.94595691479
    chattering_energy_V2@multisine/random/rig#7: 147.31691955084943
    chattering_energy_V2@multisine/random/rig#8: 1667.298377641368
    chattering_energy_V2@multisine/random/rig#9: 52.83405085509537
    chattering_energy_V2@multisine/random/rig#10: 56.39475303333781
    chattering_energy_V2@multisine/random/rig#11: 55.294313239390284
    chattering_energy_V2@multisine/random/rig#12: 141.03113386825146
    chattering_energy_V2@multisine/random/rig#13: 5752.108599813967
    chattering_energy_V2@multisine/random/rig#14: 5252.074523215878
    chattering_energy_V2@multisine/random/rig#15: 7629.3917724080975
    chattering_energy_V2@multisine/random/rig#16: 94.43274243137729
    chattering_energy_V2@multisine/random/rig#17: 63.420493091655004
    chattering_energy_V2@multisine/random/rig#18: 76.85638458602003
    chattering_energy_V2@multisine/random/rig#19: 59.039929302945986
    chattering_energy_V2@multisine/random/rig#20: 59.54205825720821
    chattering_energy_V2@multisine/random/rig#21: 63.55951779811459
    chattering_energy_V2@multisine/random/rig#22: 273.7217413774852
    chattering_energy_V2@multisine/random/rig#23: 54.72949341965428
    chattering_energy_V2@multisine/random/rig#24: 55.927886627333834
    chattering_energy_V2@multisine/random/rig#25: 79.71558943043428
    chattering_energy_V2@multisine/random/rig#26: 1540.9587522790011
    chattering_energy_V2@multisine/random/rig#27: 47.495220811652416
    chattering_energy_V2@multisine/random/rig#28: 52.292822404580825
    chattering_energy_V2@multisine/random/rig#29: 107.49075441650862
    chattering_energy_V2@multisine/random/rig#30: 1548.1435346612361
    chattering_energy_V2@multisine/random/rig#31: 54.304018950513935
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
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.9957746884977684
    worst_vertex: B_p*0.5,C_ip*5,beta_e*1.3,m_p*1.1 at F0=0 N
    neutral_modes: 2
    lmi_status: optimal
  q_margin_lmi:
    margin: 0.00038076833740956673
    margin_eig: 0.00038076833736335917
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:36f2f45abcbada51084f1de0959b4fb2b27399d9f33b80c6d6a9ba443a3c3f41
